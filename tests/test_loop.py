"""Algorithm 1 end to end on the symbolic world, with the real Fast Downward."""

import json

import pytest

from lesample.loop.record import RunRecord
from lesample.loop.runner import EpisodeConfig, run_episode
from lesample.core.scene import SHIPPED, load_scene


@pytest.mark.parametrize("entropy", [0.1, 0.4, 0.9])
@pytest.mark.parametrize("scene", SHIPPED)
def test_loop_packs_every_item_validly(scene, entropy, catalogue):
    record = run_episode(EpisodeConfig(scene=scene, entropy=entropy, seed=3))
    r = record.result
    assert r["success"] and r["arrangement_errors"] == []
    assert r["items_packed"] == r["items_total"] == 8
    picks = [s for s in r["trace"] if "valid" in s]
    assert r["mistakes"] == sum(not s["valid"] for s in picks)
    assert all(s["observed"] == load_scene(scene).classes[s["action"].split()[1].rstrip(")")]
               for s in picks)
    assert r["plan_calls"] >= 1 + r["mistakes"]  # every mistake makes it replan
    assert r["actions"] >= 16


def test_a_run_record_says_how_to_reproduce_it():
    record = run_episode(EpisodeConfig(scene="s2", entropy=0.7, seed=11))
    again = run_episode(EpisodeConfig(scene="s2", entropy=0.7, seed=11))
    assert record.seed == 11 and record.config["entropy"] == 0.7
    assert {"python", "numpy", "fast-downward.translate"} <= set(record.versions)
    assert record.result["trace"] == again.result["trace"]
    data = json.loads(json.dumps(record.to_dict()))
    assert RunRecord.from_dict(data, "run.json") == record  # the record round-trips


def test_mistakes_grow_with_entropy_for_lesample():
    def mistakes(h):
        return sum(run_episode(EpisodeConfig(scene="s1", entropy=h, seed=s)).result["mistakes"]
                   for s in range(4))

    assert mistakes(0.1) < mistakes(0.9)


def test_the_timeout_stops_an_episode():
    record = run_episode(EpisodeConfig(scene="s4", entropy=0.4, seed=1, timeout=25.0))
    r = record.result
    assert r["timed_out"] and not r["success"] and r["stop_reason"] == "timeout"
    assert r["actions"] < 16


def test_ffreplan_determinises_to_a_solvable_hypothesis(catalogue):
    """Every object's most probable class is heavy (8 heavy items, 4 slots): FF-Replan must
    still plan, for the most probable hypothesis that fits the box."""
    import numpy as np

    from lesample.core.belief import Belief, ObjectBelief
    from lesample.methods import MethodContext, method
    from lesample.loop.planning import TaskPlanner

    scene = load_scene("s1")
    heavy = catalogue.heavy_classes
    rows = [tuple(0.4 if c == "sugar_box" else (0.6 - 0.001 * k) / 7 if c not in heavy else 0.0
                  for c in catalogue.names) for k in range(8)]
    rows = [tuple(p / sum(r) for p in r) for r in rows]
    belief = Belief(catalogue.names, tuple(ObjectBelief(i.id, r) for i, r in
                                           zip(scene.items, rows)), scene.graph)
    planner = TaskPlanner(catalogue=catalogue)
    decision = method("ffreplan")(MethodContext(planner, catalogue, np.random.default_rng(0))
                                  ).decide(belief)
    assert sum(c in heavy for c in decision.hypothesis.values()) == 4
    assert decision.actions and planner.calls == 1


def _failing_episode(catalogue, failure, judged=None):
    """An episode in a world whose every place fails with ``failure(n)``, the n-th time; its
    judge says ``judged`` when given."""
    import numpy as np

    from lesample.loop.episode import Episode, PerceptionSettings
    from lesample.methods import MethodContext, method
    from lesample.loop.planning import TaskPlanner
    from lesample.loop.world import Observation
    from lesample.sim.symbolic import SymbolicWorld
    from lesample.sim.synthetic import SyntheticDetector

    class DroppingWorld(SymbolicWorld):
        places = 0

        def execute(self, action):
            if action.is_pick or failure is None:
                return super().execute(action)
            self.places += 1
            return Observation(str(action), False, failure=failure(self.places),
                               graph=self.graph)

        def judge(self):
            return judged if judged is not None else super().judge()

    planner = TaskPlanner(catalogue=catalogue)
    episode = Episode(DroppingWorld(load_scene("s1")), SyntheticDetector(catalogue),
                      method("lesample")(MethodContext(planner, catalogue, np.random.default_rng(0))),
                      catalogue, PerceptionSettings(0.1, "smooth", 0, 4), max_failures=3)
    return episode.run(lambda: planner.calls)


