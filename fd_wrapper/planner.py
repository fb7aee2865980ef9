"""Run Fast Downward (Helmert, JAIR 2006) on a domain and problem, and read its plan.

The planner is the one bundled in the ``up-fast-downward`` wheel unless ``driver`` or the
environment variable ``LESAMPLE_FAST_DOWNWARD`` names another ``fast-downward.py``.  It runs in a
scratch directory (it writes ``output.sas`` and ``sas_plan`` into its working directory), and
its exit code (FD's ``driver/returncodes.py``) becomes a result or a typed LesampleError.
Nothing here knows the grocery domain: any STRIPS/ADL domain FD accepts works.
"""

from __future__ import annotations

import importlib.util
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from lesample.fd_wrapper.process import run
from lesample.errors import (NoPlanError, PDDLError, PlannerError, PlannerNotFound,
                                 PlannerOutOfMemory, PlannerTimeout, UnsolvableError)

ENV_DRIVER = "LESAMPLE_FAST_DOWNWARD"
# Lazy greedy best-first search with the FF heuristic and its preferred operators (the paper's
# authors' "ff-lazy"): milliseconds at 50 grocery items, where A* with LM-cut ("astar(lmcut())",
# optimal) finds nothing in minutes above 10; on the shipped 8-item scenes it gives the optimal
# action count for every hypothesis the loop draws (docs/scale.md, tests/test_default_search.py).
DEFAULT_SEARCH = "let(h,ff(),lazy_greedy([h],preferred=[h]))"
OPTIMAL_SEARCH = "astar(lmcut())"

# Fast Downward driver exit codes (driver/returncodes.py)
FD_PLAN_FOUND = {0, 1, 2, 3}
FD_UNSOLVABLE = {10, 11}
FD_INCOMPLETE = {12, 13}
FD_OUT_OF_MEMORY = {20, 22, 24}
FD_OUT_OF_TIME = {21, 23}
FD_SEARCH_INPUT_ERROR = 33  # a bad search string: the search component's usage error
FD_INPUT_ERROR = {30, 31, 36}
MESSAGE_CHARS = 300  # a planner's message is quoted, never its whole log


@dataclass(frozen=True)
class PlanResult:
    actions: tuple[str, ...]  # "(pick o1)" ..., lower case, as FD writes them
    cost: int | None
    wall: float  # seconds, the whole driver call (translate + search + start-up)
    search_time: float | None  # seconds, as the search component reports it
    command: tuple[str, ...]

    def text(self) -> str:
        lines = list(self.actions)
        lines.append(f"; cost = {self.cost if self.cost is not None else len(self.actions)} "
                     "(unit cost)")
        return "\n".join(lines) + "\n"


def find_driver(driver: str | None = None) -> Path:
    """The ``fast-downward.py`` to run: the argument, then $LESAMPLE_FAST_DOWNWARD, then the
    up-fast-downward wheel's bundled build."""
    named = driver or os.environ.get(ENV_DRIVER)
    if named:
        path = Path(named)
        if not path.is_file():
            raise PlannerNotFound(f"Fast Downward driver not found at {path}"
                                  + (f" (from ${ENV_DRIVER})" if not driver else ""))
        return path
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerNotFound("Fast Downward not found: install up-fast-downward or set "
                              f"${ENV_DRIVER} to a fast-downward.py")
    path = Path(list(spec.submodule_search_locations)[0]) / "downward" / "fast-downward.py"
    if not path.is_file():
        raise PlannerNotFound(f"the up-fast-downward package has no driver at {path}")
    return path


def read_plan(text: str, source: str = "plan") -> list[str]:
    """The actions of a plan file in FD's format (one ``(action args)`` a line, ``;`` comments)."""
    actions = []
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith(";"):
            continue
        if not (line.startswith("(") and line.endswith(")")):
            raise PDDLError(f"line {number}: not a plan step: {line!r}", source=source)
        actions.append(" ".join(line.lower().split()))
    return actions


def _exception_line(output: str) -> str | None:
    """The exception a Python traceback in ``output`` ends with ("KeyError: 'x'"), if any:
    a planner's traceback is summed up, never passed through."""
    # the driver prints a component's stderr as a bytes literal: b'Traceback ...\n  File ...'
    lines = [ln.rstrip().lstrip("b'\"") if ln.startswith(("b'", 'b"')) else ln.rstrip()
             for ln in output.replace("\\n", "\n").splitlines()]
    starts = [k for k, ln in enumerate(lines) if ln.startswith("Traceback (most recent call last)")]
    if not starts:
        return None
    # the frames are indented; the exception's own line is the first one that is not
    found = [ln.strip("'\"") for ln in lines[starts[-1] + 1:] if ln and not ln[0].isspace()]
    return _bounded(found[0]) if found and found[0] else "a Python traceback"


