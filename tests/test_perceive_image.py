"""``lesample capture`` and ``lesample perceive IMAGE``: pixels to a belief, bad inputs, and the
loop where an uncovered item joins the belief."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import torch
from click.testing import CliRunner
from PIL import Image

from lesample.core.belief import load_belief
from lesample.core.catalogue import default_catalogue
from lesample.cli import main
from lesample.detector.frame import sidecar_path
from lesample.detector.model import ImageDetector, MaskedImageDetector
from lesample.detector.net import SHIPPED_WEIGHTS, CropNet
from lesample.loop.episode import Episode, PerceptionSettings
from lesample.errors import FILE_ERROR, FORMAT_ERROR
from lesample.methods import MethodContext, method
from lesample.loop.planning import PlannerOptions, TaskPlanner
from lesample.core.scene import load_scene
from lesample.sim.static_world import StaticWorld
from tests.perception_helpers import CLEAR_SCENE, HIDDEN_SCENE, write_scene


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def captured(tmp_path_factory):
    """The clear scene and the hidden one, captured once: (scene path, png path) each."""
    folder = tmp_path_factory.mktemp("capture")
    out = {}
    for name, text in (("clear", CLEAR_SCENE), ("hidden", HIDDEN_SCENE)):
        scene = write_scene(folder, text, name)
        png = folder / f"{name}.png"
        result = invoke("capture", "--scene", scene, "-o", png)
        assert result.exit_code == 0, result.output
        out[name] = (scene, png)
    return out


def test_capture_writes_an_rgb_png_and_a_classless_sidecar(captured):
    scene, png = captured["clear"]
    with Image.open(png) as img:
        assert img.mode == "RGB" and img.size == (640, 480)
    with np.load(sidecar_path(png)) as side:
        assert side["depth"].shape == (480, 640) and side["depth"].dtype == np.float32
        assert list(side["names"]) == ["o1", "o2", "o3", "o4", "o5"]
        assert side["K"].shape == (3, 3) and side["T_world_cam"].shape == (4, 4)
        text = " ".join(str(side[k]) for k in side.files)
    for cls in default_catalogue().names:
        assert cls not in text


@pytest.mark.parametrize("entropy", [0.0, 0.35, 0.8])
def test_perceive_image_hits_the_entropy_and_the_supports(captured, tmp_path, entropy):
    scene_path, png = captured["clear"]
    out = tmp_path / "belief.json"
    result = invoke("perceive", png, "--entropy", entropy, "--seed", 4, "-o", out)
    assert result.exit_code == 0, result.output
    belief = load_belief(str(out))
    scene = load_scene(str(scene_path))
    assert sorted(belief.ids()) == [i.id for i in scene.items]
    assert abs(belief.entropy - entropy) < 0.005
    for item in scene.items:
        assert belief.graph.support[item.id] == item.on
        assert belief.graph.slot.get(item.id) == item.slot
    if entropy == 0.0:
        assert {i.id: belief.top(i.id) for i in scene.items} == scene.classes


def test_perceive_image_leaves_out_the_hidden_item(captured, tmp_path):
    _, png = captured["hidden"]
    out = tmp_path / "belief.json"
    assert invoke("perceive", png, "-H", 0.2, "-o", out).exit_code == 0
    belief = load_belief(str(out))
    assert sorted(belief.ids()) == ["o2", "o3"]


@pytest.mark.parametrize("detector", [ImageDetector, MaskedImageDetector])
def test_an_uncovered_item_joins_the_belief_during_the_loop(tmp_path, detector):
    catalogue = default_catalogue()
    scene = load_scene(str(write_scene(tmp_path, HIDDEN_SCENE, "hidden")), catalogue)
    world = StaticWorld(scene, catalogue)
    planner = TaskPlanner(PlannerOptions(), catalogue)
    events = []
    try:
        ctx = MethodContext(planner, catalogue, np.random.default_rng(0), {})
        episode = Episode(world, detector(catalogue), method("lesample")(ctx), catalogue,
                          PerceptionSettings(0.1, "smooth", 3, scene.box_slots),
                          timeout=600, on_event=lambda kind, data: events.append((kind, data)))
        result = episode.run(lambda: planner.calls)
    finally:
        planner.close()
        world.close()
    first = next(data["belief"] for kind, data in events if kind == "belief")
    assert sorted(first.ids()) == ["o2", "o3"]
    joined = [data["objects"] for kind, data in events if kind == "joined"]
    assert joined == [["o1"]]
    final = next(data["belief"] for kind, data in events if kind == "done")
    assert sorted(final.ids()) == ["o1", "o2", "o3"]
    assert result.success, result.arrangement_errors


# --- bad input: one line naming the file, and the exit code -------------------------------

def _check(result, code: int, *words: str) -> None:
    assert result.exit_code == code, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lesample: error:"), result.output
    assert "Traceback" not in result.output
    for word in words:
        assert word in lines[0]


def test_not_an_image(tmp_path):
    fake = tmp_path / "scene.png"
    fake.write_text("not a png\n")
    _check(invoke("perceive", fake, "-H", 0.3), FORMAT_ERROR, str(fake), "not an image")


def test_missing_image(tmp_path):
    _check(invoke("perceive", tmp_path / "nope.png", "-H", 0.3), FILE_ERROR, "nope.png")


def test_wrong_size_image(captured, tmp_path):
    png = tmp_path / "small.png"
    with Image.open(captured["clear"][1]) as img:
        img.resize((320, 240)).save(png)
    shutil.copy(sidecar_path(captured["clear"][1]), sidecar_path(png))
    _check(invoke("perceive", png, "-H", 0.3), FORMAT_ERROR, "small.npz", "shape")


def test_mismatched_sidecar(captured, tmp_path):
    png = tmp_path / "mixed.png"
    shutil.copy(captured["clear"][1], png)
    shutil.copy(sidecar_path(captured["hidden"][1]), sidecar_path(png))
    _check(invoke("perceive", png, "-H", 0.3), FORMAT_ERROR, "mixed.npz", "does not belong")


def test_corrupt_sidecar(captured, tmp_path):
    png = tmp_path / "broken.png"
    shutil.copy(captured["clear"][1], png)
    sidecar_path(png).write_bytes(b"PK\x03\x04 garbage")
    _check(invoke("perceive", png, "-H", 0.3), FORMAT_ERROR, "broken.npz")


def test_corrupt_weights(captured, tmp_path):
    weights = tmp_path / "weights.pt"
    weights.write_bytes(SHIPPED_WEIGHTS.read_bytes()[:5000])
    _check(invoke("perceive", captured["clear"][1], "-H", 0.3, "--weights", weights),
           FORMAT_ERROR, str(weights), "not a torch weights file")


def test_wrong_shaped_weights(captured, tmp_path, catalogue):
    weights = tmp_path / "wide.pt"
    data = torch.load(SHIPPED_WEIGHTS, weights_only=True)
    data["state_dict"] = CropNet(len(catalogue.names), width=8).state_dict()
    torch.save(data, weights)
    _check(invoke("perceive", captured["clear"][1], "-H", 0.3, "--weights", weights),
           FORMAT_ERROR, str(weights), "do not fit")


def test_weights_of_the_half_resolution_segmenter_are_refused(captured, tmp_path):
    """Weights from before 2026-12-15 (no ``input`` recorded) fit the network's shapes but not
    its input: a one-line error, not a wrong segmentation."""
    weights = tmp_path / "old.pt"
    data = torch.load(SHIPPED_WEIGHTS, weights_only=True)
    del data["segmenter"]["input"]
    torch.save(data, weights)
    _check(invoke("perceive", captured["clear"][1], "-H", 0.3, "--weights", weights),
           FORMAT_ERROR, str(weights), "half-resolution images", "retrain")


def test_missing_weights(captured, tmp_path):
    _check(invoke("perceive", captured["clear"][1], "-H", 0.3, "--weights", tmp_path / "w.pt"),
           FILE_ERROR, "w.pt")


def test_image_and_scene_together_is_a_usage_error(captured):
    result = invoke("perceive", captured["clear"][1], "--scene", "s1", "-H", 0.3)
    assert result.exit_code == 2 and "either IMAGE or --scene" in result.output


# --- a camera's files: the PNG alone, depth as PNG or .npy, a camera file -------------------

def _alone(captured, tmp_path, name="alone"):
    """The clear scene's PNG without its sidecar, and the sidecar's depth and camera."""
    png = tmp_path / f"{name}.png"
    shutil.copy(captured["clear"][1], png)
    with np.load(sidecar_path(captured["clear"][1])) as side:
        return png, side["depth"].copy(), side["K"].copy(), side["T_world_cam"].copy()


def test_perceive_finds_the_objects_in_a_png_without_its_sidecar(captured, tmp_path):
    png = tmp_path / "alone.png"
    shutil.copy(captured["hidden"][1], png)  # two items seen, a third hidden under one
    out = tmp_path / "belief.json"
    result = invoke("perceive", png, "-H", 0.3, "--seed", 1, "-o", out)
    assert result.exit_code == 0, result.output
    belief = load_belief(str(out))
    assert sorted(belief.ids()) == ["d1", "d2"]
    assert sorted(belief.top(o) for o in belief.ids()) == ["cracker_box", "potted_meat_can"]
    assert abs(belief.entropy - 0.3) < 0.005
    assert belief.provenance["mode"] == "rgb"


@pytest.mark.xfail(strict=True, reason="without depth the segmenter trained with the votes "
                   "merges the red gelatin box into the red cracker box it lies on (the weights "
                   "before split it off, with a piece of the box; docs/perception.md)")
def test_rgb_alone_splits_a_stack_of_two_red_boxes(captured, tmp_path):
    """The red gelatin box lying on the red cracker box: two objects, without depth too."""
    png, *_ = _alone(captured, tmp_path)
    out = tmp_path / "belief.json"
    assert invoke("perceive", png, "-H", 0.3, "-o", out).exit_code == 0
    assert len(load_belief(str(out)).objects) == 5


def _structure(belief) -> tuple:
    """A belief up to its objects' names: classes, and what rests on what."""
    top = {o: belief.top(o) for o in belief.ids()}
    return (sorted(top.values()),
            sorted((top[o], top.get(s, s)) for o, s in belief.graph.support.items()))


