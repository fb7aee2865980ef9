"""Accuracy, calibration and speed of the image detector, on renders it was never trained on.

Test scenes come from the ``test`` seed stream of ``lesample.detector.data`` (disjoint from
the training and validation streams). Reports top-1 accuracy, per-class recall, the expected
calibration error of the top-1 confidence (15 equal-width bins) and the class-wise ECE, the
confusion matrix as a PNG, and the time per scene of the detector on the shipped scenes.

    python bench/detector_accuracy.py --scenes 400 -o docs/perception
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

BINS = 15


def ece(confidence: np.ndarray, correct: np.ndarray, bins: int = BINS) -> float:
    """sum_b |B_b| / n * |acc(B_b) - conf(B_b)| over equal-width confidence bins."""
    edges = np.linspace(0.0, 1.0, bins + 1)
    total = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (confidence > lo) & (confidence <= hi)
        if inside.any():
            total += inside.mean() * abs(correct[inside].mean() - confidence[inside].mean())
    return float(total)


def classwise_ece(probs: np.ndarray, labels: np.ndarray) -> list[float]:
    return [ece(probs[:, c], labels == c) for c in range(probs.shape[1])]


def confusion(labels: np.ndarray, predicted: np.ndarray, n: int) -> np.ndarray:
    matrix = np.zeros((n, n), dtype=int)
    np.add.at(matrix, (labels, predicted), 1)
    return matrix


def draw_confusion(matrix: np.ndarray, names: tuple[str, ...], path: Path) -> None:
    """Rows: true class, columns: predicted; cell shade is the row-normalised share."""
    from PIL import Image, ImageDraw

    cell, left, top = 56, 150, 150
    n = len(names)
    img = Image.new("RGB", (left + n * cell + 10, top + n * cell + 10), "white")
    draw = ImageDraw.Draw(img)
    share = matrix / np.maximum(matrix.sum(axis=1, keepdims=True), 1)
    for i in range(n):
        draw.text((5, top + i * cell + cell // 2 - 5), names[i], fill="black")
        label = Image.new("RGB", (top - 10, 14), "white")
        ImageDraw.Draw(label).text((0, 0), names[i], fill="black")
        img.paste(label.rotate(90, expand=True), (left + i * cell + cell // 2 - 7, 5))
        for j in range(n):
            shade = int(255 * (1 - share[i, j]))
            box = (left + j * cell, top + i * cell, left + (j + 1) * cell - 1, top + (i + 1) * cell - 1)
            draw.rectangle(box, fill=(shade, shade, 255), outline="grey")
            draw.text((box[0] + 6, box[1] + cell // 2 - 5), str(matrix[i, j]),
                      fill="white" if share[i, j] > 0.5 else "black")
    draw.text((5, 5), "rows: true class", fill="black")
    draw.text((5, 20), "columns: predicted", fill="black")
    img.save(path)


def timing(weights: str | None, repeats: int) -> dict[str, float]:
    """Median milliseconds per scene on the shipped scenes: render, and detect on the frame."""
    from lesample.detector.model import ImageDetector, capture
    from lesample.core.scene import SHIPPED, load_scene
    from lesample.sim.static_world import camera_world

    detector = ImageDetector(weights=weights)
    render_ms, detect_ms = [], []
    for name in SHIPPED:
        scene = load_scene(name)
        world = camera_world(scene)
        for _ in range(repeats):
            tick = time.perf_counter()
            frame = capture(world)
            render_ms.append(1000 * (time.perf_counter() - tick))
            tick = time.perf_counter()
            detector.detect_frame(frame, scene.box_slots)
            detect_ms.append(1000 * (time.perf_counter() - tick))
        world.close()
    return {"render_ms_median": round(statistics.median(render_ms), 1),
            "detect_ms_median": round(statistics.median(detect_ms), 1),
            "detect_ms_p90": round(float(np.percentile(detect_ms, 90)), 1)}


def evaluate(args) -> dict:
    import torch

    from lesample.detector.data import render_split
    from lesample.detector.net import load_classifier

    torch.set_num_threads(args.threads)
    classifier = load_classifier(args.weights)
    test = render_split("test", args.scenes, args.seed)
    probs = classifier.probabilities(test.patches, test.features)
    predicted = probs.argmax(axis=1)
    correct = predicted == test.labels
    names = classifier.classes
    matrix = confusion(test.labels, predicted, len(names))
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    draw_confusion(matrix, names, out / "confusion.png")
    class_ece = classwise_ece(probs, test.labels)
    return {
        "weights": args.weights or "shipped", "test_scenes": args.scenes, "seed": args.seed,
        "crops": int(len(test.labels)), "top1_accuracy": round(float(correct.mean()), 4),
        "ece_top1": round(ece(probs.max(axis=1), correct), 4),
        "per_class": {c: {"n": int((test.labels == k).sum()),
                          "recall": round(float(correct[test.labels == k].mean()), 4),
                          "classwise_ece": round(class_ece[k], 4)} for k, c in enumerate(names)},
        "accuracy_by_visible_pixels": _by_pixels(test.pixels, correct),
        "confusion": matrix.tolist(), "timing": timing(args.weights, args.repeats),
        "torch_threads": args.threads, "train_meta": classifier.meta}


def _by_pixels(pixels: np.ndarray, correct: np.ndarray) -> dict[str, float]:
    edges = [0, 100, 300, 1000, 3000, 10 ** 9]
    out = {}
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (pixels >= lo) & (pixels < hi)
        if inside.any():
            out[f"{lo}-{hi if hi < 10 ** 9 else 'inf'} px (n={int(inside.sum())})"] = \
                round(float(correct[inside].mean()), 4)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default=None, help="weights file (default: shipped)")
    parser.add_argument("--scenes", type=int, default=400, help="test scenes to render")
    parser.add_argument("--seed", type=int, default=0, help="seed of the test stream")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats per scene")
    parser.add_argument("--threads", type=int, default=2, help="torch threads")
    parser.add_argument("-o", "--output", default="docs/perception",
                        help="folder for confusion.png and results.json")
    args = parser.parse_args()
    results = evaluate(args)
    Path(args.output, "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps({k: v for k, v in results.items() if k != "confusion"}, indent=2))


if __name__ == "__main__":
    main()
