"""Random grocery states for the planner tests: a generated scene walked a few random steps
(so items sit in the box, in stacks on its floor, or in the hand), and a random feasible
hypothesis over it (which may disagree with the walk's weights, as a replan's does)."""

from __future__ import annotations

import numpy as np

from lesample.core.generate import SceneSpec, generate
from lesample.core.scenegraph import SceneGraph
from lesample.domains.grocery import apply, hypothesis_feasible, violation
from lesample.domains.grocery.pomdp import PackingModel


def random_state(catalogue, seed: int, items: int = 8, slots: int = 4,
                 steps: int | None = None) -> tuple[SceneGraph, dict[str, str]]:
    rng = np.random.default_rng(seed)
    heavy = int(rng.integers(1, min(items, slots) + 1))
    scene = generate(SceneSpec(items, heavy, (1, slots), int(rng.integers(1, 5)), seed),
                     catalogue)
    graph, weights = scene.graph, {o: catalogue.is_heavy(c) for o, c in scene.classes.items()}
    model = PackingModel(catalogue.heavy_classes, preferred=False)
    state = model.state(graph, scene.classes)
    for _ in range(int(rng.integers(0, 2 * items)) if steps is None else steps):
        actions = [a for a in model.actions(state) if a.name != "done"
                   and violation(state.graph, a, weights) is None]
        if not actions:
            break
        state = model.state(apply(state.graph, actions[int(rng.integers(len(actions)))]),
                            scene.classes)
    return state.graph, random_hypothesis(catalogue, state.graph, rng)


def random_hypothesis(catalogue, graph: SceneGraph, rng) -> dict[str, str]:
    names = catalogue.names
    while True:
        hypothesis = {o: names[int(rng.integers(len(names)))] for o in graph.objects}
        if hypothesis_feasible(graph, hypothesis, catalogue.heavy_classes):
            return hypothesis
