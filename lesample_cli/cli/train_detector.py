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
def train_detector(seed: int, output: str, scenes: int | None, epochs: int | None,
                   workers: int) -> None:
    """Train the detector's classifier on pybullet renders of random grocery clutter.

    With the defaults this reproduces the shipped weights from --seed 0 (about 5 to 10
    minutes on two CPU cores).

    \b
    Example:  lesample train-detector --seed 0 -o weights.pt
    """
    from dataclasses import replace

    from lesample.detector.train import TrainConfig, train

    cfg = TrainConfig(seed=seed, workers=workers)
    if scenes is not None:
        cfg = replace(cfg, train_scenes=scenes, val_scenes=max(10, scenes // 10))
    if epochs is not None:
        cfg = replace(cfg, epochs=epochs)
    classifier = train(cfg, log=lambda line: click.echo(line, err=True))
    classifier.save_checked(output)
    click.echo(f"wrote {output}", err=True)
