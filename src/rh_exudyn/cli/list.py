"""``rh-exudyn list``: the bundled vehicles, scenarios, studies, gradings and targets."""

from __future__ import annotations

from rh_exudyn.cli._common import dumps
from rh_exudyn.files import bundled

_ORDER = ("vehicle", "scenario", "study", "grading", "targets")


def register(sub) -> None:
    p = sub.add_parser("list", help="list the bundled data files with their descriptions",
                       description="List the data files that come with the package. A bare NAME on any "
                                   "command addresses one of them; `rh-exudyn show NAME` prints it.")
    p.add_argument("--kind", choices=_ORDER, help="only this kind of file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    files = [f for f in bundled.catalogue().values() if args.kind in (None, f.kind)]
    files.sort(key=lambda f: (_ORDER.index(f.kind), f.name))
    if args.json:
        print(dumps([{"name": f.name, "kind": f.kind, "description": f.description} for f in files]))
        return 0
    width = max(len(f.name) for f in files)
    kind = None
    for f in files:
        if f.kind != kind:
            print(f"{'' if kind is None else chr(10)}{f.kind}:")
            kind = f.kind
        print(f"  {f.name:<{width}}  {f.description}")
    return 0
