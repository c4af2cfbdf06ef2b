"""``cfql schema``: print the JSON Schema (draft 2020-12) of a file format.

``cfql schema run`` prints the schema of run.json; ``cfql schema --list`` names every schema.
The formats are described in docs/formats.md; the schemas ship inside the package
(cfql/schemas/NAME.json), so any JSON Schema validator can check a file against them.
"""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``schema`` command."""
    from cfql.schemas import NAMES

    p = sub.add_parser("schema", help="print the JSON Schema of a file format",
                       description=__doc__)
    p.add_argument("name", nargs="?", choices=NAMES, metavar="NAME",
                   help=f"one of: {', '.join(NAMES)}")
    p.add_argument("--list", action="store_true", help="list the schema names and what they cover")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print one schema, or the list of names."""
    from cfql.errors import InputError
    from cfql.schemas import NAMES, load_schema, schema_text

    if args.list:
        for name in NAMES:
            print(f"{name:9s} {load_schema(name)['title']}")
        return 0
    if args.name is None:
        raise InputError(f"schema: give a NAME (one of: {', '.join(NAMES)}) or --list")
    print(schema_text(args.name), end="")
    return 0
