"""PDDL domains and the item catalogue, shipped as package data.

``domains.path("grocery.pddl")`` finds a shipped file both in a checkout and in an installed copy.
"""

from importlib.resources import files
from pathlib import Path


def path(name: str) -> Path:
    return Path(str(files(__name__) / name))
