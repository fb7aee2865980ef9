"""Every subprocess lesample starts goes through here: time and memory limits, the exact
command logged, and on a timeout the whole process tree killed (it runs in its own session)."""

from __future__ import annotations

import logging
import os
import resource
import shlex
import signal
import subprocess
import time
from dataclasses import dataclass

log = logging.getLogger("lesample.process")


@dataclass(frozen=True)
class Completed:
    argv: tuple[str, ...]
    returncode: int | None  # None when killed at the time limit
    stdout: str
    stderr: str
    wall: float

    @property
    def timed_out(self) -> bool:
        return self.returncode is None


def _limit_memory(megabytes: int | None):
    if megabytes is None:
        return None

    def apply() -> None:
        limit = megabytes * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return apply


def _kill_tree(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def run(argv: list[str], *, cwd: str | None = None, time_limit: float | None = None,
        memory_limit_mb: int | None = None, stdin: str | None = None) -> Completed:
    """Run ``argv``; never raises for the child's own failure, only reports it."""
    log.debug("run: %s (cwd=%s, time=%s s, memory=%s MB)", shlex.join(argv), cwd, time_limit,
              memory_limit_mb)
    start = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=cwd, stdin=subprocess.PIPE if stdin is not None else
                            subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True,
                            preexec_fn=_limit_memory(memory_limit_mb))
    try:
        out, err = proc.communicate(stdin, timeout=time_limit)
        code: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        _kill_tree(proc)
        out, err = proc.communicate()
        code = None
    except BaseException:  # Ctrl-C: leave no planner behind
        _kill_tree(proc)
        proc.wait()
        raise
    else:
        _kill_tree(proc)  # grandchildren the child left behind
    return Completed(tuple(argv), code, out, err, time.perf_counter() - start)
