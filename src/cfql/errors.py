"""The one exception type for bad user input.

Every user-facing entry point raises :class:`InputError` for input it rejects;
the CLI prints its message as a single line on stderr and exits with status 2.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input, with a one-line message naming the file and field.

    Args:
        message: One line, e.g. ``"arenas/x.toml: obstacles[2].radius_m must be > 0 (got -0.1)"``.
    """

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))
