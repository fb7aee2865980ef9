"""The trained detector: shipped weights, crops of every class, geometry, training smoke run."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest
import torch

from lesample.detector import camera, geometry
from lesample.detector.crops import crop_instance
from lesample.detector.model import MaskedImageDetector
from lesample.detector.net import SHIPPED_WEIGHTS, load_classifier
from lesample.detector.train import TrainConfig, train
from lesample.core.scene import load_scene
from lesample.sim import layout
from lesample.sim.bodies import create_item
from lesample.sim.static_world import StaticWorld, build_fixtures
from tests.perception_helpers import CLEAR_SCENE, HIDDEN_SCENE, write_scene

# (table-frame x, y, yaw): two fixed places per class, left and right of the tote.
POSES = [(0.0, 0.5, 0.3), (0.08, -0.55, -1.1)]


@pytest.fixture(scope="module")
def classifier(catalogue):
    return load_classifier(None, catalogue.names)


@pytest.fixture(scope="module")
def class_crops(catalogue):
    """One crop per (class, pose): each item alone on the table, seen by the head camera."""
    client = p.connect(p.DIRECT)
    build_fixtures(client)
    out = []
    try:
        for label, name in enumerate(catalogue.names):
            item = catalogue[name]
            for x, y, yaw in POSES:
                wx, wy, wz = layout.table_to_world((x, y))
                body = create_item(client, item, (wx, wy, wz + item.size[2] / 2),
                                   p.getQuaternionFromEuler((0, 0, yaw)))
                frame = camera.render(client, {"a": body}, camera.head_camera())
                out.append((label, crop_instance(frame, 1)))
                p.removeBody(body, physicsClientId=client)
    finally:
        p.disconnect(client)
    return out


def test_shipped_weights_load_with_the_catalogue_classes(catalogue, classifier):
    assert SHIPPED_WEIGHTS.is_file() and SHIPPED_WEIGHTS.stat().st_size < 4_000_000
    assert classifier.classes == catalogue.names
    assert 0.2 < classifier.temperature < 5.0


def test_every_class_is_recognised_from_its_crop(catalogue, classifier, class_crops):
    patches = np.stack([c.patch for _, c in class_crops])
    feats = np.stack([c.features for _, c in class_crops])
    probs = classifier.probabilities(patches, feats)
    np.testing.assert_allclose(probs.sum(axis=1), 1.0, atol=1e-9)
    predicted = [catalogue.names[k] for k in probs.argmax(axis=1)]
    truth = [catalogue.names[label] for label, _ in class_crops]
    assert predicted == truth


def test_crop_features_are_metric(catalogue, class_crops):
    """The seen width of the big cracker box exceeds the small gelatin box's, in metres."""
    size = {catalogue.names[label]: c.features[2] for label, c in class_crops}
    assert size["cracker_box"] > 1.5 * size["gelatin_box"]
    assert 0.03 < size["gelatin_box"] < 0.15


def test_depth_back_projects_to_the_table_top():
    client = p.connect(p.DIRECT)
    try:
        table = build_fixtures(client)[0]
        frame = camera.render(client, {"table": table}, camera.head_camera())
    finally:
        p.disconnect(client)
    pts = camera.world_points(frame, frame.mask(1))
    assert len(pts) > 10_000
    assert np.median(np.abs(pts[:, 2] - layout.TABLE_TOP_Z)) < 0.002
    half = np.array(layout.TABLE_SIZE) / 2 + 0.005
    assert np.all(np.abs(pts[:, :2] - layout.TABLE_CENTER) <= half)


def detect_in(tmp_path, text: str, name: str, catalogue):
    """The scene written from ``text`` and the detector's detections in it, by id."""
    scene = load_scene(str(write_scene(tmp_path, text, name)), catalogue)
    world = StaticWorld(scene, catalogue)
    try:
        return scene, {d.id: d for d in MaskedImageDetector(catalogue).detect(world)}
    finally:
        world.close()


def test_detector_reports_visible_items_with_their_supports(tmp_path, catalogue):
    scene, detections = detect_in(tmp_path, CLEAR_SCENE, "clear", catalogue)
    assert sorted(detections) == [i.id for i in scene.items]
    for item in scene.items:
        d = detections[item.id]
        assert (d.support, d.slot) == (item.on, item.slot), item.id
        assert catalogue.names[int(np.argmax(d.confidences))] == item.cls, item.id
    truth = layout.table_to_world(scene.item("o4").xy)
    assert math.dist(detections["o4"].pose[:2], truth[:2]) < 0.04


def test_a_hidden_item_is_not_reported(tmp_path, catalogue):
    _, detections = detect_in(tmp_path, HIDDEN_SCENE, "hidden", catalogue)
    assert sorted(detections) == ["o2", "o3"]
    assert detections["o2"].support == "table"  # what cannot be seen cannot be a support