def _perceived(png, tmp_path, *options):
    out = tmp_path / f"belief{len(list(tmp_path.glob('belief*.json')))}.json"
    result = invoke("perceive", png, *options, "-H", 0.0, "-o", out)
    assert result.exit_code == 0, result.output
    belief = load_belief(str(out))
    assert belief.provenance["mode"] == "rgb-d"
    return belief


def _camera_file(tmp_path, K, pose):
    cam = tmp_path / "camera.yaml"
    cam.write_text(f"fx: {K[0, 0]}\nfy: {K[1, 1]}\ncx: {K[0, 2]}\ncy: {K[1, 2]}\n"
                   f"T_world_cam: {pose.tolist()}\n")
    return cam


def test_perceive_with_depth_png_and_camera_file(captured, tmp_path):
    """Depth as a 16-bit PNG in millimetres gives what the exact depth in metres gives."""
    from lesample.detector.inputs import save_depth_png

    png, depth, K, pose = _alone(captured, tmp_path)
    depth_png, exact = tmp_path / "depth.png", tmp_path / "depth_m.npy"
    save_depth_png(depth_png, depth)
    np.save(exact, depth)
    cam = _camera_file(tmp_path, K, pose)
    belief = _perceived(png, tmp_path, "--depth", depth_png, "--camera", cam)
    assert sorted(belief.ids()) == [f"d{k}" for k in range(1, len(belief.objects) + 1)]
    assert len(belief.objects) >= 5
    assert _structure(belief) == _structure(_perceived(png, tmp_path, "--depth", exact,
                                                       "--camera", cam))


