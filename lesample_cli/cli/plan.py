"""``lesample plan``: Fast Downward on a PDDL problem."""

from __future__ import annotations

import re
import sys

import click

from lesample.domains import grocery
from lesample import fd_wrapper
from lesample.cli.common import (MAX_SECONDS, PLANNER_CODES, Finite, as_path, exit_codes,
                                 output_option)
from lesample.errors import PDDLError
from lesample.fileio import display_name, read_text, write_text
from lesample.domains.grocery import HYPOTHESIS_TAG

DOMAIN_NAME = re.compile(r"\(\s*:domain\s+([^\s()]+)\s*\)", re.IGNORECASE)


def _check_domain(problem_text: str, problem: str, domain: str | None) -> str:
    """The domain file to use: --domain, else the shipped grocery domain when the problem is
    for it; a problem for another domain without --domain is an error, not a guess."""
    if domain is not None:
        return domain
    match = DOMAIN_NAME.search(problem_text)
    if match and match.group(1).lower() != "grocery":
        raise PDDLError(f"problem is for domain {match.group(1)!r}: pass its file with --domain",
                        source=display_name(problem))
    return str(grocery.DOMAIN_PDDL)


@click.command(epilog=exit_codes(31, *PLANNER_CODES))
@click.argument("problem", metavar="PROBLEM")
@click.option("--domain", "-d", default=None,
              help="PDDL domain file [default: the shipped grocery domain].")
@output_option(help="Plan file, in Fast Downward's format ('-' for stdout).")
@click.option("--alias", default=None, help="A Fast Downward alias, e.g. lama-first.")
@click.option("--search", default=None,
              help=f"A Fast Downward search string [default: {fd_wrapper.DEFAULT_SEARCH}].")
@click.option("--time-limit", type=Finite(min=0, min_open=True, max=MAX_SECONDS), default=None,
              help="Seconds; the planner's whole process tree is killed at the limit.")
@click.option("--memory-limit", type=click.IntRange(min=16, max=2 ** 30), default=None,
              help="Megabytes.")
@click.option("--planner", "driver", default=None, envvar=fd_wrapper.planner.ENV_DRIVER,
              help="A fast-downward.py to use instead of the bundled one "
                   f"(also ${fd_wrapper.planner.ENV_DRIVER}).")
def plan(problem: str, domain: str | None, output: str, alias: str | None, search: str | None,
         time_limit: float | None, memory_limit: int | None, driver: str | None) -> None:
    """Solve PROBLEM with Fast Downward and write the plan.

    Works on any STRIPS/ADL domain Fast Downward accepts. A hypothesis line in the problem
    (from 'lesample sample') is copied into the plan as a comment, for 'lesample execute'.

    \b
    Examples:
      lesample plan problem.pddl -o plan.txt
      lesample plan p01.pddl --domain blocks.pddl --alias lama-first
    """
    if alias and search:
        raise click.UsageError("give --alias or --search, not both")
    text = read_text(problem)
    with as_path(problem, ".pddl", text) as problem_file:
        result = fd_wrapper.plan(_check_domain(text, problem, domain), problem_file,
                                 search=search, alias=alias, time_limit=time_limit,
                                 memory_limit_mb=memory_limit, driver=driver)
    header = [ln for ln in text.splitlines() if ln.startswith(HYPOTHESIS_TAG)][:1]
    write_text(output, "".join(f"{ln}\n" for ln in header) + result.text())
    search_ms = f", search {result.search_time * 1000:.1f} ms" if result.search_time else ""
    click.echo(f"plan: {len(result.actions)} actions, cost {result.cost}, "
               f"{result.wall:.2f} s{search_ms}", err=True)
    sys.stdout.flush()
