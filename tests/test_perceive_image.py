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
from lesample.detector.model import ImageDetector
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


def test_an_uncovered_item_joins_the_belief_during_the_loop(tmp_path):
    catalogue = default_catalogue()
    scene = load_scene(str(write_scene(tmp_path, HIDDEN_SCENE, "hidden")), catalogue)
    world = StaticWorld(scene, catalogue)
    planner = TaskPlanner(PlannerOptions(), catalogue)
    events = []
    try:
        ctx = MethodContext(planner, catalogue, np.random.default_rng(0), {})
        episode = Episode(world, ImageDetector(catalogue), method("lesample")(ctx), catalogue,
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


def test_missing_sidecar(captured, tmp_path):
    png = tmp_path / "alone.png"
    shutil.copy(captured["clear"][1], png)
    _check(invoke("perceive", png, "-H", 0.3), FILE_ERROR, "alone.npz", "no sidecar")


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


def test_missing_weights(captured, tmp_path):
    _check(invoke("perceive", captured["clear"][1], "-H", 0.3, "--weights", tmp_path / "w.pt"),
           FILE_ERROR, "w.pt")


def test_image_and_scene_together_is_a_usage_error(captured):
    result = invoke("perceive", captured["clear"][1], "--scene", "s1", "-H", 0.3)
    assert result.exit_code == 2 and "either IMAGE or --scene" in result.output
