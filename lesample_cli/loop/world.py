"""The interfaces between the algorithm and the world it acts in.

An *executor* (a simulator, or a real robot) carries out one grocery action at a time on the
true world and answers with an Observation: the picked object's class as identified in the
hand, whether the action succeeded, how long the robot took, and the structure of the scene
graph afterwards (supports are perceived deterministically, as the paper assumes). Only an
executor may read the ground truth.

Simulators are registered by name in ``SIMULATORS``, each entry with its options and its
default perception, and imported only when asked for, so the light ones never pay for pybullet.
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
    # places the robot found it cannot reach with this item at all (``pack-heavy o6 slot9``:
    # no stance and arm pose sets it down there): trying again would fail the same way
    refused: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"action": self.action, "success": self.success,
                                "picked_class": self.picked_class, "failure": self.failure,
                                "robot_time": round(self.robot_time, 4),
                                "compute_time": round(self.compute_time, 4)}
        if self.refused:
            data["refused"] = list(self.refused)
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

    # Optional, for a robot whose camera moves with it (sim/pybullet_world.py): ``stance``
    # (where it stands), ``lookouts()`` (where to look from before the task is called done)
    # and ``walk_to(stance) -> robot seconds``; the loop uses them when all three are there.


@dataclass(frozen=True)
class SimulatorEntry:
    factory: str  # "module:attribute"; it takes (scene, **options) and returns an Executor
    help: str
    perception: str  # the detector a loop perceives with unless told otherwise
    perceptions: tuple[str, ...]  # the detectors it can feed (an image detector needs images)
    options: tuple[str, ...] = ()  # the options its factory takes, of SIMULATOR_OPTIONS


# Options a simulator may take; a command passes a simulator only those it declares.
SIMULATOR_OPTIONS = ("gui", "record", "snapshot", "seed")

SIMULATORS: dict[str, SimulatorEntry] = {
    "symbolic": SimulatorEntry("lesample.sim.symbolic:SymbolicWorld",
                               "exact and instant, a nominal 10 s of robot time an action",
                               perception="synthetic", perceptions=("synthetic",)),
    "pybullet": SimulatorEntry("lesample.sim.pybullet_world:PybulletWorld",
                               "a simulated Digit packs physically, arms moved by BiRRT",
                               perception="detector",
                               perceptions=("detector", "detector-masks", "synthetic"),
                               options=SIMULATOR_OPTIONS),
}


def simulator(name: str) -> Callable[..., Executor]:
    return load(SIMULATORS, name, "simulator")


def simulator_options(name: str, **given: Any) -> dict[str, Any]:
    """The options of ``given`` that simulator ``name`` takes. A seed it does not take is
    dropped (its world is deterministic); a view option (gui, record, snapshot) that it does
    not take but that is set is a ValueError: a silently missing video helps nobody."""
    entry = SIMULATORS[name]
    unknown = [k for k in given if k not in SIMULATOR_OPTIONS]
    if unknown:
        raise TypeError(f"not a simulator option: {unknown[0]}")
    refused = [k for k, v in given.items()
               if k not in entry.options and k != "seed" and v not in (None, False)]
    if refused:
        takers = ", ".join(n for n, e in SIMULATORS.items() if refused[0] in e.options)
        raise ValueError(f"--{refused[0]} needs a simulator that takes it ({takers})")
    return {k: v for k, v in given.items() if k in entry.options}
