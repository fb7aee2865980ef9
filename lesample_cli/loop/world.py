"""The interfaces between the algorithm and the world it acts in.

An *executor* (a simulator, or a real robot) carries out one grocery action at a time on the
true world and answers with an Observation: the picked object's class as identified in the
hand, whether the action succeeded, how long the robot took, and the structure of the scene
graph afterwards (supports are perceived deterministically, as the paper assumes). Only an
executor may read the ground truth.

Simulators are registered by name in ``SIMULATORS`` and imported only when asked for, so the
light ones never pay for pybullet.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

from lesample.domains.grocery import Action
from lesample.core.scene import Scene
from lesample.core.scenegraph import SceneGraph
from lesample.registry import load


@dataclass(frozen=True)
class Observation:
    action: str
    success: bool
    picked_class: str | None = None  # after a successful pick: the class seen in the hand
    failure: str | None = None  # why the action could not be carried out
    robot_time: float = 0.0  # simulated seconds the robot moved
    compute_time: float = 0.0  # wall seconds spent on motion planning for this action
    graph: SceneGraph | None = None  # the scene graph's structure after the action

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"action": self.action, "success": self.success,
                                "picked_class": self.picked_class, "failure": self.failure,
                                "robot_time": round(self.robot_time, 4),
                                "compute_time": round(self.compute_time, 4)}
        if self.graph is not None:
            data["support"] = dict(self.graph.support)
            data["slot"] = dict(self.graph.slot)
        return data


class Executor(Protocol):
    name: str

    def execute(self, action: Action) -> Observation: ...

    def scene(self) -> Scene:
        """The true world now, as a scene file (what ``--state-out`` writes)."""

    def judge(self) -> list[str]:
        """What is wrong with the true arrangement; empty when the goal holds."""

    def close(self) -> None: ...


# name -> "module:factory"; a factory takes (scene, **options) and returns an Executor.
SIMULATORS: dict[str, str] = {
    "symbolic": "lesample.sim.symbolic:SymbolicWorld",
    "pybullet": "lesample.sim.pybullet_world:PybulletWorld",
}


def simulator(name: str) -> Callable[..., Executor]:
    return load(SIMULATORS, name, "simulator")