def test_a_robot_that_keeps_failing_ends_the_episode(catalogue):
    """Every place fails, differently each time: the episode stops after max_failures in a
    row instead of spinning until the timeout."""
    result = _failing_episode(catalogue, lambda n: f"the place sampler found nothing ({n})")
    assert result.stop_reason.startswith("stuck: 3 actions failed in a row")
    assert result.failed_actions == 3 and not result.success and not result.timed_out


def _first_mistake_seed(recovery: str) -> tuple[int, dict]:
    """The first seed whose episode makes exactly one mistake under swap noise."""
    for seed in range(40):
        record = run_episode(EpisodeConfig(scene="s1", entropy=0.3, noise="swap", seed=seed,
                                           recovery=recovery, method="ffreplan"))
        if record.result["mistakes"] == 1:
            return seed, record.result
    raise AssertionError("no episode with exactly one mistake")


def test_put_back_costs_two_actions_per_failed_validate():
    seed, held = _first_mistake_seed("hold")
    put_back = run_episode(EpisodeConfig(scene="s1", entropy=0.3, noise="swap", seed=seed,
                                         recovery="put-back", method="ffreplan")).result
    assert put_back["mistakes"] == 1 and put_back["recoveries"] == 1 and put_back["success"]
    recovery = [s for s in put_back["trace"] if s.get("recovery") == "put-back"]
    assert len(recovery) == 1 and recovery[0]["action"].startswith("(put-down")
    # the put-down and the second pick of the same item, over the fewest actions
    assert put_back["wasted_actions"] >= 2 and put_back["actions"] >= put_back["fewest_actions"] + 2
    assert held["recoveries"] == 0 and not any(s.get("recovery") for s in held["trace"])


def test_no_mistake_wastes_no_action():
    record = run_episode(EpisodeConfig(scene="s3", entropy=0.0, noise="smooth", seed=1))
    r = record.result
    assert r["success"] and r["mistakes"] == 0
    assert r["fewest_actions"] == 16 and r["wasted_actions"] == 0


def test_belief_space_methods_commit_to_no_hypothesis():
    r = run_episode(EpisodeConfig(scene="s1", entropy=0.5, noise="swap", seed=2,
                                  method="despot")).result
    assert r["success"] and not r["validated"] and r["mistakes"] == 0
def test_an_identical_failure_is_not_retried(catalogue):
    """The same action failing the same way on an unchanged world would fail again: the
    episode ends at the second such failure, not the fifth."""
    result = _failing_episode(catalogue, lambda n: "the place sampler found nothing")
    assert result.stop_reason.startswith("stuck: the same action failed the same way twice")
    assert result.failed_actions == 2 and not result.success


def test_a_belief_goal_that_fails_the_physical_check_says_so(catalogue):
    result = _failing_episode(catalogue, None, judged=["o5 fell off the table"])
    assert result.stop_reason == ("goal reached in the belief; physical check failed: "
                                  "o5 fell off the table")
    assert not result.success and result.arrangement_errors == ["o5 fell off the table"]


def test_a_support_no_detection_names_goes_to_the_table():
    """A detector may drop a find it could not name and still report what rests on it: the
    belief puts that object on the table (it is no support anyone can plan with), instead of
    a scene graph with a dangling support (it crashed the learned-perception loop on s5)."""
    from lesample.loop.perception import Detection, anchored

    seen = [Detection("o1", (1.0,), "x2"), Detection("o2", (1.0,), "o1"),
            Detection("o3", (1.0,), "o9"), Detection("o4", (1.0,), "box", 1)]
    fixed = anchored(seen, known={"o9"})
    assert [d.support for d in fixed] == ["table", "o1", "o9", "box"]
    assert fixed[3].slot == 1


