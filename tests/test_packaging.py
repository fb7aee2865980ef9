"""The wheel installs one namespace, ``lesample``, and its data comes with it."""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys
import sysconfig

from tests.conftest import run_cli


def test_the_installed_distribution_has_one_top_level_name():
    # the installed copy, not a build's lesample.egg-info that a checkout may hold
    site = sysconfig.get_paths()["purelib"]
    (dist,) = [d for d in importlib.metadata.distributions(path=[site])
               if d.metadata["Name"] == "lesample"]
    assert dist.read_text("top_level.txt").split() == ["lesample"]
    tops = {f.parts[0] for f in dist.files or [] if f.parts[0] != ".."}  # '..': the scripts
    editable = any(t.startswith("__editable__") for t in tops)
    if not editable:  # a wheel install lists every file it put in site-packages
        assert tops - {"__pycache__"} == {"lesample", f"lesample-{dist.version}.dist-info"}


def test_shipped_data_is_found_outside_a_checkout(tmp_path):
    """From another directory the installed package is imported; its domain, catalogue,
    scenes and detector weights must come with it as package data."""
    code = ("from lesample.domains import grocery; from lesample import problems; "
            "from lesample.detector.net import SHIPPED_WEIGHTS; "
            "assert grocery.DOMAIN_PDDL.is_file() and grocery.CATALOGUE_YAML.is_file(); "
            "assert all(problems.path(f's{k}.yaml').is_file() for k in range(1, 6)); "
            "assert SHIPPED_WEIGHTS.is_file()")
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    result = run_cli("perceive", "--scene", "s4", "--entropy", "0.2", cwd=tmp_path)
    assert result.returncode == 0 and json.loads(result.stdout)["box"]["slots"] == 4


def test_generic_names_are_not_importable_at_the_top(tmp_path):
    code = ("import importlib.util as u; "
            "print([n for n in ('sim', 'domains', 'problems', 'fd_wrapper') if u.find_spec(n)])")
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stdout + done.stderr
