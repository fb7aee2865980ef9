"""BPSTREAM*: the paper's adaptation of BeliefPDDLStream (Garrett et al., IROS 2020).

Each object's belief is a set of weighted particles (8 by default), drawn from its B_i(c) when
the object is first seen. After each observation a particle filter reweights them by the
observation's likelihood (exact here: 1 if the particle's class is the one seen in the hand,
else 0) and, when no particle survives, replaces them all by the observed class. Every
decision draws one particle per object by weight, plans for that scene graph with Fast
Downward, and commits to the plan's first action only: BPSTREAM* replans after every action,
mistake or not.
"""

from __future__ import annotations

import itertools

import numpy as np

from lesample.core.belief import Belief
from lesample.domains.grocery import Action, most_probable_feasible, sample_feasible
from lesample.domains.grocery.feasibility import MAX_RANKED
from lesample.methods.base import Decision, MethodContext, plan_first_solvable
from lesample.core.sampling import Hypothesis, ranked
from lesample.loop.world import Observation

DEFAULTS = {"particles": 8, "draws": 200}


class ObjectParticles:
    def __init__(self, classes: list[str], weights: np.ndarray):
        self.classes, self.weights = classes, weights

    @classmethod
    def drawn(cls, probs: np.ndarray, names: tuple[str, ...], n: int,
              rng: np.random.Generator) -> "ObjectParticles":
        picks = rng.choice(len(names), size=n, p=probs)
        return cls([names[int(k)] for k in picks], np.full(n, 1.0 / n))

    def observe(self, seen: str) -> None:
        """Bayes with an exact observation; all particles become ``seen`` if none agreed."""
        likelihood = np.array([1.0 if c == seen else 0.0 for c in self.classes])
        weights = self.weights * likelihood
        if weights.sum() == 0:
            self.classes, weights = [seen] * len(self.classes), np.ones(len(self.classes))
        self.weights = weights / weights.sum()

    def draw(self, rng: np.random.Generator) -> str:
        return self.classes[int(rng.choice(len(self.classes), p=self.weights))]

    def distribution(self, names: tuple[str, ...]) -> tuple[float, ...]:
        """The particles' weight on each of ``names``."""
        return tuple(float(self.weights[[c == n for c in self.classes]].sum()) for n in names)


class BPStream:
    name = "bpstream"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx
        self.options = {**DEFAULTS, **ctx.options}
        self.particles: dict[str, ObjectParticles] = {}

    def _sync(self, belief: Belief) -> None:
        """Objects that joined the belief get their particles; observed ones are filtered."""
        for obj in belief.objects:
            if obj.id not in self.particles:
                self.particles[obj.id] = ObjectParticles.drawn(
                    np.asarray(obj.probs), belief.classes, int(self.options["particles"]),
                    self.ctx.rng)
            if obj.observed:
                self.particles[obj.id].observe(belief.top(obj.id))

    def _draw(self, belief: Belief) -> Hypothesis | None:
        """One particle per object, by weight, conditioned on the goal being reachable (the
        redraw of an unreachable draw, done exactly: ``sample_feasible``)."""
        probs = {o: self.particles[o].distribution(belief.classes) for o in belief.ids()}
        return sample_feasible(belief.graph, belief.classes, probs,
                               self.ctx.catalogue.heavy_classes, self.ctx.rng)

    def decide(self, belief: Belief) -> Decision:
        """A scene graph drawn from the particles, planned for; only its first action counts.
        Draws the planner rejects are redrawn, then the belief's most probable solvable
        hypotheses are tried (as LESAMPLE does)."""
        self._sync(belief)
        draws = int(self.options["draws"])
        drawn = (self._draw(belief) for _ in range(draws))
        hypotheses = itertools.chain(itertools.takewhile(lambda d: d is not None, drawn),
                                     self._best_reachable(belief),
                                     itertools.islice(ranked(belief), MAX_RANKED))
        return plan_first_solvable(self.ctx, belief, hypotheses, commit=1)

    def _best_reachable(self, belief: Belief):
        """The belief's most probable hypothesis with a reachable goal (exact), for when the
        particles have none: with few particles per object a confidently wrong detector leaves
        only its top class, and more heavy items than slots; the ranked enumeration after it
        can spend its 1000 tries on classes of the same weights."""
        probs = {o.id: dict(zip(belief.classes, o.probs)) for o in belief.objects}
        best = most_probable_feasible(belief.graph, probs, self.ctx.catalogue.heavy_classes)
        return [] if best is None else [best]

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """The particle filter's update on the class seen in the hand."""
        if action.is_pick and observation.picked_class is not None:
            self.particles[action.obj].observe(observation.picked_class)
