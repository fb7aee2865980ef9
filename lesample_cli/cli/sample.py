"""``lesample sample``: a belief to a PDDL problem for one hypothesis."""

from __future__ import annotations

import click
import numpy as np

from lesample.core.belief import load_belief
from lesample.core.catalogue import default_catalogue
from lesample.cli.common import exit_codes, output_option, seed_option
from lesample.errors import NoPlanError
from lesample.fileio import display_name, write_text
from lesample.domains.grocery import hypothesis_feasible, problem_pddl
from lesample.domains.grocery.feasibility import hypotheses


@click.command(epilog=exit_codes(11, 31))
@click.argument("belief_path", metavar="BELIEF")
@output_option()
@seed_option
@click.option("--mode", type=click.Choice(["sample", "argmax"]), default="sample",
              show_default=True,
              help="sample: weighted draw per object (LESAMPLE); argmax: most probable class "
                   "per object (FF-Replan).")
def sample(belief_path: str, output: str, seed: int, mode: str) -> None:
    """Draw one scene-graph hypothesis from BELIEF and write it as a PDDL problem.

    The problem targets the shipped grocery domain; its first line carries the hypothesis
    (';; lesample-hypothesis {...}') so that Validate can check it after execution.
    Hypotheses whose goal is unreachable (more heavy items than box slots) are redrawn.

    \b
    Example:  lesample sample belief.json --seed 3 -o problem.pddl
    """
    catalogue = default_catalogue()
    belief = load_belief(belief_path, catalogue)
    heavy = catalogue.heavy_classes
    # the same candidates, in the same order, as LESAMPLE (sample) and FF-Replan (argmax)
    candidates = hypotheses(belief, heavy, mode, np.random.default_rng(seed))
    for hypothesis in candidates:
        if hypothesis_feasible(belief.graph, hypothesis, heavy):
            write_text(output, problem_pddl(belief.graph, hypothesis, heavy))
            return
    raise NoPlanError("no hypothesis with a reachable goal", source=display_name(belief_path))
