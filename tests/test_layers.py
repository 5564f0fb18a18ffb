"""The packages' layers hold: import-linter's contracts pass, every package is on a layer, and
no modules import each other in a circle (imports inside functions count too)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    tomllib = pytest.importorskip("tomli")

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "breakfast_cli"


def _contracts() -> list[dict]:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]


def _lint_imports() -> str:
    exe = Path(sys.executable).parent / "lint-imports"
    found = str(exe) if exe.exists() else shutil.which("lint-imports")
    assert found, "lint-imports is missing: pip install -e '.[test]' (import-linter)"
    return found


def test_import_linter_contracts_are_kept():
    # --no-cache: nothing written into the repository
    proc = subprocess.run([_lint_imports(), "--no-cache"], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert "0 broken" in proc.stdout


def test_every_package_is_on_a_layer():
    layers = next(c for c in _contracts() if c["type"] == "layers")["layers"]
    on_layers = {name.strip() for layer in layers for name in layer.split("|")}
    packages = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    loose = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert packages == on_layers, (sorted(packages - on_layers), sorted(on_layers - packages))
    assert not loose, f"modules outside every package: {loose}"


def test_the_robot_contract_names_the_world():
    mind = next(c for c in _contracts() if c["id"] == "mind")
    assert mind["source_modules"] == ["breakfast_cli.robot"]
    assert {"breakfast_cli.world", "breakfast_cli.sessions"} <= set(mind["forbidden_modules"])


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for start in sorted(graph.modules):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.find_modules_directly_imported_by(start))))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.find_modules_directly_imported_by(child)))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    m = stack.pop()
                    on_stack.discard(m)
                    component.append(m)
                    if m == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_no_import_circles():
    import grimp  # import-linter brings it (the test extra)
    graph = grimp.build_graph("breakfast_cli", cache_dir=None)  # no cache written into the repository
    assert len(graph.modules) > 100  # the whole package was read
    assert _cycles(graph) == []


def test_the_cycle_finder_finds_a_circle():
    class Graph:  # a -> b -> c -> a, and d on its own
        edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
        modules = set(edges)

        def find_modules_directly_imported_by(self, m):
            return self.edges[m]

    assert _cycles(Graph()) == [["a", "b", "c"]]


def test_each_package_says_what_it_does_and_may_import():
    for init in sorted(PACKAGE.glob("*/__init__.py")):
        doc = init.read_text()
        assert doc.startswith('"""'), f"{init.relative_to(ROOT)} has no docstring"
        assert "import" in doc.split('"""')[1].lower(), f"{init.relative_to(ROOT)} does not say what it may import"
