"""The package layout: every module imports, no import cycle, no module over 400 lines.

The import graph is read from the source (AST), so lazy imports inside functions count too: a
cycle hidden behind a function-level import is still a cycle.
"""

from __future__ import annotations

import ast
import importlib
import pathlib

import pytest

import urdfdyn

PACKAGE = pathlib.Path(urdfdyn.__file__).resolve().parent
MAX_LINES = 400


def _modules() -> dict[str, pathlib.Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = ("urdfdyn",) + path.relative_to(PACKAGE).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES.get(name, pathlib.Path()).name == "__init__.py"


def _runtime_nodes(tree: ast.AST):
    """Every node except those under ``if TYPE_CHECKING:`` (imports for annotations only,
    which never run and so cannot form a cycle)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _imports(name: str, path: pathlib.Path) -> set[str]:
    """The package's modules that ``name`` imports at run time, at any nesting level (lazy
    imports inside functions count: they hide a cycle, they do not remove it)."""
    package = name if _is_package(name) else name.rpartition(".")[0]
    found = set()
    for node in _runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            targets = [f"{origin}.{alias.name}" if f"{origin}.{alias.name}" in MODULES
                       else origin for alias in node.names]
        for target in targets:
            while target and target not in MODULES:   # `import urdfdyn.a.b` -> urdfdyn.a.b
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a list of modules (first == last), or None; iterative DFS."""
    state: dict[str, int] = {}
    for start in sorted(graph):
        if state.get(start):
            continue
        stack = [(start, iter(sorted(graph[start])))]
        path = [start]
        state[start] = 1
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(child) == 1:
                return path[path.index(child):] + [child]
            elif not state.get(child):
                state[child] = 1
                path.append(child)
                stack.append((child, iter(sorted(graph.get(child, ())))))
    return None


def test_the_graph_reader_sees_lazy_and_relative_imports():
    graph = {name: _imports(name, path) for name, path in MODULES.items()}
    assert "urdfdyn.lint.inspect" in graph["urdfdyn.model.robot"]      # a lazy import
    assert "urdfdyn.bench.cases" in graph["urdfdyn.bench.run"]          # from . import cases
    assert "urdfdyn.model.link" in graph["urdfdyn.model.arm"]
    # sim.audits imports Trajectory for its annotations only (under TYPE_CHECKING)
    assert "urdfdyn.sim.trajectory" not in graph["urdfdyn.sim.audits"]
    assert "urdfdyn.sim.audits" in graph["urdfdyn.sim.trajectory"]     # a lazy import
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle():
    graph = {name: _imports(name, path) for name, path in MODULES.items()}
    assert _cycle(graph) is None


@pytest.mark.parametrize("name", sorted(set(MODULES) - {"urdfdyn.__main__"}))  # it runs the CLI
def test_every_module_imports(name):
    importlib.import_module(name)


def test_no_module_over_the_line_limit():
    long = {name: n for name, path in MODULES.items()
            if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}
