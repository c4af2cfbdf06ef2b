#!/usr/bin/env python3
"""Generate ``docs/api.md``, the C API reference, from the comments of the public headers.

    python3 scripts/api_docs.py            # write docs/api.md
    python3 scripts/api_docs.py --check    # exit 1 if docs/api.md is not what the headers give

The headers (``core/include/cfql.h`` and ``core/include/cfql/*.h``) are the only place the API
is written: every function, struct (with each field), enum and compile-time option is taken
from them with the comment that documents it (the comment block above a declaration, or the
one after a field on its line). A field under ``#if`` carries its condition. Exit status: 0
written or in sync, 1 out of sync (``--check``), 2 a header the parser cannot read.
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INCLUDE = ROOT / "core" / "include"
OUT = ROOT / "docs" / "api.md"

_IDENT = re.compile(r"\b(cfql_\w+)\s*\(")
_OPTION = re.compile(r"#ifndef (CFQL_\w+)$")


class HeaderError(ValueError):
    """A header has a construct this generator cannot read."""


@dataclass
class Member:
    """A struct field or an enumerator."""

    name: str
    ctype: str
    doc: str
    condition: str = ""


@dataclass
class Item:
    """One documented declaration of a header."""

    kind: str  # "function", "struct", "enum", "option"
    name: str
    doc: str
    signature: str = ""
    members: list[Member] = field(default_factory=list)


@dataclass
class Header:
    """A header's own comment and its declarations, in their order."""

    path: str
    doc: str
    items: list[Item]


def _comment_text(lines: list[str]) -> str:
    """The words of a comment block, ``/*`` ``*`` ``*/`` removed, paragraphs kept."""
    out: list[str] = []
    for line in lines:
        s = line.strip()
        s = re.sub(r"^/\*+", "", s)
        s = re.sub(r"\*+/$", "", s)
        s = re.sub(r"^\*(?!\*)\s?", "", s)
        out.append(s.strip())
    text = "\n".join(out).strip()
    paragraphs = [" ".join(p.split()) for p in re.split(r"\n\s*\n", text)]
    return "\n\n".join(p for p in paragraphs if p)


def _take_comment(lines: list[str], i: int) -> tuple[str, int]:
    """The comment starting at line ``i`` and the index after it."""
    block = []
    while True:
        if i >= len(lines):
            raise HeaderError("unterminated comment")
        block.append(lines[i])
        if "*/" in lines[i]:
            return _comment_text(block), i + 1
        i += 1


def _split_decl(decl: str) -> list[tuple[str, str]]:
    """``uint16_t q[9][3]`` -> [("q", "uint16_t [9][3]")]; several declarators allowed."""
    decl = " ".join(decl.split())
    m = re.match(r"^((?:const\s+|unsigned\s+|struct\s+)*\w+)\s*(.*)$", decl)
    if not m:
        raise HeaderError(f"cannot read the field {decl!r}")
    base, rest = m.group(1), m.group(2)
    out = []
    for part in rest.split(","):
        part = part.strip()
        stars = part.count("*")
        name_m = re.match(r"^\**\s*(\w+)\s*((?:\[[^\]]*\])*)$", part)
        if not name_m:
            raise HeaderError(f"cannot read the field {decl!r}")
        suffix = name_m.group(2)
        out.append((name_m.group(1), f"{base}{' ' + '*' * stars if stars else ''}{suffix}"))
    return out


def _members(lines: list[str], i: int, kind: str) -> tuple[list[Member], str, int]:
    """The members of the struct or enum whose body starts after line ``i``; its name."""
    members: list[Member] = []
    conds: list[str] = []
    pending = ""
    i += 1
    while i < len(lines):
        s = lines[i].strip()
        if s.startswith("}"):
            m = re.match(r"^\}\s*(\w+)\s*;", s)
            if not m:
                raise HeaderError(f"cannot read the end of a {kind}: {s!r}")
            return members, m.group(1), i + 1
        if not s:
            i += 1
        elif s.startswith("/*"):
            pending, i = _take_comment(lines, i)
        elif s.startswith("#if"):
            conds.append(s.split(None, 1)[1] if " " in s else s)
            i += 1
        elif s.startswith("#else"):
            conds[-1] = f"!({conds[-1]})"
            i += 1
        elif s.startswith("#endif"):
            conds.pop()
            i += 1
        else:
            code, _, rest = lines[i].partition("/*")
            doc_lines = []
            if rest:
                doc_lines.append("/*" + rest)
                while "*/" not in doc_lines[-1]:
                    i += 1
                    doc_lines.append(lines[i])
            doc = " ".join(filter(None, [pending, _comment_text(doc_lines) if doc_lines else ""]))
            pending = ""
            cond = " && ".join(conds)
            code = code.strip()
            if kind == "enum":
                name = code.rstrip(",").split("=")[0].strip()
                value = code.rstrip(",").split("=")[1].strip() if "=" in code else ""
                members.append(Member(name, value, doc, cond))
            else:
                if not code.endswith(";"):
                    raise HeaderError(f"cannot read the field {code!r}")
                for name, ctype in _split_decl(code[:-1]):
                    members.append(Member(name, ctype, doc, cond))
            i += 1
    raise HeaderError(f"unterminated {kind}")


