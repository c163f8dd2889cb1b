"""The packages' imports: every module of ``toytree`` and ``mujoco_exp`` imports on its own, and
no module imports itself through others (read statically, every ``import`` and ``from``,
those inside functions and under ``if TYPE_CHECKING`` included)."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("toytree", "mujoco_exp")


def package_modules() -> dict[str, Path]:
    """Every module of the packages by dotted name (a package by its own name), ``__main__``
    left out: importing it runs the command line."""
    modules = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__main__":
                continue
            modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


# Run in one interpreter to stay fast; before each import every module of the packages is
# dropped from sys.modules, so each one starts from none of them loaded, as in a fresh process
# (third-party modules stay loaded: only the order of the packages' own imports matters here).
IMPORT_EACH_ALONE = """
import importlib, json, sys
failures = {}
for name in json.loads(sys.argv[1]):
    for loaded in [m for m in sys.modules if m.split(".")[0] in %r]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as e:
        failures[name] = f"{type(e).__name__}: {e}"
print(json.dumps(failures))
"""


def test_every_module_imports_alone():
    names = sorted(package_modules())
    assert {"toytree", "toytree.recipes", "mujoco_exp", "mujoco_exp.demos"} <= set(names)
    done = subprocess.run(
        [sys.executable, "-c", IMPORT_EACH_ALONE % (PACKAGES,), json.dumps(names)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    failures = json.loads(done.stdout.splitlines()[-1])
    assert failures == {}, "\n".join(f"{name}: {error}" for name, error in failures.items())


def imported_modules(path: Path, name: str, modules: set[str]) -> set[str]:
    """The package modules that the module ``name`` (source ``path``) imports anywhere in its
    source: ``from P import X`` counts as importing the module P.X if there is one, else P."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the package, one level up per extra dot
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                found.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base)
    return {m for m in found if m in modules and m != name}


def import_graph() -> dict[str, set[str]]:
    modules = package_modules()
    return {name: imported_modules(path, name, set(modules)) for name, path in modules.items()}


def import_components(graph: dict[str, set[str]]) -> list[set[str]]:
    """The groups of two or more modules that import each other, directly or through others:
    the strongly connected components of the graph (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    components: list[set[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in sorted(graph[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = {stack.pop()}
            while node not in component:
                component.add(stack.pop())
            if len(component) > 1:
                components.append(component)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return components


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle per component, as the path ``[a, b, ..., a]`` from its first module by name."""
    return [cycle_through(graph, component) for component in import_components(graph)]


def cycle_through(graph: dict[str, set[str]], component: set[str]) -> list[str]:
    """A shortest path from the component's first module back to itself inside the component."""
    start = min(component)
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt_frontier = []
        for node in frontier:
            for nxt in sorted(graph[node] & component):
                if nxt == start:
                    return [*paths[node], start]
                if nxt not in paths:
                    paths[nxt] = [*paths[node], nxt]
                    nxt_frontier.append(nxt)
        frontier = nxt_frontier
    raise AssertionError(f"{sorted(component)} is no cycle")


def test_the_import_graph_is_read_from_every_kind_of_import():
    graph = import_graph()
    assert "toytree.recipes" in graph["mujoco_exp.irl"]  # a module-level ``from``
    assert "mujoco_exp.minari_io" in graph["mujoco_exp.demos"]  # an import inside a function
    assert "mujoco_exp.config" in graph["mujoco_exp.studies"]  # under ``if TYPE_CHECKING``
    assert "toytree.recipes" in graph["toytree.learner"]  # ``from toytree import recipes``
    cycle = import_cycles({"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set()})
    assert cycle == [["a", "b", "c", "a"]]


def test_no_module_imports_itself_through_others():
    cycles = import_cycles(import_graph())
    assert cycles == [], "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)
