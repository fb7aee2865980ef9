"""Options and helpers the subcommands share."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import click

from lesample.core.entropy import NOISE_MODELS
from lesample.errors import FormatError
from lesample.fileio import STDIO, read_text

EXIT_CODES_EPILOG = ("Exit codes: 0 ok; 10 unsolvable; 11 no plan; 12 validation failed; "
                     "13 action failed; 14 goal not reached; 20 time limit; 21 memory limit; "
                     "30 file error; 31 format error; 32 PDDL error; 40 planner not found; "
                     "41 planner error; 42 missing optional package; 130 interrupted.")


def entropy_option(required: bool = True):
    return click.option("--entropy", "-H", type=click.FloatRange(0.0, 1.0), required=required,
                        help="Target perceptual entropy H of Eq. 1, in [0, 1].")


noise_option = click.option("--noise", type=click.Choice(NOISE_MODELS), default="confuse",
                            show_default=True,
                            help="How entropy is added: smooth keeps the ranking, confuse moves "
                                 "mass to random wrong classes, calibrated draws the true class "
                                 "from the belief.")
seed_option = click.option("--seed", type=int, default=0, show_default=True,
                           help="Seed of every random choice.")


def output_option(default: str = STDIO, help: str = "Output file ('-' for stdout)."):
    return click.option("-o", "--output", default=default, show_default=True, help=help)


@contextmanager
def as_path(path: str, suffix: str, text: str | None = None) -> Iterator[str]:
    """A real file for ``path``: stdin ('-', whose ``text`` may have been read already) is
    copied to a temporary file first."""
    if path != STDIO:
        if not Path(path).exists():
            read_text(path)  # raises the FileError that names the file
        yield path
        return
    text = read_text(STDIO) if text is None else text
    if not text.strip():
        raise FormatError("empty input", source="<stdin>")
    fd, tmp = tempfile.mkstemp(suffix=suffix, prefix="lesample-stdin-")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        yield tmp
    finally:
        os.unlink(tmp)
