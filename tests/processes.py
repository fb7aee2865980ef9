"""Finding processes by their command line (/proc), for the tests that look for survivors."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path


def processes_mentioning(text: str) -> list[tuple[int, str]]:
    """(pid, command line) of every live process whose command line contains ``text``."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if text in cmdline and state != "Z":  # a zombie has ended, only not been reaped
            found.append((int(pid), cmdline))
    return found


def downward_processes(marker: str) -> list[tuple[int, str]]:
    """Planner processes (FD's driver, translator or ``downward`` search binary) whose command
    line carries ``marker``: a search string only one test uses, since other planners may be
    running on the machine."""
    return [(pid, cmd) for pid, cmd in processes_mentioning(marker)
            if "downward" in cmd and " -m lesample" not in cmd]


def wait_for_planner(marker: str, proc: subprocess.Popen, seconds: float = 30) -> list:
    """The (pid, command) of the search binaries carrying ``marker``, once there is one."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and proc.poll() is None:
        found = [p for p in downward_processes(marker) if "bin/downward" in p[1]]
        if found:
            return found
        time.sleep(0.05)
    raise AssertionError(f"no planner with {marker} started")


def problem_file(scene: str, path: Path, run_cli) -> Path:
    """``scene`` perceived at H 0.1 and sampled into a PDDL problem at ``path``."""
    belief = run_cli("perceive", "--scene", scene, "--entropy", "0.1").stdout
    path.write_text(run_cli("sample", "-", "-o", "-", stdin=belief).stdout)
    return path
