"""Algorithm 1 closes in the shell: update folds an observation into a belief, execute says
why it stopped, and examples/loop.sh packs s1 with the stages alone."""

import json
import os
import subprocess
import sys

import pytest

from lesample import errors
from lesample.core.belief import load_belief
from lesample.core.catalogue import default_catalogue
from lesample.core.scene import load_scene
from lesample.domains.grocery import arrangement_errors, read_hypothesis
from tests.conftest import ROOT, run_cli


def wrong_o8_belief(tmp_path):
    """s1 believed at H = 0 except o8 (a potted meat can) believed a tuna can."""
    data = json.loads(run_cli("perceive", "--scene", "s1", "--entropy", "0.0").stdout)
    data["objects"][7]["probs"] = {c: float(c == "tuna_fish_can") for c in data["classes"]}
    data.pop("entropy")
    path = tmp_path / "belief.json"
    path.write_text(json.dumps(data))
    return path


def test_execute_says_why_it_stopped_and_update_folds_what_it_saw(tmp_path):
    belief = wrong_o8_belief(tmp_path)
    assert run_cli("sample", belief, "--mode", "argmax", "-o", tmp_path / "p.pddl").returncode == 0
    assert run_cli("plan", tmp_path / "p.pddl", "-o", tmp_path / "plan.txt").returncode == 0
    done = run_cli("execute", tmp_path / "plan.txt", "--state", "s1", "--sim", "symbolic",
                   "-o", tmp_path / "obs.json", "--state-out", tmp_path / "next.yaml")
    assert done.returncode == errors.VALIDATION_FAILED
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lesample: stopped: ")
    assert "plan.txt: step" in lines[0] and "saw potted_meat_can" in lines[0]
    assert "tuna_fish_can" in lines[0]
    up = run_cli("update", belief, tmp_path / "obs.json", "-o", tmp_path / "next.json")
    assert up.returncode == 0, up.stderr
    after = load_belief(str(tmp_path / "next.json"))
    assert after["o8"].observed and after.top("o8") == "potted_meat_can"
    assert max(after["o8"].probs) == 1.0
    assert after.graph.held == "o8"  # the structure is the observed one: o8 is in the hand
    assert after.graph.support == dict(load_scene(str(tmp_path / "next.yaml")).graph.support)
    # what was seen is never sampled otherwise again
    for seed in range(10):
        problem = run_cli("sample", tmp_path / "next.json", "--seed", seed).stdout
        assert read_hypothesis(problem)["o8"] == "potted_meat_can"


def test_perceive_keep_remembers_what_was_seen(tmp_path):
    belief = wrong_o8_belief(tmp_path)
    run_cli("sample", belief, "--mode", "argmax", "-o", tmp_path / "p.pddl")
    run_cli("plan", tmp_path / "p.pddl", "-o", tmp_path / "plan.txt")
    run_cli("execute", tmp_path / "plan.txt", "--state", "s1", "--sim", "symbolic",
            "-o", tmp_path / "obs.json", "--state-out", tmp_path / "next.yaml")
    run_cli("update", belief, tmp_path / "obs.json", "-o", tmp_path / "b2.json")
    again = run_cli("perceive", "--scene", tmp_path / "next.yaml", "--entropy", "0.5",
                    "--keep", tmp_path / "b2.json", "-o", tmp_path / "b3.json")
    assert again.returncode == 0, again.stderr
    kept = load_belief(str(tmp_path / "b3.json"))
    assert kept["o8"].observed and kept.top("o8") == "potted_meat_can"
    assert kept.graph.held == "o8"


@pytest.mark.parametrize("edit, fragment", [
    (lambda d: d["executed"][0].update(success="yes"), "executed[0]: success"),
    (lambda d: d["executed"][0].update(action="(fly o1)"), "executed[0]: not a grocery action"),
    (lambda d: d["executed"][-1].update(picked_class=["x"]), "picked_class"),
    (lambda d: d["executed"][-1].update(picked_class="banana"), "unknown class 'banana'"),
    (lambda d: d["executed"][-1].update(support=["o1"]), "support"),
    (lambda d: d.update(executed={}), "executed: expected a list"),
    (lambda d: d.update(format="x"), "not an observation file"),
])
def test_update_names_what_is_wrong_in_an_observation(tmp_path, edit, fragment):
    belief = wrong_o8_belief(tmp_path)
    run_cli("sample", belief, "--mode", "argmax", "-o", tmp_path / "p.pddl")
    run_cli("plan", tmp_path / "p.pddl", "-o", tmp_path / "plan.txt")
    run_cli("execute", tmp_path / "plan.txt", "--state", "s1", "--sim", "symbolic",
            "-o", tmp_path / "obs.json")
    data = json.loads((tmp_path / "obs.json").read_text())
    edit(data)
    (tmp_path / "bad.json").write_text(json.dumps(data))
    out = tmp_path / "next.json"
    done = run_cli("update", belief, tmp_path / "bad.json", "-o", out)
    assert done.returncode == errors.FORMAT_ERROR, done.stderr
    line, = done.stderr.strip().splitlines()
    assert line.startswith("lesample: error: ") and "bad.json" in line and fragment in line, line
    assert not out.exists()


def run_loop_sh(tmp_path, *args):
    env = {**os.environ, "LESAMPLE": f"{sys.executable} -m lesample"}
    return subprocess.run(["sh", str(ROOT / "examples" / "loop.sh"), *args],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)


@pytest.mark.parametrize("entropy, seed", [("0.6", "0"), ("0.8", "3")])
def test_the_shell_loop_packs_s1(tmp_path, entropy, seed):
    done = run_loop_sh(tmp_path, "--scene", "s1", "--sim", "symbolic", "--entropy", entropy,
                       "--seed", seed, "--dir", "run")
    assert done.returncode == 0, done.stderr
    assert "packed in" in done.stderr
    world = load_scene(str(tmp_path / "run" / "state.yaml"))
    catalogue = default_catalogue()
    heavy = {i.id: catalogue.is_heavy(i.cls) for i in world.items}
    assert all(world.graph.is_packed(o) for o in world.graph.objects)
    assert arrangement_errors(world.graph, heavy) == []
    belief = load_belief(str(tmp_path / "run" / "belief.json"))
    truth = world.classes
    assert all(belief.top(o.id) == truth[o.id] for o in belief.objects if o.observed)


def test_the_shell_loop_stops_with_a_stages_code(tmp_path):
    done = run_loop_sh(tmp_path, "--scene", "nowhere.yaml", "--sim", "symbolic")
    assert done.returncode == errors.FILE_ERROR
    assert done.stderr.strip().splitlines() == [
        "lesample: error: nowhere.yaml: no such file"]
