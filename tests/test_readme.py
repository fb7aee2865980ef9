"""The README's commands work as written."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

README = (ROOT / "README.md").read_text()


def blocks() -> list[str]:
    return re.findall(r"```sh\n(.*?)```", README, re.S)


def test_ci_runs_the_readmes_test_command():
    test_command = [b.strip() for b in blocks() if "pytest" in b][0]
    assert test_command in (ROOT / ".ci" / "run").read_text()


@pytest.mark.slow
def test_the_pipeline_example_runs(tmp_path):
    pipeline = [b for b in blocks() if "lesample perceive" in b][0]
    bindir = Path(sys.executable).parent
    script = pipeline.replace("lesample ", f"{sys.executable} -m lesample ")
    done = subprocess.run(["bash", "-c", f"set -e\n{script}"], cwd=tmp_path, capture_output=True,
                          text=True, env={"PATH": f"{bindir}:/usr/bin:/bin"})
    assert (tmp_path / "plan.txt").exists() and (tmp_path / "observation.json").exists()
    # execute exits 12 when Validate fails on the way, and its observation says so
    observation = json.loads((tmp_path / "observation.json").read_text())
    assert done.returncode == (0 if observation["valid"] else 12), done.stderr


@pytest.mark.slow
def test_the_main_command_runs():
    main = [b for b in blocks() if "lesample loop" in b][0].split("&& lesample ", 1)[1].strip()
    done = subprocess.run([sys.executable, "-m", "lesample", *main.split()],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "success" in done.stdout