def test_perceive_with_npy_depth_in_millimetres(captured, tmp_path):
    png, depth, K, _ = _alone(captured, tmp_path)
    mm, metres = tmp_path / "depth.npy", tmp_path / "depth_m.npy"
    np.save(mm, depth * 1000.0)
    np.save(metres, depth)
    intrinsics = f"{K[0, 0]},{K[1, 1]},{K[0, 2]},{K[1, 2]}"
    belief = _perceived(png, tmp_path, "--depth", mm, "--depth-units", "mm",
                        "--intrinsics", intrinsics)
    assert _structure(belief) == _structure(_perceived(png, tmp_path, "--depth", metres,
                                                       "--intrinsics", intrinsics))


def test_rgb_d_finds_the_clear_scenes_items_and_their_stack(captured, tmp_path):
    """The cracker box's top face, around the gelatin box on it, and its front face are one
    instance (the centre votes join them; until 2026-12-15 this test was a strict xfail),
    and the gelatin box its own (its top stands higher: split_levels)."""
    png, depth, K, pose = _alone(captured, tmp_path)
    np.save(tmp_path / "depth.npy", depth)
    belief = _perceived(png, tmp_path, "--depth", tmp_path / "depth.npy",
                        "--camera", _camera_file(tmp_path, K, pose))
    assert len(belief.objects) == 5
    scene = load_scene(str(captured["clear"][0]))
    # the same classes and the same structure, up to the names: one stack, one item in the box
    assert sorted(belief.top(o) for o in belief.ids()) == sorted(scene.classes.values())
    stacked = [o for o in belief.ids() if belief.graph.support[o] not in ("table", "box")]
    assert [belief.top(o) for o in stacked] == ["gelatin_box"]
    assert belief.top(belief.graph.support[stacked[0]]) == "cracker_box"
    boxed = [o for o in belief.ids() if belief.graph.support[o] == "box"]
    assert [belief.top(o) for o in boxed] == ["potted_meat_can"]


