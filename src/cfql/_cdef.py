"""cffi declarations of the C core, generated from ``core/include/cfql/*.h``.

The public headers are the only place the core's contract is written. This module runs the C
preprocessor over them with the build's ``-D`` flags, parses the result with pycparser (which
comes with cffi), and prints back every typedef, enum and function declaration as cffi's
``cdef`` wants them: ``static inline`` definitions become plain declarations, and every
object-like ``CFQL_*`` macro of the headers becomes ``#define NAME ...`` (cffi then reads its
value from the compiled core, so a ``-D`` option reaches Python too).

:func:`check_source` renders a C function that takes the address of every declared function
into a pointer of the declared type and the address of every declared struct field into a
pointer of the declared field type. Compiled against the real headers with
``-Werror=incompatible-pointer-types``, it turns any disagreement between a declaration and
the header into a compile error; cffi's own checks catch field offsets, sizes and enum values.

Only the standard library and pycparser are used, so the build hook can load this file
without importing the ``cfql`` package.
"""

from __future__ import annotations

import copy
import os
import re
import subprocess
import tempfile
from collections.abc import Iterable, Mapping

from pycparser import c_ast, c_generator, c_parser

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
INCLUDE = os.path.join(ROOT, "core", "include")
HEADER_DIR = os.path.join(INCLUDE, "cfql")
#: The umbrella header: every public header of the core.
UMBRELLA = "cfql/core.h"

#: Fixed-width types cffi knows natively; pycparser only needs to see them as type names.
_BUILTIN_TYPES = ("int8_t", "uint8_t", "int16_t", "uint16_t", "int32_t", "uint32_t",
                  "int64_t", "uint64_t", "size_t")
_PRELUDE_MARK = "/* cfql-cdef: end of prelude */"
_MACRO = re.compile(r"^\s*#\s*define\s+(CFQL_[A-Za-z0-9_]+)(?!\()(?:\s+(\S.*))?$")
#: Object-like macros that are not integer constants.
_NOT_CONSTANTS = frozenset({"CFQL_INLINE", "CFQL_INLINE_FAST", "CFQL_SHARED", "CFQL_SHARED_FAST"})


def define_flags(defines: Mapping[str, str | int | None]) -> list[str]:
    """``-DNAME[=VALUE]`` compiler flags of a define mapping (None: defined without a value)."""
    return [f"-D{k}" if v is None else f"-D{k}={v}" for k, v in sorted(defines.items())]


def parse_defines(text: str) -> dict[str, str | None]:
    """``"A=1 B"`` (the ``CFQL_CORE_DEFINES`` environment variable) as ``{"A": "1", "B": None}``.

    Raises:
        ValueError: A word that is not a C macro name, optionally with ``=value``.
    """
    out: dict[str, str | None] = {}
    for word in text.split():
        name, eq, value = word.partition("=")
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            raise ValueError(f"CFQL_CORE_DEFINES: {word!r} is not NAME or NAME=VALUE")
        out[name] = value if eq else None
    return out


def macro_constants(header_dir: str = HEADER_DIR) -> list[str]:
    """Names of the object-like ``CFQL_*`` macros of the headers, minus include guards."""
    names: set[str] = set()
    for fname in sorted(os.listdir(header_dir)):
        if not fname.endswith(".h"):
            continue
        with open(os.path.join(header_dir, fname), encoding="utf-8") as f:
            for line in f:
                m = _MACRO.match(line)
                # A guard has no value; a macro without a value is a flag, not a constant.
                if m and m.group(2) and m.group(1) not in _NOT_CONSTANTS:
                    names.add(m.group(1))
    return sorted(names)


def preprocess(defines: Mapping[str, str | int | None], cc: str | None = None,
               include: str = INCLUDE) -> str:
    """The umbrella header after the C preprocessor, with the build's defines.

    ``<stdint.h>`` and ``<stddef.h>`` resolve to empty stand-ins (cffi knows their types) and
    ``__attribute__`` is removed, so the output is plain C99 that pycparser reads.
    """
    cc = cc or os.environ.get("CC", "cc")
    with tempfile.TemporaryDirectory() as tmp:
        for std in ("stdint.h", "stddef.h"):
            with open(os.path.join(tmp, std), "w", encoding="utf-8") as f:
                f.write("/* Types are declared by the cdef prelude. */\n")
        src = os.path.join(tmp, "cdef.c")
        with open(src, "w", encoding="utf-8") as f:
            f.write(f'#include "{UMBRELLA}"\n')
        cmd = [cc.split()[0], *cc.split()[1:], "-E", "-P", "-std=c99", "-nostdinc",
               "-I", tmp, "-I", include, "-D__attribute__(x)=", *define_flags(defines), src]
        res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"preprocessing {UMBRELLA} failed: {res.stderr.strip()}")
    return res.stdout


