"""The layering of docs/architecture.md, read from the source: imports only go down, no circles.

Every ``import`` statement counts, inside functions and ``TYPE_CHECKING`` blocks too; importing
``a.b.c`` also runs the ``__init__`` of ``a.b``, so that counts as an import of ``a.b``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("redarm_gym", "trajectory", "planners")

# (importer prefix, forbidden prefixes): docs/architecture.md, "must not import"
FORBIDDEN = [
    ("redarm_gym.robot", ("redarm_gym.collision", "redarm_gym.envs", "planners", "trajectory")),
    ("redarm_gym.collision", ("redarm_gym.envs", "planners", "trajectory")),
    ("redarm_gym", ("planners", "trajectory")),
    ("trajectory", ("redarm_gym", "planners")),
    ("planners.control", ("planners.evaluation", "planners.rl", "planners.reproduction",
                          "planners.cli")),
    ("planners.evaluation", ("planners.control", "planners.rl", "planners.reproduction",
                             "planners.cli")),
    ("planners.rl", ("planners.reproduction", "planners.cli")),
    ("planners.reproduction", ("planners.cli",)),
]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The project modules ``name`` imports, the packages whose ``__init__`` that runs included
    (except the packages ``name`` itself lives in, which are already being imported)."""
    is_pkg = path.name == "__init__.py"
    own = {".".join(name.split(".")[:k]) for k in range(1, name.count(".") + 1)}
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            stem = node.module or ""
            if node.level:
                base = name.split(".")
                base = base[: len(base) - node.level + (1 if is_pkg else 0)]
                stem = ".".join(base + ([node.module] if node.module else []))
            targets = [f"{stem}.{a.name}" if f"{stem}.{a.name}" in modules else stem
                       for a in node.names]
        else:
            continue
        for target in targets:
            parts = target.split(".")
            for k in range(len(parts), 0, -1):
                cand = ".".join(parts[:k])
                if cand in modules:
                    out.add(cand)
                    out.update(".".join(parts[:j]) for j in range(1, k)
                               if ".".join(parts[:j]) in modules
                               and ".".join(parts[:j]) not in own)
                    break
    out.discard(name)
    return out


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def test_no_import_circles(graph: dict[str, set[str]]) -> None:
    # Tarjan's strongly connected components; any component of two or more is a circle
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    assert circles == []


def test_imports_only_go_down(graph: dict[str, set[str]]) -> None:
    bad = []
    for name, targets in graph.items():
        for importer, forbidden in FORBIDDEN:
            if _within(name, importer):
                bad += [(name, t) for t in targets
                        if any(_within(t, f) for f in forbidden)]
                break  # the most specific rule applies (FORBIDDEN lists sub-packages first)
    assert bad == []


def test_flat_planner_modules_import_no_sub_package(graph: dict[str, set[str]]) -> None:
    subs = ("planners.control", "planners.evaluation", "planners.rl", "planners.reproduction",
            "planners.cli")
    flat = [n for n in graph if n.count(".") == 1 and n.startswith("planners.")
            and not any(_within(n, s) for s in subs)]
    assert flat, "no flat planners modules found"
    bad = [(n, t) for n in flat for t in graph[n] if any(_within(t, s) for s in subs)]
    assert bad == []


def test_the_graph_has_known_edges() -> None:
    """The graph builder finds imports at all: known edges are present."""
    modules = _modules()
    edges = _imports("planners.cli.eval", modules["planners.cli.eval"], modules)
    assert "planners.cli.arguments" in edges and "redarm_gym" in edges
