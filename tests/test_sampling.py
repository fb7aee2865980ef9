import math

import numpy as np
import pytest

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


def _brute_conditional(b, heavy, graph):
    """Every hypothesis's probability given that its goal is reachable, by enumeration."""
    from itertools import product

    from lesample.domains.grocery import hypothesis_feasible

    table = {}
    for combo in product(b.classes, repeat=len(b.objects)):
        hypothesis = dict(zip(b.ids(), combo))
        if hypothesis_feasible(graph, hypothesis, heavy):
            table[combo] = probability(b, hypothesis)
    total = sum(table.values())
    return {k: v / total for k, v in table.items() if v > 0}


@pytest.mark.parametrize("packed", [False, True])
def test_feasible_sampling_is_the_belief_conditioned_on_a_reachable_goal(packed):
    """The exact draw equals rejection sampling's distribution: chi-square against the
    enumerated conditional distribution (4 objects, 3 classes, 2 of them heavy, 1 or 2 slots)."""
    from lesample.domains.grocery import sample_feasible

    heavy = {"a", "b"}
    rows = [(0.5, 0.3, 0.2), (0.6, 0.1, 0.3), (0.2, 0.45, 0.35), (0.1, 0.3, 0.6)]
    support = {f"o{k}": "table" for k in range(4)}
    if packed:
        support["o3"] = "box"
    graph = SceneGraph(support, {"o3": 1} if packed else {}, 2 if packed else 1)
    b = Belief(CLASSES, tuple(ObjectBelief(f"o{k}", r) for k, r in enumerate(rows)), graph)
    expected = _brute_conditional(b, heavy, graph)
    rng = np.random.default_rng(7)
    n = 20000
    counts = {}
    for _ in range(n):
        draw = sample_feasible(graph, CLASSES, {o.id: o.probs for o in b.objects}, heavy, rng)
        key = tuple(draw[o] for o in b.ids())
        counts[key] = counts.get(key, 0) + 1
    assert set(counts) <= set(expected)
    chi2 = sum((counts.get(k, 0) - n * p) ** 2 / (n * p) for k, p in expected.items())
    dof = len(expected) - 1
    assert chi2 < dof + 4 * math.sqrt(2 * dof)  # about p = 0.001 for these dof


def test_feasible_sampling_needs_no_redraws_when_reachable_draws_are_rare():
    """50 objects, each heavy with probability 0.9, 9 slots: a plain draw is reachable about
    once in 10^30 draws; the exact one always is, and follows the belief within the bound."""
    from lesample.domains.grocery import hypothesis_feasible, sample_feasible

    heavy = {"a", "b"}
    ids = [f"o{k}" for k in range(50)]
    graph = SceneGraph({o: "table" for o in ids}, {}, 9)
    probs = {o: (0.45, 0.45, 0.1) for o in ids}
    rng = np.random.default_rng(3)
    draws = [sample_feasible(graph, CLASSES, probs, heavy, rng) for _ in range(200)]
    assert all(hypothesis_feasible(graph, d, heavy) for d in draws)
    counts = [sum(c in heavy for c in d.values()) for d in draws]
    assert max(counts) == 9 and np.mean(counts) > 8.5  # the mass sits at the bound
    assert {d["o0"] for d in draws} == {"a", "b", "c"}


def test_feasible_sampling_says_none_when_nothing_is_reachable():
    from lesample.domains.grocery import sample_feasible

    graph = SceneGraph({"o0": "table", "o1": "table"}, {}, 1)
    probs = {"o0": (1.0, 0.0, 0.0), "o1": (0.0, 1.0, 0.0)}  # both heavy, one slot
    assert sample_feasible(graph, CLASSES, probs, {"a", "b"}, np.random.default_rng(0)) is None


def test_the_conditional_draw_never_contradicts_a_certain_object(catalogue):
    """A certain heavy item whose probabilities sum to 1 - 1e-16, and the others' weights
    making room for it impossible: no draw at all, rather than a draw that makes it light."""
    from lesample.domains.grocery import sample_feasible

    graph = SceneGraph({"a": "hand", "b": "table", "c": "table"}, {}, 2)
    names = catalogue.names
    heavy = catalogue.heavy_classes
    almost = tuple(0.9999999999999999 if n == "sugar_box" else 0.0 for n in names)
    certain = {"a": almost, "b": tuple(1.0 if n == "cracker_box" else 0.0 for n in names),
               "c": tuple(1.0 if n == "mustard_bottle" else 0.0 for n in names)}
    assert sum(almost) < 1.0
    rng = np.random.default_rng(0)
    for _ in range(50):
        draw = sample_feasible(graph, names, certain, heavy, rng)
        assert draw is None or draw["a"] in heavy
