"""Scene and belief files: round trips, and every schema violation named clearly."""

import json

import pytest
import yaml

from lesample.core.belief import belief_dict, dump_belief, load_belief, parse_belief
from lesample.errors import FormatError
from lesample.loop.perception import belief_from_detections
from lesample.core.scene import SHIPPED, dump_scene, load_scene, parse_scene
from lesample.sim.synthetic import SyntheticDetector

SCENE = {"format": "lesample-scene", "version": 1, "name": "t", "box": {"slots": 2},
         "items": [{"id": "o1", "class": "sugar_box", "support": "table", "xy": [0, 0.4]},
                   {"id": "o2", "class": "gelatin_box", "support": "o1"}]}


def scene_with(**changes):
    data = json.loads(json.dumps(SCENE))
    for key, value in changes.items():
        index, field = key.split("__")
        data["items"][int(index[1:])][field] = value
    return data


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenes_round_trip(name):
    scene = load_scene(name)
    assert len(scene.items) == 8 and scene.box_slots == 4
    assert parse_scene(yaml.safe_load(dump_scene(scene)), "again") == scene


def test_shipped_scenes_have_the_stacks_the_experiment_needs(catalogue):
    heights, light_on_heavy, heavy_on_light = [], 0, 0
    for name in SHIPPED:
        graph = load_scene(name).graph
        classes = load_scene(name).classes
        for obj, below in graph.support.items():
            if below in graph.support:
                top_heavy, below_heavy = (catalogue.is_heavy(classes[o]) for o in (obj, below))
                light_on_heavy += not top_heavy and below_heavy
                heavy_on_light += top_heavy and not below_heavy
        for obj in graph.objects:
            depth, o = 1, obj
            while graph.support[o] in graph.support:
                depth, o = depth + 1, graph.support[o]
            heights.append(depth)
    assert max(heights) >= 3 and 2 in heights
    assert light_on_heavy and heavy_on_light


@pytest.mark.parametrize("change, message", [
    ({"i1__class": "banana"}, "unknown class 'banana'"),
    ({"i1__id": "o1"}, "duplicate item id 'o1'"),
    ({"i1__support": "o2"}, "rests on itself"),
    ({"i0__support": "o2"}, "support cycle"),
    ({"i1__support": "o9"}, "'o9', which does not exist"),
])
def test_bad_scenes_are_named(change, message):
    with pytest.raises(FormatError) as err:
        parse_scene(scene_with(**change), "bad.yaml")
    assert message in str(err.value) and str(err.value).startswith("bad.yaml: ")


def test_too_few_slots_for_the_heavy_items():
    data = scene_with(i1__class="cracker_box")
    data["box"]["slots"] = 1
    with pytest.raises(FormatError, match="2 heavy items .* only 1 box slots"):
        parse_scene(data, "s.yaml")


def belief_data(catalogue):
    scene = load_scene("s2")
    detections = SyntheticDetector(catalogue).detect(scene)
    return belief_dict(belief_from_detections(detections, catalogue, 4, 0.4, "confuse", 2))


def test_belief_round_trip(tmp_path, catalogue):
    data = belief_data(catalogue)
    path = tmp_path / "b.json"
    path.write_text(json.dumps(data))
    belief = load_belief(str(path))
    assert belief.entropy == pytest.approx(0.4, abs=1e-4)
    assert json.loads(dump_belief(belief)) == data


def corrupt(data, edit):
    data = json.loads(json.dumps(data))
    edit(data)
    return data


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["objects"][0]["probs"].update(sugar_box=-0.1), "non-negative"),
    (lambda d: d["objects"][1]["probs"].update(sugar_box=0.5), "sum to"),
    (lambda d: d["objects"][0]["probs"].update(banana=0.0), "unknown class 'banana'"),
    (lambda d: d["objects"][0].update(support=d["objects"][1]["id"]), "support cycle"),
    (lambda d: d.update(entropy=0.9), "recorded entropy"),
    (lambda d: d.update(version=7), "version 7"),
])
def test_bad_beliefs_are_named(catalogue, edit, message):
    data = corrupt(belief_data(catalogue), edit)  # in s2, o2 rests on o1
    with pytest.raises(FormatError) as err:
        parse_belief(data, "b.json")
    assert message in str(err.value)
