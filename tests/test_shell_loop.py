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


# --- what a person sees: the live view ------------------------------------------------------

def run_in_terminal(*args, rows=24, cols=80, timeout=120):
    """The bytes a terminal of rows x cols receives from ``lesample *args``, and the seconds
    until the first visible one."""
    import fcntl
    import pty
    import select
    import struct
    import termios
    import time

    pid, fd = pty.fork()
    if pid == 0:  # the child: lesample on the terminal
        os.environ.update(COLUMNS=str(cols), LINES=str(rows), TERM="xterm")
        os.execv(sys.executable, [sys.executable, "-m", "lesample", *args])
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    start, first, out = time.monotonic(), None, b""
    while time.monotonic() - start < timeout:
        ready, _, _ = select.select([fd], [], [], 0.05)
        if not ready:
            continue
        try:
            chunk = os.read(fd, 65536)
        except OSError:
            break
        if not chunk:
            break
        if first is None and chunk.strip():
            first = time.monotonic() - start
        out += chunk
    os.waitpid(pid, 0)
    return out.decode("utf-8", "replace"), first


def test_the_live_view_logs_every_event_and_shows_something_at_once():
    import re

    out, first = run_in_terminal("loop", "--scene", "s3", "--entropy", "0.5", "--sim", "symbolic")
    assert first is not None and first < 3.0  # measured 0.8 s on 2 idle cores
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", out)
    assert "starting" in text.split("perceived")[0]  # the first frame, before any work
    # each event is printed once, as a line of the log (the live region is redrawn)
    lines = [ln for ln in text.replace("\r", "\n").split("\n")
             if not re.match(r"^[✓› ]?\s*\d+\. ", ln)]  # not the plan window's lines
    for pattern in (r"perceived 8 objects", r"expected \w+: mistake 1\b", r"expected \w+: mistake 2\b",
                    r"\(pick o6\)"):
        logged = [ln for ln in lines if re.search(pattern, ln)]
        assert len(logged) == 1, (pattern, logged)
    assert "goal reached" in text


def test_the_live_region_fits_an_80_by_24_terminal():
    from rich.console import Console

    from lesample.cli.view import LoopView
    from lesample.core.catalogue import default_catalogue
    from lesample.core.scene import load_scene
    from lesample.loop.perception import belief_from_detections
    from lesample.methods.base import Decision
    from lesample.domains.grocery import Action
    from lesample.sim.synthetic import SyntheticDetector

    catalogue = default_catalogue()
    scene = load_scene("s3")
    belief = belief_from_detections(SyntheticDetector(catalogue).detect(scene), catalogue, 4,
                                    0.5, "confuse", 1)
    console = Console(width=80, height=24, file=open(os.devnull, "w"), force_terminal=True)
    view = LoopView(console, "lesample on s3  H = 0.5")
    plan = [Action.parse(f"(pick o{k % 8 + 1})") for k in range(30)]
    view("plan", {"decision": Decision({o: "sugar_box" for o in belief.ids()}, plan),
                  "belief": belief})
    view.belief = belief
    lines = console.render_lines(view._render(), console.options, pad=False)
    assert len(lines) <= 23 and all(sum(len(seg.text) for seg in ln) <= 80 for ln in lines)


# --- a run, kept and replayed; a scene, previewed -------------------------------------------

def test_the_run_record_keeps_each_step_and_its_plan(tmp_path):
    out = tmp_path / "run.json"
    assert run_cli("loop", "--scene", "s3", "--entropy", "0.5", "--sim", "symbolic", "-q",
                   "--json-out", out).returncode == 0
    result = json.loads(out.read_text())["result"]
    assert len(result["plans"]) == result["decisions"] >= 2
    assert len(result["step_times"]) == len(result["trace"]) == result["actions"]
    for step in result["trace"]:
        plan = result["plans"][step["plan"]]
        assert step["action"] in plan["actions"] and set(plan["hypothesis"]) >= {"o1", "o8"}
        assert step["observation"]["action"] == step["action"]
    times = [t["at"] for t in result["step_times"]]
    assert times == sorted(times) and times[-1] <= result["episode_time"]


def test_replay_renders_a_record_with_an_overlay(tmp_path):
    import imageio.v2 as imageio

    out = tmp_path / "run.json"
    run_cli("loop", "--scene", "s1", "--entropy", "0.3", "--sim", "symbolic", "-q",
            "--json-out", out)
    record = json.loads(out.read_text())
    record["result"]["trace"] = record["result"]["trace"][:2]  # a pick and a pack: quick
    out.write_text(json.dumps(record))
    done = run_cli("replay", out, "--record", tmp_path / "run.gif")
    assert done.returncode == 0, done.stderr
    frames = imageio.mimread(tmp_path / "run.gif")
    assert len(frames) > 10
    band = frames[-1][:18]
    assert band.mean() < 60 and band.max() > 200  # white text on the dark band
    bad = run_cli("replay", tmp_path / "run.gif", "--record", tmp_path / "again.gif")
    assert bad.returncode == errors.FILE_ERROR or bad.returncode == errors.FORMAT_ERROR
    assert not (tmp_path / "again.gif").exists()


def test_replay_walks_the_last_looks_and_skips_failed_decisions():
    from lesample.cli.replay import _stance, _steps
    from lesample.errors import FormatError
    from lesample.sim.stance import Stance

    trace = [{"action": "(pick o1)"}, {"decision": "failed", "error": "timeout"},
             {"look": [0.0, -0.2, 0.0], "robot_time": 0.9, "found": []}]
    steps = _steps({"result": {"trace": trace}}, "run.json")
    assert [s.get("action") for s in steps] == ["(pick o1)", None]
    assert _stance(steps[1]) == Stance(0.0, -0.2, 0.0)
    for bad in ("home", [float("nan"), 0.0, 0.0]):
        with pytest.raises(FormatError, match="expected each step to have an 'action'"):
            _steps({"result": {"trace": [{"look": bad}]}}, "run.json")


def test_show_previews_a_scene(tmp_path):
    from PIL import Image

    done = run_cli("show", "s3", "-o", tmp_path / "s3.png")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert Image.open(tmp_path / "s3.png").size == (480, 360)
    bad = run_cli("show", "s3", "-o", tmp_path / "s3.jpg")
    assert bad.returncode == errors.FILE_ERROR and not (tmp_path / "s3.jpg").exists()
