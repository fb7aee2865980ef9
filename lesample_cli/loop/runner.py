"""Build an episode from a configuration and run it: what ``loop`` and ``bench`` share."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import lesample
from lesample.core.catalogue import default_catalogue
from lesample.loop.episode import Episode, Event, PerceptionSettings
from lesample.methods import MethodContext, method
from lesample.loop.perception import detector
from lesample.loop.planning import PlannerOptions, TaskPlanner
from lesample.core.scene import load_scene, resolve
from lesample.versions import versions
from lesample.loop.world import simulator

RECORD_FORMAT = "lesample-run"


@dataclass
class EpisodeConfig:
    scene: str
    entropy: float
    method: str = "lesample"
    noise: str = "confuse"
    seed: int = 0
    sim: str = "symbolic"
    perception: str = "synthetic"
    timeout: float = 900.0
    max_failures: int = 5  # failed actions in a row that end an episode
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    sim_options: dict[str, Any] = field(default_factory=dict)
    method_options: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def run_episode(config: EpisodeConfig, on_event: Event | None = None) -> dict[str, Any]:
    """Run one episode and return its record: result, configuration, seed and versions."""
    catalogue = default_catalogue()
    scene = load_scene(config.scene, catalogue)
    perception_seed, method_seed = np.random.SeedSequence(config.seed).generate_state(2)
    world = simulator(config.sim)(scene, **config.sim_options)
    planner = TaskPlanner(config.planner, catalogue)
    try:
        ctx = MethodContext(planner, catalogue, np.random.default_rng(int(method_seed)),
                            dict(config.method_options), planner.deadline)
        episode = Episode(world, detector(config.perception)(), method(config.method)(ctx),
                          catalogue,
                          PerceptionSettings(config.entropy, config.noise, int(perception_seed),
                                             scene.box_slots),
                          timeout=config.timeout, on_event=on_event,
                          max_failures=config.max_failures, deadline=planner.deadline)
        result = episode.run(lambda: planner.calls)
        result.plan_call_times = [round(call.seconds, 5) for call in planner.log]
        result.plan_call_cpu = [round(call.cpu, 5) for call in planner.log]
    finally:
        planner.close()
        world.close()
    return {"format": RECORD_FORMAT, "version": 1, "lesample": lesample.__version__,
            "scene": scene.name, "scene_path": resolve(config.scene), "method": config.method,
            "entropy": config.entropy, "noise": config.noise, "seed": config.seed,
            "sim": config.sim, "perception": config.perception,
            "result": result.to_dict(), "config": config.to_dict(), "versions": versions()}
