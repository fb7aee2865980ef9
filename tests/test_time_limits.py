"""Time limits that hold: every plan call is bounded by its own limit and by what is left of the
episode; a call that runs out is a failed decision in the run record, never a hang; and no
planner process outlives its call."""

from __future__ import annotations

import json
import time

from lesample.loop.planning import PlannerOptions
from lesample.loop.runner import EpisodeConfig, run_episode
from tests.conftest import run_cli
from tests.processes import downward_processes

# An exhaustive search on 20 items (minutes); the bound only marks this test's processes.
SLOW = "astar(blind(),bound=987651)"


def scene20(tmp_path) -> str:
    path = tmp_path / "s20.yaml"
    done = run_cli("scene", "generate", "--items", "20", "--heavy", "9", "--slots", "3x3",
                   "--stacks", "3", "--seed", "4", "-o", path)
    assert done.returncode == 0, done.stderr
    return str(path)


def test_a_plan_call_past_its_limit_is_a_failed_decision(tmp_path):
    config = EpisodeConfig(scene20(tmp_path), 0.3, seed=1, max_failures=3,
                           planner=PlannerOptions(search=SLOW, time_limit=0.3))
    start = time.perf_counter()
    result = run_episode(config).result
    assert time.perf_counter() - start < 10
    failed = [s for s in result["trace"] if s.get("decision") == "failed"]
    assert len(failed) == result["failed_decisions"] == 3
    assert all(s["exit_code"] == 20 and "time limit" in s["error"] for s in failed)
    assert result["stop_reason"].startswith("stuck: 3 decisions ran out of time in a row")
    assert not result["success"]
    assert all(0.25 < t < 1.5 for t in result["plan_call_times"])
    time.sleep(0.2)
    assert downward_processes("bound=987651") == []


def test_the_episode_timeout_bounds_a_plan_call_in_wall_time(tmp_path):
    config = EpisodeConfig(scene20(tmp_path), 0.3, seed=1, timeout=2.0,
                           planner=PlannerOptions(search=SLOW))
    start = time.perf_counter()
    result = run_episode(config).result
    assert time.perf_counter() - start < 2.0 + 1.5
    assert result["timed_out"] and result["stop_reason"] == "timeout"
    assert result["failed_decisions"] == 1 and result["actions"] == 0
    assert result["wall_time"] < 3.0 and result["planning_time"] < 3.0
    time.sleep(0.2)
    assert downward_processes("bound=987651") == []


def test_loop_reports_a_planner_timeout_in_its_run_record(tmp_path):
    out = tmp_path / "run.json"
    done = run_cli("loop", "--scene", scene20(tmp_path), "--entropy", "0.3", "--sim",
                   "symbolic", "--search", SLOW, "--plan-time-limit", "0.3", "--timeout", "60",
                   "--json-out", out, "-q")
    assert done.returncode == 14, done.stderr  # the goal was not reached
    record = json.loads(out.read_text())
    assert record["config"]["planner"]["time_limit"] == 0.3
    assert record["result"]["failed_decisions"] == 5
    assert "time limit" in record["result"]["stop_reason"]
    assert "failed decisions" in done.stdout
    assert downward_processes("bound=987651") == []


def test_plan_past_its_time_limit_exits_20_and_leaves_no_process(tmp_path):
    problem = tmp_path / "p20.pddl"
    belief = run_cli("perceive", "--scene", scene20(tmp_path), "--entropy", "0.1").stdout
    problem.write_text(run_cli("sample", "-", "-o", "-", stdin=belief).stdout)
    done = run_cli("plan", problem, "--search", SLOW, "--time-limit", "1", "-o",
                   tmp_path / "plan.txt")
    assert done.returncode == 20 and done.stderr.startswith("lesample: error: ")
    assert "time limit" in done.stderr and not (tmp_path / "plan.txt").exists()
    time.sleep(0.2)
    assert downward_processes("bound=987651") == []
