"""Whole rendered scenes: the frame, and the truth about it (classes, supports), for training
the segmenter and for evaluating the whole detector. The truth is the simulator's: it is used
only as a label, never as an input to perception.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Callable, Iterator

import numpy as np

from lesample.detector import camera, heights, segment, segnet
from lesample.detector.camera import Frame
from lesample.detector.data import ITEMS, ClutterStage, jittered_camera, random_light, scene_seed

BOX_SLOTS = 4  # the renders' task: a tote of four slots


@dataclass
class Rendered:
    frame: Frame  # with the simulator's instance masks: labels, for evaluation only
    classes: dict[str, str]  # instance name -> class
    support: dict[str, str]  # instance name -> "table", "box" or the instance below
    box_slots: int = BOX_SLOTS


def render_scene(stage: ClutterStage, split: str, index: int, seed: int,
                 items: tuple[int, int] = ITEMS,
                 pose: Callable[[np.random.Generator], camera.CameraPose] = jittered_camera
                 ) -> Rendered:
    """Scene ``index`` of ``split``, seen from ``pose(rng)`` (the jittered head camera)."""
    rng = np.random.default_rng(scene_seed(split, index, seed))
    bodies = stage.arrange(rng, items)
    frame = camera.render(stage.client, bodies, pose(rng), random_light(rng))
    cls_of = {body: cls for cls, body in stage.pool}
    return Rendered(frame, {n: cls_of[b] for n, b in bodies.items()},
                    {n: stage.support[n] for n in bodies})


def scenes(split: str, n_scenes: int, seed: int, start: int = 0,
           items: tuple[int, int] = ITEMS,
           pose: Callable[[np.random.Generator], camera.CameraPose] = jittered_camera
           ) -> Iterator[Rendered]:
    stage = ClutterStage()
    try:
        for index in range(start, start + n_scenes):
            yield render_scene(stage, split, index, seed, items, pose)
    finally:
        stage.close()


@dataclass
class SegSet:
    """The segmenter's training set: its inputs at full resolution and its targets."""

    rgb: np.ndarray  # (N, h, w, 3) uint8
    height: np.ndarray  # (N, h, w) float16, the network's height channel (decimetres)
    has_depth: np.ndarray  # (N,) bool: a table plane was found
    target: np.ndarray  # (N, 2, h/s, w/s) uint8: object, core depth, times 255 (s: scale)
    votes: np.ndarray  # (N, 2, h/s, w/s) float16: offsets to the centre, output pixels
    classes: np.ndarray  # (N, h/s, w/s) uint8: 1 + the class index of the item there, or 0
    # (N, h, w) uint8: the clean height's steps (``heights.steps_by_axis``) across the image
    # (bit 0) and down it (bit 1), found once per scene for the crops (``train_seg``)
    steps: np.ndarray

    @staticmethod
    def concat(parts: list["SegSet"]) -> "SegSet":
        return SegSet(*(np.concatenate([getattr(p, f.name) for p in parts])
                        for f in fields(SegSet)))


def seg_sample(frame: Frame, classes: list[int], scale: int = segnet.SCALE_OUT
               ) -> tuple[np.ndarray, ...]:
    """One scene's inputs and targets; ``classes[k - 1]`` is the class index of the
    frame's instance k."""
    height = heights.height_map(frame.depth, frame.K)
    h, w = frame.rgb.shape[:2]
    h, w = h - h % 16, w - w % 16  # as the network's input is cropped
    channel = np.zeros((h, w), np.float32) if height is None else \
        heights.height_channel(height[:h, :w])
    target = np.clip(segment.targets(frame.instances, scale) * 255 + 0.5, 0, 255).astype(np.uint8)
    votes = segment.centre_offsets(frame.instances, scale).astype(np.float16)
    kinds = segment.class_targets(frame.instances, np.asarray(classes), scale)
    stored = channel.astype(np.float16)  # the steps of the height as the crops will have it
    across, down = heights.steps_by_axis(stored)
    steps = (across > 0).astype(np.uint8) | ((down > 0).astype(np.uint8) << 1)
    return (frame.rgb[:h, :w].copy(), stored, height is not None, target, votes, kinds, steps)


def seg_set(samples: list[tuple]) -> SegSet:
    """The samples (``seg_sample``'s tuples, in ``SegSet``'s field order) stacked."""
    return SegSet(*(np.array(part) if f.name == "has_depth" else np.stack(part)
                    for f, part in zip(fields(SegSet), zip(*samples))))
