"""A tiny reader of the PDDL problems lesample writes, for round-trip tests (not a parser of
PDDL in general)."""

from __future__ import annotations

import re


def init_facts(problem: str) -> set[str]:
    body = problem.split("(:init", 1)[1].split("(:goal", 1)[0]
    return {" ".join(f.split()) for f in re.findall(r"\([^()]*\)", body)}


def goal_facts(problem: str) -> set[str]:
    body = problem.split("(:goal", 1)[1]
    return {" ".join(f.split()) for f in re.findall(r"\([^()]*\)", body)}
