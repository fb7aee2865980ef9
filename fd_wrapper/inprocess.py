"""A faster path to the same plans: Fast Downward's translator run in this process, and only
its C++ search as a subprocess (through ``fd_wrapper.process``).

A driver call costs about 0.15 s, mostly two Python start-ups (the driver, then the
translator) and the translator's imports; a method that replans after every action (BPSTREAM*)
pays it dozens of times an episode. Here the translator (the ``fast_downward.translate``
package inside the up-fast-downward wheel) is imported once, and each call parses, normalises
and translates in memory, then feeds the SAS task to the ``downward`` search binary on stdin.
The search, its options and its exit codes are those of the driver, so the plans are the
same; ``plan_inprocess`` takes ``plan``'s arguments and returns its PlanResult. Other drivers
($LESAMPLE_FAST_DOWNWARD, ``driver=``) and aliases go through ``plan`` unchanged.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import itertools
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Collection
from dataclasses import replace
from functools import cache
from pathlib import Path

from lesample.fd_wrapper.planner import (DEFAULT_SEARCH, ENV_DRIVER, FD_PLAN_FOUND, PlanResult,
                                _cost, _raise_for, _search_time, find_driver, plan, read_plan)
from lesample.fd_wrapper.process import run
from lesample.errors import PDDLError, PlannerError, PlannerTimeout

_translator = None


@cache
def _bin_dir() -> Path:
    """The bundled build's binaries (only used when no other driver is named)."""
    return find_driver().parent / "builds" / "release" / "bin"


def _load_translator():
    """The wheel's translator modules, imported once per process."""
    global _translator
    if _translator is None:
        bin_dir = str(_bin_dir())
        if bin_dir not in sys.path:
            sys.path.append(bin_dir)
        from fast_downward.translate import normalize, options, pddl_parser
        from fast_downward.translate.main import pddl_to_sas
        _translator = (options, pddl_parser, normalize, pddl_to_sas)
    return _translator


def translate(domain: Path, problem: Path) -> str:
    """The SAS task of ``domain`` and ``problem``, as the driver's translate step writes it."""
    options, pddl_parser, normalize, pddl_to_sas = _load_translator()
    options.set_options([str(domain), str(problem)])
    text = io.StringIO()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            task = pddl_parser.open(domain_filename=str(domain), problem_filename=str(problem))
            normalize.normalize(task)
            pddl_to_sas(task).output(text)
    except pddl_parser.ParseError as err:
        raise PDDLError(str(err).replace("\n", " "), source=str(problem)) from None
    except SystemExit as err:  # the translator exits on some input errors
        raise PDDLError(f"the translator rejected the input (exit {err.code})",
                        source=str(problem)) from None
    except (AssertionError, KeyError, ValueError) as err:
        raise PlannerError(f"the translator failed: {type(err).__name__}: {err}",
                           source=str(problem)) from None
    return text.getvalue()


def plan_inprocess(domain: str | os.PathLike, problem: str | os.PathLike, *,
                   search: str | None = None, alias: str | None = None,
                   time_limit: float | None = None, memory_limit_mb: int | None = None,
                   driver: str | None = None, without: Collection[str] = ()) -> PlanResult:
    """``fd_wrapper.plan`` with the translator in this process (see the module docstring);
    the ground actions named in ``without`` (``pack-heavy o6 slot9``) are left out of the
    task. Through the driver (``alias``, ``driver``, a memory limit) nothing is left out."""
    if alias or driver or os.environ.get(ENV_DRIVER) or memory_limit_mb:
        return plan(domain, problem, search=search, alias=alias, time_limit=time_limit,
                    memory_limit_mb=memory_limit_mb, driver=driver)
    domain, problem = Path(domain).resolve(), Path(problem).resolve()
    for path in (domain, problem):
        if not path.is_file():
            raise PDDLError("no such PDDL file", source=str(path))
    start = time.perf_counter()
    sas = without_operators(translate(domain, problem), without)
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - start), 0.01)
    result = search_sas(sas, search=search, time_limit=left, source=str(problem))
    return replace(result, wall=time.perf_counter() - start)


def without_operators(sas: str, names: Collection[str]) -> str:
    """The SAS+ task ``sas`` without the operators named ``names`` (as the task names them,
    case aside: ``pack-heavy o6 slot9``), its operator count mended."""
    drop = {" ".join(n.strip("() ").lower().split()) for n in names}
    if not drop:
        return sas
    lines = sas.split("\n")
    try:
        first = lines.index("begin_operator")
    except ValueError:
        return sas
    kept, k = [], first  # the line before the first operator is their count
    while k < len(lines) and lines[k] == "begin_operator":
        end = lines.index("end_operator", k)
        if lines[k + 1].strip().lower() not in drop:
            kept.append(lines[k:end + 1])
        k = end + 1
    body = [line for op in kept for line in op]
    return "\n".join(lines[:first - 1] + [str(len(kept))] + body + lines[k:])


def search_sas(sas: str, *, search: str | None = None, time_limit: float | None = None,
               source: str = "<sas>") -> PlanResult:
    """Fast Downward's search binary on a SAS+ task given as text (on its stdin); the plan's
    steps as the task names its operators. ``time_limit`` bounds the whole process tree."""
    start = time.perf_counter()
    scratch = _scratch()
    name = f"plan-{next(_counter)}"
    argv = [str(_bin_dir() / "downward"), "--search", search or DEFAULT_SEARCH,
            "--internal-plan-file", name]
    try:
        done = run(argv, cwd=str(scratch), time_limit=time_limit, stdin=sas)
        output = done.stdout + "\n" + done.stderr
        if done.timed_out:
            raise PlannerTimeout(f"no plan within the time limit of {time_limit:.3g} s",
                                 source=source)
        plan_files = sorted(scratch.glob(f"{name}*"))  # an anytime search numbers its plans
        if done.returncode in FD_PLAN_FOUND and plan_files:
            text = plan_files[-1].read_text()
            return PlanResult(tuple(read_plan(text, str(plan_files[-1]))), _cost(text),
                              time.perf_counter() - start, _search_time(output), tuple(argv))
    finally:
        for path in scratch.glob(f"{name}*"):
            path.unlink(missing_ok=True)
    _raise_for(done.returncode, output, Path(source), time_limit, None)
    raise AssertionError("unreachable")


_counter = itertools.count()


@cache
def _scratch() -> Path:
    """One working directory for this process's searches (removed at exit): making and
    removing a directory per call cost ~5 ms here, as much as the search at 8 items."""
    path = Path(tempfile.mkdtemp(prefix="lesample-fd-"))
    atexit.register(shutil.rmtree, path, True)
    return path