def _planner_message(output: str) -> str:
    """The translator's own words on why the input was rejected, on one line."""
    crashed = _exception_line(output)
    if crashed:
        return f"the translator failed: {crashed}"
    lines = [ln.strip() for ln in output.splitlines()]
    keep = [ln for ln in lines if ln and not ln.startswith(("INFO", "Parsing...",
            "translate exit code", "Driver aborting", "search exit code", "[t="))]
    errors = [ln for ln in keep if ln.lower().startswith(("error", "b'error", 'b"error'))]
    text = " ".join(errors or keep)
    text = re.sub(r"^b[\"'](.*)[\"']$", r"\1", text).replace("\\n", " ")
    return _bounded(text) or "the planner rejected the input"


def _bounded(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= MESSAGE_CHARS else text[:MESSAGE_CHARS - 3] + "..."


def _search_message(output: str) -> str:
    """Fast Downward's own words on a bad search string: its usage error, and where in the
    string its parser was (the last step of the traceback it prints)."""
    lines = [ln.strip() for ln in output.splitlines() if ln.strip()]
    tail = lines[lines.index("Traceback:") + 1:] if "Traceback:" in lines else lines[-3:]
    tail = [ln for ln in tail if ln != "Usage error occurred."]
    steps = [ln[2:].strip() for ln in tail if ln.startswith("->")]
    message = tail[-1] if tail else "usage error"
    return _bounded(message + (f" (at: {steps[-1]})" if steps else ""))


def _last_words(output: str) -> str:
    """The last line a crashed planner printed (a traceback's exception line), bounded."""
    crashed = _exception_line(output)
    if crashed:
        return crashed
    lines = [ln.strip() for ln in output.splitlines() if ln.strip()
             and not ln.startswith(("INFO", "Driver aborting"))]
    return _bounded(lines[-1]) if lines else "no output"


def plan(domain: str | os.PathLike, problem: str | os.PathLike, *, search: str | None = None,
         alias: str | None = None, time_limit: float | None = None,
         memory_limit_mb: int | None = None, driver: str | None = None) -> PlanResult:
    """Solve ``problem`` with Fast Downward; raise a LesampleError when no plan comes back."""
    driver_path = find_driver(driver)
    domain, problem = Path(domain).resolve(), Path(problem).resolve()
    for path in (domain, problem):
        if not path.is_file():
            raise PDDLError("no such PDDL file", source=str(path))
    with tempfile.TemporaryDirectory(prefix="lesample-fd-") as scratch:
        # The driver applies the memory limit to each component and reports running out with
        # its own exit codes; the time limit is enforced here, on the whole process tree.
        args = ["--overall-memory-limit", f"{memory_limit_mb}M"] if memory_limit_mb else []
        args += ["--alias", alias] if alias else []
        args += [str(domain), str(problem)]
        args += [] if alias else ["--search", search or DEFAULT_SEARCH]
        argv = [sys.executable, str(driver_path), *args]
        done = run(argv, cwd=scratch, time_limit=time_limit)
        output = done.stdout + "\n" + done.stderr
        if done.timed_out:
            raise PlannerTimeout(f"no plan within the time limit of {time_limit} s",
                                 source=str(problem))
        code = done.returncode
        plan_files = sorted(Path(scratch).glob("sas_plan*"))
        if code in FD_PLAN_FOUND and plan_files:
            text = plan_files[-1].read_text()
            return PlanResult(tuple(read_plan(text, str(plan_files[-1]))), _cost(text), done.wall,
                              _search_time(output), tuple(argv))
    _raise_for(code, output, problem, time_limit, memory_limit_mb)
    raise AssertionError("unreachable")


def _raise_for(code, output: str, problem: Path, time_limit, memory_limit_mb) -> None:
    source = str(problem)
    if code in FD_UNSOLVABLE:
        raise UnsolvableError("the planner proved there is no plan", source=source)
    if code in FD_INCOMPLETE:
        raise NoPlanError("the search ended without finding a plan", source=source)
    if code in FD_OUT_OF_TIME:
        raise PlannerTimeout(f"planner time limit reached ({time_limit} s)", source=source)
    if code in FD_OUT_OF_MEMORY or code == -9 or "MemoryError" in output:
        raise PlannerOutOfMemory(f"planner memory limit reached ({memory_limit_mb} MB)",
                                 source=source)
    if code == FD_SEARCH_INPUT_ERROR:
        raise PlannerError(f"Fast Downward rejected the search: {_search_message(output)}")
    if code in FD_INPUT_ERROR:
        raise PDDLError(_planner_message(output), source=source)
    raise PlannerError(f"the planner exited with code {code}: {_last_words(output)}",
                       source=source)


def _cost(text: str) -> int | None:
    match = re.search(r"; cost = (\d+)", text)
    return int(match.group(1)) if match else None


def _search_time(output: str) -> float | None:
    match = re.search(r"Search time: ([0-9.]+)s", output)
    return float(match.group(1)) if match else None
