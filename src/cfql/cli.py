# PYTHON_ARGCOMPLETE_OK
"""The ``cfql`` command.

Each sub-command lives in :mod:`cfql.commands` as a module with
``register(subparsers)``; it adds its parser and sets ``func`` to a handler
taking the parsed arguments and returning an exit status. Bad input anywhere
raises :class:`cfql.errors.InputError`, printed here as one line on stderr
with exit status 2.

Shell completion: with ``argcomplete`` installed (``pip install argcomplete``),
``eval "$(register-python-argcomplete cfql)"`` completes commands and options.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import re
import sys
import textwrap
from collections.abc import Sequence
from typing import Any

from cfql import __version__
from cfql._optional import DependencyNotInstalled
from cfql.errors import InputError, one_line

# Sub-command modules, in the order ``cfql --help`` lists them.
COMMANDS = ("arena", "learn", "evaluate", "navigate", "export", "reproduce", "tradeoff", "adapt",
            "faults", "arduino", "schema")

# reStructuredText markup that docstrings use and a terminal should not show.
_ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|obj):`~?([^`]+)`")
_LITERAL = re.compile(r"``([^`]+)``")
_INTERPRETED = re.compile(r"`([^`]+)`")


def plain_text(text: str | None) -> str | None:
    """``text`` with reStructuredText roles and literals reduced to their plain words."""
    if text is None:
        return None
    text = _ROLE.sub(lambda m: m.group(1).rsplit(".", 1)[-1], text)
    text = _LITERAL.sub(r"\1", text)
    text = _INTERPRETED.sub(r"'\1'", text)
    return text.replace("::\n", ":\n")


class _Formatter(argparse.HelpFormatter):
    """Rewraps each paragraph of a description on its own; keeps indented blocks as they are."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for para in textwrap.dedent(text).strip().split("\n\n"):
            if para.startswith((" ", "*", "-")) or "\n " in para:
                out.append("\n".join(indent + line for line in para.splitlines()))
            else:
                out.append(textwrap.fill(" ".join(para.split()), width,
                                         initial_indent=indent, subsequent_indent=indent))
        return "\n\n".join(out)


class _Parser(argparse.ArgumentParser):
    """An argument parser with plain-text help and one-line errors (exit status 2)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["description"] = plain_text(kwargs.get("description"))
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:  # type: ignore[override]
        if isinstance(kwargs.get("help"), str):
            kwargs["help"] = plain_text(kwargs["help"])
        return super().add_argument(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        # main() prints "cfql: error: "; name the sub-command only (never "cfql" twice).
        where = self.prog.removeprefix("cfql").strip()
        raise InputError(f"{where}: {message}" if where else message)


def build_parser() -> argparse.ArgumentParser:
    """The full ``cfql`` parser with every available sub-command."""
    parser = _Parser(
        prog="cfql",
        description="Learning robot navigation on tiny computers: QL, FQL and integer-only "
        "Compact FQL in a subsumption controller, with a Webots-faithful 2D simulator.",
        epilog="Run 'cfql COMMAND --help' for a command's options. File formats: docs/formats.md "
        "and 'cfql schema --list'.",
    )
    parser.add_argument("--version", action="version", version=f"cfql {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"cfql.commands.{name}").register(sub)
    return parser


def _autocomplete(parser: argparse.ArgumentParser) -> None:
    """Answer a shell's completion request when argcomplete is installed (else do nothing)."""
    try:
        import argcomplete
    except ImportError:
        return
    argcomplete.autocomplete(parser)


class _GuardedStdout:
    """``sys.stdout`` that remembers the first failed write (a full device, an I/O error)
    instead of raising it in the middle of a command; :func:`main` decides what it means.
    A closed pipe still raises ``BrokenPipeError`` (the reader went away)."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.error: OSError | None = None

    def write(self, text: str) -> int:
        if self.error is None:
            try:
                return self.inner.write(text)
            except BrokenPipeError:
                raise
            except OSError as exc:
                self.error = exc
        return len(text)

    def flush(self) -> None:
        if self.error is None:
            try:
                self.inner.flush()
            except BrokenPipeError:
                raise
            except OSError as exc:
                self.error = exc

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


def _writes_files(args: argparse.Namespace | None) -> bool:
    """Is the result of this command a file it wrote (so stdout only carries a summary line)?
    ``--version``, ``--help``, ``schema``, ``arena check`` and ``--list`` answer on stdout."""
    if args is None or getattr(args, "list", False):
        return False
    if args.command == "arena":
        return args.arena_command in ("show", "generate")
    return args.command not in ("schema",)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``cfql`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit status.

    When stdout cannot be written (``/dev/full``, an I/O error): a command whose result is the
    files it wrote exits with its status and one ``cfql: note:`` line on stderr (the files are
    the result; only the summary line is lost); a command whose only output is stdout
    (``--version``, ``--help``, ``schema``, ``arena check``, ``--list``) exits 2 with one
    ``cfql: error:`` line, as its output is lost.
    """
    guard = _GuardedStdout(sys.stdout)
    sys.stdout = guard
    parsed: list[argparse.Namespace] = []
    try:
        status = _main(argv, parsed)
        guard.flush()
    finally:
        sys.stdout = guard.inner
    if guard.error is not None:
        # What is still buffered can never be written: point stdout at /dev/null, so the
        # interpreter's own flush at exit does not fail again and print a traceback.
        with contextlib.suppress(OSError, ValueError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), guard.inner.fileno())
    if guard.error is not None and status == 0:
        reason = one_line(guard.error.strerror or guard.error)
        if _writes_files(parsed[0] if parsed else None):
            print(f"cfql: note: cannot write to stdout ({reason}); the results were written, "
                  "only this summary is lost", file=sys.stderr)
            return 0
        print(f"cfql: error: cannot write to stdout ({reason}); the output is lost",
              file=sys.stderr)
        return 2
    return status


def _main(argv: Sequence[str] | None, parsed: list[argparse.Namespace]) -> int:
    try:
        parser = build_parser()
        if argv is None:
            _autocomplete(parser)
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version: printed, then argparse exits.
            return exc.code if isinstance(exc.code, int) else 0
        parsed.append(args)
        return int(args.func(args) or 0)
    except (InputError, DependencyNotInstalled) as exc:
        print(f"cfql: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader of our output went away (``cfql schema run | head``): stop quietly, as
        # command-line tools do, and keep Python from complaining when it flushes stdout.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:
        # A file the user named could not be read or written (permissions, full disk, ...).
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"cfql: error: {one_line(where + str(exc.strerror or exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cfql: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
