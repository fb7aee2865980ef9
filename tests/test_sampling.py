import math

import numpy as np

from lesample.core.belief import Belief, ObjectBelief
from lesample.core.sampling import argmax, probability, ranked, sample
from lesample.core.scenegraph import SceneGraph

CLASSES = ("a", "b", "c")


def belief(*rows):
    objects = tuple(ObjectBelief(f"o{k}", row) for k, row in enumerate(rows))
    return Belief(CLASSES, objects, SceneGraph({o.id: "table" for o in objects}))


def test_sampling_frequencies_match_the_weights():
    weights = (0.7, 0.2, 0.1)
    b = belief(weights, (0.0, 0.0, 1.0))
    rng = np.random.default_rng(1234)
    draws = [sample(b, rng) for _ in range(20000)]
    counts = np.array([sum(d["o0"] == c for d in draws) for c in CLASSES])
    expected = 20000 * np.array(weights)
    chi2 = float(((counts - expected) ** 2 / expected).sum())
    assert chi2 < 13.8  # chi-square, 2 degrees of freedom, p = 0.001
    assert all(d["o1"] == "c" for d in draws)  # zero-weight classes are never drawn


def test_sampling_is_reproducible_by_seed():
    b = belief((0.4, 0.3, 0.3), (0.3, 0.3, 0.4))
    first = [sample(b, np.random.default_rng(5)) for _ in range(3)]
    assert first == [sample(b, np.random.default_rng(5)) for _ in range(3)]


def test_argmax_takes_the_most_probable_class_of_each_object():
    assert argmax(belief((0.2, 0.5, 0.3), (0.6, 0.3, 0.1))) == {"o0": "b", "o1": "a"}


def test_ranked_enumerates_joint_hypotheses_by_decreasing_probability():
    b = belief((0.5, 0.3, 0.2), (0.6, 0.4, 0.0))
    hypotheses = list(ranked(b))
    probs = [probability(b, h) for h in hypotheses]
    assert hypotheses[0] == argmax(b)
    assert len(hypotheses) == 6  # 3 x 2 classes with non-zero weight
    assert all(p >= q - 1e-12 for p, q in zip(probs, probs[1:]))
    assert math.isclose(sum(probs), 1.0)


def test_most_probable_feasible_respects_the_box_slots():
    from itertools import product

    from lesample.domains.grocery import hypothesis_feasible, most_probable_feasible

    classes = ("h1", "h2", "l1")
    heavy = {"h1", "h2"}
    rows = [(0.5, 0.3, 0.2), (0.6, 0.1, 0.3), (0.2, 0.45, 0.35), (0.1, 0.3, 0.6)]
    b = Belief(classes, tuple(ObjectBelief(f"o{k}", r) for k, r in enumerate(rows)),
               SceneGraph({f"o{k}": "table" for k in range(4)}, {}, 2))
    probs = {o.id: dict(zip(classes, o.probs)) for o in b.objects}
    best = most_probable_feasible(b.graph, probs, heavy)
    feasible = [dict(zip(b.ids(), combo)) for combo in product(classes, repeat=4)
                if hypothesis_feasible(b.graph, dict(zip(b.ids(), combo)), heavy)]
    brute = max(feasible, key=lambda h: probability(b, h))
    assert best == brute
    assert sum(c in heavy for c in best.values()) <= 2
