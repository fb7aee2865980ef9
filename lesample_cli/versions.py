"""Versions of lesample and of what it ran with, for the run records."""

from __future__ import annotations

import platform
import sys
from importlib import metadata

PACKAGES = ("lesample", "numpy", "fast-downward.translate", "up-fast-downward", "pybullet",
            "ompl", "torch", "click", "rich", "pyyaml")


def versions() -> dict[str, str]:
    found = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found
