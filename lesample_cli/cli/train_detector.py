"""``lesample train-detector``: render the training set and train the crop classifier."""

from __future__ import annotations

import click

from lesample.cli.common import OUTPUT, SEED, exit_codes


@click.command("train-detector", epilog=exit_codes(42))
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Seed of the renders, the initialisation and the batches.")
@click.option("-o", "--output", type=OUTPUT, default="weights.pt", show_default=True,
              help="Where to write the weights (the shipped ones: "
                   "lesample_cli/detector/weights.pt, installed as lesample/detector/weights.pt).")
@click.option("--scenes", type=click.IntRange(10), default=None,
              help="Training scenes to render (default: as the shipped weights).")
@click.option("--epochs", type=click.IntRange(1), default=None,
              help="Training epochs (default: as the shipped weights).")
@click.option("--workers", type=click.IntRange(1, 16), default=2, show_default=True,
              help="Rendering processes (the result does not depend on it).")
@click.option("--class-maps", is_flag=True,
              help="The segmenter also maps each pixel's class, and its regions are cut by "
                   "class: better from RGB alone, slower to train and to run (not the shipped "
                   "weights; docs/perception.md).")
@click.option("--no-item", "no_item", is_flag=True,
              help="The classifier also learns \"no item\", from what the trained segmenter "
                   "finds off the items in the renders, and such finds are not reported: "
                   "fewer false finds, a few more items missed, about 3 minutes more to train "
                   "(not the shipped weights; docs/perception.md).")
@click.option("--data", default=None,
              help="Train the classifier on your labelled images instead: a Pascal VOC folder "
                   "or a COCO JSON file or folder (starting from --base).")
@click.option("--classes", "class_map", default=None,
              help="With --data: class map, YAML/JSON 'label: catalogue class' (null ignores).")
@click.option("--camera", "camera_file", default=None,
              help="With --data: camera file of the images (default: the head camera).")
@click.option("--base", default=None,
              help="With --data: weights to start from, whose segmenter is kept (default: "
                   "the shipped ones).")
def train_detector(seed: int, output: str, scenes: int | None, epochs: int | None,
                   workers: int, class_maps: bool, no_item: bool, data: str | None,
                   class_map: str | None, camera_file: str | None, base: str | None) -> None:
    """Train the detector (instance segmenter and classifier) on pybullet renders of random
    grocery clutter, or its classifier on your own labelled images (--data).

    With the defaults this reproduces the shipped weights from --seed 0 on a CPU with native
    bfloat16 (about 17 minutes on two cores); on one without, the segmenter trains in float32,
    slower (19 to 27 minutes), and gives other weights (it says so first).

    \b
    Example:  lesample train-detector --seed 0 -o weights.pt
              lesample train-detector --data my_voc --classes map.yaml -o mine.pt
    """
    from dataclasses import replace

    if (class_maps or no_item) and data is not None:
        raise click.UsageError("--class-maps and --no-item train the renders' detector, "
                               "--data only the classifier of --base")
    if data is not None:
        from lesample.detector.datasets import load_data
        from lesample.detector.finetune import finetune
        from lesample.detector.model import ImageDetector

        detector = ImageDetector(weights=base)
        items = load_data(data, detector.catalogue.names, class_map)
        classifier = finetune(detector, items, seed=seed, epochs=epochs or 10,
                              log=lambda line: click.echo(line, err=True), camera_file=camera_file)
        classifier.save_checked(output)
        click.echo(f"wrote {output}", err=True)
        return
    if class_map or camera_file or base:
        raise click.UsageError("--classes, --camera and --base go with --data")

    from lesample.detector.net import load_classifier
    from lesample.detector.train import TrainConfig, precision_note, train

    cfg = TrainConfig(seed=seed, workers=workers, seg_class_maps=class_maps, not_an_item=no_item)
    if scenes is not None:
        cfg = replace(cfg, train_scenes=scenes, val_scenes=max(10, scenes // 10))
    if epochs is not None:
        cfg = replace(cfg, epochs=epochs)
    note = precision_note(load_classifier().meta)
    if note:
        click.echo(f"note: {note}", err=True)
    classifier = train(cfg, log=lambda line: click.echo(line, err=True))
    classifier.save_checked(output)
    click.echo(f"wrote {output}", err=True)
