"""lesample bench survives being killed, never runs an episode twice, and feeds report; the
Ray backend runs episodes on a local instance."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter

import pytest

from lesample.experiment.backends import run_ray, run_serial
from lesample.experiment.protocol import ExperimentProtocol, pending
from lesample.experiment.results import ResultsFile
from tests.conftest import run_cli

SMALL = ["--methods", "lesample,ffreplan", "--scenes", "s1", "--entropies", "0.3,0.5",
         "--runs", "2", "--noise", "confuse"]  # 8 episodes


def _keys(path) -> Counter:
    return Counter(json.loads(line)["key"] for line in open(path) if line.strip())


def test_killed_bench_resumes_and_runs_each_episode_once(tmp_path):
    out = tmp_path / "results.jsonl"
    args = [sys.executable, "-m", "lesample", "bench", *SMALL, "-o", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not out.exists() or len(_keys(out)) < 2):
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = _keys(out)
    assert 2 <= sum(before.values()) < 8, "the kill came too late to test anything"
    with open(out, "a") as handle:
        handle.write('{"key": "torn')  # a write cut short by the kill
    done = run_cli("bench", *SMALL, "-o", out)
    assert done.returncode == 0, done.stderr
    after = _keys(out)
    assert len(after) == 8 and set(after.values()) == {1}
    assert all(after[k] == 1 for k in before)
    again = run_cli("bench", *SMALL, "-o", out)
    assert again.returncode == 0 and "running 0" in again.stderr and _keys(out) == after


def test_a_bench_does_not_mix_episodes_perceived_with_other_weights(tmp_path):
    """A bench perceiving through weights other than those a results file's episodes name
    (by digest) refuses in one line, the file as it was; --weights needs an image
    detector."""
    out = tmp_path / "results.jsonl"
    protocol = ExperimentProtocol(methods=("ffreplan",), scenes=("s1",), entropies=(0.3,), runs=1)
    results = ResultsFile(out)
    for record in run_serial(protocol, pending(protocol, results.done())):
        record["versions"]["detector_weights"] = "0123456789abcdef"  # as if others perceived it
        results.append(record)
    before = out.read_bytes()
    task = ["--methods", "ffreplan", "--scenes", "s1", "--entropies", "0.3", "--runs", "1"]
    refused = run_cli("bench", *task, "--sim", "pybullet", "--perception", "detector", "-o", out)
    assert refused.returncode == 31, refused.stderr
    assert refused.stderr.count("\n") == 1 and str(out) in refused.stderr
    assert "0123456789abcdef" in refused.stderr and out.read_bytes() == before
    synthetic = run_cli("bench", *task, "--weights", "w.pt", "-o", tmp_path / "other.jsonl")
    assert synthetic.returncode == 2 and "--weights needs --perception" in synthetic.stderr


def _small_results(tmp_path):
    protocol = ExperimentProtocol(methods=("lesample", "ffreplan", "pomcp-er"), scenes=("s1",),
                        entropies=(0.3, 0.7), runs=1, noises=("smooth", "calibrated"))
    results = ResultsFile(tmp_path / "small.jsonl")
    for record in run_serial(protocol, pending(protocol, results.done())):
        results.append(record)
    return results.path


def test_report_builds_table_and_figures(tmp_path):
    path = _small_results(tmp_path)
    done = run_cli("report", path, "-o", tmp_path / "report")
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "report" / "report.md").read_text()
    assert "## Table I, noise model `calibrated`" in text and "| LESAMPLE | 1 |" in text
    assert "411.3" in text and "lesample bench --methods lesample,ffreplan,pomcp-er" in text
    for name in ("fig5_timing", "fig6_mistakes", "fig7_actions", "fig9_entropy_sweep"):
        png = tmp_path / "report" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"({name}.png)" in text


def test_report_rejects_a_file_without_episodes(tmp_path):
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    done = run_cli("report", empty, "-o", tmp_path / "r")
    assert done.returncode == 31 and done.stderr.count("\n") == 1


@pytest.mark.slow
def test_ray_backend_runs_two_episodes_locally():
    pytest.importorskip("ray", reason="ray is not installed (pip install 'lesample[ray]')")
    protocol = ExperimentProtocol(methods=("ffreplan",), scenes=("s1",), entropies=(0.3,), runs=2)
    records = list(run_ray(protocol, protocol.episodes(), "local", workers=2))
    assert sorted(r["key"] for r in records) == sorted(s.key for s in protocol.episodes())
    assert all(r["result"]["success"] for r in records)


@pytest.mark.parametrize("script, output", [("physical_20.py", "dir"), ("detector_ceiling.py", "dir"),
                                            ("scale.py", "file"), ("segmenter_step.py", "dir")])
def test_a_benchmark_script_given_a_bad_output_says_so_in_one_line(tmp_path, script, output):
    """The benchmarks run as the CLI does: a folder where a file goes (or the other way
    round) is one line and exit 30, before any work and without a traceback."""
    target = tmp_path / "out"
    target.mkdir() if output == "dir" else target.write_text("")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    done = subprocess.run([sys.executable, os.path.join(root, "bench", script), "-o", str(target)],
                          capture_output=True, text=True, timeout=120)
    last = done.stderr.strip().splitlines()[-1]
    assert done.returncode == 30, done.stderr
    assert last.startswith("lesample: error: ") and str(target) in last
    assert "Traceback" not in done.stderr


def test_the_segmenter_step_benchmark_times_and_profiles_a_training_step(tmp_path):
    """bench/segmenter_step.py: one real training step timed and one profiled, its
    operators' shares adding up to the whole, the convolutions among them."""
    from lesample.detector.segnet import BF16, FLOAT32, native_bf16

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = tmp_path / "step.json"
    done = subprocess.run([sys.executable, os.path.join(root, "bench", "segmenter_step.py"),
                           "--steps", "1", "--width", "4", "-o", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(out.read_text())
    assert result["precision"] == (BF16 if native_bf16() else FLOAT32)
    assert result["width"] == 4 and result["step_ms_median"] > 0
    shares = result["shares_of_profiled_time"]
    assert abs(sum(shares.values()) - 1) < 0.01
    assert shares["convolution backward"] > 0 and shares["convolution forward"] > 0
    assert "a step" in done.stdout and "convolution backward" in done.stdout
