"""The simulators' modules import each other without a cycle (issue 9): shared fixtures live
in sim/fixtures.py, the camera's physical world comes from the SIMULATORS registry, and each
constant sits beside its user."""

from __future__ import annotations

import ast
from pathlib import Path

SIM = Path(__file__).resolve().parents[1] / "sim"


def _imports() -> dict[str, set[str]]:
    modules = {f.stem for f in SIM.glob("*.py")}
    graph = {}
    for name in modules:
        found = set()
        for node in ast.walk(ast.parse((SIM / f"{name}.py").read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module == "lesample.sim":
                    found |= {a.name for a in node.names}
                elif node.module.startswith("lesample.sim."):
                    found.add(node.module.split(".")[2])
        graph[name] = found & modules
    return graph


def test_sim_modules_import_without_a_cycle():
    graph, done, cycles = _imports(), set(), []

    def visit(node, path):
        for dep in graph[node]:
            if dep in path:
                cycles.append(path[path.index(dep):] + [dep])
            elif dep not in done:
                visit(dep, path + [dep])
        done.add(node)

    for name in sorted(graph):
        visit(name, [name])
    assert cycles == []


def test_static_world_reaches_the_physical_one_only_through_the_registry():
    graph = _imports()
    assert "pybullet_world" not in graph["static_world"]
    assert "static_world" not in graph["stage"] and "actions" not in graph["placement"]
