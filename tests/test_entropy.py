import numpy as np
import pytest

from lesample.core.entropy import NOISE_MODELS, belief_entropy, inject, object_entropies

BASE = np.full((8, 8), 0.03 / 7)
np.fill_diagonal(BASE, 0.97)


def test_eq1_one_hot_is_zero_and_uniform_is_one():
    assert belief_entropy(np.eye(8)) == 0.0
    assert belief_entropy(np.full((5, 8), 1 / 8)) == pytest.approx(1.0)


def test_eq1_is_the_normalised_sum_over_objects():
    probs = np.array([[0.5, 0.5, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    # -sum p log2 p = 1 bit for the first object, 0 for the second; H_max = 2 objects * 2 bits
    assert belief_entropy(probs) == pytest.approx(1 / 4)
    assert object_entropies(probs).tolist() == pytest.approx([0.5, 0.0])


@pytest.mark.parametrize("noise", NOISE_MODELS)
@pytest.mark.parametrize("target", [0.0, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0])
def test_injection_hits_the_target(noise, target):
    probs = inject(BASE, target, noise, seed=11)
    assert abs(belief_entropy(probs) - target) < 0.005
    assert np.all(probs >= 0)
    assert np.allclose(probs.sum(axis=1), 1.0)


@pytest.mark.parametrize("noise", NOISE_MODELS)
def test_injection_is_reproducible_by_seed(noise):
    assert np.array_equal(inject(BASE, 0.6, noise, seed=3), inject(BASE, 0.6, noise, seed=3))


@pytest.mark.parametrize("noise", ["confuse", "calibrated"])
def test_random_models_depend_on_the_seed(noise):
    assert not np.allclose(inject(BASE, 0.6, noise, seed=3), inject(BASE, 0.6, noise, seed=4))


def test_smooth_keeps_every_ranking():
    for target in (0.01, 0.4, 0.95):
        assert np.array_equal(inject(BASE, target, "smooth").argmax(axis=1), np.arange(8))


def test_confuse_ranks_a_wrong_class_first_more_often_as_h_grows():
    def wrong_rate(target):
        wrong = [(inject(BASE, target, "confuse", seed).argmax(axis=1) != np.arange(8)).mean()
                 for seed in range(40)]
        return float(np.mean(wrong))

    low, mid, high = wrong_rate(0.1), wrong_rate(0.5), wrong_rate(0.9)
    assert low == 0.0
    assert 0.0 < mid < high


def test_calibrated_top_class_is_right_as_often_as_its_confidence():
    right, confidence = [], []
    for seed in range(300):
        probs = inject(BASE, 0.5, "calibrated", seed)
        right += (probs.argmax(axis=1) == np.arange(8)).tolist()
        confidence += probs.max(axis=1).tolist()
    assert np.mean(right) == pytest.approx(np.mean(confidence), abs=0.03)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError):
        inject(BASE, 1.2)
    with pytest.raises(ValueError):
        inject(BASE, 0.5, "gaussian")


def _wrong_top_share(probs: np.ndarray, truth: np.ndarray) -> float:
    return float((probs.argmax(axis=1) != truth).mean())


def test_swap_at_one_ranks_a_wrong_class_first_for_every_object():
    truth = BASE.argmax(axis=1)
    for target in (0.1, 0.4, 0.9):
        probs = inject(BASE, target, "swap", seed=5, wrong_top=1.0)
        assert _wrong_top_share(probs, truth) == 1.0
        assert abs(belief_entropy(probs) - target) < 0.005


def test_wrong_top_zero_reproduces_smooth_and_confuse_exactly():
    for noise in ("smooth", "confuse", "calibrated"):
        assert np.array_equal(inject(BASE, 0.5, noise, seed=9, wrong_top=0.0),
                              inject(BASE, 0.5, noise, seed=9))
    assert np.array_equal(inject(BASE, 0.5, "swap", seed=9, wrong_top=0.0),
                          inject(BASE, 0.5, "smooth", seed=9))


def test_swap_share_is_the_wrong_top_rate_at_every_entropy():
    base = np.tile(BASE, (50, 1))  # 400 objects
    truth = base.argmax(axis=1)
    for eps in (0.1, 0.3, 0.5):
        for target in (0.2, 0.6):
            share = _wrong_top_share(inject(base, target, "swap", seed=2, wrong_top=eps), truth)
            assert abs(share - eps) < 0.07  # binomial, n = 400: about 3 standard deviations