@pytest.mark.parametrize("name, content, words", [
    ("depth.png", b"\x89PNG\r\n\x1a\n broken", ("not a PNG depth image",)),
    ("depth.npy", b"\x93NUMPY garbage", ("not a numpy .npy depth array",)),
    ("small.npy", None, ("depth is 320x240, the image 640x480",)),
    ("rgb.png", "rgb", ("16-bit",)),
])
def test_a_corrupted_depth_file_is_one_line(captured, tmp_path, name, content, words):
    png, depth, *_ = _alone(captured, tmp_path)
    bad = tmp_path / name
    if content is None:
        np.save(bad, depth[::2, ::2])
    elif content == "rgb":
        shutil.copy(png, bad)
    else:
        bad.write_bytes(content)
    _check(invoke("perceive", png, "--depth", bad, "-H", 0.3), FORMAT_ERROR, str(bad), *words)


def test_a_missing_depth_file_is_a_file_error(captured, tmp_path):
    png, *_ = _alone(captured, tmp_path)
    _check(invoke("perceive", png, "--depth", tmp_path / "none.png", "-H", 0.3), FILE_ERROR,
           "none.png", "no such depth file")


@pytest.mark.parametrize("name, text, words", [
    ("cam.yaml", "fx: [1, 2\n", ("not a YAML/JSON camera file",)),
    ("cam.json", "{\"fx\": 500,", ("not a YAML/JSON camera file",)),
    ("cam.yaml", "fx: 500\nfy: 500\ncx: 320\n", ("missing cy",)),
    ("cam.yaml", "K: [[1, 0], [0, 1]]\n", ("K must be 3x3",)),
    ("cam.yaml", "- 1\n- 2\n", ("a camera file is a mapping",)),
])
def test_a_corrupted_camera_file_is_one_line(captured, tmp_path, name, text, words):
    png, *_ = _alone(captured, tmp_path)
    bad = tmp_path / name
    bad.write_text(text)
    _check(invoke("perceive", png, "--camera", bad, "-H", 0.3), FORMAT_ERROR, str(bad), *words)


def test_bad_intrinsics_option_is_one_line(captured, tmp_path):
    png, *_ = _alone(captured, tmp_path)
    _check(invoke("perceive", png, "--intrinsics", "500,500", "-H", 0.3), FORMAT_ERROR,
           "--intrinsics")
