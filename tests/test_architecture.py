"""The core and the methods depend on the planner's interface (``lesample.core.planner``), not
on Fast Downward: importing them loads no subprocess machinery and no fd_wrapper."""

from __future__ import annotations

import json
import subprocess
import sys

PROBE = r"""
import importlib, json, pkgutil, sys
import lesample.core, lesample.methods
names = []
for package in (lesample.core, lesample.methods):
    for info in pkgutil.iter_modules(package.__path__):
        if info.name != "_pomdp_py":  # pomdp-py's own adapter: scipy loads subprocess
            names.append(f"{package.__name__}.{info.name}")
for name in names:
    importlib.import_module(name)
print(json.dumps({"imported": names, "subprocess": "subprocess" in sys.modules,
                  "fd_wrapper": sorted(m for m in sys.modules if "fd_wrapper" in m),
                  "planning": "lesample.loop.planning" in sys.modules}))
"""


def test_core_and_methods_load_no_subprocess_and_no_fd_wrapper():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    assert "lesample.core.planner" in found["imported"]
    assert {"lesample.methods.lesample", "lesample.methods.pomcp_er",
            "lesample.methods.despot"} <= set(found["imported"])
    assert found["subprocess"] is False
    assert found["fd_wrapper"] == []
    assert found["planning"] is False


def test_the_fast_downward_adapter_implements_the_planner_interface():
    from lesample.core.planner import Planner
    from lesample.loop.planning import TaskPlanner

    for name in ("solve", "calls", "seconds"):
        assert name in Planner.__annotations__ or hasattr(Planner, name)
        assert hasattr(TaskPlanner(), name)
