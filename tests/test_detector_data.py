"""A user's labelled images: a Pascal VOC folder and a COCO file, made here from renders,
train the classifier (``train-detector --data``) and are scored (``evaluate-detector``)."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from lesample.cli import main
from lesample.detector.datasets import write_coco, write_voc
from lesample.detector.scenes import scenes
from lesample.errors import FORMAT_ERROR


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def renders():
    return list(scenes("test", 3, 11, items=(4, 7)))


@pytest.fixture(scope="module")
def voc(renders, catalogue, tmp_path_factory):
    folder = tmp_path_factory.mktemp("voc")
    write_voc(folder, renders, catalogue.names)
    return folder


@pytest.fixture(scope="module")
def coco(renders, catalogue, tmp_path_factory):
    """A COCO file whose labels are not the catalogue's names: a class map maps them."""
    path = tmp_path_factory.mktemp("coco") / "annotations.json"
    write_coco(path, renders, catalogue.names)
    data = json.loads(path.read_text())
    for c in data["categories"]:
        c["name"] = "ycb-" + c["name"].replace("_", "-")
    data["categories"].append({"id": 99, "name": "banana"})
    path.write_text(json.dumps(data))
    mapping = path.parent / "classes.yaml"
    mapping.write_text("".join(f"ycb-{c.replace('_', '-')}: {c}\n" for c in catalogue.names)
                       + "banana: null\n")
    return path, mapping


def test_a_voc_folder_trains_and_evaluates(voc, tmp_path):
    weights = tmp_path / "voc.pt"
    result = invoke("train-detector", "--data", voc, "--epochs", 2, "-o", weights)
    assert result.exit_code == 0, result.output
    assert weights.is_file()
    out = tmp_path / "eval"
    result = invoke("evaluate-detector", "--data", voc, "--weights", weights, "-o", out)
    assert result.exit_code == 0, result.output
    assert "precision" in result.output and "ECE" in result.output
    summary = json.loads((out / "results.json").read_text())
    assert summary["images"] == 3 and summary["true_instances"] > 0
    assert summary["detection_f1"] > 0.5
    assert set(summary["per_class"]) == set(summary["confusion_axes"][:-1])
    assert (out / "reliability.png").stat().st_size > 1000
    assert (out / "confusion.png").stat().st_size > 1000


def test_a_coco_file_with_a_class_map_trains_and_evaluates(coco, tmp_path):
    path, mapping = coco
    weights = tmp_path / "coco.pt"
    result = invoke("train-detector", "--data", path, "--classes", mapping, "--epochs", 1,
                    "-o", weights)
    assert result.exit_code == 0, result.output
    result = invoke("evaluate-detector", "--data", path.parent, "--classes", mapping,
                    "--weights", weights, "-o", tmp_path / "eval")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "eval" / "results.json").read_text())
    assert summary["matched"] > 0 and summary["ece_top1"] is not None


def test_an_unmapped_label_is_one_line(coco, tmp_path):
    path, _ = coco
    result = invoke("evaluate-detector", "--data", path)
    assert result.exit_code == FORMAT_ERROR, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "--classes" in lines[0] and "ycb-cracker-box" in lines[0]


def test_a_broken_annotation_is_one_line(voc, tmp_path):
    import shutil

    broken = tmp_path / "voc"
    shutil.copytree(voc, broken)
    next((broken / "Annotations").glob("*.xml")).write_text("<annotation><object>")
    result = invoke("evaluate-detector", "--data", broken)
    assert result.exit_code == FORMAT_ERROR, result.output
    assert len(result.output.strip().splitlines()) == 1 and "Pascal VOC" in result.output


def test_evaluate_renders_writes_the_scores(tmp_path):
    result = invoke("evaluate-detector", "--scenes", 2, "--seed", 5, "-o", tmp_path)
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "results.json").read_text())
    assert summary["mode"] == "rgb-d" and summary["supports_checked"] > 0
    stacking = summary["recall_by_stacking"]
    assert sum(b["true"] for b in stacking.values()) == summary["true_instances"]
    assert 0 <= summary["supports_with_support_unfound"] <= summary["supports_checked"]
    assert summary["supports_right_when_support_found"] >= summary["supports_right"]
    assert "recall by stacking" in result.output
    apart = summary["detection_lower_items_apart"]
    assert apart["true"] == stacking["rest"]["true"] and "without the items under" in result.output


def test_your_own_images_keep_the_no_item_output_of_the_base_weights(voc, tmp_path, catalogue):
    """Weights with the "no item" output (``--no-item``), fine-tuned on a user's boxes (all
    items), keep it; ``--no-item`` itself trains on renders, not with ``--data``."""
    import torch

    from lesample.detector.net import load_classifier

    base = load_classifier(None, catalogue.names)
    last = base.net.head[-1]
    wider = torch.nn.Linear(last.in_features, last.out_features + 1)
    with torch.no_grad():
        wider.weight[:-1], wider.bias[:-1] = last.weight, last.bias
    base.net.head[-1], base.not_an_item = wider, True
    base.save(tmp_path / "base.pt")
    out = tmp_path / "mine.pt"
    result = invoke("train-detector", "--data", voc, "--base", tmp_path / "base.pt",
                    "--epochs", 1, "-o", out)
    assert result.exit_code == 0, result.output
    tuned = load_classifier(out, catalogue.names)
    assert tuned.not_an_item and tuned.net.head[-1].out_features == len(catalogue.names) + 1
    result = invoke("train-detector", "--data", voc, "--no-item", "-o", tmp_path / "x.pt")
    assert result.exit_code == 2 and "--no-item" in result.output
    assert not (tmp_path / "x.pt").exists()
