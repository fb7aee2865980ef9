"""Every subprocess lesample starts goes through here: time and memory limits, the exact
command logged, and no child outliving lesample.

A child runs in its own session (a process group of its own), and the whole group is killed
when its time is up, when the call is interrupted (Ctrl-C, or SIGTERM/SIGHUP turned into an
exception by ``raise_on_termination``), and at exit. If lesample dies without running any of
that (SIGKILL), a reaper ends the groups: a small process started once per lesample process,
which reads which groups are running from a pipe and, when the pipe closes (lesample has
exited, however it died), kills those still registered. That costs nothing per call, where a
``PR_SET_PDEATHSIG`` set in the child (a ``preexec_fn``) makes Python fork instead of vfork:
4 to 12 ms a call, a plan call's whole budget at 8 items (docs/scale.md).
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
import threading
import time
from dataclasses import dataclass

log = logging.getLogger("lesample.process")

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_libc = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None
_live: set[int] = set()  # process groups of the children running now
# While a child is being started and registered, a termination signal waits: handled inside
# Popen (after the fork) it would leave a child that neither _live nor the reaper knows of.
_starting = 0
_deferred: list[int] = []

# Kills the registered process groups once lesample's end of its stdin closes; ignores the
# signals a terminal or `timeout` sends, so that it is there to do so.
REAPER = """import os, signal, sys
for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
    signal.signal(s, signal.SIG_IGN)
groups = set()
for line in sys.stdin:
    (groups.add if line[0] == "+" else groups.discard)(int(line[1:]))
for group in groups:
    try:
        os.killpg(group, signal.SIGKILL)
    except OSError:
        pass
"""


class _Reaper:
    """The reaper of this process (started at the first child; a forked copy of lesample
    starts its own)."""

    def __init__(self) -> None:
        self.pid: int | None = None
        self.proc: subprocess.Popen | None = None
        self.lock = threading.Lock()

    def tell(self, line: str) -> None:
        with self.lock:
            if self.proc is None or self.pid != os.getpid() or self.proc.poll() is not None:
                self.proc = subprocess.Popen([sys.executable, "-I", "-S", "-c", REAPER],
                                             stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                             stderr=subprocess.DEVNULL, text=True,
                                             start_new_session=True)
                self.pid = os.getpid()
            try:
                self.proc.stdin.write(line + "\n")
                self.proc.stdin.flush()
            except OSError:
                pass


_reaper = _Reaper()


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread so that cleanup (killing children) runs;
    a KeyboardInterrupt, so no ``except Exception`` swallows it."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


def raise_on_termination(*signums: int) -> None:
    """Turn SIGTERM and SIGHUP (or ``signums``) into a Terminated exception."""
    def handler(signum, frame):
        if _defer(signum):
            return
        raise Terminated(signum)

    for signum in signums or (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, handler)


def exit_on_termination() -> None:
    """On SIGTERM or SIGHUP, kill the children running now and exit at once, quietly (for a
    worker process, whose parent reports the interruption)."""
    def handler(signum, frame):
        if _defer(signum):
            return
        _kill_all()
        os._exit(128 + signum)

    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, handler)


def _defer(signum: int) -> bool:
    """In a handler: keep ``signum`` for later if a child is being started now."""
    if _starting:
        _deferred.append(signum)
        return True
    return False


def _start(argv: list[str], **kwargs) -> subprocess.Popen:
    """Popen, with the child registered (for _kill_all and the reaper); a termination signal
    that came meanwhile is acted on by ``_deferred_signal``, once the caller can clean up."""
    global _starting
    _starting += 1
    try:
        proc = subprocess.Popen(argv, start_new_session=True, **kwargs)
        _live.add(proc.pid)
        _reaper.tell(f"+{proc.pid}")
    finally:
        _starting -= 1
    return proc


def _deferred_signal() -> None:
    """Act now on a termination signal that came while a child was being started."""
    if _deferred and not _starting:
        signum = _deferred[-1]
        _deferred.clear()
        signal.raise_signal(signum)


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


def _limit_memory(megabytes: int | None):
    """In the child, before exec, its memory limit (a preexec_fn: only when one is asked for)."""
    if megabytes is None:
        return None
    limit = megabytes * 1024 * 1024

    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return apply


def _kill_tree(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    if proc.pid in _live:
        _live.discard(proc.pid)
        _reaper.tell(f"-{proc.pid}")


@atexit.register
def _kill_all() -> None:
    for group in list(_live):
        try:
            os.killpg(group, signal.SIGKILL)
        except ProcessLookupError:
            pass
    _live.clear()


def run(argv: list[str], *, cwd: str | None = None, time_limit: float | None = None,
        memory_limit_mb: int | None = None, stdin: str | None = None) -> Completed:
    """Run ``argv``; never raises for the child's own failure, only reports it."""
    log.debug("run: %s (cwd=%s, time=%s s, memory=%s MB)", shlex.join(argv), cwd, time_limit,
              memory_limit_mb)
    start = time.perf_counter()
    proc = _start(argv, cwd=cwd, stdin=subprocess.PIPE if stdin is not None else
                  subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                  preexec_fn=_limit_memory(memory_limit_mb))
    try:
        _deferred_signal()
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
