"""Learning how far a detector's confidences can be trusted, from what the robot saw in its hand.

Every pick is a free label: the object's belief when it was first perceived, and the class
then observed. The model has two parameters, fitted by maximum likelihood on a grid:

    p'(c) = (1 - s) * p_T(c) + s * p_T(swap(c)),    p_T(c) = p(c)^(1/T) / sum_k p(k)^(1/T)

a temperature T (T > 1: the detector is over-confident, its confidences are flattened; T < 1:
under-confident) and a swap share s (how often the detector's top two classes trade places,
as in the paper's authors' noise). ``swap`` exchanges an object's two most probable classes.

The log-likelihood of every grid point is a sum over observations, so the sums are sufficient
statistics: a Calibration keeps only them (a few hundred numbers, whatever the number of
observations), adds observations online, and is saved to and loaded from a small JSON file
(``--calibration FILE``). A weak prior (``PRIOR_T``, ``PRIOR_S``) keeps the fit at the
detector's own word until the data say otherwise. Only observations go in:
never a simulator's truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from lesample.errors import FormatError
from lesample.fileio import check_header, dump_json, load_json, write_text

FORMAT, VERSION = "lesample-calibration", 1
TEMPERATURES = tuple(float(t) for t in np.round(np.exp(np.linspace(np.log(0.25), np.log(16), 25)), 4))
SWAPS = tuple(round(0.05 * k, 2) for k in range(11))  # 0 ... 0.5
# The prior, in nats: PRIOR_T per unit of |log2 T| and PRIOR_S per unit of swap share hold the
# fit at the detector's word (T = 1, s = 0) until about ten labels say otherwise (one label
# of a class the detector ranked second is worth up to ~5 nats at s = 0.1).
PRIOR_T, PRIOR_S = 2.5, 25.0
FLOOR = 1e-9  # a probability never quite 0 in the likelihood


def transform(probs: np.ndarray, temperature: float, swap: float) -> np.ndarray:
    """The calibrated distributions of ``probs`` (objects x classes) for one (T, s)."""
    probs = np.atleast_2d(np.asarray(probs, dtype=float))
    logs = np.log(np.clip(probs, FLOOR, None)) / temperature
    tempered = np.exp(logs - logs.max(axis=1, keepdims=True))
    tempered /= tempered.sum(axis=1, keepdims=True)
    if swap == 0 or probs.shape[1] < 2:
        return tempered
    order = np.argsort(-probs, axis=1, kind="stable")
    swapped = tempered.copy()
    rows = np.arange(len(probs))
    first, second = order[:, 0], order[:, 1]
    swapped[rows, first], swapped[rows, second] = tempered[rows, second], tempered[rows, first]
    return (1 - swap) * tempered + swap * swapped


@dataclass
class Calibration:
    loglik: np.ndarray = field(default_factory=lambda: np.zeros((len(TEMPERATURES), len(SWAPS))))
    observations: int = 0

    def observe(self, probs: Sequence[float], observed: int) -> None:
        """One label: ``probs`` as perceived, and the index of the class seen in the hand."""
        probs = np.asarray(probs, dtype=float)
        logs = np.log(np.clip(probs, FLOOR, None))[None, :] / np.array(TEMPERATURES)[:, None]
        tempered = np.exp(logs - logs.max(axis=1, keepdims=True))
        tempered /= tempered.sum(axis=1, keepdims=True)  # temperatures x classes
        first, second = np.argsort(-probs, kind="stable")[:2]
        partner = {first: second, second: first}.get(observed, observed)
        swaps = np.array(SWAPS)[None, :]
        likelihood = (1 - swaps) * tempered[:, [observed]] + swaps * tempered[:, [partner]]
        self.loglik += np.log(np.clip(likelihood, FLOOR, None))
        self.observations += 1

    def fit(self) -> tuple[float, float]:
        """The (temperature, swap share) of highest posterior under the prior."""
        prior = -(PRIOR_T * np.abs(np.log2(np.array(TEMPERATURES)))[:, None]
                  + PRIOR_S * np.array(SWAPS)[None, :])
        i, j = np.unravel_index(int(np.argmax(self.loglik + prior)), self.loglik.shape)
        return TEMPERATURES[i], SWAPS[j]

    def apply(self, probs: np.ndarray) -> np.ndarray:
        temperature, swap = self.fit()
        return transform(probs, temperature, swap)

    def merged(self, other: "Calibration") -> "Calibration":
        return Calibration(self.loglik + other.loglik, self.observations + other.observations)

    def to_dict(self) -> dict[str, Any]:
        temperature, swap = self.fit()
        return {"format": FORMAT, "version": VERSION, "temperature": temperature, "swap": swap,
                "observations": self.observations, "temperatures": list(TEMPERATURES),
                "swaps": list(SWAPS), "loglik": np.round(self.loglik, 6).tolist()}


def load_calibration(path: str) -> Calibration:
    data = load_json(path)
    check_header(data, FORMAT, VERSION, path, "calibration file")
    if data.get("temperatures") != list(TEMPERATURES) or data.get("swaps") != list(SWAPS):
        raise FormatError("calibration grid differs from this lesample's", source=path)
    try:
        loglik = np.array(data["loglik"], dtype=float)
        observations = int(data["observations"])
    except (KeyError, TypeError, ValueError):
        raise FormatError("loglik and observations must be numbers", source=path) from None
    if loglik.shape != (len(TEMPERATURES), len(SWAPS)) or not np.all(np.isfinite(loglik)):
        raise FormatError("loglik is not a finite temperatures x swaps table", source=path)
    return Calibration(loglik, observations)


def save_calibration(path: str, calibration: Calibration) -> None:
    write_text(path, dump_json(calibration.to_dict()))
