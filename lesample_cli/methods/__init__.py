"""The planning methods, by name. A test loops over this registry, so a method added here is
tested the day it is added; the report names and orders methods from it too.

A method sees only the belief (and its own history of observations), never the world. Each
round it returns a Decision: the hypothesis it planned for, the actions, and how many of
them to execute before asking it again (None: all, until Validate fails).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from lesample.methods.base import Decision, Method, MethodContext
from lesample.registry import load


@dataclass(frozen=True)
class MethodEntry:
    factory: str  # "module:attribute" of a class taking a MethodContext
    label: str  # how tables and figures name it
    help: str
    # The paper's Table I row (H in 0.3-0.5): total time (s), time per action (s), items
    # packed. DESPOT and POMCP-ER timed out; the paper sets their total time to 900 s ("**").
    paper_table1: tuple[float, float, float] | None = None


METHODS: dict[str, MethodEntry] = {
    "lesample": MethodEntry("lesample.methods.lesample:LESample", "LESAMPLE",
                            "Algorithm 1: plan for a hypothesis sampled from the belief",
                            (411.3, 11.5, 8.0)),
    "ffreplan": MethodEntry("lesample.methods.ffreplan:FFReplan", "FF-Replan",
                            "plan for the most probable hypothesis, replan on a failed Validate",
                            (658.3, 13.2, 8.0)),
    "bpstream": MethodEntry("lesample.methods.bpstream:BPStream", "BPSTREAM*",
                            "per-object particle filters, a replan after every action",
                            (770.4, 20.3, 8.0)),
    "despot": MethodEntry("lesample.methods.despot:DESPOT", "DESPOT",
                          "anytime regularised DESPOT over the grocery POMDP",
                          (900.0, 71.0, 4.5)),
    "pomcp-er": MethodEntry("lesample.methods.pomcp_er:POMCPER", "POMCP-ER",
                            "pomdp-py's POMCP with the paper's episodic rewards",
                            (900.0, 539.9, 1.0)),
    "weightwise": MethodEntry("lesample.methods.weightwise:WeightWise", "WEIGHTWISE",
                              "plan by calibrated weights, pick uncertain items only when "
                              "either weight can go straight into the box"),
}

# The methods of the paper's comparison, in its order (the bench's default).
PAPER_METHODS = tuple(name for name, entry in METHODS.items() if entry.paper_table1)


def method(name: str) -> Callable[[MethodContext], Method]:
    return load(METHODS, name, "method")


def label(name: str) -> str:
    """A method's name in tables and figures (its own name when not registered)."""
    return METHODS[name].label if name in METHODS else name


__all__ = ["METHODS", "PAPER_METHODS", "Decision", "Method", "MethodContext", "MethodEntry",
           "label", "method"]
