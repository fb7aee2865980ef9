"""Generated scenes (``lesample scene generate``): valid, solvable, what was asked for, on the
table; out-of-range requests are one line and exit 2, and write nothing."""

from __future__ import annotations

import pytest
import yaml

from lesample import errors
from lesample.core.generate import SceneSpec, generate, parse_slots
from lesample.core.scene import load_scene, parse_scene, scene_dict
from lesample.domains.grocery import apply, arrangement_errors, goal_reached, violation
from lesample.errors import BadArgument, FormatError
from lesample.loop.planning import TaskPlanner
from lesample.sim import layout
from tests.conftest import run_cli
from tests.test_cli import one_line_error

SPECS = [SceneSpec(8, 4, (2, 2), 3, 0), SceneSpec(12, 6, (2, 3), 2, 1),
         SceneSpec(20, 9, (3, 3), 3, 2), SceneSpec(30, 9, (3, 3), 4, 3),
         SceneSpec(50, 9, (3, 3), 4, 4), SceneSpec(50, 25, (5, 5), 1, 5),
         SceneSpec(50, 1, (1, 1), 2, 6)]


def heights(graph) -> list[int]:
    out = []
    for obj in graph.objects:
        depth, below = 1, graph.support[obj]
        while below in graph.support:
            depth, below = depth + 1, graph.support[below]
        out.append(depth)
    return out


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: f"{s.items}items-{s.heavy}heavy")
def test_generated_scenes_are_valid_and_what_was_asked(spec, catalogue):
    scene = generate(spec, catalogue)
    again = parse_scene(yaml.safe_load(yaml.safe_dump(scene_dict(scene))), "t", catalogue)
    assert again == scene
    assert len(scene.items) == spec.items and scene.box_slots == spec.slots
    assert scene.box_grid == spec.grid
    assert sum(catalogue.is_heavy(i.cls) for i in scene.items) == spec.heavy
    assert max(heights(scene.graph)) <= spec.stack
    half_x, half_y = layout.TABLE_SIZE[0] / 2, layout.TABLE_SIZE[1] / 2
    for item in scene.items:
        assert (item.xy is not None) == (item.on == "table")
        if item.xy:
            assert abs(item.xy[0]) < half_x and abs(item.xy[1]) < half_y  # on the table
            assert abs(item.xy[1]) > layout.BOX_OUTER[1] / 2  # beside the tote
    assert generate(spec, catalogue) == scene  # seeded


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: f"{s.items}items-{s.heavy}heavy")
def test_generated_scenes_are_solvable(spec, catalogue):
    scene = generate(spec, catalogue)
    heavy = {o: catalogue.is_heavy(c) for o, c in scene.classes.items()}
    graph = scene.graph
    planner = TaskPlanner(catalogue=catalogue)
    for action in planner.solve(graph, scene.classes):
        assert violation(graph, action, heavy, strict=True) is None
        graph = apply(graph, action)
    assert goal_reached(graph) and arrangement_errors(graph, heavy) == []


def test_stacks_of_every_height_up_to_four_occur(catalogue):
    seen = set()
    for seed in range(5):
        seen |= set(heights(generate(SceneSpec(30, 9, (3, 3), 4, seed), catalogue).graph))
    assert seen == {1, 2, 3, 4}


@pytest.mark.parametrize("text, grid", [("3x3", (3, 3)), ("9", (3, 3)), ("2X4", (2, 4)),
                                        ("4", (2, 2)), ("7", (1, 7)), ("25", (5, 5))])
def test_slots_as_a_grid_or_a_count(text, grid):
    assert parse_slots(text) == grid


@pytest.mark.parametrize("text", ["0", "26", "6x1", "0x3", "3x", "abc", "-2"])
def test_bad_slots(text):
    with pytest.raises(BadArgument):
        parse_slots(text)


def test_a_grid_must_hold_the_slots(catalogue):
    data = scene_dict(generate(SPECS[0], catalogue))
    data["box"]["grid"] = [3, 3]
    with pytest.raises(FormatError, match="3 x 3 grid has 9 slots, not 4"):
        parse_scene(data, "t")


