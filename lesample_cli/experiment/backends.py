"""Where bench episodes run: in this process, in local worker processes, or on a Ray cluster.

Every backend yields records as they finish; the caller appends each one to the results file
at once, so only the parent process ever writes it.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Iterator

from lesample.errors import MissingDependency
from lesample.experiment.protocol import EpisodeSpec, ExperimentProtocol, run_spec

Record = dict[str, Any]


def run_serial(protocol: ExperimentProtocol, specs: list[EpisodeSpec]) -> Iterator[Record]:
    for spec in specs:
        yield run_spec(protocol, spec)


def run_processes(protocol: ExperimentProtocol, specs: list[EpisodeSpec], workers: int) -> Iterator[Record]:
    """``workers`` spawned processes; at most two episodes per worker are queued, so an
    interrupt loses little work in flight."""
    context = multiprocessing.get_context("spawn")
    todo = list(reversed(specs))
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        running = set()
        try:
            while todo or running:
                while todo and len(running) < 2 * workers:
                    running.add(pool.submit(run_spec, protocol, todo.pop()))
                finished, running = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    yield future.result()
        finally:
            for future in running:
                future.cancel()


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
