"""Shipped scenes (s1 ... s5) and example PDDL problems, shipped as package data.

``problems.path("s1.yaml")`` finds a shipped file both in a checkout and in an installed copy.
"""

from importlib.resources import files
from pathlib import Path


def path(name: str) -> Path:
    return Path(str(files(__name__) / name))
