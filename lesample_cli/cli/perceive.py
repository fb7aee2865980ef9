"""``lesample perceive``: a scene to a belief JSON."""

from __future__ import annotations

import click

from dataclasses import replace

from lesample.core.belief import Belief, dump_belief, load_belief
from lesample.core.catalogue import default_catalogue
from lesample.cli.common import (entropy_option, exit_codes, noise_option, output_option,
                                 seed_option, wrong_top_option)
from lesample.errors import FormatError
from lesample.fileio import write_text
from lesample.loop.perception import belief_from_detections
from lesample.core.scene import load_scene


def keep_learned(prior: Belief, perceived: Belief) -> Belief:
    """The perceived belief, with what ``prior`` knew of each object it already held (its
    class distribution, and whether its class was seen): a new look adds objects and
    structure, it does not forget an observation."""
    known = {o.id: o for o in prior.objects}
    if prior.classes != perceived.classes:
        raise FormatError("--keep: its classes are not the catalogue's")
    objects = tuple(replace(o, probs=known[o.id].probs, observed=known[o.id].observed)
                    if o.id in known else o for o in perceived.objects)
    return replace(perceived, objects=objects, provenance={**perceived.provenance,
                                                           "kept_from": prior.provenance})


@click.command(epilog=exit_codes(31, 42))
@click.argument("image", required=False)
@click.option("--scene", "scene_path", default=None,
              help="Scene YAML, or a shipped scene's name (s1 ... s5): the synthetic detector.")
@click.option("--weights", default=None,
              help="Detector weights for IMAGE (default: the shipped ones).")
@click.option("--keep", "keep_path", default=None, metavar="BELIEF",
              help="Keep what this earlier belief learned (the classes of the objects it "
                   "holds, seen ones included); perceive only the structure and new objects.")
@entropy_option()
@noise_option
@wrong_top_option
@seed_option
@output_option()
def perceive(image: str | None, scene_path: str | None, weights: str | None,
             keep_path: str | None, entropy: float, noise: str, wrong_top: float | None,
             seed: int, output: str) -> None:
    """Perceive a scene and write the belief over scene graphs as JSON.

    With IMAGE (a PNG written by ``lesample capture``, with its .npz sidecar next to it) the
    trained detector classifies each visible instance from its pixels and places it from
    depth; hidden objects are not in the belief.

    The synthetic detector gives each object its true class with high confidence (it is a
    sensor model, so it may read the scene); entropy is then added until the belief's H
    (Eq. 1) equals --entropy.

    \b
    Examples:
      lesample perceive --scene s1 --entropy 0.4 --seed 3 -o belief.json
      lesample perceive s1.png --entropy 0.4 --seed 3 -o belief.json
      lesample perceive --scene next.yaml --keep belief.json --entropy 0.4 -o belief.json
    """
    if (image is None) == (scene_path is None):
        raise click.UsageError("give either IMAGE or --scene, not both or neither")
    if weights is not None and image is None:
        raise click.UsageError("--weights applies to IMAGE only")
    catalogue = default_catalogue()
    prior = load_belief(keep_path, catalogue) if keep_path else None
    if image is not None:
        from lesample.detector.pipeline import belief_from_image

        belief = belief_from_image(image, entropy, noise, seed, weights, wrong_top=wrong_top)
    else:
        from lesample.sim.synthetic import SyntheticDetector

        scene = load_scene(scene_path, catalogue)
        detections = SyntheticDetector(catalogue).detect(scene)
        belief = belief_from_detections(detections, catalogue, scene.box_slots, entropy, noise,
                                        seed, {"perception": "synthetic", "scene": scene.name},
                                        wrong_top)
    write_text(output, dump_belief(keep_learned(prior, belief) if prior else belief))
