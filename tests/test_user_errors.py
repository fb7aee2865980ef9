"""Issue 13's fuzz findings, each through the real CLI: a documented exit code, one line on
stderr naming the file, no traceback, and no partial or modified file."""

from __future__ import annotations

import json
import os
import resource
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from lesample import errors
from tests.conftest import ROOT, run_cli

IS_ROOT = os.geteuid() == 0


def one_line(result, code, *fragments, kind="error"):
    assert result.returncode == code, (result.returncode, result.stderr)
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"lesample: {kind}: "), lines[0]
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else b"<dir>")
            for p in sorted(folder.rglob("*")) if not p.is_fifo()}


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A belief, problem, plan and observation of s1, and a finished results file."""
    d = tmp_path_factory.mktemp("made")
    run_cli("perceive", "--scene", "s1", "--entropy", "0.3", "-o", d / "belief.json")
    run_cli("sample", d / "belief.json", "-o", d / "problem.pddl")
    run_cli("plan", d / "problem.pddl", "-o", d / "plan.txt")
    run_cli("execute", d / "plan.txt", "--state", "s1", "--sim", "symbolic",
            "-o", d / "obs.json")
    run_cli("bench", "--methods", "lesample", "--scenes", "s1", "--entropies", "0.3",
            "--runs", "1", "-o", d / "results.jsonl")
    return d


# --- numeric options ---------------------------------------------------------------------

@pytest.mark.parametrize("args, fragment", [
    (["perceive", "--scene", "s1", "--entropy", "nan"], "--entropy"),
    (["perceive", "--scene", "s1", "--entropy", "inf"], "--entropy"),
    (["sample", "{d}/belief.json", "--seed", "-1"], "--seed"),
    (["loop", "--scene", "s1", "--entropy", "0.3", "--seed", "-1"], "--seed"),
    (["plan", "{d}/problem.pddl", "--time-limit", "inf"], "--time-limit"),
    (["plan", "{d}/problem.pddl", "--time-limit", "nan"], "--time-limit"),
    (["loop", "--scene", "s1", "--entropy", "0.3", "--timeout", "nan"], "--timeout"),
    (["bench", "--entropies", "abc", "-o", "{t}/r.jsonl"], "--entropies"),
    (["bench", "--entropies", "nan", "-o", "{t}/r.jsonl"], "--entropies"),
    (["bench", "--entropies", "5", "-o", "{t}/r.jsonl"], "--entropies"),
    (["bench", "--entropies", "-1", "-o", "{t}/r.jsonl"], "--entropies"),
    (["bench", "--entropies", "0.3,nan", "-o", "{t}/r.jsonl"], "--entropies"),
    (["bench", "--scenes", "nope", "-o", "{t}/r.jsonl"], "nope"),
    (["bench", "--noise", "loud", "-o", "{t}/r.jsonl"], "--noise"),
    (["bench", "--timeout", "nan", "-o", "{t}/r.jsonl"], "--timeout"),
])
def test_bad_numbers_and_names_are_refused_before_any_work(made, tmp_path, args, fragment):
    result = run_cli(*[a.format(d=made, t=tmp_path) for a in args])
    one_line(result, errors.USAGE, fragment)
    assert not (tmp_path / "r.jsonl").exists()


def test_repeated_and_comma_lists_are_the_same(tmp_path):
    a = run_cli("bench", "--methods", "lesample", "--methods", "ffreplan", "--scenes", "s1",
                "--entropies", "0.3", "--entropies", "0.5", "--runs", "1", "-o", tmp_path / "a")
    b = run_cli("bench", "--methods", "lesample,ffreplan", "--scenes", "s1",
                "--entropies", "0.3,0.5", "--runs", "1", "-o", tmp_path / "b")
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    keys = [sorted(json.loads(ln)["key"] for ln in (tmp_path / n).read_text().splitlines())
            for n in "ab"]
    assert keys[0] == keys[1] and len(keys[0]) == 4
    assert "4 of 4 episodes done" in a.stderr and "4 succeeded, 0 failed, 0 errors" in a.stderr


# --- output paths, for every command that writes -------------------------------------------

WRITERS = {
    "perceive": ["perceive", "--scene", "s1", "--entropy", "0.3", "-o", "{out}"],
    "sample": ["sample", "{d}/belief.json", "-o", "{out}"],
    "plan": ["plan", "{d}/problem.pddl", "-o", "{out}"],
    "execute": ["execute", "{d}/plan.txt", "--state", "s1", "--sim", "symbolic", "-o", "{out}"],
    "execute --state-out": ["execute", "{d}/plan.txt", "--state", "s1", "--sim", "symbolic",
                            "-o", "{t}/obs.json", "--state-out", "{out}"],
    "update": ["update", "{d}/belief.json", "{d}/obs.json", "-o", "{out}"],
    "loop": ["loop", "--scene", "s1", "--entropy", "0.3", "--sim", "symbolic", "-q",
             "--json-out", "{out}"],
    "bench": ["bench", "--methods", "lesample", "--scenes", "s1", "--entropies", "0.3",
              "--runs", "1", "-o", "{out}"],
    "report": ["report", "{d}/results.jsonl", "--no-figures", "-o", "{out}"],
    "capture": ["capture", "--scene", "s1", "-o", "{out}"],
    "train-detector": ["train-detector", "-o", "{out}"],
}

BAD_OUTPUTS = {
    "an existing directory": ("{t}/folder", "is a directory"),
    "an empty name": ("", "empty file name"),
    "a parent that is a file": ("{t}/file.txt/out", "cannot write"),
    "/proc": ("/proc/self/lesample-out", "cannot write"),
}


@pytest.mark.parametrize("where", list(BAD_OUTPUTS))
@pytest.mark.parametrize("command", list(WRITERS))
def test_a_bad_output_path_is_a_file_error(made, tmp_path, command, where):
    (tmp_path / "folder").mkdir()
    (tmp_path / "file.txt").write_text("mine\n")
    out, fragment = BAD_OUTPUTS[where]
    out = out.format(t=tmp_path)
    if command == "report" and where == "an existing directory":
        out = f"{tmp_path}/file.txt"  # report writes into a folder: a file there is the mistake
    args = [a.format(d=made, t=tmp_path, out=out) for a in WRITERS[command]]
    before = snapshot(tmp_path)
    result = run_cli(*args)
    line = one_line(result, errors.FILE_ERROR)
    assert out.split("/")[-1] in line or out == ""
    assert snapshot(tmp_path) == before, f"{command} left or changed a file"


@pytest.mark.skipif(IS_ROOT, reason="root writes into any directory")
def test_an_unwritable_directory_is_a_file_error(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        one_line(run_cli("perceive", "--scene", "s1", "--entropy", "0.3",
                         "-o", locked / "b.json"), errors.FILE_ERROR, "permission denied")
    finally:
        locked.chmod(0o700)


def test_a_full_disk_leaves_no_file(tmp_path):
    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (200, 200))

    done = subprocess.run([sys.executable, "-m", "lesample", "perceive", "--scene", "s1",
                           "--entropy", "0.3", "-o", str(tmp_path / "b.json")],
                          capture_output=True, text=True, preexec_fn=small_files)
    one_line(done, errors.FILE_ERROR, "b.json", "cannot write")
    assert list(tmp_path.iterdir()) == []


def test_execute_writes_both_outputs_or_neither(made, tmp_path):
    result = run_cli("execute", made / "plan.txt", "--state", "s1", "--sim", "symbolic",
                     "-o", tmp_path / "obs.json", "--state-out", "/proc/self/next.yaml")
    one_line(result, errors.FILE_ERROR, "next.yaml")
    assert list(tmp_path.iterdir()) == []
    result = run_cli("execute", made / "plan.txt", "--state", "s1", "--sim", "symbolic",
                     "-o", tmp_path / "same.json", "--state-out", tmp_path / "same.json")
    one_line(result, errors.FILE_ERROR, "same.json")
    assert list(tmp_path.iterdir()) == []


def test_a_capture_with_its_sidecar_blocked_writes_no_png(tmp_path):
    (tmp_path / "x.npz").mkdir()
    one_line(run_cli("capture", "--scene", "s1", "-o", tmp_path / "x.png"), errors.FILE_ERROR,
             "x.npz")
    assert not (tmp_path / "x.png").exists()


# --- special files: written through, never replaced ----------------------------------------

@pytest.mark.skipif(not IS_ROOT, reason="only root could replace a device node")
def test_a_device_node_is_written_through_not_replaced(made, tmp_path):
    null = tmp_path / "null"  # our own /dev/null: the machine's is shared with other runs
    os.mknod(null, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    assert run_cli("sample", made / "belief.json", "-o", null).returncode == 0
    after = os.stat(null)
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == os.makedev(1, 3)


def test_dev_stdout_is_written_through(made, tmp_path):
    done = run_cli("sample", made / "belief.json", "-o", "/dev/stdout")
    assert done.returncode == 0 and "(define (problem" in done.stdout
    out = tmp_path / "shell.txt"  # /dev/stdout redirected to a file: the shell's file
    with open(out, "w") as handle:
        done = subprocess.run([sys.executable, "-m", "lesample", "sample",
                               str(made / "belief.json"), "-o", "/dev/stdout"], stdout=handle)
    assert done.returncode == 0 and "(define (problem" in out.read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["shell.txt"]


def test_a_symlink_is_followed_and_stays_a_link(made, tmp_path):
    target = tmp_path / "real.pddl"
    target.write_text("old\n")
    link = tmp_path / "link.pddl"
    link.symlink_to(target)
    assert run_cli("sample", made / "belief.json", "-o", link).returncode == 0
    assert link.is_symlink() and "(define (problem" in target.read_text()
    dangling = tmp_path / "dangling.pddl"
    dangling.symlink_to(tmp_path / "made-by-the-write.pddl")
    assert run_cli("sample", made / "belief.json", "-o", dangling).returncode == 0
    assert dangling.is_symlink() and (tmp_path / "made-by-the-write.pddl").is_file()


def test_a_fifo_is_written_through(made, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    done = run_cli("sample", made / "belief.json", "-o", fifo, timeout=30)
    reader.join(timeout=30)
    assert done.returncode == 0 and fifo.is_fifo() and "(define (problem" in got[0]


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_files_get_the_users_umask(made, tmp_path, mask, mode):
    out = tmp_path / "p.pddl"
    done = subprocess.run([sys.executable, "-m", "lesample", "sample", str(made / "belief.json"),
                           "-o", str(out)], capture_output=True, preexec_fn=lambda: os.umask(mask))
    assert done.returncode == 0 and stat.S_IMODE(out.stat().st_mode) == mode


# --- inputs: wrong types named, sizes bounded ----------------------------------------------

S1 = (ROOT / "problems" / "s1.yaml").read_text()


@pytest.mark.parametrize("text, fragment", [
    (S1 + "sim: [1, 2]\n", "sim: expected a mapping"),
    (S1.replace("slots: 4", "slots: " + "9" * 5001), "not valid YAML"),
    (S1.replace("slots: 4", "slots: 1000000000000"), "box.slots"),
    (S1.replace("slots: 4", "slots: true"), "box.slots"),
    ("a: &a ['x','x','x','x','x','x','x','x','x']\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n"
     "c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\n" + S1.replace("name: s1", "name: [*c, *c, *c]"),
     "anchors and aliases are not allowed"),
    (S1.replace("name: s1", "name: {a: 1}"), "name: expected a name"),
    (S1 + "sim: {arms: {left: [a, b]}}\n", "sim.arms.left"),
    (S1 + "sim: {when: 2001-12-14}\n", "sim.when: expected plain data"),
])
def test_a_bad_scene_is_a_format_error_naming_the_field(tmp_path, text, fragment):
    scene = tmp_path / "scene.yaml"
    scene.write_text(text)
    for args in (["perceive", "--scene", scene, "--entropy", "0.3"],
                 ["loop", "--scene", scene, "--entropy", "0.3", "--sim", "symbolic"]):
        one_line(run_cli(*args), errors.FORMAT_ERROR, "scene.yaml", fragment)


def _belief(made):
    return json.loads((made / "belief.json").read_text())


@pytest.mark.parametrize("edit, fragment", [
    (lambda d: d.update(provenance=[1, 2]), "provenance: expected a mapping"),
    (lambda d: d.update(box={"slots": 10 ** 12}), "box.slots"),
    (lambda d: d.update(classes="abc"), "classes"),
    (lambda d: d["objects"][0].update(id=["o1"]), "objects[0]: id"),
    (lambda d: d["objects"][0]["probs"].update(sugar_box="0.5"), "objects[0]: probs.sugar_box"),
    (lambda d: d["objects"][0].update(observed="yes"), "objects[0]: observed"),
    (lambda d: d["objects"][0].update(pose=[1] * 100), "objects[0]: pose"),
    (lambda d: d.update(entropy="high"), "entropy"),
])
def test_a_bad_belief_is_a_format_error_naming_the_field(made, tmp_path, edit, fragment):
    data = _belief(made)
    edit(data)
    (tmp_path / "b.json").write_text(json.dumps(data))
    one_line(run_cli("sample", tmp_path / "b.json"), errors.FORMAT_ERROR, "b.json", fragment)


def test_deep_json_and_a_newline_in_a_file_name(tmp_path):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    one_line(run_cli("sample", deep), errors.FORMAT_ERROR, "deep.json", "nested too deeply")
    odd = tmp_path / "two\nlines.json"
    odd.write_text("{")
    one_line(run_cli("sample", odd), errors.FORMAT_ERROR, "two\\nlines.json")


def test_probabilities_a_hair_from_one_still_sample(made, tmp_path):
    data = _belief(made)
    for obj in data["objects"]:
        obj["probs"] = {c: p * (1 - 5e-7) for c, p in obj["probs"].items()}
    data.pop("entropy")
    (tmp_path / "b.json").write_text(json.dumps(data))
    done = run_cli("sample", tmp_path / "b.json", "--seed", "4")
    assert done.returncode == 0, done.stderr


def test_a_png_whose_header_says_huge_is_refused(tmp_path):
    import struct
    import zlib

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", 100_000, 100_000, 8, 2, 0, 0, 0)
    (tmp_path / "huge.png").write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                                        + chunk(b"IDAT", zlib.compress(b"\0")) + chunk(b"IEND", b""))
    one_line(run_cli("perceive", tmp_path / "huge.png", "--entropy", "0.3"), errors.FORMAT_ERROR,
             "huge.png", "larger than")


# --- planner faults inside the loop keep their codes ----------------------------------------

def _planner(tmp_path, body: str) -> Path:
    path = tmp_path / "fast-downward.py"
    path.write_text(body)
    return path


@pytest.mark.parametrize("planner, code, fragment", [
    ("/bin/false", errors.PLANNER_ERROR, "exited with code"),
    ("{t}/nowhere.py", errors.PLANNER_NOT_FOUND, "nowhere.py"),
    ("garbage", errors.PLANNER_ERROR, "exited with code 3: garbage"),
    ("traceback", errors.PLANNER_ERROR, "ZeroDivisionError: division by zero"),
])
def test_a_planner_fault_in_loop_keeps_its_code(tmp_path, planner, code, fragment):
    scripts = {"garbage": "print('garbage')\nraise SystemExit(3)\n",
               "traceback": "1 / 0\n"}
    if planner in scripts:
        planner = str(_planner(tmp_path, scripts[planner]))
    result = run_cli("loop", "--scene", "s1", "--entropy", "0.3", "--sim", "symbolic", "-q",
                     "--planner", planner.format(t=tmp_path), "--json-out", tmp_path / "run.json")
    one_line(result, code, fragment)
    assert not (tmp_path / "run.json").exists()


def test_a_bad_search_string_quotes_fast_downward(made):
    line = one_line(run_cli("plan", made / "problem.pddl", "--search", "astar(nope())"),
                    errors.PLANNER_ERROR, "rejected the search",
                    "No feature defined for FunctionCallNode 'nope'")
    assert "Translator" not in line and len(line) < 300


def test_loop_json_out_dash_is_pure_json(tmp_path):
    done = run_cli("loop", "--scene", "s1", "--entropy", "0.3", "--sim", "symbolic", "-q",
                   "--json-out", "-")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["format"] == "lesample-run"
    assert "plan calls" in done.stderr  # the summary, for the person, on stderr


def test_loop_not_reaching_the_goal_says_why_in_one_line(tmp_path):
    done = run_cli("loop", "--scene", "s1", "--entropy", "0.3", "--sim", "symbolic", "-q",
                   "--timeout", "15")
    assert done.returncode == errors.GOAL_NOT_REACHED
    stopped = [ln for ln in done.stderr.splitlines() if ln.startswith("lesample: ")]
    assert stopped == ["lesample: stopped: s1: 1 of 8 items packed; timeout"]


# --- results files: ours or refused untouched; nothing dropped -----------------------------

BENCH = ["bench", "--methods", "lesample", "--scenes", "s1", "--entropies", "0.3", "--runs", "2"]


@pytest.mark.parametrize("content", [
    b"my notes\n", b"my notes", "{\"key\": 1}\n".encode("utf-16"),
    b'{"key": "a", "format": "lesample-run"}\n{"key": "caf\xe9"}\n', b"[1, 2]\n",
])
def test_a_results_file_that_is_not_ours_is_refused_untouched(tmp_path, content):
    out = tmp_path / "notes.txt"
    out.write_bytes(content)
    one_line(run_cli(*BENCH, "-o", out), errors.FORMAT_ERROR, "notes.txt", "left untouched")
    assert out.read_bytes() == content and sorted(os.listdir(tmp_path)) == ["notes.txt"]


def test_a_results_fifo_is_refused_without_hanging(tmp_path):
    os.mkfifo(tmp_path / "fifo")
    one_line(run_cli(*BENCH, "-o", tmp_path / "fifo", timeout=30), errors.FILE_ERROR,
             "not a regular file")


def test_a_last_record_without_its_newline_is_kept_and_a_torn_one_set_aside(made, tmp_path):
    record = (made / "results.jsonl").read_bytes().rstrip(b"\n")
    out = tmp_path / "r.jsonl"
    out.write_bytes(record)  # complete, but its newline was never written
    done = run_cli(*BENCH[:-1], "1", "-o", out)
    assert done.returncode == 0 and "1 of 1 episodes already" in done.stderr, done.stderr
    assert out.read_bytes() == record + b"\n"
    out.write_bytes(record + b"\n" + record[:40])  # a write cut short
    done = run_cli(*BENCH, "-o", out)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "r.jsonl.torn").read_bytes() == record[:40] + b"\n"
    lines = out.read_bytes().splitlines()
    assert len(lines) == 2 and lines[0] == record


# --- report: "line N: what is wrong", all files or none --------------------------------------

def _results_with(made, tmp_path, edit) -> Path:
    record = json.loads((made / "results.jsonl").read_text())
    edit(record)
    good = (made / "results.jsonl").read_text()
    path = tmp_path / "r.jsonl"
    path.write_text(good + json.dumps(record) + "\n")
    return path


@pytest.mark.parametrize("edit, fragment", [
    (lambda r: r["result"].update(actions="many"), "line 2: result.actions: expected a number"),
    (lambda r: r["result"].pop("mistakes"), "line 2: result.mistakes: missing"),
    (lambda r: r["result"].update(planning_time=float("nan")), "line 2: result.planning_time"),
    (lambda r: r.update(entropy=None), "line 2: entropy"),
    (lambda r: r.update(result=[1]), "line 2: result: expected a mapping"),
    (lambda r: r.update(method=7), "line 2: method: expected a string"),
])
def test_report_names_the_line_and_writes_nothing(made, tmp_path, edit, fragment):
    results = _results_with(made, tmp_path, edit)
    one_line(run_cli("report", results, "-o", tmp_path / "rep"), errors.FORMAT_ERROR,
             "r.jsonl", fragment)
    assert not (tmp_path / "rep").exists()


def test_report_on_a_bad_byte_names_the_line(made, tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_bytes((made / "results.jsonl").read_bytes() + b'{"key": "\xff"}\n')
    one_line(run_cli("report", path, "-o", tmp_path / "rep"), errors.FORMAT_ERROR,
             "line 2: not UTF-8")
    assert not (tmp_path / "rep").exists()


def test_report_writes_its_figures_and_markdown_together(made, tmp_path):
    rep = tmp_path / "rep"
    (rep / "report.md").mkdir(parents=True)  # the Markdown cannot be written
    one_line(run_cli("report", made / "results.jsonl", "-o", rep), errors.FILE_ERROR, "report.md")
    assert sorted(p.name for p in rep.iterdir()) == ["report.md"]
    (rep / "report.md").rmdir()
    done = run_cli("report", made / "results.jsonl", "-o", rep)
    assert done.returncode == 0, done.stderr
    assert {"report.md", "fig5_timing.png"} <= {p.name for p in rep.iterdir()}


@pytest.mark.parametrize("command", [
    ["execute", "{d}/plan.txt", "--state", "s1", "-o", "{t}/obs.json"],
    ["loop", "--scene", "s1", "--entropy", "0.3", "--json-out", "{t}/run.json"]])
@pytest.mark.parametrize("view", [["--record", "{t}/run.mp4"], ["--snapshot", "{t}/box.png"]])
def test_a_video_or_snapshot_of_the_symbolic_world_is_refused(made, tmp_path, command, view):
    args = [a.format(d=made, t=tmp_path) for a in command + ["--sim", "symbolic"] + view]
    one_line(run_cli(*args), errors.USAGE, view[0])
    assert list(tmp_path.iterdir()) == []


def test_the_bench_progress_names_the_running_episode_and_sums_up():
    from lesample.cli.bench import _progress
    from lesample.experiment.protocol import ExperimentProtocol

    todo = ExperimentProtocol(methods=("lesample", "ffreplan"), scenes=("s1",),
                              entropies=(0.3,), runs=1).episodes()
    progress = _progress(todo, workers=1)
    assert progress.running() == "running lesample s1 H=0.3 confuse run 0"
    progress.finished.add(todo[0].key)
    assert progress.running() == "running ffreplan s1 H=0.3 confuse run 0"
    progress.advance({"key": todo[1].key, "method": "ffreplan", "scene": "s1", "entropy": 0.3,
                      "noise": "confuse", "run": 0, "result": None, "error": "boom"})
    assert progress.running() == "done"
    assert progress.summary().startswith("bench: 2 of 2 episodes done")
    assert progress.summary().endswith("0 succeeded, 0 failed, 1 errors")


def test_found_by_the_fuzz_bench(tmp_path):
    """bench/fuzz.py's finds, kept: a required -o left out, and an empty problem on stdin."""
    one_line(run_cli("show", "s3"), errors.USAGE, "--output")
    one_line(run_cli("plan", "-", stdin=""), errors.FORMAT_ERROR, "<stdin>", "empty input")