def _with_lookouts(world_class):
    """``world_class`` with the physical world's lookouts (home, 0.2 m to either side); each
    walk to one takes 2 s and is recorded in ``walks``."""
    from lesample.sim.stance import HOME, Stance

    class Looking(world_class):
        walks: list = []

        def lookouts(self):
            return [HOME, Stance(0.0, -0.2, 0.0), Stance(0.0, 0.2, 0.0)]

        def walk_to(self, where):
            self.stance = where
            self.walks.append(where)
            return 2.0

    return Looking


def _run_episode(world, detector, catalogue, name: str):
    """One episode of method ``name`` on ``world``, seen through ``detector``, at H 0.1."""
    import numpy as np

    from lesample.loop.episode import Episode, PerceptionSettings
    from lesample.loop.planning import TaskPlanner
    from lesample.methods import MethodContext, method

    planner = TaskPlanner(catalogue=catalogue)
    decide = method(name)(MethodContext(planner, catalogue, np.random.default_rng(0)))
    episode = Episode(world, detector, decide, catalogue, PerceptionSettings(0.1, "smooth", 0, 4))
    return episode.run(lambda: planner.calls)


def test_a_failure_the_belief_cannot_explain_makes_the_robot_look_around(catalogue):
    """The pudding box on the big can shows only from a stance aside: the robot, which never
    saw it, tries to pick the can, fails ("o2 rests on o1"), and looks from its lookouts
    before replanning; the box joins the belief as seen and everything is packed. A world
    without lookouts has nowhere to look: the box the pick met joins the belief unseen, its
    class unknown, and is lifted first; without that it would fail the same way twice."""
    from lesample.sim.stance import HOME, Stance
    from lesample.sim.symbolic import SymbolicWorld
    from lesample.sim.synthetic import SyntheticDetector

    scene = load_scene("s1")
    assert scene.graph.support["o2"] == "o1"
    aside = Stance(0.0, -0.2, 0.0)

    class StandingWorld(SymbolicWorld):
        stance = HOME

    class Hidden(SyntheticDetector):
        def detect(self, world):
            return [d for d in super().detect(world) if d.id != "o2" or world.stance == aside]

    standing = _run_episode(StandingWorld(scene), Hidden(catalogue), catalogue, "ffreplan")
    assert standing.success and standing.items_packed == 8
    failed = [s for s in standing.trace if s.get("failure") == "o2 rests on o1"]
    assert len(failed) == 1 and failed[0]["felt"] == ["o2"]
    actions = [s["action"] for s in standing.trace if "action" in s]
    assert actions.index("(unstack o2 o1)") < actions.index("(pick o1)", 1)  # lifted off first
    lifted = next(s for s in standing.trace if s.get("action") == "(unstack o2 o1)")
    assert lifted["observed"] == "pudding_box"  # Validate names what was never seen
    result = _run_episode(_with_lookouts(StandingWorld)(scene), Hidden(catalogue), catalogue,
                          "ffreplan")
    assert result.success and result.items_packed == 8
    steps = result.trace
    failed = next(k for k, s in enumerate(steps) if s.get("failure") == "o2 rests on o1")
    assert "felt" not in steps[failed]  # a look showed it: it joined as seen
    looks = [s for s in steps[failed + 1:] if "look" in s]
    assert looks and looks[0]["found"] == ["o2"] and looks[0]["look"] == [0.0, -0.2, 0.0]


