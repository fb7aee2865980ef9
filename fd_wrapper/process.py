"""Every subprocess lesample starts goes through here: time and memory limits, the exact
command logged, and no child outliving lesample.

A child runs in its own session (a process group of its own), and the whole group is killed
when its time is up, when the call is interrupted (Ctrl-C, or SIGTERM/SIGHUP turned into an
exception by ``raise_on_termination``), and at exit. If lesample dies without running any
of that (SIGKILL), the kernel ends the child: it is started with ``PR_SET_PDEATHSIG``
(SIGKILL). A Python child that starts children of its own (FD's driver) runs under a small
guard instead, whose death signal is SIGTERM and whose handler kills its whole group.
"""

from __future__ import annotations

import atexit
import ctypes
import logging
import os
import resource
import shlex
import signal
import subprocess
import sys
import time
from dataclasses import dataclass

log = logging.getLogger("lesample.process")

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_libc = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None
_live: set[int] = set()  # process groups of the children running now

# Runs a Python script so that its children die with lesample: the guard's death signal is
# SIGTERM, on which it kills its process group (itself, the script and the script's children).
GUARD = """\
import os, runpy, signal, sys
def end(*_):
    os.killpg(0, signal.SIGKILL)
signal.signal(signal.SIGTERM, end)
if sys.platform.startswith("linux"):
    import ctypes
    ctypes.CDLL(None).prctl(1, signal.SIGTERM)
if os.getppid() != int(sys.argv[1]):
    end()
script = sys.argv[2]
sys.argv = sys.argv[2:]
sys.path[0] = os.path.dirname(os.path.abspath(script))
runpy.run_path(script, run_name="__main__")
"""


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread so that cleanup (killing children) runs;
    a KeyboardInterrupt, so no ``except Exception`` swallows it."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


def raise_on_termination(*signums: int) -> None:
    """Turn SIGTERM and SIGHUP (or ``signums``) into a Terminated exception."""
    def handler(signum, frame):
        raise Terminated(signum)

    for signum in signums or (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, handler)


def exit_on_termination() -> None:
    """On SIGTERM or SIGHUP, kill the children running now and exit at once, quietly (for a
    worker process, whose parent reports the interruption)."""
    def handler(signum, frame):
        _kill_all()
        os._exit(128 + signum)

    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, handler)


def die_with_parent(signum: int = signal.SIGKILL, parent: int | None = None) -> None:
    """Ask the kernel to send ``signum`` to this process when its parent dies (Linux); if the
    parent is already gone, send it now."""
    if _libc is not None:
        _libc.prctl(PR_SET_PDEATHSIG, int(signum))
    if parent is not None and os.getppid() != parent:
        os.kill(os.getpid(), signum)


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


def _preexec(megabytes: int | None, parent: int):
    """In the child, before exec: its death signal, and its memory limit."""
    limit = None if megabytes is None else megabytes * 1024 * 1024

    def apply() -> None:
        die_with_parent(signal.SIGKILL, parent)
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return apply


def _kill_tree(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    _live.discard(proc.pid)


@atexit.register
def _kill_all() -> None:
    for group in list(_live):
        try:
            os.killpg(group, signal.SIGKILL)
        except ProcessLookupError:
            pass
    _live.clear()


def python_argv(script: str, args: list[str]) -> list[str]:
    """The command that runs the Python ``script`` with ``args`` under the guard."""
    return [sys.executable, "-c", GUARD, str(os.getpid()), script, *args]


def run(argv: list[str], *, cwd: str | None = None, time_limit: float | None = None,
        memory_limit_mb: int | None = None, stdin: str | None = None) -> Completed:
    """Run ``argv``; never raises for the child's own failure, only reports it."""
    log.debug("run: %s (cwd=%s, time=%s s, memory=%s MB)", shlex.join(argv), cwd, time_limit,
              memory_limit_mb)
    start = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=cwd, stdin=subprocess.PIPE if stdin is not None else
                            subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True,
                            preexec_fn=_preexec(memory_limit_mb, os.getpid()))
    _live.add(proc.pid)
    try:
        out, err = proc.communicate(stdin, timeout=time_limit)
        code: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        _kill_tree(proc)
        out, err = proc.communicate()
        code = None
    except BaseException:  # Ctrl-C, SIGTERM, SIGHUP: leave no planner behind
        _kill_tree(proc)
        proc.wait()
        raise
    else:
        _kill_tree(proc)  # grandchildren the child left behind
    return Completed(tuple(argv), code, out, err, time.perf_counter() - start)
