"""``lesample perceive``: a scene to a belief JSON."""

from __future__ import annotations

import click

from lesample.core.belief import dump_belief
from lesample.core.catalogue import default_catalogue
from lesample.cli.common import (EXIT_CODES_EPILOG, entropy_option, noise_option,
                                 output_option, seed_option, wrong_top_option)
from lesample.fileio import write_text
from lesample.loop.perception import belief_from_detections
from lesample.core.scene import load_scene


@click.command(epilog=EXIT_CODES_EPILOG)
@click.argument("image", required=False)
@click.option("--scene", "scene_path", default=None,
              help="Scene YAML, or a shipped scene's name (s1 ... s5): the synthetic detector.")
@click.option("--weights", default=None,
              help="Detector weights for IMAGE (default: the shipped ones).")
@entropy_option()
@noise_option
@wrong_top_option
@seed_option
@output_option()
def perceive(image: str | None, scene_path: str | None, weights: str | None, entropy: float,
             noise: str, wrong_top: float | None, seed: int, output: str) -> None:
    """Perceive a scene and write the belief over scene graphs as JSON.

    With IMAGE (a PNG written by ``lesample capture``, with its .npz sidecar next to it) the
    trained detector classifies each visible instance from its pixels and places it from
    depth; hidden objects are not in the belief.

    The synthetic detector gives each object its true class with high confidence (it is a
    sensor model, so it may read the scene); entropy is then added until the belief's H
    (Eq. 1) equals --entropy.

    Example:  lesample perceive --scene s1 --entropy 0.4 --seed 3 -o belief.json
              lesample perceive s1.png --entropy 0.4 --seed 3 -o belief.json
    """
    if (image is None) == (scene_path is None):
        raise click.UsageError("give either IMAGE or --scene, not both or neither")
    if weights is not None and image is None:
        raise click.UsageError("--weights applies to IMAGE only")
    if image is not None:
        from lesample.detector.pipeline import belief_from_image

        write_text(output, dump_belief(belief_from_image(image, entropy, noise, seed, weights,
                                                         wrong_top=wrong_top)))
        return
    from lesample.sim.synthetic import SyntheticDetector

    catalogue = default_catalogue()
    scene = load_scene(scene_path, catalogue)
    detections = SyntheticDetector(catalogue).detect(scene)
    belief = belief_from_detections(detections, catalogue, scene.box_slots, entropy, noise, seed,
                                    {"perception": "synthetic", "scene": scene.name}, wrong_top)
    write_text(output, dump_belief(belief))
