"""``lesample evaluate-detector``: the detector scored on labelled images."""

from __future__ import annotations

import json

import click

from lesample.cli.common import EXIT_CODES_EPILOG, OutputFolder


@click.command("evaluate-detector", epilog=EXIT_CODES_EPILOG)
@click.option("--data", default=None,
              help="A labelled data set: a Pascal VOC folder (Annotations/*.xml) or a COCO "
                   "JSON file or folder. Default: held-out renders of random clutter.")
@click.option("--classes", "class_map", default=None,
              help="Class map, YAML/JSON 'data set label: catalogue class' (null ignores a "
                   "label).")
@click.option("--camera", "camera_file", default=None,
              help="Camera file (YAML/JSON) of the data set's images (default: the head camera).")
@click.option("--scenes", type=click.IntRange(1), default=100, show_default=True,
              help="Held-out renders to score (without --data).")
@click.option("--items", type=click.IntRange(1, 24), default=None,
              help="Items per render (without --data; default: 3 to 12, as in training).")
@click.option("--rgb-only", is_flag=True, help="Score renders from RGB alone (no depth).")
@click.option("--weights", default=None, help="Detector weights (default: the shipped ones).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the test renders.")
@click.option("-o", "--output", type=OutputFolder("results.json"), default=None,
              help="Folder for results.json, reliability.png and confusion.png.")
def evaluate_detector(data: str | None, class_map: str | None, camera_file: str | None,
                      scenes: int, items: int | None, rgb_only: bool, weights: str | None,
                      seed: int, output: str | None) -> None:
    """Score the detector: instances found (precision, recall, F1 at IoU 0.5), per-class
    precision and recall, the confusion of the matched, calibration (ECE of the top-1
    confidence, 15 bins) with a reliability plot, supports (renders), and ms per image.

    Example:  lesample evaluate-detector --data my_voc --classes map.yaml -o eval/
              lesample evaluate-detector --scenes 50 --rgb-only
    """
    from pathlib import Path

    from lesample.detector import evaluate, metrics
    from lesample.detector.model import ImageDetector
    from lesample.fileio import write_files

    detector = ImageDetector(weights=weights)
    if data is not None:
        from lesample.detector.datasets import load_data

        labelled = load_data(data, detector.catalogue.names, class_map)
        summary = evaluate.evaluate_dataset(detector, labelled, camera_file=camera_file)
        summary["data"] = data
    else:
        from lesample.detector.scenes import ITEMS, scenes as renders

        counts = (items, items + 1) if items else ITEMS
        summary = evaluate.evaluate_renders(detector, renders("test", scenes, seed, items=counts),
                                            use_depth=not rgb_only)
        summary.update(data="renders (test stream)", seed=seed, items=list(counts),
                       mode="rgb" if rgb_only else "rgb-d")
    summary["weights"] = weights or "shipped"
    click.echo(table(summary))
    if output:
        folder = Path(output)
        write_files({folder / "results.json": json.dumps(summary, indent=2) + "\n",
                     folder / "reliability.png": metrics.draw_reliability(summary),
                     folder / "confusion.png": metrics.draw_confusion(summary)})
        click.echo(f"wrote {folder / 'results.json'}, reliability.png, confusion.png", err=True)


def table(s: dict) -> str:
    lines = [f"images {s['images']}: {s['true_instances']} true instances, "
             f"{s['found_instances']} found, {s['matched']} matched at IoU 0.5",
             f"detection precision {s['detection_precision']}, recall {s['detection_recall']}, "
             f"F1 {s['detection_f1']}",
             f"top-1 accuracy of the matched {s['top1_accuracy']}, ECE {s['ece_top1']}"]
    if s.get("supports_checked"):
        lines.append(f"supports right {s['supports_right']} ({s['supports_checked']} checked); "
                     f"{s['supports_right_when_support_found']} of those whose support was "
                     f"found ({s['supports_with_support_unfound']} whose support was not)")
    if "ms_per_image_median" in s:
        lines.append(f"ms per image: median {s['ms_per_image_median']}, "
                     f"p90 {s['ms_per_image_p90']}")
    lines.append(f"{'class':<18}{'true':>6}{'found':>7}{'precision':>11}{'recall':>8}")
    for name, c in s["per_class"].items():
        lines.append(f"{name:<18}{c['true']:>6}{c['found']:>7}{_f(c['precision']):>11}"
                     f"{_f(c['recall']):>8}")
    if s.get("recall_by_visible_pixels"):
        lines.append("recall by visible pixels: " + ", ".join(
            f"{b['pixels_from']}-{b['pixels_below'] or ''}: {_f(b['recall'])} of {b['true']}"
            for b in s["recall_by_visible_pixels"]))
    if s.get("recall_by_stacking"):
        lines.append("recall by stacking: " + ", ".join(
            f"{key.replace('_', ' ')} {_f(b['recall'])} of {b['true']}"
            for key, b in s["recall_by_stacking"].items()))
    apart = s.get("detection_lower_items_apart")
    if apart:
        lines.append(f"without the items under another (ignored, as are finds matched to them): "
                     f"precision {_f(apart['precision'])}, recall {_f(apart['recall'])}, "
                     f"F1 {_f(apart['f1'])} of {apart['true']}")
    return "\n".join(lines)


def _f(v) -> str:
    return "-" if v is None else f"{v:.3f}"
