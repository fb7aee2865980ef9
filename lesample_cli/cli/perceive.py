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
@click.option("--depth", default=None,
              help="Depth for IMAGE: a 16-bit PNG or a .npy array of the image's size, along "
                   "the optical axis (0 = no reading). Without it (and without a sidecar) "
                   "IMAGE is perceived from RGB alone.")
@click.option("--depth-units", type=click.Choice(["mm", "m"]), default=None,
              help="Units of --depth [default: mm for PNG, m for .npy].")
@click.option("--camera", "camera_file", default=None,
              help="Camera file (YAML/JSON): fx, fy, cx, cy or K; optionally T_world_cam or "
                   "eye and target. Default: the robot's head camera.")
@click.option("--intrinsics", default=None, metavar="FX,FY,CX,CY",
              help="Pinhole intrinsics in pixels (override --camera's).")
@click.option("--box-slots", type=click.IntRange(1, 64), default=None,
              help="The tote's floor slots of the task [default: the sidecar's, else 4].")
@entropy_option()
@noise_option
@wrong_top_option
@seed_option
@output_option()
def perceive(image: str | None, scene_path: str | None, weights: str | None,
             keep_path: str | None, depth: str | None, depth_units: str | None,
             camera_file: str | None, intrinsics: str | None, box_slots: int | None,
             entropy: float, noise: str, wrong_top: float | None, seed: int,
             output: str) -> None:
    """Perceive a scene and write the belief over scene graphs as JSON.

    With IMAGE (a camera's PNG) the trained detector finds the objects itself (RGB-D with
    --depth, RGB alone without), classifies each from its pixels and infers what rests on
    what; hidden objects are not in the belief. A PNG written by ``lesample capture`` brings
    depth and camera in its .npz sidecar (its masks only name the items found).

    The synthetic detector gives each object its true class with high confidence (it is a
    sensor model, so it may read the scene); entropy is then added until the belief's H
    (Eq. 1) equals --entropy.

    \b
    Examples:
      lesample perceive --scene s1 --entropy 0.4 --seed 3 -o belief.json
      lesample perceive s1.png --entropy 0.4 --seed 3 -o belief.json
      lesample perceive photo.png --depth photo_depth.png --camera cam.yaml -H 0.4
      lesample perceive --scene next.yaml --keep belief.json --entropy 0.4 -o belief.json
    """
    if (image is None) == (scene_path is None):
        raise click.UsageError("give either IMAGE or --scene, not both or neither")
    image_only = {"--weights": weights, "--depth": depth, "--depth-units": depth_units,
                  "--camera": camera_file, "--intrinsics": intrinsics, "--box-slots": box_slots}
    if image is None and any(v is not None for v in image_only.values()):
        given = [k for k, v in image_only.items() if v is not None]
        raise click.UsageError(f"{', '.join(given)} appl{'ies' if len(given) == 1 else 'y'} "
                               "to IMAGE only")
    catalogue = default_catalogue()
    prior = load_belief(keep_path, catalogue) if keep_path else None
    if image is not None:
        from lesample.detector.pipeline import belief_from_image

        belief = belief_from_image(image, entropy, noise, seed, weights, wrong_top=wrong_top,
                                   depth=depth, depth_units=depth_units, camera_file=camera_file,
                                   intrinsics=intrinsics, box_slots=box_slots)
    else:
        from lesample.sim.synthetic import SyntheticDetector

        scene = load_scene(scene_path, catalogue)
        detections = SyntheticDetector(catalogue).detect(scene)
        belief = belief_from_detections(detections, catalogue, scene.box_slots, entropy, noise,
                                        seed, {"perception": "synthetic", "scene": scene.name},
                                        wrong_top)
    write_text(output, dump_belief(keep_learned(prior, belief) if prior else belief))
