"""Where bench episodes run: in this process, in local worker processes, or on a Ray cluster.

Every backend yields records as they finish; the caller appends each one to the results file
at once, so only the parent process ever writes it.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Iterator

from lesample.errors import MissingDependency, WorkerDied
from lesample.fd_wrapper.process import die_with_parent, exit_on_termination
from lesample.experiment.protocol import EpisodeSpec, ExperimentProtocol, run_spec

Record = dict[str, Any]
POLL = 0.5  # seconds between checks that every worker lives


def run_serial(protocol: ExperimentProtocol, specs: list[EpisodeSpec]) -> Iterator[Record]:
    for spec in specs:
        yield run_spec(protocol, spec)


def run_processes(protocol: ExperimentProtocol, specs: list[EpisodeSpec], workers: int) -> Iterator[Record]:
    """``workers`` spawned processes; at most two episodes per worker are queued, so an
    interrupt loses little work in flight.

    No worker outlives the bench, and no planner a worker: a worker dies (SIGTERM, which ends
    its planner call) when the bench dies, and is sent SIGTERM when the bench is interrupted.
    A worker that dies breaks the pool: the others are ended and WorkerDied raised."""
    context = multiprocessing.get_context("spawn")
    todo = list(reversed(specs))
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_worker_start, initargs=(os.getpid(),))
    running: set = set()
    try:
        while todo or running:
            while todo and len(running) < 2 * workers:
                running.add(pool.submit(run_spec, protocol, todo.pop()))
            finished, running = wait(running, timeout=POLL, return_when=FIRST_COMPLETED)
            for future in finished:
                yield future.result()
            if not finished and _a_worker_died(pool):
                raise BrokenProcessPool("a worker died")
    except BrokenProcessPool:
        _end_workers(pool)
        raise WorkerDied("a bench worker died (killed?); rerun the same command to resume: "
                         "finished episodes are kept") from None
    except BaseException:
        _end_workers(pool)
        raise
    pool.shutdown()


def _a_worker_died(pool: ProcessPoolExecutor) -> bool:
    """Whether a worker has ended. The pool's own thread notices only the workers that
    existed when it last began to wait: with the spawn context, workers start on demand,
    after submit has woken that thread, so a late worker that is killed could go unnoticed
    and the bench would wait for ever (1 run in 3 of the killed-worker test, CPython 3.11).
    Workers run until the pool ends, so any exit code here is a death."""
    return any(proc.exitcode is not None
               for proc in list((getattr(pool, "_processes", None) or {}).values()))


def _worker_start(parent: int) -> None:
    """In each worker: die with the bench, by SIGTERM, on which it kills its planner first."""
    exit_on_termination()
    die_with_parent(signal.SIGTERM, parent)


def _end_workers(pool: ProcessPoolExecutor, grace: float = 5.0) -> None:
    """SIGTERM to every worker (each kills its planner on the way out), SIGKILL to any still
    there after ``grace`` seconds, and only then the pool's shutdown: once a worker has died,
    the pool's own thread joins the others while holding the lock that shutdown takes, so a
    worker that outlived SIGTERM would hang the bench there."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    deadline = time.monotonic() + grace
    for proc in processes:
        proc.join(max(deadline - time.monotonic(), 0.0))
        if proc.is_alive():
            proc.kill()
            proc.join(grace)
    manager = getattr(pool, "_executor_manager_thread", None)
    wakeup = getattr(pool, "_executor_manager_thread_wakeup", None)
    pool.shutdown(wait=False, cancel_futures=True)
    if manager is not None:
        manager.join(grace)
        if wakeup is not None and not manager.is_alive():
            # Nothing reads the pool's wake-up pipe any more. concurrent.futures' exit hook
            # still writes to it unless it is marked closed, and after an interrupted bench
            # (about 1 run in 20 here) its descriptor was already gone: "Exception ignored
            # ... OSError: [Errno 9] Bad file descriptor" and a traceback after our one line.
            # Marking it closed touches no descriptor.
            wakeup._closed = True


def run_ray(protocol: ExperimentProtocol, specs: list[EpisodeSpec], address: str,
            workers: int | None = None) -> Iterator[Record]:
    """Episodes as Ray tasks (``address`` 'local' starts a local instance)."""
    try:
        import ray
    except ImportError:
        raise MissingDependency("--ray needs the 'ray' extra: pip install 'lesample[ray]'") from None
    started = not ray.is_initialized()
    if started:
        kwargs = {"num_cpus": workers} if address == "local" and workers else {}
        ray.init(address=None if address == "local" else address, include_dashboard=False,
                 log_to_driver=False, **kwargs)
    remote = ray.remote(num_cpus=1)(run_spec)
    try:
        protocol_ref = ray.put(protocol)
        pending = [remote.remote(protocol_ref, spec) for spec in specs]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            for ref in finished:
                yield ray.get(ref)
    finally:
        if started:
            ray.shutdown()
