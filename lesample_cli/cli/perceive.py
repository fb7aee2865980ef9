"""``lesample perceive``: a scene to a belief JSON."""

from __future__ import annotations

import click

from lesample_cli.belief import dump_belief
from lesample_cli.catalogue import default_catalogue
from lesample_cli.cli.common import (EXIT_CODES_EPILOG, entropy_option, noise_option,
                                     output_option, seed_option)
from lesample_cli.fileio import write_text
from lesample_cli.perception import belief_from_detections
from lesample_cli.scene import load_scene


@click.command(epilog=EXIT_CODES_EPILOG)
@click.option("--scene", "scene_path", required=True,
              help="Scene YAML, or a shipped scene's name (s1 ... s5).")
@entropy_option()
@noise_option
@seed_option
@output_option()
def perceive(scene_path: str, entropy: float, noise: str, seed: int, output: str) -> None:
    """Perceive a scene and write the belief over scene graphs as JSON.

    The synthetic detector gives each object its true class with high confidence (it is a
    sensor model, so it may read the scene); entropy is then added until the belief's H
    (Eq. 1) equals --entropy.

    Example:  lesample perceive --scene s1 --entropy 0.4 --seed 3 -o belief.json
    """
    from sim.synthetic import SyntheticDetector

    catalogue = default_catalogue()
    scene = load_scene(scene_path, catalogue)
    detections = SyntheticDetector(catalogue).detect(scene)
    belief = belief_from_detections(detections, catalogue, scene.box_slots, entropy, noise, seed,
                                    {"perception": "synthetic", "scene": scene.name})
    write_text(output, dump_belief(belief))
