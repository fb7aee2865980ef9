"""One episode of a method in a world: Algorithm 1's loop of plan, act, observe, validate.

The orchestrator owns the belief and the clock; the method decides, the executor acts, the
detector perceives. Validate (Section IV) compares the class seen in the hand after a pick
with the class the hypothesis gave that object. Every observed class collapses the belief
(even a valid one, so a later replan cannot forget it); a failed Validate discards the rest
of the plan, and the recovery decides what happens to the item in the hand: ``hold`` keeps
it there for the next plan, ``put-back`` (the paper's authors' recovery) puts it down on the
table first, so it must be picked again. A method whose decisions carry no hypothesis (the
belief-space searches) is never validated, so it makes no mistakes in this sense. The
episode ends when the belief's own scene graph has every object packed, or on the timeout; success is then judged by the world on its ground truth.

The timeout bounds both the episode's time (planning + motion planning + simulated robot time)
and its wall time. Before each decision the method's deadline is set to what is left of it, so
no plan call outlives the episode; a decision that runs out of time (PlannerTimeout) is a
failed decision, recorded in the trace, and counts towards ``max_failures`` like a failed
action.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

from lesample.core.belief import Belief, ObjectBelief
from lesample.core.catalogue import Catalogue
from lesample.core.planner import Deadline
from lesample.errors import NoPlanError, PlannerTimeout, UnsolvableError
from lesample.loop.execution import validate
from lesample.domains.grocery import Action, goal_reached
from lesample.methods import Method
from lesample.loop.perception import Detector, anchored, belief_from_detections
from lesample.core.scenegraph import TABLE, SceneGraph
from lesample.loop.world import Executor, Observation

Event = Callable[[str, dict[str, Any]], None]
RECOVERIES = ("hold", "put-back")
# a belief the actions bring back this many times (every action succeeding: the "failed
# twice" stop never fires) is a method going in circles: DESPOT once picked and put down
# the same box 240 times until the timeout (docs/experiment.md)
MAX_RETURNS = 5


@dataclass
class PerceptionSettings:
    entropy: float
    noise: str
    seed: int
    box_slots: int
    wrong_top: float | None = None  # the chance an object's top two classes swap (entropy.py)


@dataclass
class EpisodeResult:
    success: bool = False
    items_packed: int = 0
    items_total: int = 0
    mistakes: int = 0  # Validate returned False
    validated: bool = False  # some decision carried a hypothesis to validate against
    recoveries: int = 0  # put-downs the put-back recovery made
    put_downs: int = 0  # put-down actions carried out (each one forced by an earlier pick)
    # the fewest actions that pack the true scene, and how many more this episode took (set
    # by whoever knows the truth: runner.py; None where no closed form applies, or where the
    # episode did not pack the scene: one that stopped early may have taken fewer)
    fewest_actions: int | None = None
    wasted_actions: int | None = None
    actions: int = 0  # actions attempted on the robot
    failed_actions: int = 0  # actions the world could not carry out
    plan_calls: int = 0
    decisions: int = 0
    failed_decisions: int = 0  # decisions that ran out of time (a planner timeout)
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
    plan_call_times: list[float] = field(default_factory=list)  # wall seconds of each call
    plan_call_cpu: list[float] = field(default_factory=list)  # its CPU seconds, planner's too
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


def _resting_on(obj: str, obs: Observation, known: set[str]) -> list[str]:
    """Objects the belief does not know of that the world's answer to a failed pick of
    ``obj`` shows resting on it: what the gripper met instead of ``obj``."""
    if obs.graph is None:
        return []
    return sorted(o for o, s in obs.graph.support.items() if s == obj and o not in known)


def _elsewhere(action, obs: Observation) -> bool:
    """Whether a successful place put the object somewhere other than the action said
    (the physical world's answer to a blocked slot or top)."""
    if obs.graph is None or action.name not in ("pack-heavy", "pack-light"):
        return False
    obj, where = action.args
    if action.name == "pack-light":
        return obs.graph.support.get(obj) != where
    return f"slot{obs.graph.slot.get(obj)}" != where


class Episode:
    def __init__(self, world: Executor, detector: Detector, method: Method,
                 catalogue: Catalogue, perception: PerceptionSettings, timeout: float = 900.0,
                 on_event: Event | None = None, max_failures: int = 5,
                 recovery: str = "hold", deadline: Deadline | None = None,
                 refused: set[str] | None = None):
        if recovery not in RECOVERIES:
            raise ValueError(f"unknown recovery {recovery!r} (known: {', '.join(RECOVERIES)})")
        self.recovery = recovery
        self.world, self.detector, self.method = world, detector, method
        self.catalogue, self.perception, self.timeout = catalogue, perception, timeout
        self.deadline = deadline or Deadline()  # the method's; set before each decision
        # the ground actions the world refused for good, which the planner leaves out (shared
        # with it: TaskPlanner.refused); forgotten if without them no plan is left
        self.refused = refused if refused is not None else set()
        self._start = time.perf_counter()
        self.max_failures = max_failures  # failed actions in a row before giving up
        self._failures_in_row = 0
        self._last_failure = ""
        # (action, failure, world's graph, belief's graph, belief's objects)
        self._failed: set[tuple] = set()
        self._repeated = False
        self._unexplained = False  # the last action, a pick, failed on an object held clear
        # the last failed pick's object, those never seen that it met resting on it, and
        # the pick's step in the trace
        self._felt: tuple[str, list[str], dict] = ("", [], {})
        self._visits: dict[tuple, int] = {}  # beliefs after successful actions, how often
        self._returns = 0  # the most visits of one of them
        self.emit: Event = on_event or (lambda kind, data: None)
        self.result = EpisodeResult()
        self._looks = 0

    def perceive(self, belief: Belief | None) -> Belief:
        """Look at the world; objects not in ``belief`` join it at the task's entropy."""
        known = set(belief.ids()) if belief is not None else set()
        detections = anchored(self.detector.detect(self.world), known)
        fresh = [d for d in detections if d.id not in known]
        if belief is not None and not fresh:
            return belief
        p = self.perception
        seed = p.seed + 7919 * self._looks
        self._looks += 1
        new = belief_from_detections(fresh, self.catalogue, p.box_slots, p.entropy, p.noise,
                                     seed, {"perception": self.detector.name}, p.wrong_top)
        if belief is None:
            return new
        for obj in new.objects:
            belief = belief.with_object(obj, new.graph.support[obj.id], new.graph.slot.get(obj.id))
        self.emit("joined", {"objects": [o.id for o in new.objects]})
        return belief

    def _elapsed(self) -> float:
        r = self.result
        return r.planning_time + r.motion_time + r.robot_time

    def _left(self) -> float:
        """Seconds left of the timeout, on the episode's clock and on the wall clock."""
        return self.timeout - max(self._elapsed(), time.perf_counter() - self._start)

    def _stop_reason(self) -> str | None:
        """Why the episode must end before the goal: the timeout, or a robot (or a planner)
        that keeps failing (a physical failure tends to repeat: the same plan fails the same
        way)."""
        if self._left() <= 0:
            return "timeout"
        if self._failures_in_row >= self.max_failures:
            what = "decisions ran out of time" if self._last_failure.startswith("decision") \
                else "actions failed"
            return f"stuck: {self._failures_in_row} {what} in a row ({self._last_failure})"
        if self._repeated:
            return f"stuck: the same action failed the same way twice ({self._last_failure})"
        if self._returns >= MAX_RETURNS:
            return (f"stuck: the actions brought the belief back to the same state "
                    f"{self._returns} times (the method goes in circles)")
        return None

    def _visited(self, belief: Belief) -> None:
        """Count ``belief``'s state (where each object is, what is known of its class)."""
        g = belief.graph
        key = (tuple(sorted(g.support.items())), tuple(sorted(g.slot.items())),
               tuple(sorted((o.id, o.probs) for o in belief.objects)))
        self._visits[key] = self._visits.get(key, 0) + 1
        self._returns = max(self._returns, self._visits[key])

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
        self._start = start = time.perf_counter()
        belief = self.perceive(None)
        r.items_total = len(belief.objects)
        self.emit("belief", {"belief": belief})
        while True:
            if goal_reached(belief.graph):
                again = self._look_around(belief)
                if again is None:
                    r.stop_reason = "goal reached in the belief"
                    break
                belief = again
                r.items_total = max(r.items_total, len(belief.objects))
                continue
            stop = self._stop_reason()
            if stop:
                r.timed_out, r.stop_reason = stop == "timeout", stop
                break
            decision = self._decide(belief)
            if decision is None:
                if r.stop_reason:
                    break
                continue
            r.plans.append({"hypothesis": None if decision.hypothesis is None
                            else dict(decision.hypothesis),
                            "actions": [str(a) for a in decision.actions]})
            self.emit("plan", {"decision": decision, "belief": belief})
            belief = self._act(belief, decision)
            known = set(belief.ids())
            belief = self.perceive(belief)
            if self._unexplained and set(belief.ids()) == known:
                # nothing the robot knows says why the pick failed: look from elsewhere
                # before replanning; if no look shows it, what the pick met joins unseen
                again = self._look_around(belief) or self._join_felt(belief)
                if again is not None:
                    belief, self._repeated = again, False  # it knows more: it may not repeat
            r.items_total = max(r.items_total, len(belief.objects))
        self.deadline.set(None)
        r.plan_calls = planner_calls()
        r.episode_time = self._elapsed()
        r.wall_time = time.perf_counter() - start
        r.arrangement_errors = self.world.judge()
        r.success = not r.arrangement_errors
        if r.arrangement_errors and r.stop_reason == "goal reached in the belief":
            r.stop_reason += "; physical check failed: " + "; ".join(r.arrangement_errors)
        true_scene = self.world.scene()
        r.items_packed = sum(1 for o in true_scene.items if true_scene.graph.is_packed(o.id))
        r.items_total = max(r.items_total, len(true_scene.items))
        self.emit("done", {"result": r, "belief": belief})
        return r

    def _look_around(self, belief: Belief) -> Belief | None:
        """The goal holds in the belief, or an action failed that the belief cannot explain.
        A robot whose camera moves with it may have walked away from an object it saw only
        from elsewhere, or that only now shows: where the world offers ``lookouts`` (and
        ``walk_to`` and ``stance``), the robot walks to each in turn, but the one it stands
        at (its last look was from there), and looks. The belief with the objects the first
        fruitful look adds, or None when none adds any."""
        if not all(hasattr(self.world, a) for a in ("lookouts", "walk_to", "stance")):
            return None
        here = self.world.stance
        for where in self.world.lookouts():
            if where == here:
                continue
            seconds = self.world.walk_to(where)
            self.result.robot_time += seconds
            after = self.perceive(belief)
            found = sorted(set(after.ids()) - set(belief.ids()))
            self.result.trace.append({"look": [where.x, where.y, where.yaw],
                                      "robot_time": round(seconds, 4), "found": found})
            if found:
                return after
        return None

    def _join_felt(self, belief: Belief) -> Belief | None:
        """The objects the failed pick met resting on its object, which no look has shown
        (the detector merged them into it, say), join the belief there, their class
        unknown: every class alike. The next plan lifts them first, and Validate names them
        in the hand. None when there are none."""
        under, met, step = self._felt
        if not met:
            return None
        uniform = tuple(1.0 / len(belief.classes) for _ in belief.classes)
        for obj in met:
            belief = belief.with_object(ObjectBelief(obj, uniform), under)
        step["felt"] = list(met)
        self.emit("joined", {"objects": list(met)})
        return belief

    def _decide(self, belief: Belief):
        """The method's decision, within what is left of the timeout; None when it failed:
        out of time (recorded, and the loop goes on to its stop checks) or with no plan at
        all (``stop_reason`` set)."""
        r = self.result
        self.deadline.set(self._left())
        tick = time.perf_counter()
        try:
            decision = self.method.decide(belief)
        except PlannerTimeout as err:
            r.failed_decisions += 1
            self._failures_in_row += 1
            self._last_failure = f"decision: {err}"
            r.trace.append({"decision": "failed", "error": str(err), "exit_code": err.exit_code})
            self.emit("timeout", {"error": err, "belief": belief})
            return None
        except (UnsolvableError, NoPlanError) as err:  # a planner fault propagates (40, 41)
            if self.refused:  # no plan avoids every place refused: try them again instead
                self.result.trace.append({"decision": "no plan without the refused actions",
                                          "refused": sorted(self.refused)})
                self.refused.clear()
                self._repeated = False
                return None
            r.stop_reason = f"no plan: {err}"
            return None
        finally:
            r.planning_time += time.perf_counter() - tick
        r.decisions += 1
        r.validated = r.validated or decision.hypothesis is not None
        return decision

    def _act(self, belief: Belief, decision) -> Belief:
        """Execute the decision's actions until Validate fails, an action fails, the method's
        commitment runs out, or time does."""
        r = self.result
        self._unexplained = False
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
                # a pick that failed although the belief, observation included, holds the
                # object clear: something it never saw may rest on it
                self._unexplained = action.is_pick and belief.graph.is_clear(action.obj)
                self._felt = (action.obj, _resting_on(action.obj, obs, set(belief.ids()))
                              if self._unexplained else [], step)
                self._last_failure = f"{action}: {obs.failure}"
                self.refused.update(obs.refused)
                # the world's answer and what the robot now believes of it: an object that
                # joined the belief since (a look found it) is a change, and the plan may differ
                key = (str(action), str(obs.failure), repr(obs.graph),
                       tuple(sorted(belief.graph.support.items())), belief.ids())
                self._repeated = key in self._failed  # nothing changed: it would fail again
                self._failed.add(key)
                r.failed_actions += 1
                step["failure"] = obs.failure
                r.trace.append(step)
                self.emit("failure", {"action": action, "observation": obs, "belief": belief})
                break
            valid = validate(decision.hypothesis, action, obs,
                             self.catalogue.heavy_classes if decision.by_weight else None)
            if action.is_pick and obs.picked_class is not None:
                belief = belief.collapse(action.obj, obs.picked_class)
                step.update(observed=obs.picked_class, expected=(decision.hypothesis or {}).get(action.obj),
                            valid=valid)
            self.method.update(belief, action, obs)
            r.trace.append(step)
            self.emit("action", {"action": action, "observation": obs, "valid": valid,
                                 "belief": belief})
            if action.name == "put-down":
                r.put_downs += 1
            self._visited(belief)
            if not valid:
                r.mistakes += 1
                if self.recovery == "put-back":
                    belief = self._put_back(belief, action)
                break
            if _elsewhere(action, obs):
                break  # the world placed it elsewhere (a blocked slot): replan from there
            if decision.provisional and not validate(decision.provisional, action, obs,
                                                     self.catalogue.heavy_classes):
                break  # an unclaimed guess turned out otherwise: the method decides again
            if decision.commit is not None and k + 1 >= decision.commit:
                break
            if self._left() <= 0:
                break
        return belief

    def _put_back(self, belief: Belief, pick: Action) -> Belief:
        """The put-back recovery: the mistaken item goes down on free table."""
        r = self.result
        action = Action("put-down", (pick.obj,))
        obs = self.world.execute(action)
        belief = self._observe(belief, obs)
        step = {"action": str(action), "success": obs.success, "recovery": "put-back"}
        if obs.success:
            r.recoveries += 1
            r.put_downs += 1
            self.method.update(belief, action, obs)
        else:
            r.failed_actions += 1
            step["failure"] = obs.failure
        r.trace.append(step)
        self.emit("action" if obs.success else "failure",
                  {"action": action, "observation": obs, "valid": True, "belief": belief})
        return belief
 