def test_the_command_writes_a_scene_the_loop_runs(tmp_path):
    out = tmp_path / "s20.yaml"
    done = run_cli("scene", "generate", "--items", "20", "--heavy", "9", "--slots", "3x3",
                   "--stacks", "3", "--seed", "1", "-o", out)
    assert done.returncode == 0, done.stderr
    scene = load_scene(str(out))
    assert len(scene.items) == 20 and scene.box_grid == (3, 3)
    assert out.read_text().startswith("# Generated: lesample scene generate --items 20")
    loop = run_cli("loop", "--scene", out, "--entropy", "0.3", "--sim", "symbolic", "-q")
    assert loop.returncode == 0, loop.stderr


@pytest.mark.parametrize("args, fragment", [
    (["--items", "51"], "--items 51: must be 1..50"),
    (["--items", "0"], "--items 0"),
    (["--items", "10", "--heavy", "0"], "--heavy 0: must be 1..9"),
    (["--items", "10", "--heavy", "10"], "--heavy 10: must be 1..9"),
    (["--items", "3", "--heavy", "4"], "--heavy 4: must be 1..3"),
    (["--items", "10", "--slots", "6x6"], "--slots '6x6'"),
    (["--items", "10", "--slots", "30"], "--slots 30"),
    (["--items", "10", "--stacks", "5"], "--stacks 5"),
    (["--items", "10", "--stacks", "0"], "--stacks 0"),
    (["--items", "10", "--seed", "-1"], "--seed -1"),
    (["--items", "10", "--heavy", "4", "--slots", "1x4", "--physical"],
     "--slots 1x4 with --physical: the physical tote for 4 slots is 2x2"),
    (["--items", "20", "--slots", "4x4", "--physical"], "at most 9 slots"),
])
def test_out_of_range_is_one_line_and_no_file(tmp_path, args, fragment):
    out = tmp_path / "scene.yaml"
    done = run_cli("scene", "generate", *args, "-o", out)
    one_line_error(done, errors.USAGE, fragment)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def _readme_block(tmp_path, physical: bool):
    import re
    import subprocess
    import sys
    from pathlib import Path

    from tests.conftest import ROOT

    blocks = re.findall(r"```sh\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    block = [b for b in blocks if "lesample scene generate" in b
             and ("--physical" in b) == physical][0]
    script = block.replace("lesample ", f"{sys.executable} -m lesample ")
    return subprocess.run(["bash", "-c", f"set -e\n{script}"], cwd=tmp_path,
                          capture_output=True, text=True,
                          env={"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin"})


@pytest.mark.slow
def test_the_readmes_physical_scene_example_packs_it(tmp_path):
    """The README's --physical block runs as written: the Digit packs the generated scene."""
    done = _readme_block(tmp_path, physical=True)
    assert done.returncode == 0, done.stderr
    assert "success" in done.stdout and "yes" in done.stdout


def test_the_readmes_scale_example_runs(tmp_path):
    """The README's block with 'lesample scene generate' runs as written."""
    done = _readme_block(tmp_path, physical=False)
    assert done.returncode == 0, done.stderr
    assert "success" in done.stdout and "yes" in done.stdout


@pytest.mark.parametrize("args", [
    ["--items", "20", "--heavy", "9", "--slots", "3x3", "--stacks", "3", "--seed", "1"],
    ["--items", "8", "--heavy", "4", "--slots", "2x2", "--stacks", "2", "--seed", "3"],
])
def test_a_physical_scene_stands_on_the_table_within_reach(tmp_path, catalogue, args):
    """--physical: every stack stands (each item no wider than the one below, and the
    simulator settles it as written), every table item is on the table and within reach."""
    from lesample.sim.scene_layout import check_layout, fits_on, settles_as_written

    out = tmp_path / "scene.yaml"
    done = run_cli("scene", "generate", *args, "--physical", "-o", out)
    assert done.returncode == 0, done.stderr
    scene = load_scene(str(out))
    assert len(scene.items) == int(args[1])
    assert sum(catalogue[i.cls].heavy for i in scene.items) == int(args[3])
    check_layout(scene, catalogue)
    for item in scene.items:
        if item.on == "table":
            assert item.xy is not None
        else:
            assert item.xy is None
            assert fits_on(catalogue[item.cls], catalogue[scene.item(item.on).cls])
    assert settles_as_written(scene)
    again = run_cli("scene", "generate", *args, "--physical", "-o", "-")
    assert again.stdout == out.read_text()  # the seed decides everything
