"""``lesample update``: fold an observation into a belief (Algorithm 1's belief update)."""

from __future__ import annotations

import click

from lesample.cli.common import exit_codes, output_option
from lesample.core.belief import dump_belief, load_belief
from lesample.core.catalogue import default_catalogue
from lesample.fileio import display_name, write_text
from lesample.loop.execution import fold, load_observation


@click.command(epilog=exit_codes(31))
@click.argument("belief_path", metavar="BELIEF")
@click.argument("observation_path", metavar="OBSERVATION")
@output_option(help="The next belief (JSON; '-' for stdout).")
def update(belief_path: str, observation_path: str, output: str) -> None:
    """Fold OBSERVATION (from 'lesample execute -o') into BELIEF and write the next belief.

    Every class seen in the hand collapses that object's belief to it (marked observed, so a
    later sample cannot forget it); supports, box slots and the object in hand are the last
    ones observed. This is the update the loop makes after every action.

    \b
    Example:  lesample update belief.json observation.json -o belief.json
    """
    if observation_path == belief_path == "-":
        raise click.UsageError("BELIEF and OBSERVATION cannot both be stdin")
    belief = load_belief(belief_path, default_catalogue())
    steps = load_observation(observation_path)
    write_text(output, dump_belief(fold(belief, steps, display_name(observation_path))))