def test_a_failure_after_a_look_that_changed_the_belief_is_no_repeat(catalogue):
    """The look that the failed pick prompts finds the pudding box but puts it on the table
    (a detector's wrong support); the pick of the can fails again the same way, and the
    world's answer, now about an object the belief holds, sets the box on the can. That
    belief is new, so the robot replans (lifting the box first) instead of stopping as if
    nothing had changed."""
    from dataclasses import replace

    from lesample.sim.stance import HOME, Stance
    from lesample.sim.symbolic import SymbolicWorld
    from lesample.sim.synthetic import SyntheticDetector

    scene = load_scene("s1")
    aside = Stance(0.0, -0.2, 0.0)

    class StandingWorld(SymbolicWorld):
        stance = HOME

    class Misplaced(SyntheticDetector):
        def detect(self, world):
            return [replace(d, support="table") if d.id == "o2" else d
                    for d in super().detect(world) if d.id != "o2" or world.stance == aside]

    result = _run_episode(_with_lookouts(StandingWorld)(scene), Misplaced(catalogue),
                          catalogue, "ffreplan")
    failures = [s for s in result.trace if s.get("failure") == "o2 rests on o1"]
    assert len(failures) == 2 and "felt" not in failures[0]  # the look found it
    assert result.success and result.items_packed == 8, result.stop_reason


def test_last_looks_find_what_the_robot_walked_away_from(catalogue):
    """A camera that moves with the robot may never see an object again once the robot has
    walked away. When the goal holds in the belief, the robot looks from each of the world's
    lookouts: the object seen only from home joins the belief and is packed; a world without
    lookouts ends with it on the table."""
    from lesample.sim.stance import HOME, Stance
    from lesample.sim.symbolic import SymbolicWorld
    from lesample.sim.synthetic import SyntheticDetector

    scene = load_scene("s1")
    carrying = set(scene.graph.support.values())
    free = [o.id for o in scene.items if o.on == "table" and o.id not in carrying]
    hidden, first = free[:2]
    away = Stance(0.0, 0.6, 0.0)

    class WalkingWorld(SymbolicWorld):
        """Away from home after every action (it walked to reach something)."""
        stance = HOME

        def execute(self, action):
            self.stance = away
            return super().execute(action)

    class Occluded(SyntheticDetector):
        """``hidden`` shows only from home, once ``first`` (in front of it) has been moved."""

        def detect(self, world):
            seen = world.stance == HOME and world.scene().graph.support[first] != "table"
            return [d for d in super().detect(world) if seen or d.id != hidden]

    walking = _run_episode(WalkingWorld(scene), Occluded(catalogue), catalogue, "lesample")
    assert not walking.success and walking.stop_reason.endswith(f"{hidden} is not packed")
    world = _with_lookouts(WalkingWorld)(scene)
    result = _run_episode(world, Occluded(catalogue), catalogue, "lesample")
    assert result.success and result.stop_reason == "goal reached in the belief"
    looks = [s for s in result.trace if "look" in s]
    # home shows it; after it is packed, no lookout shows anything new and the episode ends
    assert [s["found"] for s in looks] == [[hidden], [], [], []]
    assert looks[0]["look"] == [0.0, 0.0, 0.0] and world.walks[1:] == world.lookouts()
    assert result.robot_time >= 8.0


def _refusing(item):
    """A symbolic world whose robot cannot pack ``item`` where it is first asked to (a slot
    for a heavy item, an item to rest on for a light one), and says so for good
    (``refused``), as the physical world does when no stance reaches a place."""
    from lesample.loop.world import Observation
    from lesample.sim.symbolic import SymbolicWorld

    class Refusing(SymbolicWorld):
        unreachable = None

        def execute(self, action):
            if action.name.startswith("pack-") and action.obj == item:
                self.unreachable = self.unreachable or action.args[1]
                if action.args[1] == self.unreachable:
                    return Observation(str(action), False, failure="cannot place: out of reach",
                                       graph=self.graph, refused=(str(action),))
            return super().execute(action)

    return Refusing


