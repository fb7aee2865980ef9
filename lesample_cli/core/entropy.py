"""Perceptual entropy (Eq. 1 of the paper) and entropy injection.

Eq. 1:   H = -(1 / H_max) * sum_i sum_{c in C} p_i^c log2 p_i^c,   H_max = N log2 |C|

(H_max, Eq. 2, is the entropy of the uniform belief over N objects and |C| classes), so H is
0 for a one-hot belief and 1 for the uniform one.

The paper normalises the detector's confidences and "adds entropy" until the belief's H is the
task's value (Section VII), without saying how.  Three documented noise models do it here; each
solves for one global strength so that the belief's H equals the target (within ``TOL``):

* ``smooth``: mixes every distribution with the uniform one (or, to go below the base entropy,
  sharpens it as p^k / sum p^k). Rankings are kept: the top class never changes.
* ``confuse``: mixes every distribution first with a random distribution over the classes other
  than its top one (Dirichlet(1), drawn per object from the seed), then towards the uniform.
  Mass goes to randomly chosen wrong classes, so the top class is sometimes wrong, more often
  as H grows.
* ``calibrated``: the ``smooth`` distribution, whose top class is then swapped with a class drawn
  from that same distribution. If the base top class is the true one, the true class is
  distributed exactly as the belief says (a calibrated detector); entropy is unchanged by a swap.
* ``swap``: the noise of the paper's authors' own experiment (``shared/reference/AUTHORS.md``):
  per object, with probability ``wrong_top`` (default 0.5) the detector's top two confidences
  trade places, so a wrong class carries the top confidence; then ``smooth`` brings the belief
  to the target H without changing any ranking. The share of objects whose top class is
  wrong is then ``wrong_top`` at every H.

``wrong_top`` (eps in [0, 1]) is a knob for every model: before injection, each object's top two
confidences swap with probability eps (drawn from a stream of its own, so eps = 0 leaves every
other draw, and so the belief, exactly as without it). With ``smooth`` and ``swap`` the wrong-top
share is eps; the other models add their own.

None of them reads the true class: they see only the base confidences.
"""

from __future__ import annotations

import numpy as np

NOISE_MODELS = ("smooth", "confuse", "calibrated", "swap")
SWAP_DEFAULT = 0.5  # the authors' "half the time the top two classes swap"
TOL = 1e-4  # |H - target| after injection; the issue asks for 0.005


def object_entropies(probs: np.ndarray) -> np.ndarray:
    """Each object's Shannon entropy in bits, divided by log2 |C| (so in [0, 1])."""
    probs = np.atleast_2d(np.asarray(probs, dtype=float))
    logs = np.log2(np.where(probs > 0, probs, 1.0))
    return 0.0 - (probs * logs).sum(axis=1) / np.log2(probs.shape[1])  # 0.0 -: no "-0.00"


def belief_entropy(probs: np.ndarray) -> float:
    """Eq. 1: the normalised entropy of a belief given as an (N objects x |C| classes) array."""
    probs = np.atleast_2d(np.asarray(probs, dtype=float))
    if probs.shape[0] == 0:
        return 0.0
    return float(object_entropies(probs).mean())


def _solve(path, target: float, lo: float, hi: float, steps: int = 64) -> np.ndarray:
    """The point of ``path`` (strength -> belief) where H first reaches ``target``.

    H is continuous along every path used here, but not always monotone (``confuse`` can pass
    its maximum before the uniform end), so the first crossing is bracketed on a grid and then
    bisected.
    """
    grid = np.linspace(lo, hi, steps + 1)
    values = [belief_entropy(path(s)) - target for s in grid]
    for k in range(steps):
        if values[k] == 0:
            return path(grid[k])
        if values[k] < 0 <= values[k + 1]:
            a, b = grid[k], grid[k + 1]
            for _ in range(60):
                mid = (a + b) / 2
                if belief_entropy(path(mid)) < target:
                    a = mid
                else:
                    b = mid
            return path(b)
    return path(grid[int(np.argmin(np.abs(values)))])


