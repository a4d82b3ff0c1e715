"""The layers of docs/architecture.md, checked on the source: each module imports
only from its own room and the rooms below it, CGAL is imported by one module,
and the certificate shares nothing with what it checks but the geometry layer."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "exactquads"

# Room of a module -> rank; a module may import rooms of lower rank and its own room.
RANKS = {
    "base": 0,  # errors, _lazy, seeds, highs: used by everyone
    "geometry": 1,
    "mis": 1,  # any graph: knows nothing of geometry
    "quads": 2,
    "methods": 3,  # pipeline, pairing, mesh, certificate, result, optimum, tiling
    "front": 4,  # routes: the front door choosing among the methods
    "io": 5,
    "paper": 6,  # Table 1, figures, demo: pictures and files from io
    "testing": 7,  # the test kit builds on the paper's families
    "cli": 8,
    "top": 9,  # the package's __init__ and __main__
}
BASE = {"errors", "_lazy", "seeds", "_validate", "highs", "records", "plugins", "__version__"}


def room(module: str) -> str:
    """The room of ``exactquads.a.b``."""
    parts = module.split(".")[1:]
    if not parts or parts[0] in ("__init__", "__main__"):
        return "top"
    head = parts[0]
    if head in BASE:
        return "base"
    if head in ("geometry", "mis", "quads", "io", "paper", "testing"):
        return head
    if head in ("cli", "routes"):
        return {"cli": "cli", "routes": "front"}[head]
    return "methods"


def module_name(path: Path) -> str:
    relative = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(relative.parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts.pop()
    return ".".join(parts)


def imports_of(path: Path) -> set[str]:
    """Every module named by an import anywhere in the file (functions included)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module == "exactquads":
            names.update(f"exactquads.{alias.name}" for alias in node.names)  # import mis
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


SOURCES = sorted(p for p in PACKAGE.rglob("*.py"))
MODULES = {module_name(p): p for p in SOURCES}


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_only_from_rooms_below(name: str) -> None:
    here = room(name)
    if here == "top":
        return
    wrong = []
    for imported in imports_of(MODULES[name]):
        if not imported.startswith("exactquads"):
            continue
        there = room(imported)
        if there == "top":
            wrong.append(imported)  # the package's lazy surface is for users only
        elif there != here and RANKS[there] >= RANKS[here]:
            wrong.append(imported)
    assert not wrong, f"{name} ({here}) imports {sorted(wrong)} from its own rank or above"


def test_cgal_is_imported_by_one_module() -> None:
    importers = sorted(
        name
        for name, path in MODULES.items()
        if any(m == "CGAL" or m.startswith("CGAL.") for m in imports_of(path))
    )
    assert importers == ["exactquads.quads.cgal"]


def test_geometry_and_mis_are_independent_of_each_other() -> None:
    for name, path in MODULES.items():
        if room(name) in ("geometry", "mis"):
            other = "mis" if room(name) == "geometry" else "geometry"
            assert not any(room(m) == other for m in imports_of(path) if m.startswith("exactquads"))


def test_the_certificate_uses_only_the_geometry_layer() -> None:
    used = {m for m in imports_of(MODULES["exactquads.certificate"]) if m.startswith("exactquads.")}
    assert {room(m) for m in used} <= {"base", "geometry"}, used


def test_the_tiled_certificate_uses_only_the_certificate_and_geometry() -> None:
    used = {
        m
        for m in imports_of(MODULES["exactquads.tiled_certificate"])
        if m.startswith("exactquads.") and m != "exactquads.certificate"
    }
    assert {room(m) for m in used} <= {"base", "geometry"}, used


def test_the_room_rule_catches_an_upward_import() -> None:
    # the check itself can fail: a geometry module importing the pipeline is caught
    assert RANKS[room("exactquads.pipeline")] > RANKS[room("exactquads.geometry.points")]
    assert room("exactquads.quads.graph") == "quads"
    assert room("exactquads") == "top"


def _package_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports (function-level imports included),
    an ``import exactquads.a`` of a package counted as its ``__init__``."""
    graph = {}
    for name, path in MODULES.items():
        targets = set()
        for imported in imports_of(path):
            while imported and imported not in MODULES:  # "from pkg.mod import name"
                imported = imported.rpartition(".")[0]
            if imported and imported != name and imported.startswith("exactquads."):
                targets.add(imported)
        graph[name] = targets
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected component of more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle_between_modules() -> None:
    # per module, function-level imports included; a package's __init__ re-exporting
    # its own modules is not a cycle of ideas, so imports of a package's own
    # __init__ from inside it are left out
    graph = _package_graph()
    for name, targets in graph.items():
        graph[name] = {t for t in targets if not name.startswith(t + ".")}
    assert _cycles(graph) == []


def test_the_cycle_check_finds_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


#: Lines of code a function may have, its docstring left out (issue: no function
#: holds more than one screenful of ideas).
MAX_FUNCTION_LINES = 100


def _long_functions(source: str, limit: int = MAX_FUNCTION_LINES) -> list[tuple[str, int]]:
    """``(name, lines)`` of the functions of `source` with more than `limit` lines
    of code (from ``def`` to the last line, the docstring not counted)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            lines = node.end_lineno - node.lineno + 1
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                if isinstance(first.value.value, str):
                    lines -= first.end_lineno - first.lineno + 1
            if lines > limit:
                found.append((node.name, lines))
    return found


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_function_above_the_limit(name: str) -> None:
    assert _long_functions(MODULES[name].read_text(encoding="utf-8")) == []


def test_the_length_check_counts_code_not_docstrings() -> None:
    body = "".join(f"    x{i} = {i}\n" for i in range(4))
    doc = '    """' + "\n" * 10 + '    """\n'
    source = f"def short():\n{doc}{body}\ndef long():\n{body}{body}"
    assert _long_functions(source, limit=6) == [("long", 9)]
