"""``rh-exudyn show NAME``: print a bundled data file so a user can copy and edit it."""

from __future__ import annotations

import sys

from rh_exudyn.files import bundled


def register(sub) -> None:
    p = sub.add_parser("show", help="print a bundled data file (to copy and edit)",
                       description="Print the bundled file NAME (see `rh-exudyn list`) as it is stored. "
                                   "Redirect it to a file to start your own: "
                                   "`rh-exudyn show compact_hatchback > my_car.yaml`. Relative paths "
                                   "inside a copied scenario or study point at files beside the original; "
                                   "replace them with bundled names or your own paths.")
    p.add_argument("name", metavar="NAME", help="bundled file name (e.g. compact_hatchback, potholes)")
    p.add_argument("--path", action="store_true", help="print the file's location instead of its text")
    p.set_defaults(func=run)


def run(args) -> int:
    path = bundled.find(args.name, key="NAME")
    if args.path:
        print(path)
    else:
        sys.stdout.write(path.read_text(encoding="utf-8"))
    return 0
