"""fd_wrapper.plan_inprocess (translator in this process, search as a subprocess) gives plans
of the same cost as the fast-downward.py driver, and the same verdicts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lesample.domains import grocery
from lesample import fd_wrapper
from lesample.errors import PDDLError, UnsolvableError
from lesample.loop.planning import PlannerOptions, TaskPlanner
from lesample.core.scene import SHIPPED, load_scene


def _verdict(solve, domain, problem):
    try:
        result = solve(domain, problem)
    except UnsolvableError:
        return "unsolvable"
    return result.cost, len(result.actions)


@pytest.mark.parametrize("scene", SHIPPED)
def test_inprocess_plans_cost_what_the_driver_plans_cost(tmp_path, catalogue, scene):
    planner = TaskPlanner(catalogue=catalogue)
    rng = np.random.default_rng(len(scene))
    graph = load_scene(scene, catalogue).graph
    hypotheses = [load_scene(scene, catalogue).classes] + [
        {o: catalogue.names[int(rng.integers(len(catalogue.names)))] for o in graph.objects}
        for _ in range(2)]
    domain = str(grocery.DOMAIN_PDDL)
    for k, hypothesis in enumerate(hypotheses):
        problem = tmp_path / f"p{k}.pddl"
        problem.write_text(planner.problem(graph, hypothesis))
        assert _verdict(fd_wrapper.plan_inprocess, domain, problem) == \
            _verdict(fd_wrapper.plan, domain, problem)


def test_inprocess_reports_bad_pddl_as_the_driver_does(tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem p) (:domain grocery) (:objects a - item) (:init (nonsense a)) "
                   "(:goal (packed a)))")
    for solve in (fd_wrapper.plan, fd_wrapper.plan_inprocess):
        with pytest.raises(PDDLError):
            solve(str(grocery.DOMAIN_PDDL), bad)


def test_task_planner_uses_the_inprocess_path_when_asked(catalogue):
    """Same plan lengths, and each path ran what it says: the in-process path starts only the
    ``downward`` search binary, the driver path a ``fast-downward.py`` process."""
    scene = load_scene("s1", catalogue)
    fast = TaskPlanner(PlannerOptions(inprocess=True, translator="fd"), catalogue)
    slow = TaskPlanner(PlannerOptions(inprocess=False), catalogue)
    assert len(fast.solve(scene.graph, scene.classes)) == len(slow.solve(scene.graph, scene.classes))
    assert Path(fast.last.command[0]).name == "downward"
    assert not any(arg.endswith("fast-downward.py") for arg in fast.last.command)
    assert any(arg.endswith("fast-downward.py") for arg in slow.last.command)
