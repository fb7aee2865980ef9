"""Joining the pieces of one item that the classifier names alike (``detector.alike``).

The rules are pure logic over label maps, votes and heights, tested here with a stand-in
for the classifier (a function of the crop's mean colour); the detector's own use of it,
with the shipped networks, on a render."""

from __future__ import annotations

import numpy as np
import pytest

from lesample.detector import alike
from lesample.detector.camera import Frame

RED, BLUE = (200, 30, 30), (30, 30, 200)


def _frame(labels: np.ndarray, colours: dict[int, tuple[int, int, int]]) -> Frame:
    rgb = np.zeros(labels.shape + (3,), np.uint8)
    for k, colour in colours.items():
        rgb[labels == k] = colour
    K = np.array([[300.0, 0, labels.shape[1] / 2], [0, 300.0, labels.shape[0] / 2], [0, 0, 1]])
    return Frame(rgb, np.full(labels.shape, 1.0, np.float32), labels,
                 tuple(f"d{k}" for k in range(1, int(labels.max()) + 1)), K, np.eye(4))


def _by_colour(crops: list) -> np.ndarray:
    """A stand-in classifier: class 0 for a reddish crop, class 1 for a bluish one, sure."""
    out = []
    for c in crops:
        mask = c.patch[..., 3] > 0
        r, b = c.patch[..., 0][mask].mean(), c.patch[..., 2][mask].mean()
        out.append([0.9, 0.1] if r > b else [0.1, 0.9])
    return np.array(out)


def _two_pieces(scale: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Two instances side by side (touching), 40 x 40 pixels each, and votes at ``scale``
    from every output pixel to the point between them."""
    labels = np.zeros((96, 128), np.int32)
    labels[20:60, 20:60] = 1
    labels[20:60, 60:100] = 2
    h, w = labels.shape[0] // scale, labels.shape[1] // scale
    rows, cols = np.mgrid[:h, :w]
    votes = np.stack([40 / scale - rows, 60 / scale - cols]).astype(np.float32)
    return labels, votes


def test_touching_pairs_are_those_within_the_distance():
    labels = np.array([[1, 1, 0, 2],
                       [1, 0, 0, 2],
                       [0, 0, 0, 0],
                       [3, 0, 0, 0]])
    assert alike.touching(labels, within=1) == set()
    assert alike.touching(labels, within=2) == {(1, 2), (1, 3)}
    assert alike.touching(np.array([[1, 2, 3]]), within=1) == {(1, 2), (2, 3)}


def test_voted_centres_are_the_median_of_each_instances_votes():
    low = np.zeros((6, 6), np.int32)
    low[:2, :2], low[4:, 4:] = 1, 2
    votes = np.zeros((2, 6, 6), np.float32)
    votes[0][low == 1], votes[1][low == 1] = 2.0, 3.0  # pixels (0..1, 0..1) vote +2, +3
    centres = alike.voted_centres(low, votes, {1, 2, 3})
    assert np.allclose(centres[1], [2.5, 3.5]) and np.allclose(centres[2], [4.5, 4.5])
    assert 3 not in centres  # no pixel, no centre


def test_two_touching_pieces_named_alike_are_one():
    labels, votes = _two_pieces()
    joined = alike.join_alike(_frame(labels, {1: RED, 2: RED}), votes, 2, None, _by_colour)
    assert joined.max() == 1 and np.array_equal(joined > 0, labels > 0)


@pytest.mark.parametrize("why", ["other class", "votes apart", "apart", "two levels"])
def test_pieces_stay_apart_unless_every_rule_holds(why):
    labels, votes = _two_pieces()
    colours = {1: RED, 2: BLUE if why == "other class" else RED}
    height = None
    if why == "votes apart":
        votes[1][:, 30:] += 2 * alike.RADIUS  # the right piece votes far to the right
    if why == "apart":
        labels[:, 60:64] = 0  # 4 image pixels between them: 2 output pixels
    if why == "two levels":  # the right piece's top stands 5 cm higher: one lies on the other
        height = np.zeros(labels.shape, np.float32)
        height[labels == 1], height[labels == 2] = 0.05, 0.10
    joined = alike.join_alike(_frame(labels, colours), votes, 2, height, _by_colour)
    assert joined.max() == 2


def test_one_level_of_faces_lets_the_pieces_join():
    labels, votes = _two_pieces()
    height = np.where(labels > 0, 0.06, 0.0).astype(np.float32)
    joined = alike.join_alike(_frame(labels, {1: RED, 2: RED}), votes, 2, height, _by_colour)
    assert joined.max() == 1


def test_the_detector_joins_the_pieces_of_a_cracker_box_on_a_tower():
    """Validation render 34 (seed 0), with depth: a cracker box lying on a tower of two
    master chef cans is cut in pieces by the segmenter (its best find at IoU 0.47, nine
    finds for six items); joined, it is found (IoU 0.86) and every find is an item."""
    from lesample.detector.evaluate import _visible_truth
    from lesample.detector.inputs import Capture
    from lesample.detector.metrics import mask_iou, match
    from lesample.detector.model import ImageDetector, find_instances
    from lesample.detector.scenes import scenes

    scene = next(iter(scenes("val", 1, 0, start=34)))
    f = scene.frame
    shot = Capture(f.rgb, f.depth, f.K, f.T_world_cam, scene.box_slots)
    truth, names = _visible_truth(scene)
    box = next(t for t, n in enumerate(names) if scene.classes[n] == "cracker_box")
    detector = ImageDetector()
    for found, joined in ((find_instances(detector.segmenter, shot), False),
                          (detector.find(shot), True)):
        n = int(found.instances.max())
        iou = mask_iou(found.instances, truth, n, len(names))
        assert (iou[:, box].max() > 0.8) == joined, iou[:, box].max()
        assert (len(match(iou)) == n) == joined  # joined: no find that is no item