def test_report_to_dash_is_refused_not_a_folder_called_dash(made, tmp_path):
    """Found in the repository after a fuzz run: report -o - had made a folder named '-'."""
    one_line(run_cli("report", made / "results.jsonl", "-o", "-", cwd=tmp_path),
             errors.FILE_ERROR, "-:", "not stdout")
    assert list(tmp_path.iterdir()) == []


def test_a_results_record_with_a_bad_optional_count_is_one_line(made, tmp_path):
    """Found by the fuzz test in CI: put_downs null crashed the report (TypeError). Null now
    means 'count them from the trace', as for an older record; a wrong type is one line."""
    import json

    record = json.loads((made / "results.jsonl").read_text().splitlines()[0])
    record["result"]["put_downs"] = None
    path = tmp_path / "null.jsonl"
    path.write_text(json.dumps(record) + "\n")
    done = run_cli("report", path, "--no-figures", "-o", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    record["result"]["put_downs"] = "two"
    path.write_text(json.dumps(record) + "\n")
    one_line(run_cli("report", path, "--no-figures", "-o", tmp_path / "out2"),
             errors.FORMAT_ERROR, "line 1: result.put_downs")
    assert not (tmp_path / "out2").exists()


def test_an_output_folder_that_is_a_file_is_refused_before_the_work(made, tmp_path):
    """evaluate-detector -o FILE had scored every render and then failed ('File exists');
    the folder is judged first now, as report's is, and a folder given for --weights is
    named as a folder."""
    a_file = tmp_path / "a_file"
    a_file.write_text("mine\n")
    one_line(run_cli("evaluate-detector", "--scenes", "1", "-o", a_file),
             errors.FILE_ERROR, str(a_file), "is a file, expected a folder")
    one_line(run_cli("report", made / "results.jsonl", "-o", a_file),
             errors.FILE_ERROR, str(a_file), "is a file, expected a folder")
    assert a_file.read_text() == "mine\n"
    one_line(run_cli("evaluate-detector", "--scenes", "1", "--weights", tmp_path),
             errors.FILE_ERROR, str(tmp_path), "is a folder, expected a weights file")
