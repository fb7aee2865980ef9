"""WEIGHTWISE: belief-aware packing that makes mistakes rare and cheap.

A plan depends on each item's weight (heavy or light), not its class, so this method works on
the weight marginals P(heavy) = sum of B_i(c) over the heavy classes, after calibrating the
detector's confidences on what the robot has seen in its hand (``core/calibration.py``):

1. **Weight, not class.** It plans for the most probable weight assignment whose goal is
   reachable (each object given its most probable class within that weight, for the PDDL),
   and claims only weights: a pick whose class differs from the plan's but whose weight is the
   planned one is no mistake (``Decision.by_weight``).
2. **Observe before committing.** An item whose planned weight is not near certain (calibrated
   P < ``certainty``) is claimed nothing, and is packed only once its class is seen in the
   hand (rule 5: the plan goes on if the weight is the planned one, else the method decides
   again with it seen). So an uncertain item is never packed on a guess. Whatever it
   turns out to be it can go straight into the box (a valid scene has a floor slot for every
   heavy item, and once anything is packed a light one has a top to rest on), except before
   anything is packed: then
3. **the first item packed is the most probably heavy clear one**: packed at once when it is
   certain, else picked and looked at first, so nothing waits on the table for a base that a
   wrong guess would have needed.
4. **Learn the detector's calibration.** Every pick adds (the first-seen belief, the class
   seen) to a Calibration; the fit (temperature, swap share) recalibrates the belief before
   each decision. ``calibration`` (a file from ``lesample loop --calibration``) starts it from
   earlier episodes.

5. **Plan once for a look that confirms.** The plan assumes each uncertain item's more
   probable weight (``Decision.provisional``, claimed nothing); after its pick the plan goes
   on when the weight seen is that one, and the method decides again only when it is not.
   The actions are those of deciding again after every look (the next plan would be made for
   the same weights); only the plan calls are fewer.

Options: ``certainty`` (0.95; 0 claims every weight and never looks first), ``calibration`` (a
file to start from, or none), ``learn`` (true), ``save`` (a file the fit is written to after every
label, or none), ``first`` (true: rule 3), ``go_on`` (true: rule 5; false decides again after
every look). bench/ablation.py measures each part. It sees only the belief and the observations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lesample.core.belief import Belief
from lesample.core.calibration import Calibration, load_calibration, save_calibration
from lesample.core.scenegraph import HAND, TABLE
from lesample.domains.grocery import Action, apply, most_probable_feasible, slot_name
from lesample.errors import NoPlanError, UnsolvableError
from lesample.loop.world import Observation
from lesample.methods.base import Decision, MethodContext

DEFAULTS: dict[str, Any] = {"certainty": 0.95, "calibration": None, "learn": True, "save": None,
                            "first": True, "go_on": True}


class WeightWise:
    name = "weightwise"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx
        self.options = {**DEFAULTS, **ctx.options}
        path = self.options["calibration"]
        self.calibration = load_calibration(path) if path else Calibration()
        self._first_seen: dict[str, tuple[float, ...]] = {}

    def decide(self, belief: Belief) -> Decision:
        for obj in belief.objects:
            if not obj.observed:
                self._first_seen.setdefault(obj.id, obj.probs)
        p_heavy = self._heavy_marginals(belief)
        weights = self._weights(belief, p_heavy)
        certain = {o for o, w in weights.items()
                   if max(p_heavy[o], 1 - p_heavy[o]) >= float(self.options["certainty"])}
        hypothesis = self._classes(belief, weights)
        graph = belief.graph
        if self.options["first"] and graph.held is None and \
                not any(graph.is_packed(o) for o in graph.objects):
            return self._first(belief, p_heavy, certain, hypothesis)
        try:
            actions = self.ctx.planner.solve(belief.graph, hypothesis)
        except UnsolvableError:
            raise NoPlanError("the most probable reachable weight assignment is unsolvable")
        claimed, guessed = _split(hypothesis, certain)
        if self.options["go_on"]:  # past a look whose weight is the planned one
            return Decision(claimed, actions, None, by_weight=True, provisional=guessed)
        commit = next((k + 1 for k, a in enumerate(actions)
                       if a.is_pick and a.obj not in certain), None)
        return Decision(claimed, actions, commit, by_weight=True)

    def _first(self, belief: Belief, p_heavy: dict[str, float], certain: set[str],
               hypothesis: dict[str, str]) -> Decision:
        """Nothing packed yet: take the clear item most probably heavy. If it is certain, pack
        it at once; if not, pick it and decide again with its class seen."""
        graph = belief.graph
        clear = [o for o in graph.objects if graph.is_clear(o) and graph.support[o] != HAND]
        obj = max(clear, key=lambda o: (p_heavy[o], o))
        below = graph.support[obj]
        pick = Action("pick", (obj,)) if below == TABLE else Action("unstack", (obj, below))
        place = Action("pack-heavy", (obj, slot_name(graph.free_slots()[0]))) \
            if p_heavy[obj] >= 0.5 and graph.free_slots() else None
        if obj in certain and place is not None:
            return self._then_plan(graph, [pick, place], hypothesis, certain,
                                   {obj: hypothesis[obj]}, {})
        if self.options["go_on"] and place is not None:
            return self._then_plan(graph, [pick, place], hypothesis, certain - {obj}, {},
                                   {obj: hypothesis[obj]})
        return Decision({}, [pick], 1, by_weight=True)

    def _then_plan(self, graph, first: list[Action], hypothesis: dict[str, str],
                   certain: set[str], claimed: dict[str, str], provisional: dict[str, str]):
        """``first``, then (with go_on) the plan from where it leaves the scene, in one
        decision: one decision fewer than deciding again after the first item is packed."""
        if not self.options["go_on"]:
            return Decision(claimed, first, None, by_weight=True)
        after = graph
        for action in first:
            after = apply(after, action)
        try:
            rest = self.ctx.planner.solve(after, hypothesis)
        except UnsolvableError:
            return Decision(claimed, first, None, by_weight=True, provisional=provisional)
        sure, guessed = _split({o: c for o, c in hypothesis.items() if o not in claimed}, certain)
        return Decision({**claimed, **sure}, first + rest, None, by_weight=True,
                        provisional={**provisional, **guessed})

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """A pick's observed class is a label for the calibration."""
        if not (self.options["learn"] and action.is_pick and observation.picked_class):
            return
        probs = self._first_seen.pop(action.obj, None)
        if probs is not None and observation.picked_class in belief.classes:
            self.calibration.observe(probs, belief.classes.index(observation.picked_class))
            if self.options["save"]:
                save_calibration(self.options["save"], self.calibration)

    def _heavy_mask(self, belief: Belief) -> np.ndarray:
        return np.array([c in self.ctx.catalogue.heavy_classes for c in belief.classes])

    def _heavy_marginals(self, belief: Belief) -> dict[str, float]:
        """Calibrated P(heavy) of each object (observed ones are certain)."""
        matrix = belief.matrix
        observed = np.array([o.observed for o in belief.objects])
        calibrated = matrix.copy()
        if (~observed).any():
            calibrated[~observed] = self.calibration.apply(matrix[~observed])
        return dict(zip(belief.ids(), calibrated[:, self._heavy_mask(belief)].sum(axis=1).tolist()))

    def _weights(self, belief: Belief, p_heavy: dict[str, float]) -> dict[str, bool]:
        """The most probable weight assignment with a reachable goal (exact: feasibility
        depends on how many objects are heavy)."""
        two_class = {o: {"heavy": p, "light": 1.0 - p} for o, p in p_heavy.items()}
        best = most_probable_feasible(belief.graph, two_class, {"heavy"})
        if best is None:
            raise NoPlanError("no weight assignment of the belief has a reachable goal")
        return {o: c == "heavy" for o, c in best.items()}

    def _classes(self, belief: Belief, weights: dict[str, bool]) -> dict[str, str]:
        """Each object's most probable class within its weight (what the PDDL problem needs)."""
        heavy, out = self._heavy_mask(belief), {}
        for obj in belief.objects:
            mask = heavy if weights[obj.id] else ~heavy
            probs = np.where(mask, np.asarray(obj.probs) + 1e-12, -1.0)
            out[obj.id] = belief.classes[int(np.argmax(probs))]
        return out


def _split(hypothesis: dict[str, str], certain: set[str]) -> tuple[dict[str, str], dict[str, str]]:
    """The hypothesis's claims on the ``certain`` objects, and its guesses on the others."""
    return ({o: c for o, c in hypothesis.items() if o in certain},
            {o: c for o, c in hypothesis.items() if o not in certain})