@pytest.mark.parametrize("translator", ["direct", "fd"])
@pytest.mark.parametrize("kind", ["heavy", "light"])
def test_a_place_the_robot_cannot_reach_is_planned_around(catalogue, translator, kind):
    """The robot cannot put a heavy item in the slot first planned for it, or a light item
    on the item first planned for it: the place refused is left out of the plans that
    follow, never tried again, and everything is packed."""
    import numpy as np

    from lesample.loop.episode import Episode, PerceptionSettings
    from lesample.loop.planning import PlannerOptions, TaskPlanner
    from lesample.methods import MethodContext, method
    from lesample.sim.synthetic import SyntheticDetector

    scene = load_scene("s1")
    heavy = sorted(o for o, c in scene.classes.items() if catalogue.is_heavy(c))
    item = heavy[0] if kind == "heavy" else sorted(set(scene.classes) - set(heavy))[0]

    def run(world):
        planner = TaskPlanner(PlannerOptions(translator=translator), catalogue)
        decide = method("ffreplan")(MethodContext(planner, catalogue, np.random.default_rng(0)))
        episode = Episode(world, SyntheticDetector(catalogue), decide, catalogue,
                          PerceptionSettings(0.1, "smooth", 0, 4), refused=planner.refused)
        return episode.run(lambda: planner.calls), planner

    result, planner = run(_refusing(item)(scene))
    assert result.success, result.stop_reason
    tried = [s["action"] for s in result.trace if s.get("action", "").startswith("(pack-")
             and s["action"].split()[1] == item]
    assert len(tried) == 2 and tried[0] != tried[1]  # refused once, then elsewhere
    assert planner.refused == {tried[0]}


def test_the_operators_a_plan_must_not_use_are_left_out_of_the_sas_task():
    from lesample import fd_wrapper
    from lesample.domains.grocery import sas

    scene = load_scene("s1")
    heavy = {o: o in ("o1", "o3", "o5", "o7") for o in scene.graph.objects}
    task = sas.sas_task(scene.graph, heavy)
    ops = task.count("begin_operator")
    fewer = fd_wrapper.without_operators(task, {"(pack-heavy o1 slot1)", "PICK O2"})
    assert fewer.count("begin_operator") == ops - 2 == int(fewer.split("begin_operator")[0].split()[-1])
    assert "\npack-heavy o1 slot1\n" in task and "\npack-heavy o1 slot1\n" not in fewer
    assert "\npick o2\n" not in fewer and fewer.endswith(task[task.rindex("end_operator") + 12:])
    assert fd_wrapper.without_operators(task, ()) == task


def test_a_light_item_refused_on_an_item_is_refused_on_the_stack_that_item_tops():
    from lesample.core.scenegraph import SceneGraph
    from lesample.domains.grocery import sas

    graph = SceneGraph({"h": "box", "l": "h", "m": "table", "k": "box"}, {"h": 2, "k": 3}, 4)
    names = sas.operator_names(graph, ["(pack-light m l)", "(pack-light m h)", "(pack-heavy h slot1)"])
    assert names == {"pack-light m @2", "pack-heavy h slot1"}  # h tops no stack: l is on it


def test_a_method_going_in_circles_ends_the_episode(catalogue):
    """Every action succeeds, but the method only picks a box and puts it down again (as
    DESPOT once did 240 times, until the timeout): the episode stops when the belief has
    come back to the same state MAX_RETURNS times."""
    from lesample.domains.grocery import Action
    from lesample.loop.episode import MAX_RETURNS, Episode, PerceptionSettings
    from lesample.methods.base import Decision
    from lesample.sim.symbolic import SymbolicWorld
    from lesample.sim.synthetic import SyntheticDetector

    class Dithering:
        name = "dithering"

        def decide(self, belief):
            held = [o for o, s in belief.graph.support.items() if s == "hand"]
            if held:
                return Decision(None, [Action("put-down", (held[0],))])
            clear = sorted(o for o in belief.ids() if belief.graph.is_clear(o))
            return Decision(None, [Action("pick", (clear[0],))])

        def update(self, belief, action, observation):
            pass

    method = Dithering()
    episode = Episode(SymbolicWorld(load_scene("s1")), SyntheticDetector(catalogue), method,
                      catalogue, PerceptionSettings(0.1, "smooth", 0, 4))
    result = episode.run(lambda: 0)
    assert result.stop_reason.startswith(
        f"stuck: the actions brought the belief back to the same state {MAX_RETURNS} times")
    assert not result.success and not result.timed_out and result.failed_actions == 0
    # the first put-down uncovers another box, which is then picked and put down again:
    # the belief holding it returns once per pick, MAX_RETURNS picks of it and no more
    actions = [t["action"] for t in result.trace]
    assert actions[-1].startswith("(pick") and actions.count(actions[-1]) == MAX_RETURNS
    assert result.actions == len(actions) <= 2 * MAX_RETURNS + 1
