"""Argument types and checks shared by the sub-commands: each bad value is one clear line."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from cfql.errors import InputError

AGENTS = ("ql", "fql", "cfql")


def positive_int(text: str) -> int:
    """An integer >= 1 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1 (got {value})")
    return value


def non_negative_int(text: str) -> int:
    """An integer >= 0 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer (got {text!r})") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (got {value})")
    return value


def seed_int(text: str) -> int:
    """A seed: an integer in 0..2**32-1 (argparse type)."""
    value = non_negative_int(text)
    if value > 0xFFFFFFFF:
        raise argparse.ArgumentTypeError(f"must be < 2**32 (got {value})")
    return value


def output_dir(path: str, option: str = "--out") -> Path:
    """Check that ``path`` is a folder we can create or write into, without creating it."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError(f"{option} {path}: exists and is not a folder")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: folder is not writable")
    return out


def input_file(path: str, option: str) -> Path:
    """Check that ``path`` is a readable file."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{option} {path}: no such file")
    if not os.access(p, os.R_OK):
        raise InputError(f"{option} {path}: file is not readable")
    return p


def arena_file(name_or_path: str) -> Path:
    """An ``--arena`` value: a TOML file, or the name of a shipped arena (``reference``)."""
    from cfql.sim import resolve_arena

    path = Path(resolve_arena(name_or_path))
    return input_file(str(path), "--arena")


def default_out(command: str, *parts: object) -> str:
    """The default ``--out``: ``runs/COMMAND-PART-PART...`` (e.g. ``runs/learn-avoid-cfql``)."""
    words = [command, *(str(p) for p in parts if p is not None and str(p) != "")]
    return str(Path("runs") / "-".join(w.replace(os.sep, "_") for w in words))
