"""The Fast Downward adapter, with the real planner."""

import os
import time
from pathlib import Path

import pytest

from lesample.domains import grocery
from lesample import fd_wrapper
from lesample.errors import (PDDLError, PlannerNotFound, PlannerTimeout, UnsolvableError)
from lesample.domains.grocery import problem_pddl
from lesample.core.scene import SHIPPED, load_scene
from tests.conftest import DATA

BLOCKS = DATA / "blocksworld"


def test_solves_a_standard_blocksworld_problem_optimally():
    result = fd_wrapper.plan(BLOCKS / "domain.pddl", BLOCKS / "p01.pddl")
    assert result.cost == 6 and len(result.actions) == 6
    assert result.actions[0] == "(unstack c a)"


@pytest.mark.parametrize("name", SHIPPED)
def test_solves_the_grocery_problem_of_every_shipped_scene(tmp_path, catalogue, name):
    scene = load_scene(name)
    path = tmp_path / f"{name}.pddl"
    path.write_text(problem_pddl(scene.graph, scene.classes, catalogue.heavy_classes))
    result = fd_wrapper.plan(grocery.DOMAIN_PDDL, path)
    assert len(result.actions) == 16  # one pick and one place per item is optimal here
    assert result.search_time is not None and result.wall > 0


def test_an_alias_runs_a_satisficing_search():
    result = fd_wrapper.plan(BLOCKS / "domain.pddl", BLOCKS / "p01.pddl", alias="lama-first")
    assert len(result.actions) >= 6


def unsolvable_problem(tmp_path, catalogue) -> Path:
    scene = load_scene("s5")
    classes = dict(scene.classes, o3="sugar_box")  # five heavy items, four slots
    path = tmp_path / "unsolvable.pddl"
    path.write_text(problem_pddl(scene.graph, classes, catalogue.heavy_classes))
    return path


def test_unsolvable_is_its_own_outcome(tmp_path, catalogue):
    with pytest.raises(UnsolvableError) as err:
        fd_wrapper.plan(grocery.DOMAIN_PDDL, unsolvable_problem(tmp_path, catalogue),
                        search="astar(blind())")
    assert err.value.exit_code == 10


def _processes_mentioning(text: str) -> list[str]:
    found = []
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            if text in cmdline:
                found.append(cmdline)
    return found


def test_a_timeout_kills_the_whole_planner_tree(tmp_path, catalogue):
    problem = unsolvable_problem(tmp_path, catalogue)
    marker = "astar(lmcut(),bound=987654321)"  # an argument only this test's search binary has
    with pytest.raises(PlannerTimeout):
        fd_wrapper.plan(grocery.DOMAIN_PDDL, problem, search=marker, time_limit=1.0)
    time.sleep(0.2)
    assert _processes_mentioning(str(problem)) == []
    assert _processes_mentioning(marker) == []


def test_bad_pddl_gives_the_planners_message(tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text((BLOCKS / "p01.pddl").read_text().replace("(on c a)", "(onn c a)"))
    with pytest.raises(PDDLError) as err:
        fd_wrapper.plan(BLOCKS / "domain.pddl", bad)
    assert "onn" in str(err.value) and str(bad) in str(err.value)


def test_a_missing_planner_is_reported(monkeypatch):
    monkeypatch.setenv(fd_wrapper.planner.ENV_DRIVER, "/nonexistent/fast-downward.py")
    with pytest.raises(PlannerNotFound) as err:
        fd_wrapper.plan(BLOCKS / "domain.pddl", BLOCKS / "p01.pddl")
    assert err.value.exit_code == 40


def test_read_plan_skips_comments_and_rejects_garbage():
    assert fd_wrapper.read_plan("(a b)\n; cost = 1 (unit cost)\n") == ["(a b)"]
    with pytest.raises(PDDLError):
        fd_wrapper.read_plan("pick o1\n")
