"""The paper's experiment (Section VIII) as a list of episodes.

Each episode is keyed by (method, scene, entropy, noise, run, seed). Its seed depends on
everything but the method, so every method meets the same beliefs (common random numbers).
"""

from __future__ import annotations

import itertools
import zlib
from dataclasses import dataclass, field
from typing import Any, Iterable

from lesample.loop.planning import PlannerOptions
from lesample.loop.world import simulator_options
from lesample.methods import PAPER_METHODS
from lesample.loop.record import RunRecord
from lesample.loop.runner import EpisodeConfig
from lesample.core.scene import SHIPPED

PRESETS = {"table1": (0.3, 0.4, 0.5),  # Table I, Figs. 5-7: "H values between 0.3 and 0.5"
           "sweep": (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)}  # Fig. 9
PAPER_RUNS = 5


@dataclass(frozen=True)
class EpisodeSpec:
    method: str
    scene: str
    entropy: float
    noise: str
    run: int
    seed: int
    wrong_top: float | None = None
    recovery: str = "hold"

    @property
    def key(self) -> str:
        """Unique in a results file; the defaults leave the key as it was before they existed."""
        noise = self.noise if self.wrong_top is None else f"{self.noise}+wt{self.wrong_top:g}"
        key = f"{self.method}|{self.scene}|{self.entropy:g}|{noise}|{self.run}|{self.seed}"
        return key if self.recovery == "hold" else f"{key}|{self.recovery}"


@dataclass
class ExperimentProtocol:
    methods: tuple[str, ...] = PAPER_METHODS
    scenes: tuple[str, ...] = SHIPPED
    entropies: tuple[float, ...] = PRESETS["sweep"]
    noises: tuple[str, ...] = ("confuse",)
    wrong_tops: tuple[float | None, ...] = (None,)  # None: the noise model's own default
    recoveries: tuple[str, ...] = ("hold",)
    runs: int = PAPER_RUNS
    timeout: float = 900.0
    sim: str = "symbolic"
    perception: str = "synthetic"
    weights: str | None = None  # an image detector's weights file (None: the shipped ones)
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    method_options: dict[str, dict[str, Any]] = field(default_factory=dict)

    def episodes(self) -> list[EpisodeSpec]:
        """Grouped by task, so that a partial run has every method on the same tasks. A task's
        seed does not depend on the method, the wrong-top share or the recovery, so those
        comparisons are paired (common random numbers)."""
        specs = []
        for noise, eps, recovery, entropy, scene, run in itertools.product(
                self.noises, self.wrong_tops, self.recoveries, self.entropies, self.scenes,
                range(self.runs)):
            seed = task_seed(scene, entropy, noise, run)
            specs += [EpisodeSpec(m, scene, entropy, noise, run, seed, eps, recovery)
                      for m in self.methods]
        return specs

    def config(self, spec: EpisodeSpec) -> EpisodeConfig:
        sim_options = simulator_options(self.sim, seed=spec.seed)
        return EpisodeConfig(scene=spec.scene, entropy=spec.entropy, method=spec.method,
                             noise=spec.noise, seed=spec.seed, wrong_top=spec.wrong_top,
                             recovery=spec.recovery, sim=self.sim,
                             perception=self.perception, weights=self.weights,
                             timeout=self.timeout,
                             planner=self.planner, sim_options=sim_options,
                             method_options=dict(self.method_options.get(spec.method, {})))


def task_seed(scene: str, entropy: float, noise: str, run: int) -> int:
    """A stable seed for one task (not Python's salted hash)."""
    return zlib.crc32(f"{scene}|{entropy:g}|{noise}|{run}".encode()) & 0x7FFFFFFF


def run_spec(protocol: ExperimentProtocol, spec: EpisodeSpec) -> dict[str, Any]:
    """Run one episode and return its record (as the results file holds it) with the bench
    key; an error becomes a record too (so a rerun does not repeat it), with ``error`` set and
    no result."""
    from lesample.loop.runner import run_episode

    config = protocol.config(spec)
    try:
        record = run_episode(config)
    except Exception as err:  # noqa: BLE001 - recorded, reported, never silently dropped
        record = RunRecord(method=spec.method, scene=spec.scene, entropy=spec.entropy,
                           noise=spec.noise, seed=spec.seed, wrong_top=spec.wrong_top,
                           recovery=spec.recovery, sim=config.sim, perception=config.perception,
                           config=config.to_dict(), error=f"{type(err).__name__}: {err}")
    record.run, record.key = spec.run, spec.key
    return record.to_dict()


def pending(protocol: ExperimentProtocol, done: Iterable[str]) -> list[EpisodeSpec]:
    finished = set(done)
    return [s for s in protocol.episodes() if s.key not in finished]