def _state(classifier) -> list[torch.Tensor]:
    return [t.clone() for t in classifier.net.state_dict().values()] + \
        [t.clone() for t in classifier.segmenter.net.state_dict().values()]


@pytest.mark.slow
def test_training_is_reproducible_from_its_seed():
    small = dict(train_scenes=8, val_scenes=4, epochs=1, batch=16, workers=1, seg_scenes=8,
                 seg_steps=6, seg_batch=4)
    first = train(TrainConfig(seed=5, **small), log=lambda _: None)
    second = train(TrainConfig(seed=5, **small), log=lambda _: None)
    assert all(torch.equal(a, b) for a, b in zip(_state(first), _state(second)))
    other = train(TrainConfig(seed=6, **small), log=lambda _: None)
    assert not all(torch.equal(a, b) for a, b in zip(_state(first), _state(other)))


def test_training_says_when_this_cpu_cannot_reproduce_the_shipped_weights():
    """Segmenters trained in another precision than the shipped weights' differ: a note says
    so before training; none where they are the same (weights that do not say: bfloat16)."""
    from lesample.detector.train import precision_note

    bf16, f32 = {"seg_precision": "bfloat16 autocast"}, {"seg_precision": "float32"}
    assert precision_note(bf16, native=True) is None and precision_note({}, native=True) is None
    assert precision_note(f32, native=False) is None
    note = precision_note(bf16, native=False)
    assert "in float32, slower" in note and "other weights" in note
    assert "in bfloat16 autocast;" in precision_note(f32, native=True)
    assert precision_note(load_classifier().meta, native=True) is None  # shipped: bfloat16


def test_a_segmenter_trained_with_class_maps_saves_loads_and_segments(tmp_path):
    """``train-detector --class-maps --no-item``: one class map per catalogue class beside
    the four maps, kept by the weights file and used by the decoding; and the classifier's
    "no item" output, trained on what the segmenter found off the items."""
    from lesample.detector.net import load_classifier

    small = dict(train_scenes=6, val_scenes=3, epochs=1, batch=16, workers=1, seg_scenes=6,
                 seg_steps=4, seg_batch=4, seg_class_maps=True, not_an_item=True)
    trained = train(TrainConfig(seed=3, **small), log=lambda _: None)
    path = tmp_path / "w.pt"
    trained.save(path)
    loaded = load_classifier(path, trained.classes)
    n = len(trained.classes)
    assert loaded.segmenter.net.outputs == 4 + n and loaded.meta["seg_class_maps"] == n
    rgb = np.random.default_rng(0).integers(0, 255, (64, 96, 3), dtype=np.uint8)
    maps = loaded.segmenter.maps(rgb, None)
    assert maps.classes.shape == (n,) + maps.core.shape
    assert np.allclose(maps.classes.sum(axis=0), 1.0, atol=1e-4)
    assert loaded.segmenter.segment(rgb, None).instances.shape == rgb.shape[:2]
    # the classifier's "no item" class, from what the segmenter found off the items
    assert loaded.not_an_item and loaded.net.head[-1].out_features == n + 1
    assert loaded.meta["no_item_crops"] > 0 and loaded.meta["no_item_val_crops"] > 0


def test_the_no_item_output_stands_apart_from_the_class_confidences(tmp_path, catalogue):
    """Weights with the "no item" output: the confidences over the classes are those given
    that the crop is an item (the softmax over the classes' logits alone), the last output is
    the probability of no item; the weights file keeps it; weights without it give zeros."""
    from lesample.detector.net import Classifier, CropNet, to_tensors

    n = len(catalogue.names)
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    patches = rng.integers(0, 255, (5, 32, 32, 4), dtype=np.uint8)
    feats = rng.uniform(0.02, 0.2, (5, 3)).astype(np.float32)
    with_none = Classifier(CropNet(n + 1), catalogue.names, 0.7, not_an_item=True)
    probs, none = with_none.scores(patches, feats)
    with torch.no_grad():
        logits = with_none.net(*to_tensors(patches, feats)).double() / 0.7
    np.testing.assert_allclose(probs, torch.softmax(logits[:, :n], 1).numpy(), atol=1e-12)
    np.testing.assert_allclose(none, torch.softmax(logits, 1)[:, n].numpy(), atol=1e-12)
    np.testing.assert_allclose(probs.sum(axis=1), 1.0, atol=1e-12)
    assert np.all((none > 0) & (none < 1))
    with_none.save(tmp_path / "none.pt")
    loaded = load_classifier(tmp_path / "none.pt", catalogue.names)
    assert loaded.not_an_item
    np.testing.assert_allclose(loaded.scores(patches, feats)[1], none, atol=1e-12)
    Classifier(CropNet(n), catalogue.names).save(tmp_path / "items.pt")
    older = load_classifier(tmp_path / "items.pt", catalogue.names)
    assert not older.not_an_item and np.all(older.scores(patches, feats)[1] == 0)