def _sharpen(base: np.ndarray, target: float) -> np.ndarray:
    """Lower the entropy to ``target`` with p^k / sum p^k, k >= 1 (keeps the ranking)."""
    def path(log_k: float) -> np.ndarray:
        powered = np.power(base, np.exp(log_k))
        return powered / powered.sum(axis=1, keepdims=True)

    # H decreases with k, so solve on -H: search for the first k whose H is <= target.
    grid = np.linspace(0.0, 6.0, 65)
    for k in range(64):
        if belief_entropy(path(grid[k + 1])) <= target:
            a, b = grid[k], grid[k + 1]
            for _ in range(60):
                mid = (a + b) / 2
                a, b = (mid, b) if belief_entropy(path(mid)) > target else (a, mid)
            return path(b)
    top = np.zeros_like(base)
    top[np.arange(len(base)), base.argmax(axis=1)] = 1.0
    return top


def _smooth(base: np.ndarray, target: float) -> np.ndarray:
    if target < belief_entropy(base):
        return _sharpen(base, target)
    uniform = np.full_like(base, 1.0 / base.shape[1])
    return _solve(lambda s: (1 - s) * base + s * uniform, target, 0.0, 1.0)


def _confuse(base: np.ndarray, target: float, rng: np.random.Generator) -> np.ndarray:
    if target < belief_entropy(base):
        return _sharpen(base, target)
    n, c = base.shape
    wrong = rng.dirichlet(np.ones(c - 1), size=n)
    confusion = np.zeros_like(base)
    for i, top in enumerate(base.argmax(axis=1)):
        confusion[i, np.arange(c) != top] = wrong[i]
    # Objects differ in how confusable they are: object i ends up with a share m_i ~ U(0, 1)
    # of its mass on the wrong classes (reached at strength 1); then all flatten together
    # towards the uniform belief. So at a given H a few objects are badly confused, most not.
    share = rng.uniform(0.0, 1.0, size=(n, 1))
    uniform = np.full_like(base, 1.0 / c)

    def path(s: float) -> np.ndarray:
        confused = (1 - share * min(s, 1.0)) * base + share * min(s, 1.0) * confusion
        b = max(s - 1.0, 0.0)
        return (1 - b) * confused + b * uniform

    return _solve(path, target, 0.0, 2.0, steps=128)


def _calibrated(base: np.ndarray, target: float, rng: np.random.Generator) -> np.ndarray:
    probs = _smooth(base, target)
    for i, top in enumerate(base.argmax(axis=1)):
        drawn = rng.choice(probs.shape[1], p=probs[i] / probs[i].sum())
        probs[i, [top, drawn]] = probs[i, [drawn, top]]
    return probs


def swap_top_two(base: np.ndarray, share: float, seed: int) -> np.ndarray:
    """Each row's two largest entries trade places with probability ``share`` (its own seeded
    stream: the injection's draws are the same whatever the share)."""
    probs = np.array(base, dtype=float)
    if share <= 0 or probs.shape[1] < 2:
        return probs
    rng = np.random.default_rng([seed, 0x5A4B])
    flips = rng.random(len(probs)) < share
    for i in np.flatnonzero(flips):
        first, second = np.argsort(-probs[i], kind="stable")[:2]
        probs[i, [first, second]] = probs[i, [second, first]]
    return probs


def inject(base: np.ndarray, target: float, noise: str = "smooth", seed: int = 0,
           wrong_top: float | None = None) -> np.ndarray:
    """A belief whose Eq. 1 entropy is ``target``, made from base confidences (N x |C|);
    ``wrong_top`` is the chance that an object's top two classes swap first (default: 0.5
    for ``swap``, 0 for the others)."""
    if noise not in NOISE_MODELS:
        raise ValueError(f"unknown noise model {noise!r} (known: {', '.join(NOISE_MODELS)})")
    if not 0.0 <= target <= 1.0:
        raise ValueError(f"entropy must be in [0, 1], got {target}")
    share = (SWAP_DEFAULT if noise == "swap" else 0.0) if wrong_top is None else wrong_top
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"wrong_top must be in [0, 1], got {share}")
    base = np.asarray(base, dtype=float)
    base = swap_top_two(base / base.sum(axis=1, keepdims=True), share, seed)
    rng = np.random.default_rng(seed)
    if noise in ("smooth", "swap"):
        probs = _smooth(base, target)
    elif noise == "confuse":
        probs = _confuse(base, target, rng)
    else:
        probs = _calibrated(base, target, rng)
    probs = np.clip(probs, 0.0, None)
    return probs / probs.sum(axis=1, keepdims=True)
