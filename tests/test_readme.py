"""The README's commands work as written."""

import re
import subprocess
import sys
from pathlib import Path

from tests.conftest import ROOT

README = (ROOT / "README.md").read_text()


def blocks() -> list[str]:
    return re.findall(r"```sh\n(.*?)```", README, re.S)


def test_ci_runs_the_readmes_test_command():
    test_command = [b.strip() for b in blocks() if "pytest" in b][0]
    assert test_command in (ROOT / ".ci" / "run").read_text()


def test_the_pipeline_example_runs(tmp_path):
    pipeline = [b for b in blocks() if "lesample perceive" in b][0]
    bindir = Path(sys.executable).parent
    script = pipeline.replace("lesample ", f"{sys.executable} -m lesample ")
    done = subprocess.run(["bash", "-c", f"set -e\n{script}"], cwd=tmp_path, capture_output=True,
                          text=True, env={"PATH": f"{bindir}:/usr/bin:/bin"})
    # execute exits 12 when Validate fails on the way: both are the command working
    assert done.returncode in (0, 12), done.stderr
    assert (tmp_path / "plan.txt").exists() and (tmp_path / "observation.json").exists()


def test_the_main_command_runs():
    main = [b for b in blocks() if "lesample loop" in b][0].split("&& lesample ", 1)[1].strip()
    done = subprocess.run([sys.executable, "-m", "lesample", *main.split()],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "success" in done.stdout