def test_a_find_off_the_items_is_mined_as_no_item_and_one_on_an_item_is_not():
    """Mining the classifier's "no item" crops: of two instances a segmenter finds in a
    render, the one on an item's pixels is not taken, the one on the bare table is, once
    with depth and once without."""
    from lesample.detector import scenes, segment
    from lesample.detector.data import ClutterStage
    from lesample.detector.train import no_item_crops

    stage = ClutterStage()
    try:
        scene = scenes.render_scene(stage, "test", 0, 0)
    finally:
        stage.close()
    items = scene.frame.instances
    largest = int(np.argmax(np.bincount(items.ravel())[1:])) + 1
    found = np.where(items == largest, 1, 0).astype(np.int32)
    bare = np.zeros(items.shape, bool)
    bare[300:340, 20:80] = True
    assert not (bare & (items > 0)).any()
    found[bare] = 2

    class Fixed:  # a segmenter that finds these two instances
        def segment(self, rgb, height):
            return segment.Segmentation(found.copy(), 2)

    cut = no_item_crops(Fixed(), scene, label=8)
    assert len(cut) == 2 and all(label == 8 for _, _, label, _ in cut)
    assert [pixels for *_, pixels in cut] == [int(bare.sum())] * 2


def test_what_the_classifier_takes_for_no_item_is_not_reported(tmp_path, catalogue):
    """A look reports only what the classifier does not take for no item: the shipped
    weights given a "no item" output (weights trained with ``--no-item`` have one), its bias
    set to make it sure, then never."""
    from lesample.detector.model import ImageDetector

    scene = load_scene(str(write_scene(tmp_path, CLEAR_SCENE, "clear")), catalogue)
    world = StaticWorld(scene, catalogue)
    try:
        detector = ImageDetector(catalogue)
        seen = {d.id for d in detector.detect(world)}
        assert seen == {i.id for i in scene.items}
        last = detector.classifier.net.head[-1]
        wider = torch.nn.Linear(last.in_features, last.out_features + 1)
        with torch.no_grad():
            wider.weight[:-1], wider.bias[:-1] = last.weight, last.bias
            wider.weight[-1] = 0.0
            detector.classifier.net.head[-1] = wider
            detector.classifier.not_an_item = True
            wider.bias[-1] = 100.0
            assert detector.detect(world) == []
            wider.bias[-1] = -100.0
            assert {d.id for d in detector.detect(world)} == seen
    finally:
        world.close()


# --- supports from geometry, on synthetic point clouds -------------------------------------

def _cuboid(name: str, x: float, y: float, size, bottom: float, seen_from: float = 0.0):
    """Points on the top face and the near (-x) side of a box standing at (x, y)."""
    sx, sy, sz = size
    grid = np.linspace(-0.5, 0.5, 12)
    top = [(x + a * sx, y + b * sy, bottom + sz) for a in grid for b in grid]
    side = [(x - sx / 2, y + b * sy, bottom + max(seen_from, 0.0) + c * (sz - seen_from))
            for b in grid for c in np.linspace(0, 1, 6)]
    pts = np.array(top + side)
    lo, hi = np.percentile(pts[:, :2], 2, axis=0), np.percentile(pts[:, :2], 98, axis=0)
    z = np.percentile(pts[:, 2], [2, 98])
    return geometry.Seen(name, pts, lo, hi, float(z[0]), float(z[1]))


TABLE = layout.TABLE_TOP_Z


def test_geometry_finds_a_stack_and_the_table():
    base = _cuboid("a", 0.4, 0.5, (0.2, 0.16, 0.06), TABLE)
    load = _cuboid("b", 0.4, 0.5, (0.08, 0.07, 0.03), TABLE + 0.06)
    assert geometry.supports([base, load], 4) == {"a": ("table", None), "b": ("a", None)}


def test_an_object_in_front_is_not_a_support():
    """The low box in front hides the big box's lower side; it does not carry it."""
    big = _cuboid("big", 0.45, 0.5, (0.16, 0.2, 0.06), TABLE, seen_from=0.045)
    front = _cuboid("front", 0.32, 0.5, (0.08, 0.1, 0.05), TABLE)
    assert geometry.supports([big, front], 4)["big"] == ("table", None)


