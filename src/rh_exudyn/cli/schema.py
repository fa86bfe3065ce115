"""``rh-exudyn schema KIND``: the JSON Schema of a file kind, for editors."""

from __future__ import annotations

import json

from rh_exudyn.files.kinds import KINDS, json_schema


def register(sub) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of a file kind (for editors)",
                       description="Print the JSON Schema (draft 2020-12) of a file kind, with every key's "
                                   "description, unit and range, so an editor can validate and complete "
                                   "YAML files (e.g. '# yaml-language-server: $schema=vehicle.schema.json').")
    p.add_argument("kind", metavar="KIND", choices=list(KINDS), help=f"file kind: {', '.join(KINDS)}")
    p.set_defaults(func=run)


def run(args) -> int:
    print(json.dumps(json_schema(args.kind), indent=2))
    return 0