def _function(lines: list[str], i: int) -> tuple[str, str, int]:
    """The signature and name of the function declared or defined from line ``i``."""
    text = ""
    j = i
    while True:
        text += " " + lines[j].strip()
        if text.count("(") and text.count("(") == text.count(")"):
            break
        j += 1
    sig = " ".join(text.split())
    sig = re.sub(r"\s*\{.*$", "", sig).rstrip(";").strip()
    sig = re.sub(r"^(static inline|CFQL_SHARED_FAST|CFQL_SHARED|CFQL_INLINE)\s+", "", sig)
    name = _IDENT.search(sig)
    if name is None:
        raise HeaderError(f"cannot read the function {sig!r}")
    j += 1
    if "{" in text or (j < len(lines) and lines[j].strip() == "{"):
        depth = text.count("{") - text.count("}")
        while depth > 0 or (depth == 0 and "{" not in text):
            text += lines[j]
            depth = text.count("{") - text.count("}")
            j += 1
    return sig, name.group(1), j


def parse_header(path: Path) -> Header:
    """Every documented declaration of one header."""
    lines = path.read_text(encoding="utf-8").splitlines()
    items: list[Item] = []
    seen: set[str] = set()
    head_doc, i = _take_comment(lines, 0) if lines and lines[0].startswith("/*") else ("", 0)
    pending = ""
    while i < len(lines):
        raw = lines[i]
        s = raw.strip()
        opt = _OPTION.match(s)
        if not s:
            pending = ""
            i += 1
        elif s.startswith("/*"):
            pending, i = _take_comment(lines, i)
            if re.match(r"^-+ .* -+$", pending):  # A section rule, no declaration's comment.
                pending = ""
        elif opt and not opt.group(1).endswith("_H"):
            name, doc, j = opt.group(1), pending, i + 1
            value = ""
            while j < len(lines) and not lines[j].strip().startswith("#endif"):
                t = lines[j].strip()
                if t.startswith("/*"):
                    doc, j = _take_comment(lines, j)
                    continue
                m = re.match(rf"#define {name}\s+(.*)$", t)
                if m:
                    value = m.group(1).strip()
                j += 1
            items.append(Item("option", name, doc, value))
            pending, i = "", j + 1
        elif s.startswith(("typedef struct", "typedef enum")):
            kind = "struct" if "struct" in s else "enum"
            members, name, i = _members(lines, i, kind)
            items.append(Item(kind, name, pending, members=members))
            pending = ""
        elif raw[:1].isalpha() and _IDENT.search(raw) and not s.startswith(("typedef", "#")):
            sig, name, i = _function(lines, i)
            if name not in seen:
                items.append(Item("function", name, pending, sig))
                seen.add(name)
            elif pending:  # The prototype's comment of a function first seen with its body.
                next(it for it in items if it.name == name).doc = pending
            pending = ""
        else:
            if not s.startswith("#"):
                pending = ""
            i += 1
    return Header(path.relative_to(INCLUDE).as_posix(), head_doc, items)


def headers() -> list[Path]:
    """The public headers: cfql.h first, then cfql/*.h in name order."""
    return [INCLUDE / "cfql.h", *sorted((INCLUDE / "cfql").glob("*.h"))]


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n\n", " ") or "-"


def render(parsed: list[Header]) -> str:
    """docs/api.md from the parsed headers."""
    out = [
        "# C API reference",
        "",
        "*For Arduino users and anyone who calls the C core.* Index of every page: "
        "[docs/README.md](README.md).",
        "",
        "<!-- Generated by scripts/api_docs.py from the comments of core/include/cfql.h and "
        "core/include/cfql/*.h: do not edit by hand; run `python3 scripts/api_docs.py`. -->",
        "",
        "In a sketch, `#include <cfql.h>` (it gives the C core C linkage in C++); the build "
        "options are set in the library's `cfql/options.h`. Every object is a struct the "
        "caller owns, set up by its `*_init()` from a params struct that `*_default_params()` "
        "fills; functions return `CFQL_OK` (0) or a negative `cfql_status_t`. Speeds are in "
        "speed units (0.1 rad/s of wheel speed), sensor values are ADC counts. Fields under a "
        "condition exist only in builds where it holds.",
        "",
    ]
    for h in parsed:
        out += [f"## `{h.path}`", ""]
        if h.doc:
            out += [h.doc, ""]
        options = [it for it in h.items if it.kind == "option"]
        if options:
            out += ["Compile-time options (set them in `cfql/options.h`):", "",
                    "| option | default | meaning |", "|---|---|---|"]
            out += [f"| `{o.name}` | `{_cell(o.signature)}` | {_cell(o.doc)} |" for o in options]
            out.append("")
        for it in h.items:
            if it.kind == "function":
                out += [f"### `{it.name}()`", "", "```c", it.signature + ";", "```", ""]
                if it.doc:
                    out += [it.doc, ""]
            elif it.kind in ("struct", "enum"):
                out += [f"### `{it.name}` ({it.kind})", ""]
                if it.doc:
                    out += [it.doc, ""]
                head = "| field | type | meaning |" if it.kind == "struct" else \
                    "| name | value | meaning |"
                out += [head, "|---|---|---|"]
                for m in it.members:
                    cond = f" (only if `{m.condition}`)" if m.condition else ""
                    out.append(f"| `{m.name}` | `{_cell(m.ctype)}` | {_cell(m.doc)}{cond} |")
                out.append("")
    return "\n".join(out).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write docs/api.md, or with ``--check`` compare it; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare with docs/api.md")
    ap.add_argument("--out", type=Path, default=OUT, help="the page (default: docs/api.md)")
    args = ap.parse_args(argv)
    try:
        text = render([parse_header(p) for p in headers()])
    except (HeaderError, IndexError, StopIteration) as exc:
        print(f"api_docs: {exc}", file=sys.stderr)
        return 2
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.is_file() else ""
        if current != text:
            print(f"api_docs: {args.out} is not in sync with the headers "
                  "(run python3 scripts/api_docs.py)", file=sys.stderr)
            return 1
        return 0
    tmp = args.out.with_suffix(".md.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(args.out)
    print(f"api_docs: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