def _parse(text: str) -> c_ast.FileAST:
    prelude = "".join(f"typedef int {t};\n" for t in _BUILTIN_TYPES)
    ast = c_parser.CParser().parse(prelude + text, filename=UMBRELLA)
    ast.ext = ast.ext[len(_BUILTIN_TYPES):]
    return ast


def _as_declaration(node: c_ast.Node) -> c_ast.Node | None:
    """A top-level node as a cdef declaration (None: nothing to declare)."""
    if isinstance(node, c_ast.FuncDef):
        node = node.decl
    if isinstance(node, c_ast.Typedef):
        return node
    if isinstance(node, c_ast.Decl):
        d = copy.deepcopy(node)
        d.storage, d.funcspec = [], []
        return d
    return None


def generate(defines: Mapping[str, str | int | None] | None = None, cc: str | None = None) -> str:
    """The cffi ``cdef`` text of the whole core, built with ``defines``."""
    ast = _parse(preprocess(defines or {}, cc))
    gen = c_generator.CGenerator()
    lines = [f"/* Generated from core/include/{UMBRELLA} by cfql/_cdef.py. Do not edit. */"]
    for node in ast.ext:
        decl = _as_declaration(node)
        if decl is not None:
            lines.append(gen.visit(decl) + ";")
    lines += [f"#define {name} ..." for name in macro_constants()]
    return "\n".join(lines) + "\n"


def _pointer_to(decl: c_ast.Decl, name: str, init: c_ast.Node) -> c_ast.Decl:
    """``TYPE (*name) = init`` for the type of ``decl`` (function or object)."""
    d = copy.deepcopy(decl)
    d.name, d.storage, d.funcspec, d.init, d.bitsize = name, [], [], init, None
    inner = d.type
    while not isinstance(inner, c_ast.TypeDecl):
        inner = inner.type
    inner.declname = name
    d.type = c_ast.PtrDecl(quals=[], type=d.type)
    return d


def _struct_typedefs(ast: c_ast.FileAST) -> Iterable[tuple[str, list[c_ast.Decl]]]:
    for node in ast.ext:
        if isinstance(node, c_ast.Typedef) and isinstance(node.type, c_ast.TypeDecl):
            st = node.type.type
            if isinstance(st, c_ast.Struct) and st.decls:
                yield node.name, [f for f in st.decls if isinstance(f, c_ast.Decl)]


def check_source(cdef: str) -> str:
    """C code that compiles against the real headers only when ``cdef`` agrees with them.

    ``cdef`` is a cffi declaration text (``#define NAME ...`` lines are skipped: cffi reads
    those values from the compiler).
    """
    text = re.sub(r"/\*.*?\*/", " ", cdef, flags=re.S)
    text = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))
    ast = _parse(text.replace("...;", ""))
    gen = c_generator.CGenerator()
    body: list[str] = []
    for node in ast.ext:
        if isinstance(node, c_ast.Decl) and isinstance(node.type, c_ast.FuncDecl):
            ptr = _pointer_to(node, "fn", c_ast.UnaryOp("&", c_ast.ID(node.name)))
            body.append("    { " + gen.visit(ptr) + "; (void)fn; }")
    for tname, fields in _struct_typedefs(ast):
        for f in fields:
            init = c_ast.UnaryOp("&", c_ast.StructRef(c_ast.ID("obj"), "->", c_ast.ID(f.name)))
            ptr = _pointer_to(f, "field", init)
            body.append(f"    {{ {tname} *obj = 0; " + gen.visit(ptr) + "; (void)field; }")
    return ("/* Every declaration of the cdef, checked against the headers. */\n"
            f'#include "{UMBRELLA}"\n'
            "void cfql_cdef_check(void);\n"
            "void cfql_cdef_check(void)\n{\n" + "\n".join(body) + "\n}\n")


def check(cdef: str, defines: Mapping[str, str | int | None] | None = None,
          cc: str | None = None) -> None:
    """Compile :func:`check_source` of ``cdef`` against the headers.

    Raises:
        RuntimeError: A declaration disagrees with the header (the compiler's message).
    """
    cc = cc or os.environ.get("CC", "cc")
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "cdef_check.c")
        with open(src, "w", encoding="utf-8") as f:
            f.write(check_source(cdef))
        cmd = [*cc.split(), "-std=c99", "-fsyntax-only", "-Wall", "-Wextra",
               "-Werror=incompatible-pointer-types", "-Werror=int-conversion",
               "-I", INCLUDE, *define_flags(defines or {}), src]
        res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError("the cffi declarations disagree with core/include/cfql/*.h:\n"
                           + res.stderr.strip())
