"""Build an episode from a configuration and run it: what ``loop`` and ``bench`` share."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import lesample
from lesample.core.catalogue import default_catalogue
from lesample.domains.grocery.optimal import fewest_actions
from lesample.loop.episode import Episode, Event, PerceptionSettings
from lesample.loop.record import RunRecord
from lesample.methods import MethodContext, method
from lesample.loop.perception import detector
from lesample.loop.planning import PlannerOptions, TaskPlanner
from lesample.core.scene import load_scene, resolve
from lesample.versions import versions
from lesample.loop.world import simulator


@dataclass
class EpisodeConfig:
    scene: str
    entropy: float
    method: str = "lesample"
    noise: str = "confuse"
    seed: int = 0
    wrong_top: float | None = None  # the noise's chance of a swapped top class (core/entropy.py)
    recovery: str = "hold"  # after a failed Validate: "hold" or "put-back" (loop/episode.py)
    sim: str = "symbolic"
    perception: str = "synthetic"
    weights: str | None = None  # an image detector's weights file (None: the shipped ones)
    timeout: float = 900.0
    max_failures: int = 5  # failed actions in a row that end an episode
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    sim_options: dict[str, Any] = field(default_factory=dict)
    method_options: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def run_episode(config: EpisodeConfig, on_event: Event | None = None) -> RunRecord:
    """Run one episode and return its record: result, configuration, seed and versions."""
    catalogue = default_catalogue()
    scene = load_scene(config.scene, catalogue)
    perception_seed, method_seed = np.random.SeedSequence(config.seed).generate_state(2)
    world = simulator(config.sim)(scene, **config.sim_options)
    planner = TaskPlanner(config.planner, catalogue)
    try:
        ctx = MethodContext(planner, catalogue, np.random.default_rng(int(method_seed)),
                            dict(config.method_options), planner.deadline)
        perceiver = detector(config.perception)(**({"weights": config.weights}
                                                    if config.weights else {}))
        episode = Episode(world, perceiver, method(config.method)(ctx),
                          catalogue,
                          PerceptionSettings(config.entropy, config.noise, int(perception_seed),
                                             scene.box_slots, config.wrong_top),
                          recovery=config.recovery,
                          timeout=config.timeout, on_event=on_event,
                          max_failures=config.max_failures, deadline=planner.deadline,
                          refused=planner.refused)
        result = episode.run(lambda: planner.calls)
        heavy = {o: catalogue.is_heavy(c) for o, c in scene.classes.items()}
        result.fewest_actions = fewest_actions(scene.graph, heavy)
        if result.fewest_actions is not None and result.success:  # unpacked: not counted
            result.wasted_actions = result.actions - result.fewest_actions
        result.plan_call_times = [round(call.seconds, 5) for call in planner.log]
        result.plan_call_cpu = [round(call.cpu, 5) for call in planner.log]
    finally:
        planner.close()
        world.close()
    return RunRecord(method=config.method, scene=scene.name, entropy=config.entropy,
                     noise=config.noise, seed=config.seed, wrong_top=config.wrong_top,
                     recovery=config.recovery, sim=config.sim, perception=config.perception,
                     result=result.to_dict(), config=config.to_dict(),
                     versions={**versions(), **_weights(perceiver)},
                     lesample=lesample.__version__, scene_path=resolve(config.scene))


def _weights(perceiver) -> dict[str, str]:
    """An image detector's weights, by digest (``detector.net.weights_digest``): the record
    says which weights it perceived with."""
    digest = getattr(perceiver, "digest", None)
    return {"detector_weights": digest} if digest else {}