def test_a_load_well_above_the_table_rests_on_what_shows_beneath_it():
    """Only the front of the lower box shows (its load hides the rest), so the load's centre
    is not over what is seen of it: the tipping test fails, but an object 8 cm above the
    table rests on something, and the lower box shows its top at the load's bottom."""
    def front_of(height):
        whole = _cuboid("a", 0.4, 0.5, (0.2, 0.16, height), TABLE)
        pts = whole.points[whole.points[:, 0] < 0.36]
        lo, hi = np.percentile(pts[:, :2], 2, axis=0), np.percentile(pts[:, :2], 98, axis=0)
        z = np.percentile(pts[:, 2], [2, 98])
        return geometry.Seen("a", pts, lo, hi, float(z[0]), float(z[1]))

    base, load = front_of(0.08), _cuboid("b", 0.42, 0.5, (0.1, 0.1, 0.04), TABLE + 0.08)
    assert geometry._support_points(load, base) == 0  # the tipping test
    assert geometry.supports([base, load], 4)["b"] == ("a", None)
    # 5 cm up is not clearly lifted (a box whose lower part is hidden may look that high)
    base, load = front_of(0.05), _cuboid("b", 0.42, 0.5, (0.1, 0.1, 0.04), TABLE + 0.05)
    assert geometry._support_points(load, base, tipping=False) >= geometry.MIN_SUPPORT_POINTS
    assert geometry.supports([base, load], 4)["b"] == ("table", None)


def test_one_object_per_support_and_per_slot():
    base = _cuboid("a", 0.4, 0.5, (0.2, 0.16, 0.06), TABLE)
    one = _cuboid("b", 0.37, 0.5, (0.06, 0.06, 0.03), TABLE + 0.06)
    two = _cuboid("c", 0.43, 0.5, (0.06, 0.06, 0.04), TABLE + 0.06)
    result = geometry.supports([base, one, two], 4)
    assert sorted(result[k][0] for k in ("b", "c")) == ["a", "table"]
    x, y = layout.slot_centers(4)[0]
    boxed = [_cuboid(n, x + dx, y, (0.05, 0.05, 0.04), layout.box_floor_z()) for n, dx in
             (("d", -0.01), ("e", 0.01))]
    slots = geometry.supports(boxed, 4)
    assert {s for s, _ in slots.values()} == {"box"}
    assert 1 in {k for _, k in slots.values()} and len({k for _, k in slots.values()}) == 2


def test_every_slot_of_the_nine_slot_tote_is_in_the_box():
    """The 3 x 3 tote is larger than the demo tote: an item in its corner slot is in the box,
    in that slot (the far row lies beyond the 4-slot tote's walls)."""
    corners = (1, 3, 7, 9)
    for slot in corners:
        x, y = layout.slot_centers(9)[slot - 1]
        item = _cuboid("d", x, y, (0.06, 0.06, 0.05), layout.box_floor_z())
        assert geometry.supports([item], 9) == {"d": ("box", slot)}
    x, y = layout.slot_centers(9)[8]
    assert not geometry.in_box(_cuboid("d", x, y, (0.06, 0.06, 0.05), layout.box_floor_z()), 4)


# --- the segmenter's pieces, on synthetic maps ----------------------------------------------

def test_core_targets_split_touching_instances():
    from lesample.detector import segment, segnet

    truth = np.zeros((64, 96), np.int32)
    truth[16:48, 8:48], truth[16:48, 48:88] = 1, 2  # two boxes side by side, touching
    obj, core = segment.targets(truth)
    k = segnet.SCALE_OUT
    assert obj.shape == (64 // k, 96 // k) and core.max() == pytest.approx(1.0)
    assert core[:, 44 // k:52 // k].max() < segment.CORE  # the seam between them is no core
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0)
    assert found.count == 2
    for k in (1, 2):
        labels = np.bincount(found.instances[truth == k])
        assert labels.argmax() > 0 and labels.max() > 0.9 * (truth == k).sum()


def _box_behind_a_can() -> np.ndarray:
    truth = np.zeros((64, 128), np.int32)
    truth[16:48, 8:120] = 1  # a long box ...
    truth[8:56, 56:72] = 2  # ... with a can standing in front of its middle
    return truth


def test_an_item_seen_in_two_pieces_decodes_to_two_instances_by_its_cores_alone():
    """What bench/detector_ceiling.py measures: the core rule cannot join the pieces of one
    item that something in front cuts apart, however right the maps are."""
    from lesample.detector import segment

    truth = _box_behind_a_can()
    obj, core = segment.targets(truth)
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0, min_core=4)
    assert found.count == 3  # the can, and the box twice
    can = np.bincount(found.instances[truth == 2]).argmax()
    box = np.bincount(found.instances[truth == 1], minlength=4)
    pieces = [k for k in range(1, 4) if k != can and box[k] > 0.4 * (truth == 1).sum()]
    assert len(pieces) == 2


def test_the_pieces_of_an_item_vote_for_one_centre_and_are_joined():
    from lesample.detector import segment, segnet

    truth = _box_behind_a_can()
    obj, core = segment.targets(truth)
    votes = segment.centre_offsets(truth)
    k = segnet.SCALE_OUT
    rows, cols = np.mgrid[:obj.shape[0], :obj.shape[1]]
    box = truth[k // 2::k, k // 2::k] == 1
    centre = np.array([rows[box].mean(), cols[box].mean()])
    assert np.allclose(rows[box] + votes[0][box], centre[0])  # every box pixel, both pieces
    assert np.allclose(cols[box] + votes[1][box], centre[1])
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0, votes=votes)
    assert found.count == 2
    for item in (1, 2):
        labels = np.bincount(found.instances[truth == item])
        assert labels.argmax() > 0 and labels.max() > 0.9 * (truth == item).sum()


