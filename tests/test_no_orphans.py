"""No orphans: SIGTERM, SIGHUP and SIGKILL to lesample commands, and a bench worker killed,
leave no planner process behind. Each test's search string carries its own marker, so other
planners on the machine are not mistaken for survivors; each first waits until the marked
planner runs, so that the signal meets it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lesample import errors
from tests.conftest import run_cli
from tests.processes import (downward_processes, problem_file, processes_mentioning,
                             wait_for_planner)

LESAMPLE = [sys.executable, "-m", "lesample"]


def slow(marker: int) -> str:
    """An exhaustive search on 20 items: minutes, unless something ends it; silent, so that no
    broken pipe (SIGPIPE) ends it for us."""
    return f"astar(blind(),bound={marker},verbosity=silent)"


@pytest.fixture(scope="module")
def scene20(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("scene") / "s20.yaml"
    done = run_cli("scene", "generate", "--items", "20", "--heavy", "9", "--slots", "3x3",
                   "--stacks", "3", "--seed", "4", "-o", path)
    assert done.returncode == 0, done.stderr
    return str(path)


def survivors(marker: str) -> list:
    time.sleep(0.3)
    return downward_processes(marker)


STARTED: list[subprocess.Popen] = []


def start(args: list[str], prefix: list[str] = ()) -> subprocess.Popen:
    proc = subprocess.Popen([*prefix, *LESAMPLE, *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    STARTED.append(proc)
    return proc


@pytest.fixture(autouse=True)
def _no_leftovers():
    """A test that fails must not leave its command or planners running: they would load the
    machine, and a later run of the same test would find them and fail too."""
    yield
    for proc in STARTED:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    STARTED.clear()
    for pid, _ in downward_processes("bound=9876"):
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


def test_timeout_sigterm_to_loop_leaves_no_planner(scene20):
    search = slow(987601)
    proc = start(["loop", "--scene", scene20, "--entropy", "0.3", "--sim", "symbolic",
                  "--search", search, "-q"], ["timeout", "-s", "TERM", "5"])
    wait_for_planner(search, proc)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 124  # timeout's code: it sent SIGTERM
    assert stderr.strip() == "lesample: error: interrupted (SIGTERM)"
    assert survivors(search) == []


@pytest.mark.parametrize("workers", ["1", "2"])
def test_timeout_sigterm_to_bench_leaves_no_planner_and_no_worker(scene20, tmp_path, workers):
    search = slow(987610 + int(workers))
    proc = start(["bench", "--methods", "lesample,ffreplan", "--scenes", scene20,
                  "--entropies", "0.3", "--runs", "1", "--workers", workers, "--search", search,
                  "-o", str(tmp_path / "r.jsonl")], ["timeout", "-s", "TERM", "6"])
    wait_for_planner(search, proc)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 124
    assert stderr.strip().endswith("lesample: error: interrupted (SIGTERM)")
    assert survivors(search) == []
    assert downward_processes(str(tmp_path / "r.jsonl")) == []


def bench_and_a_planning_worker(scene: str, search: str, tmp_path) -> tuple[subprocess.Popen, int]:
    """A two-worker bench on ``scene`` with ``search``, and the pid of a worker whose planner
    runs."""
    proc = start(["bench", "--methods", "lesample,ffreplan", "--scenes", scene,
                  "--entropies", "0.3", "--runs", "1", "--workers", "2", "--search", search,
                  "-o", str(tmp_path / "r.jsonl")])
    planner = wait_for_planner(search, proc)[0][0]
    return proc, int(Path(f"/proc/{planner}/stat").read_text().rsplit(")", 1)[1].split()[1])


def test_a_killed_bench_worker_takes_its_planner_with_it(scene20, tmp_path):
    search = slow(987620)
    proc, worker = bench_and_a_planning_worker(scene20, search, tmp_path)
    assert worker != proc.pid
    os.kill(worker, signal.SIGKILL)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == errors.INTERRUPTED
    assert stderr.strip().splitlines()[-1].startswith("lesample: error: a bench worker died")
    assert survivors(search) == []


def test_sigkill_to_plan_ends_the_drivers_children(scene20, tmp_path):
    """``lesample plan`` runs FD's driver, which runs the translator and the search: they die
    with lesample even when it cannot clean up (SIGKILL)."""
    problem = problem_file(scene20, tmp_path / "p20.pddl", run_cli)
    search = slow(987630)
    proc = start(["plan", str(problem), "--search", search, "-o", str(tmp_path / "plan.txt")])
    wait_for_planner(search, proc)  # the search binary, the driver's grandchild
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    assert survivors(search) == []


def test_sighup_to_plan_is_exit_130_and_no_planner(scene20, tmp_path):
    problem = problem_file(scene20, tmp_path / "p20.pddl", run_cli)
    search = slow(987640)
    proc = start(["plan", str(problem), "--search", search])
    wait_for_planner(search, proc)
    proc.send_signal(signal.SIGHUP)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == errors.INTERRUPTED
    assert stderr.strip() == "lesample: error: interrupted (SIGHUP)"
    assert survivors(search) == []


def test_a_killed_bench_takes_its_workers_and_their_planners_with_it(scene20, tmp_path):
    """kill -9 of the bench itself: its workers die with it (their death signal), and each
    kills its planner first."""
    search = slow(987650)
    proc, worker = bench_and_a_planning_worker(scene20, search, tmp_path)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and Path(f"/proc/{worker}").exists() and \
            Path(f"/proc/{worker}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
        time.sleep(0.05)
    assert survivors(search) == []


def test_a_signal_while_a_child_starts_still_ends_the_child(monkeypatch):
    """SIGTERM arriving inside Popen (after the fork, before lesample knows the child) waits
    until the child is registered, then ends it: no unknown survivor."""
    from lesample.fd_wrapper import process

    real = subprocess.Popen
    started = []

    def popen_then_sigterm(*args, **kwargs):
        child = real(*args, **kwargs)
        started.append(child)
        os.kill(os.getpid(), signal.SIGTERM)  # handled at once, here in the main thread
        return child

    previous = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)
    process.raise_on_termination()
    monkeypatch.setattr(process.subprocess, "Popen", popen_then_sigterm)
    try:
        with pytest.raises(process.Terminated):
            process.run(["sleep", "987660"])
    finally:
        signal.signal(signal.SIGTERM, previous[0])
        signal.signal(signal.SIGHUP, previous[1])
    assert started and started[0].poll() is not None  # killed, and reaped
    assert started[0].pid not in process._live
    time.sleep(0.3)
    assert processes_mentioning("sleep 987660") == []
