"""Shared fixtures: the shipped catalogue, small scenes, and a way to run the real CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from lesample.core.catalogue import default_catalogue

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def catalogue():
    return default_catalogue()


def run_cli(*args: str, stdin: str | None = None, cwd: str | os.PathLike | None = None,
            env: dict | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    """The real ``lesample`` command, as a separate process."""
    return subprocess.run([sys.executable, "-m", "lesample", *map(str, args)], input=stdin,
                          capture_output=True, text=True, cwd=cwd, timeout=timeout,
                          env={**os.environ, **(env or {})})


@pytest.fixture
def cli():
    return run_cli


def pytest_addoption(parser):
    parser.addoption("--run-slow", action="store_true",
                     help="also run the tests marked slow (whole physical episodes); CI does")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--run-slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --run-slow (CI does)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
