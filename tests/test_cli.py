"""The command line, as a user meets it: pipelines, and every bad input as one line and an
exit code (the README's table), never a traceback and never half an output file."""

import json
import signal
import subprocess
import sys

import pytest

from lesample import errors
from lesample.core.scene import load_scene
from lesample.loop.record import RunRecord
from lesample.domains.grocery import Action, read_hypothesis
from tests.conftest import DATA, ROOT, run_cli


def one_line_error(result, code, *fragments):
    assert result.returncode == code, (result.returncode, result.stderr)
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("lesample: error: "), result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_help_lists_the_subcommands_with_examples():
    top = run_cli("--help")
    from lesample.cli import SUBCOMMANDS

    for command in SUBCOMMANDS:
        assert command in top.stdout
        sub = run_cli(command, "--help")
        assert sub.returncode == 0 and "Example" in sub.stdout


def test_the_stages_compose_in_a_shell_pipeline(tmp_path):
    plan = tmp_path / "plan.txt"
    pipeline = (f"{sys.executable} -m lesample perceive --scene s1 --entropy 0.6 -o - | "
                f"{sys.executable} -m lesample sample - --seed 2 -o - | "
                f"{sys.executable} -m lesample plan - -o {plan}")
    done = subprocess.run(pipeline, shell=True, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    text = plan.read_text()
    steps = [Action.parse(ln) for ln in text.splitlines() if ln.startswith("(")]
    assert len(steps) >= 16
    # what execute must find: the first pick of an object the hypothesis got wrong
    truth, hypothesis = load_scene("s1").classes, read_hypothesis(text)
    wrong = [k for k, a in enumerate(steps) if a.is_pick and hypothesis[a.obj] != truth[a.obj]]
    result = run_cli("execute", plan, "--state", "s1", "--sim", "symbolic",
                     "-o", tmp_path / "obs.json", "--state-out", tmp_path / "next.yaml")
    observation = json.loads((tmp_path / "obs.json").read_text())
    assert result.returncode == (errors.VALIDATION_FAILED if wrong else errors.SUCCESS)
    assert observation["valid"] == (not wrong)
    assert len(observation["executed"]) == (wrong[0] + 1 if wrong else len(steps))
    assert len(observation["remaining"]) == len(steps) - len(observation["executed"])
    assert load_scene(str(tmp_path / "next.yaml")).graph.held == (steps[wrong[0]].obj
                                                                   if wrong else None)


def test_execute_stops_at_the_first_failed_validate(tmp_path):
    belief = run_cli("perceive", "--scene", "s1", "--entropy", "0.0", "-o", "-").stdout
    data = json.loads(belief)
    wrong = data["objects"][7]  # o8, the potted meat can, believed to be a tuna can
    wrong["probs"] = {c: (1.0 if c == "tuna_fish_can" else 0.0) for c in data["classes"]}
    data.pop("entropy")
    (tmp_path / "b.json").write_text(json.dumps(data))
    problem = run_cli("sample", tmp_path / "b.json", "--mode", "argmax", "-o", "-").stdout
    plan = run_cli("plan", "-", "-o", "-", stdin=problem).stdout
    result = run_cli("execute", "-", "--state", "s1", "-o", "-", stdin=plan)
    assert result.returncode == errors.VALIDATION_FAILED
    observation = json.loads(result.stdout)
    assert observation["observation"]["action"].startswith("(pick o8")
    assert observation["observation"]["picked_class"] == "potted_meat_can"


@pytest.mark.slow
def test_loop_writes_its_record(tmp_path):
    out = tmp_path / "run.json"
    result = run_cli("loop", "--scene", "s2", "--entropy", "0.4", "--seed", "1", "--json-out", out)
    assert result.returncode == 0, result.stderr
    record = RunRecord.from_dict(json.loads(out.read_text()), str(out))
    assert record.result["success"] and record.seed == 1
    assert (record.sim, record.perception) == ("pybullet", "detector")  # the defaults
    assert "success" in result.stdout and "plan calls" in result.stdout


@pytest.fixture
def files(tmp_path):
    (tmp_path / "bad.yaml").write_text("format: lesample-scene\nitems: [unclosed\n")
    (tmp_path / "bad.json").write_text('{"format": "lesample-belief", ')
    (tmp_path / "latin1.yaml").write_bytes(b"name: caf\xe9\n")
    (tmp_path / "unknown.yaml").write_text(
        (ROOT / "problems" / "s1.yaml").read_text().replace("pudding_box", "banana"))
    belief = json.loads(run_cli("perceive", "--scene", "s1", "--entropy", "0.3").stdout)
    belief["objects"][0]["probs"]["sugar_box"] += 0.2
    (tmp_path / "sum.json").write_text(json.dumps(belief))
    (tmp_path / "broken.pddl").write_text("(define (problem p) (:domain grocery) (:init")
    return tmp_path


@pytest.mark.parametrize("args, code, fragments", [
    (["perceive", "--scene", "{d}/missing.yaml", "--entropy", "0.3"], errors.FILE_ERROR,
     ["missing.yaml", "no such file"]),
    (["perceive", "--scene", "{d}", "--entropy", "0.3"], errors.FILE_ERROR, ["is a directory"]),
    (["perceive", "--scene", "{d}/latin1.yaml", "--entropy", "0.3"], errors.FILE_ERROR,
     ["latin1.yaml", "cannot read"]),
    (["perceive", "--scene", "{d}/bad.yaml", "--entropy", "0.3"], errors.FORMAT_ERROR,
     ["bad.yaml", "not valid YAML"]),
    (["perceive", "--scene", "{d}/unknown.yaml", "--entropy", "0.3"], errors.FORMAT_ERROR,
     ["unknown.yaml", "unknown class 'banana'"]),
    (["sample", "{d}/bad.json"], errors.FORMAT_ERROR, ["bad.json", "not valid JSON"]),
    (["sample", "{d}/sum.json"], errors.FORMAT_ERROR, ["sum.json", "sum to"]),
    (["plan", "{d}/broken.pddl"], errors.PDDL_ERROR, ["broken.pddl"]),
    (["plan", "{d}/missing.pddl"], errors.FILE_ERROR, ["missing.pddl", "no such file"]),
    (["execute", "{d}/broken.pddl", "--state", "s1"], errors.PDDL_ERROR, ["broken.pddl"]),
    (["loop", "--scene", "{d}/unknown.yaml", "--entropy", "0.3"], errors.FORMAT_ERROR,
     ["unknown class"]),
])
def test_bad_input_is_one_line_and_an_exit_code(files, args, code, fragments):
    result = run_cli(*[a.format(d=files) for a in args])
    one_line_error(result, code, *fragments)


def unsolvable(tmp_path):
    problem = run_cli("sample", "-", "-o", "-", stdin=run_cli(
        "perceive", "--scene", "s5", "--entropy", "0.0").stdout).stdout
    # a fifth heavy item for four slots: the planner must exhaust the space to prove it
    problem = problem.replace("(light o3)", "(heavy o3)")
    path = tmp_path / "unsolvable.pddl"
    path.write_text(problem)
    return path


def test_unsolvable_and_timeout_leave_no_output_file(tmp_path):
    problem = unsolvable(tmp_path)
    out = tmp_path / "plan.txt"
    result = run_cli("plan", problem, "-o", out, "--search", "astar(blind())")
    one_line_error(result, errors.UNSOLVABLE, "unsolvable.pddl", "no plan")
    result = run_cli("plan", problem, "-o", out, "--time-limit", "0.5")
    one_line_error(result, errors.TIME_LIMIT, "time limit")
    assert not out.exists() and not list(tmp_path.glob(".plan.txt*"))


def test_a_memory_limit_is_its_own_outcome(tmp_path):
    out = tmp_path / "plan.txt"
    result = run_cli("plan", ROOT / "problems" / "example.pddl", "--memory-limit", "20", "-o", out)
    one_line_error(result, errors.MEMORY_LIMIT, "memory limit")
    assert not out.exists()


def test_a_missing_planner(tmp_path):
    result = run_cli("plan", ROOT / "problems" / "example.pddl",
                     env={"LESAMPLE_FAST_DOWNWARD": str(tmp_path / "nowhere.py")})
    one_line_error(result, errors.PLANNER_NOT_FOUND, "nowhere.py")


def test_a_problem_for_another_domain_needs_its_domain_file():
    blocks = DATA / "blocksworld"
    one_line_error(run_cli("plan", blocks / "p01.pddl"), errors.PDDL_ERROR, "--domain")
    assert run_cli("plan", blocks / "p01.pddl", "--domain", blocks / "domain.pddl").returncode == 0


def test_ctrl_c_is_exit_130_and_one_line(tmp_path):
    """Ctrl-C while the search runs (a blind search on 20 items: minutes, unless ended; the
    signal is sent once the search binary is seen, so that a fast machine cannot finish
    first, as it did proving an 8-item problem unsolvable within a fixed 1.5 s)."""
    from tests.processes import problem_file, wait_for_planner

    problem = problem_file("s6", tmp_path / "p20.pddl", run_cli)
    search = "astar(blind(),bound=987690,verbosity=silent)"
    # SIGINT at its default in the child: a shell starts a background job (a CI script run
    # with `&`, say) with SIGINT ignored, and Python then never raises KeyboardInterrupt
    proc = subprocess.Popen([sys.executable, "-m", "lesample", "plan", str(problem),
                             "--search", search],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        wait_for_planner(search, proc)
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=20)
    finally:
        proc.kill()  # on a failure: lesample's reaper then ends the search it started
    assert proc.returncode == errors.INTERRUPTED
    assert stderr.strip() == "lesample: error: interrupted"


def test_the_readme_exit_code_table_matches_the_code():
    readme = (ROOT / "README.md").read_text()
    table = {}
    for line in readme.split("## Exit codes", 1)[1].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0].isdigit():
            table[int(cells[0])] = cells[1]
    assert table == errors.EXIT_CODES
