"""The ``cfql`` command.

Each sub-command lives in :mod:`cfql.commands` as a module with
``register(subparsers)``; it adds its parser and sets ``func`` to a handler
taking the parsed arguments and returning an exit status. Bad input anywhere
raises :class:`cfql.errors.InputError`, printed here as one line on stderr
with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from cfql._optional import DependencyNotInstalled
from cfql.errors import InputError

# Sub-command modules, in the order ``cfql --help`` lists them.
COMMANDS = ("arena", "learn", "navigate", "export", "reproduce", "faults")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The full ``cfql`` parser with every available sub-command."""
    parser = _Parser(
        prog="cfql",
        description="Learning robot navigation on tiny computers: QL, FQL and integer-only "
        "Compact FQL in a subsumption controller, with a Webots-faithful 2D simulator.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"cfql.commands.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``cfql`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit status."""
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except (InputError, DependencyNotInstalled) as exc:
        print(f"cfql: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        # A file the user named could not be read or written (permissions, full disk, ...).
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"cfql: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cfql: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
