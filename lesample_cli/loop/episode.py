"""One episode of a method in a world: Algorithm 1's loop of plan, act, observe, validate.

The orchestrator owns the belief and the clock; the method decides, the executor acts, the
detector perceives. Validate (Section IV) compares the class seen in the hand after a pick
with the class the hypothesis gave that object. Every observed class collapses the belief
(even a valid one, so a later replan cannot forget it); a failed Validate discards the rest
of the plan. The episode ends when the belief's own scene graph has every object packed, or
on the timeout; success is then judged by the world on its ground truth.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

from lesample.core.belief import Belief
from lesample.core.catalogue import Catalogue
from lesample.errors import NoPlanError, UnsolvableError
from lesample.loop.execution import validate
from lesample.domains.grocery import goal_reached
from lesample.methods import Method
from lesample.loop.perception import Detector, belief_from_detections
from lesample.core.scenegraph import TABLE, SceneGraph
from lesample.loop.world import Executor, Observation

Event = Callable[[str, dict[str, Any]], None]


@dataclass
class PerceptionSettings:
    entropy: float
    noise: str
    seed: int
    box_slots: int


@dataclass
class EpisodeResult:
    success: bool = False
    items_packed: int = 0
    items_total: int = 0
    mistakes: int = 0  # Validate returned False
    actions: int = 0  # actions attempted on the robot
    failed_actions: int = 0  # actions the world could not carry out
    plan_calls: int = 0
    decisions: int = 0
    planning_time: float = 0.0  # wall seconds deciding (task planning, Fast Downward included)
    motion_time: float = 0.0  # wall seconds of motion planning inside the executor
    robot_time: float = 0.0  # simulated seconds the robot moved (the paper's execution time)
    episode_time: float = 0.0  # planning + motion + robot time: what the timeout bounds
    wall_time: float = 0.0
    timed_out: bool = False
    stop_reason: str = ""
    arrangement_errors: list[str] = field(default_factory=list)
    # what a replay needs: every decision (its hypothesis and plan), every step (the action,
    # its decision, what was seen) and, apart because wall time never repeats, each step's
    # clock (episode time after it, its motion planning)
    plans: list[dict[str, Any]] = field(default_factory=list)
    trace: list[dict[str, Any]] = field(default_factory=list)
    step_times: list[dict[str, float]] = field(default_factory=list)

    @property
    def time_per_action(self) -> float:
        return self.episode_time / self.actions if self.actions else 0.0

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["time_per_action"] = round(self.time_per_action, 4)
        for key in ("planning_time", "motion_time", "robot_time", "episode_time", "wall_time"):
            data[key] = round(data[key], 4)
        return data


def _visible(graph: SceneGraph, known: set[str]) -> SceneGraph:
    """The observed structure restricted to the objects the belief knows of."""
    support = {o: (s if s in known or s in ("table", "box", "hand") else TABLE)
               for o, s in graph.support.items() if o in known}
    return SceneGraph(support, {o: s for o, s in graph.slot.items() if o in known},
                      graph.box_slots)


class Episode:
    def __init__(self, world: Executor, detector: Detector, method: Method,
                 catalogue: Catalogue, perception: PerceptionSettings, timeout: float = 900.0,
                 on_event: Event | None = None, max_failures: int = 5):
        self.world, self.detector, self.method = world, detector, method
        self.catalogue, self.perception, self.timeout = catalogue, perception, timeout
        self.max_failures = max_failures  # failed actions in a row before giving up
        self._failures_in_row = 0
        self._last_failure = ""
        self.emit: Event = on_event or (lambda kind, data: None)
        self.result = EpisodeResult()
        self._looks = 0

    def perceive(self, belief: Belief | None) -> Belief:
        """Look at the world; objects not in ``belief`` join it at the task's entropy."""
        detections = self.detector.detect(self.world)
        known = set(belief.ids()) if belief is not None else set()
        fresh = [d for d in detections if d.id not in known]
        if belief is not None and not fresh:
            return belief
        p = self.perception
        seed = p.seed + 7919 * self._looks
        self._looks += 1
        new = belief_from_detections(fresh, self.catalogue, p.box_slots, p.entropy, p.noise,
                                     seed, {"perception": self.detector.name})
        if belief is None:
            return new
        for obj in new.objects:
            belief = belief.with_object(obj, new.graph.support[obj.id], new.graph.slot.get(obj.id))
        self.emit("joined", {"objects": [o.id for o in new.objects]})
        return belief

    def _elapsed(self) -> float:
        r = self.result
        return r.planning_time + r.motion_time + r.robot_time

    def _stop_reason(self) -> str | None:
        """Why the episode must end before the goal: the timeout, or a robot that keeps failing
        (a physical failure tends to repeat: the same plan fails the same way)."""
        if self._elapsed() >= self.timeout:
            return "timeout"
        if self._failures_in_row >= self.max_failures:
            return f"stuck: {self._failures_in_row} actions failed in a row ({self._last_failure})"
        return None

    def _observe(self, belief: Belief, obs: Observation) -> Belief:
        r = self.result
        r.actions += 1
        r.robot_time += obs.robot_time
        r.motion_time += obs.compute_time
        if obs.graph is not None:
            belief = belief.with_graph(_visible(obs.graph, set(belief.ids())))
        return belief

    def run(self, planner_calls: Callable[[], int]) -> EpisodeResult:
        r = self.result
        start = time.perf_counter()
        belief = self.perceive(None)
        r.items_total = len(belief.objects)
        self.emit("belief", {"belief": belief})
        while not goal_reached(belief.graph):
            stop = self._stop_reason()
            if stop:
                r.timed_out, r.stop_reason = stop == "timeout", stop
                break
            tick = time.perf_counter()
            try:
                decision = self.method.decide(belief)
            except (UnsolvableError, NoPlanError) as err:  # a planner fault propagates (40, 41, 20)
                r.planning_time += time.perf_counter() - tick
                r.stop_reason = f"no plan: {err}"
                break
            r.planning_time += time.perf_counter() - tick
            r.decisions += 1
            r.plans.append({"hypothesis": dict(decision.hypothesis),
                            "actions": [str(a) for a in decision.actions]})
            self.emit("plan", {"decision": decision, "belief": belief})
            belief = self._act(belief, decision)
            belief = self.perceive(belief)
            r.items_total = max(r.items_total, len(belief.objects))
        else:
            r.stop_reason = "goal reached in the belief"
        r.plan_calls = planner_calls()
        r.episode_time = self._elapsed()
        r.wall_time = time.perf_counter() - start
        r.arrangement_errors = self.world.judge()
        r.success = not r.arrangement_errors
        true_scene = self.world.scene()
        r.items_packed = sum(1 for o in true_scene.items if true_scene.graph.is_packed(o.id))
        r.items_total = max(r.items_total, len(true_scene.items))
        self.emit("done", {"result": r, "belief": belief})
        return r

    def _act(self, belief: Belief, decision) -> Belief:
        """Execute the decision's actions until Validate fails, an action fails, the method's
        commitment runs out, or time does."""
        r = self.result
        for k, action in enumerate(decision.actions):
            obs = self.world.execute(action)
            belief = self._observe(belief, obs)
            seen = {k: v for k, v in obs.to_dict().items() if k != "compute_time"}
            step = {"action": str(action), "success": obs.success, "plan": len(r.plans) - 1,
                    "observation": seen}
            r.step_times.append({"at": round(self._elapsed(), 4),
                                 "motion": round(obs.compute_time, 4)})
            self._failures_in_row = 0 if obs.success else self._failures_in_row + 1
            if not obs.success:
                self._last_failure = f"{action}: {obs.failure}"
                r.failed_actions += 1
                step["failure"] = obs.failure
                r.trace.append(step)
                self.emit("failure", {"action": action, "observation": obs, "belief": belief})
                break
            valid = validate(decision.hypothesis, action, obs)
            if action.is_pick and obs.picked_class is not None:
                belief = belief.collapse(action.obj, obs.picked_class)
                step.update(observed=obs.picked_class, expected=decision.hypothesis.get(action.obj),
                            valid=valid)
            self.method.update(belief, action, obs)
            r.trace.append(step)
            self.emit("action", {"action": action, "observation": obs, "valid": valid,
                                 "belief": belief})
            if not valid:
                r.mistakes += 1
                break
            if decision.commit is not None and k + 1 >= decision.commit:
                break
            if self._elapsed() >= self.timeout:
                break
        return belief