def test_a_box_centred_on_a_larger_one_is_not_joined_to_it_by_their_common_centre():
    """The ring of the lower box that is seen votes for the middle of the box on top: the
    same centre, but the lower box encloses the upper one, so they stay two."""
    from lesample.detector import segment

    truth = np.zeros((96, 96), np.int32)
    truth[8:88, 8:88] = 1
    truth[32:64, 32:64] = 2
    obj, core = segment.targets(truth)
    votes = segment.centre_offsets(truth)
    assert segment.instances_from_maps(obj, core, truth.shape, truth > 0, votes=votes).count == 2


def _strip_under_a_box(sure: float):
    """Maps of a box (class 0) with a strip of another item (class 1) showing under it, the
    core map running over the strip as a network's does: one core for both."""
    from lesample.detector import segnet

    truth = np.zeros((64, 96), np.int32)
    truth[8:44, 16:80] = 1  # the box on top
    truth[44:52, 16:80] = 2  # the lower item's strip, 8 pixels high
    k = segnet.SCALE_OUT
    obj = (truth[k // 2::k, k // 2::k] > 0).astype(np.float32)
    core = np.zeros_like(obj)
    core[12 // k:48 // k, 24 // k:72 // k] = 0.9  # the box's core, over the strip's top
    classes = np.zeros((8,) + obj.shape, np.float32)
    lab = truth[k // 2::k, k // 2::k]
    classes[0][lab == 1] = 1.0
    classes[1][lab == 2], classes[0][lab == 2] = sure, 1.0 - sure
    return truth, obj, core, classes


def test_the_class_maps_split_off_the_strip_of_an_item_under_another():
    from lesample.detector import segment

    truth, obj, core, classes = _strip_under_a_box(sure=0.95)
    assert segment.instances_from_maps(obj, core, truth.shape, truth > 0).count == 1
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0, classes=classes)
    assert found.count == 2
    for item in (1, 2):
        labels = np.bincount(found.instances[truth == item])
        assert labels.argmax() > 0 and labels.max() > 0.9 * (truth == item).sum()
    assert np.bincount(found.instances[truth == 1]).argmax() != \
        np.bincount(found.instances[truth == 2]).argmax()


def test_class_maps_unsure_of_the_strip_leave_it_with_the_box():
    from lesample.detector import segment

    truth, obj, core, classes = _strip_under_a_box(sure=0.6)  # under CLASS_SURE
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0, classes=classes)
    assert found.count == 1 and (found.instances[truth > 0] == 1).all()


def test_votes_join_the_pieces_of_one_class_and_not_of_two():
    """A can in front of a box: the box's two pieces vote for one centre and are joined;
    pieces of two items of unlike classes voting for one place are not."""
    from lesample.detector import segment, segnet

    truth = _box_behind_a_can()
    obj, core = segment.targets(truth)
    votes = segment.centre_offsets(truth)
    k = segnet.SCALE_OUT
    lab = truth[k // 2::k, k // 2::k]
    classes = np.zeros((8,) + obj.shape, np.float32)
    classes[2][lab == 1], classes[5][lab == 2] = 1.0, 1.0  # box class 2, can class 5
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0, votes=votes,
                                        classes=classes)
    assert found.count == 2
    # the box's right piece seen as of another class than its left: not one item
    right = np.zeros_like(lab, bool)
    right[:, 72 // k:] = lab[:, 72 // k:] == 1
    classes[2][right], classes[6][right] = 0.0, 1.0
    found = segment.instances_from_maps(obj, core, truth.shape, truth > 0, votes=votes,
                                        classes=classes)
    assert found.count == 3


@pytest.mark.parametrize("k", [2, 4])
def test_segmenter_batches_keep_crops_and_targets_aligned(k):
    """A crop, its mirror and its noise keep each output pixel over its own k x k pixels, at
    both output scales."""
    from types import SimpleNamespace

    from lesample.detector import segment, segnet, train_seg
    from lesample.detector.scenes import SegSet

    n, h, w = 3, 64, 96
    truth = np.zeros((h, w), np.int32)
    truth[8:40, 4:36] = 1  # an object on the left, on whole output pixels
    rgb = np.zeros((n, h, w, 3), np.uint8)
    rgb[:, truth > 0] = 255
    target = np.clip(segment.targets(truth, k) * 255 + 0.5, 0, 255).astype(np.uint8)
    votes = segment.centre_offsets(truth, k).astype(np.float16)
    kinds = segment.class_targets(truth, np.array([3]), k)
    data = SegSet(rgb, np.zeros((n, h, w), np.float16), np.ones(n, bool), np.stack([target] * n),
                  np.stack([votes] * n), np.stack([kinds] * n), np.zeros((n, h, w), np.uint8))
    cfg = SimpleNamespace(seg_batch=16, seg_crop=48, seg_scale=k)
    gen = torch.Generator().manual_seed(0)
    x, y = train_seg._batch(data, cfg, gen, train_seg.noise_bank(cfg, gen))
    out = 48 // k
    assert x.shape == (16, 6, 48, 48) and y.shape == (16, 5, out, out)
    bright = x[:, 0].reshape(16, out, k, out, k).mean(dim=(2, 4)) > 0
    assert torch.equal(bright, y[:, 0] > 0.5)
    assert torch.equal(y[:, 4] == 4, bright)  # the object's class, 3, plus one; 0 off it
    # mirrored or not, every object pixel of a crop votes for the same (the object's) centre
    cols = torch.arange(out, dtype=torch.float32)
    for j in range(16):
        on = y[j, 0] > 0.5
        if on.any():
            at = (cols + y[j, 3] * segment.vote_norm(k))[on]
            assert torch.allclose(at, at[0].expand_as(at))
    # full resolution in, 1/k out
    assert segnet.SegNet(8, scale=k)(x[:2]).shape == (2, 4, out, out)


def test_the_height_steps_mark_an_occluding_edge_not_a_steep_face():
    """A jump of 2 cm between two neighbours marks both; a face rising 1.5 cm a pixel,
    steadily, marks nothing (only a jump twice the rise beside it is a step); a batch of
    channels gives each its own steps."""
    from lesample.detector import heights, segnet

    flat = np.zeros((6, 8), np.float32)
    jump = flat.copy()
    jump[3:] = 0.2  # decimetres: 2 cm higher from row 3 down
    steps = heights.height_steps(jump)
    assert steps[2:4].all() and steps[:2].sum() == 0 and steps[4:].sum() == 0
    ramp = np.tile(0.15 * np.arange(8, dtype=np.float32), (6, 1))  # 1.5 cm a column
    assert heights.height_steps(ramp).sum() == 0
    both = heights.height_steps(np.stack([jump, ramp, flat]))
    assert np.array_equal(both[0], steps) and both[1:].sum() == 0
    without = segnet.net_input(np.zeros((16, 16, 3), np.uint8), np.full((16, 16), 0.02), 5)
    assert without.shape == (5, 16, 16)  # the input of the networks trained before the steps


def test_steps_found_once_per_scene_are_each_crops_own():
    """Training finds a scene's steps once; each crop's, cut from them and found again along
    the crop's border, are bit for bit what ``height_steps`` finds in the crop itself, cut
    mirrored too."""
    from lesample.detector import heights, train_seg

    rng = np.random.default_rng(0)
    height = np.zeros((96, 128), np.float32)
    for _ in range(12):  # boxes at random heights, some on others, and a steep ramp
        y, x = rng.integers(0, 80), rng.integers(0, 110)
        height[y:y + rng.integers(6, 30), x:x + rng.integers(6, 30)] += rng.uniform(0.1, 1.5)
    height[10:40, 60:90] += np.linspace(0, 1.2, 30)[None, :]
    height = (height + rng.normal(0, 0.01, height.shape)).astype(np.float16)
    across, down = heights.steps_by_axis(height)
    packed = (across > 0).astype(np.uint8) | ((down > 0).astype(np.uint8) << 1)
    assert across.any() and down.any()
    corners = [(0, 0), (96 - 48, 128 - 48), (0, 128 - 48), (96 - 48, 0)]
    corners += [(int(rng.integers(0, 49)), int(rng.integers(0, 81))) for _ in range(40)]
    crops = np.stack([height[y:y + 48, x:x + 48] for y, x in corners]).astype(np.float32)
    cut = np.stack([packed[y:y + 48, x:x + 48] for y, x in corners])
    assert np.array_equal(train_seg.crops_steps(cut, crops), heights.height_steps(crops))
    mirrored = crops[:, :, ::-1]  # as a mirrored crop is cut
    assert np.array_equal(train_seg.crops_steps(cut[:, :, ::-1], mirrored),
                          heights.height_steps(np.ascontiguousarray(mirrored)))


def test_the_segmenter_folds_the_image_inside_its_first_convolution():
    """The first layer, a 6 x 6 stride-4 convolution of rearranged weights, is the 3 x 3
    stride-2 convolution over the image folded 2 x 2 into channels."""
    from lesample.detector import segnet

    torch.manual_seed(0)
    conv = segnet.FoldedConv(5, 8)
    x = torch.randn(2, 5, 32, 48)
    plain = torch.nn.functional.conv2d(segnet.fold(x), conv.weight, stride=2, padding=1)
    assert torch.allclose(conv(x), plain, atol=1e-5)


def test_the_inference_form_of_the_segmenter_computes_the_same_maps():
    """Batch norms folded into the convolutions: the same function as the trained network,
    in float32."""
    from lesample.detector import segnet

    torch.manual_seed(0)
    net = segnet.SegNet(8)
    net.train()
    with torch.no_grad():  # running statistics other than the initial ones
        for _ in range(3):
            net(torch.randn(2, segnet.IN_CHANNELS, 64, 96) * 2 + 0.5)
    net.eval()
    x = torch.randn(2, segnet.IN_CHANNELS, 64, 96)
    fast = segnet.for_inference(net)
    with torch.no_grad():
        slow, quick = net(x), fast(x)
    k = segnet.SCALE_OUT
    assert quick.shape == slow.shape == (2, 4, 64 // k, 96 // k)
    assert torch.allclose(quick, slow, atol=1e-4)
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in fast.modules())


@pytest.mark.parametrize("native, trained, runs_bf16", [
    (True, "bfloat16 autocast", True), (True, None, True), (True, "float32", False),
    (False, "bfloat16 autocast", False), (False, "float32", False)])
def test_the_segmenter_runs_in_the_precision_it_was_trained_in(monkeypatch, native, trained,
                                                                runs_bf16):
    """bfloat16 only on a CPU that has it and for weights trained in it (weights that do not
    say were: all before 2026-12-18); the shipped float32 weights run in float32 anywhere."""
    from lesample.detector import segment, segnet

    monkeypatch.setattr(segment, "native_bf16", lambda: native)
    meta = {} if trained is None else {"seg_precision": trained}
    assert segment.Segmenter(segnet.SegNet(8), meta).bf16 is runs_bf16
    assert segment.Segmenter(segnet.SegNet(8), meta, bf16=not runs_bf16).bf16 is not runs_bf16


def test_the_mirrored_look_turns_its_votes_back_and_older_weights_decode_without_votes():
    """The mirror's votes point the other way, so the averaged votes of a mirror-symmetric
    network's input are those of one pass; weights without vote channels (before
    2026-12-15) still load and segment, by their cores alone."""
    from lesample.detector import segment, segnet
    from lesample.detector.net import segmenter_from_record

    rgb = np.random.default_rng(0).integers(0, 255, (64, 96, 3), dtype=np.uint8)
    rgb = np.concatenate([rgb, rgb[:, ::-1]], axis=1)  # symmetric left to right
    torch.manual_seed(0)
    net = segnet.SegNet(8)
    single = segment.Segmenter(net, mirror=False, bf16=False).maps(rgb, None)
    mirrored = segment.Segmenter(net, mirror=True, bf16=False).maps(rgb, None)
    # on a symmetric image the mirrored pass sees the same image: the average is one pass,
    # only if the mirror's column votes are negated back
    flipped = single.votes[1][:, ::-1]
    assert np.allclose(mirrored.votes[1], (single.votes[1] - flipped) / 2, atol=1e-5)
    assert np.allclose(mirrored.votes[0], (single.votes[0] + single.votes[0][:, ::-1]) / 2, atol=1e-5)

    old = segnet.SegNet(8, outputs=2, scale=4, inputs=5)  # as trained before 2026-12-15
    loaded = segmenter_from_record({"state_dict": old.state_dict(), "width": 8,
                                    "input": segnet.INPUT},
                                   "old.pt", {})
    maps = loaded.maps(rgb, None)
    assert maps.votes is None and maps.core.shape == (64 // 4, 192 // 4)
    assert loaded.segment(rgb, None).instances.shape == rgb.shape[:2]


def test_recall_is_reported_by_how_much_of_an_instance_is_seen():
    from lesample.detector.metrics import Tally

    tally = Tally(("a", "b"))
    probs = np.array([[0.9, 0.1], [0.2, 0.8]])
    # four true instances of 150, 150, 800 and 5000 pixels; found: the 800 and the 5000
    tally.add(probs, [0, 1, 0, 1], [(0, 2), (1, 3)], [150, 150, 800, 5000])
    bins = {b["pixels_from"]: b for b in tally.summary()["recall_by_visible_pixels"]}
    assert (bins[0]["true"], bins[0]["recall"]) == (2, 0.0)
    assert (bins[500]["true"], bins[500]["recall"]) == (1, 1.0)
    assert (bins[3000]["true"], bins[3000]["recall"], bins[3000]["pixels_below"]) == (1, 1.0, None)
    assert bins[200]["true"] == 0 and bins[200]["recall"] is None


def test_recall_is_reported_apart_for_the_lower_items_of_stacks():
    from lesample.detector.metrics import Tally

    tally = Tally(("a", "b"))
    probs = np.array([[0.9, 0.1], [0.2, 0.8]])
    # true 0 and 2 have items on them; found: 1 and 2
    tally.add(probs, [0, 1, 0], [(0, 1), (1, 2)], under=[True, False, True])
    tally.supports_total, tally.supports_right, tally.supports_unfound = 4, 2, 1
    s = tally.summary()
    assert s["recall_by_stacking"] == {"under_another_item": {"true": 2, "recall": 0.5},
                                       "rest": {"true": 1, "recall": 1.0}}
    assert (s["supports_right"], s["supports_right_when_support_found"]) == (0.5, round(2 / 3, 4))


def test_detection_is_also_scored_with_the_lower_items_of_stacks_apart():
    """Without the items under another: a find matched to one is neither right nor wrong,
    an unmatched find still counts against precision."""
    from lesample.detector.metrics import Tally

    tally = Tally(("a", "b"))
    probs = np.array([[0.9, 0.1], [0.2, 0.8], [0.6, 0.4]])
    # true 0 and 2 have items on them; find 0 is true 1, find 1 true 2, find 2 matches nothing
    tally.add(probs, [0, 1, 0, 1], [(0, 1), (1, 2)], under=[True, False, True, False])
    apart = tally.summary()["detection_lower_items_apart"]
    assert apart == {"true": 2, "found": 2, "precision": 0.5, "recall": 0.5, "f1": 0.5}
    assert Tally(("a",)).summary()["detection_lower_items_apart"] == {}


def test_the_table_plane_is_fitted_from_depth_alone():
    from lesample.detector import heights

    client = p.connect(p.DIRECT)
    try:
        build_fixtures(client)
        frame = camera.render(client, {}, camera.head_camera())
    finally:
        p.disconnect(client)
    height = heights.height_map(frame.depth, frame.K)
    table = camera.world_points(frame, np.ones(frame.depth.shape, bool))[:, 2].reshape(
        frame.depth.shape)
    on_table = np.abs(table - layout.TABLE_TOP_Z) < 0.002
    assert np.median(np.abs(height[on_table])) < 0.003


# --- the head camera moves with the robot ---------------------------------------------------

def test_the_head_camera_moves_and_turns_with_the_robot():
    from lesample.sim.stance import HOME, Stance

    home = camera.head_camera()
    assert camera.head_camera(stance=HOME) == home
    aside = camera.head_camera(stance=Stance(0.0, -0.2, 0.0))
    assert aside.eye == pytest.approx((home.eye[0], home.eye[1] - 0.2, home.eye[2]))
    assert aside.target == pytest.approx((home.target[0], home.target[1] - 0.2, home.target[2]))
    far = camera.head_camera(stance=Stance(0.943, 0.0, math.pi))
    assert far.eye == pytest.approx((0.943 - home.eye[0], 0.0, home.eye[2]))
    assert far.target[0] == pytest.approx(0.943 - home.target[0])  # it looks back, to -x


def test_a_step_aside_shows_what_the_tote_hides_from_home():
    """s7's tuna can stands behind the tote's wall: a sliver from the home stance, in plain
    view one stance to the side, where the world's capture now looks from."""
    from lesample.detector.model import capture
    from lesample.sim.pybullet_world import PybulletWorld
    from lesample.sim.stance import Stance

    world = PybulletWorld(load_scene("s7"))
    try:
        def seen(frame):
            return int((frame.instances == frame.names.index("o2") + 1).sum())

        home = capture(world)
        assert Stance(0.0, -0.2, 0.0) in world.lookouts()  # the loop's last looks go there
        assert world.walk_to(Stance(0.0, -0.2, 0.0)) > 0  # robot time
        aside = capture(world)
    finally:
        world.close()
    assert aside.T_world_cam[1, 3] == pytest.approx(home.T_world_cam[1, 3] - 0.2)
    assert seen(home) < 200 and seen(aside) > 2 * seen(home)


def test_points_below_a_height_gap_are_not_the_instances():
    """A mask that spills onto the table below a stacked item must not put its bottom on the
    table; an item's own sides (no gap) and a spill of half the points or more are kept."""
    rng = np.random.default_rng(0)
    item = np.column_stack([rng.uniform(0, 0.05, (200, 2)), rng.uniform(0.85, 0.95, 200)])
    spill = np.column_stack([rng.uniform(0, 0.05, (12, 2)), np.full(12, 0.80)])
    kept = geometry._attached(np.vstack([item, spill]))
    assert len(kept) == 200 and kept[:, 2].min() >= 0.85
    side = np.column_stack([rng.uniform(0, 0.05, (200, 2)), np.linspace(0.80, 0.95, 200)])
    assert len(geometry._attached(side)) == 200
    half = np.vstack([item[:100], np.column_stack([item[:100, :2], np.full(100, 0.80)])])
    assert len(geometry._attached(half)) == 200
