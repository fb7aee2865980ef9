"""Finding processes by their command line (/proc), for the tests that look for survivors."""

from __future__ import annotations

import os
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
