"""The simulator's modules depend one way: the arena parser knows nothing of the world.

Every import between ``cfql.sim`` modules counts, at module level or inside a function, except
those under ``if TYPE_CHECKING:`` (annotations only), so a cycle cannot hide behind a
function-local import.
"""

from __future__ import annotations

import ast
from pathlib import Path

SIM = Path(__file__).resolve().parents[2] / "src" / "cfql" / "sim"


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _sim_imports(path: Path) -> set[str]:
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module.startswith("cfql.sim."):
                found.add(node.module.split(".")[2])
            elif node.module == "cfql.sim":
                found.add("__init__")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("cfql.sim."):
                    found.add(alias.name.split(".")[2])
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text()))
    found.discard("_kernel")  # The compiled extension imports nothing back.
    return found


def _graph() -> dict[str, set[str]]:
    return {p.stem: _sim_imports(p) for p in SIM.glob("*.py") if p.stem != "__init__"}


def test_no_import_cycle_in_the_simulator() -> None:
    graph = _graph()
    state: dict[str, int] = {}

    def walk(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            assert nxt != "__init__", f"{node} imports the cfql.sim package from inside it"
            if state.get(nxt) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*stack, node, nxt]))
            if nxt not in state:
                walk(nxt, [*stack, node])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            walk(node, [])


def test_the_arena_parser_needs_no_simulator_module() -> None:
    graph = _graph()
    assert graph["arena"] == set()
    assert {"arena", "reach", "scene"} <= graph["load"]
    assert "load" not in graph["reach"] and "load" not in graph["world"]
