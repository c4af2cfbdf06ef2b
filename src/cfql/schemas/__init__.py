"""JSON Schemas (draft 2020-12) of every file cfql reads or writes.

Each schema ships as ``cfql/schemas/NAME.json`` and is documented in ``docs/formats.md``:

========  ==============================================================
NAME      File
========  ==============================================================
arena     an arena TOML file, as parsed (``tomllib.load``)
robot     a robot TOML file (a variant of the simulated robot), as parsed
learn     ``learn.json`` written by ``cfql learn``
run       ``run.json`` written by ``cfql navigate``
eval      ``eval.json`` written by ``cfql evaluate``
metrics   ``metrics.json`` written by ``cfql reproduce``
policy    the policy file (``policy.json``) written by ``cfql learn``
tradeoff  ``tradeoff.json`` written by ``cfql tradeoff``
adapt     ``adapt.json`` written by ``cfql adapt``
========  ==============================================================

Example::

    from cfql.schemas import load_schema, validate
    schema = load_schema("run")
    validate(json.load(open("runs/navigate/run.json")), "run")   # needs jsonschema

A schema states the shape of a file (keys, types, ranges). The loaders check more (a policy
file's checksum, an arena's geometry), so a file that passes its schema can still be refused.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

#: Every shipped schema, in the order ``cfql schema --list`` prints them.
NAMES = ("arena", "robot", "learn", "run", "eval", "metrics", "policy", "tradeoff", "adapt")


@cache
def _text(name: str) -> str:
    return resources.files(__package__).joinpath(f"{name}.json").read_text(encoding="utf-8")


def schema_text(name: str) -> str:
    """The schema ``name`` as the JSON text shipped in the package.

    Raises:
        KeyError: ``name`` is not one of :data:`NAMES`.
    """
    if name not in NAMES:
        raise KeyError(f"unknown schema {name!r} (known: {', '.join(NAMES)})")
    return _text(name)


def load_schema(name: str) -> dict[str, Any]:
    """The schema ``name`` as a dict (a new copy on each call)."""
    return json.loads(schema_text(name))


def validate(doc: Any, name: str) -> None:
    """Check ``doc`` against schema ``name``.

    Needs the optional ``jsonschema`` package (``pip install jsonschema``).

    Raises:
        jsonschema.ValidationError: ``doc`` breaks the schema (the error names the path).
        ImportError: ``jsonschema`` is not installed.
    """
    try:
        import jsonschema
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("cfql.schemas.validate needs jsonschema: "
                          "pip install jsonschema") from exc
    validator = jsonschema.Draft202012Validator(load_schema(name))
    error = jsonschema.exceptions.best_match(validator.iter_errors(doc))
    if error is not None:
        raise error
