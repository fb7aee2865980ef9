"""How often each noise model ranks a wrong class first, at H = 0.1 ... 0.9.

Base confidences are the synthetic detector's (true class 0.97), over the 8 items of every
shipped scene and 200 seeds each; each model at its default wrong-top share, then the wrong-top
knob (--wrong-top) on ``smooth`` and ``confuse``. Run:  python bench/noise.py
"""

from __future__ import annotations

import numpy as np

from lesample.core.catalogue import default_catalogue
from lesample.core.entropy import NOISE_MODELS, inject
from lesample.core.scene import SHIPPED, load_scene
from lesample.sim.synthetic import SyntheticDetector

ENTROPIES = (0.1, 0.3, 0.5, 0.7, 0.9)
SEEDS = 200


def wrong_top_rate(noise: str, entropy: float, wrong_top: float | None = None) -> float:
    catalogue = default_catalogue()
    detector = SyntheticDetector(catalogue)
    wrong = total = 0
    for name in SHIPPED:
        scene = load_scene(name, catalogue)
        truth = np.array([catalogue.names.index(i.cls) for i in scene.items])
        base = np.array([d.confidences for d in detector.detect(scene)])
        for seed in range(SEEDS):
            wrong += int((inject(base, entropy, noise, seed, wrong_top).argmax(axis=1) != truth).sum())
            total += len(truth)
    return wrong / total


def main() -> None:
    print("| noise | " + " | ".join(f"H = {h}" for h in ENTROPIES) + " |")
    print("|---|" + "---|" * len(ENTROPIES))
    rows = [(noise, None) for noise in NOISE_MODELS]
    rows += [(noise, eps) for noise in ("smooth", "confuse") for eps in (0.1, 0.25, 0.5)]
    for noise, eps in rows:
        rates = [wrong_top_rate(noise, h, eps) for h in ENTROPIES]
        name = noise if eps is None else f"{noise}, --wrong-top {eps:g}"
        print(f"| {name} | " + " | ".join(f"{100 * r:.1f}%" for r in rates) + " |")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
