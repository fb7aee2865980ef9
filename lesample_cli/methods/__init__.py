"""The planning methods, by name. A test loops over this registry, so a method added here is
tested the day it is added.

A method sees only the belief (and its own history of observations), never the world. Each
round it returns a Decision: the hypothesis it planned for, the actions, and how many of
them to execute before asking it again (None: all, until Validate fails).
"""

from __future__ import annotations

from typing import Callable

from lesample_cli.methods.base import Decision, Method, MethodContext
from lesample_cli.registry import load

METHODS: dict[str, str] = {
    "lesample": "lesample_cli.methods.lesample:LESample",
    "ffreplan": "lesample_cli.methods.ffreplan:FFReplan",
    "bpstream": "lesample_cli.methods.bpstream:BPStream",
    "pomcp-er": "lesample_cli.methods.pomcp_er:POMCPER",
    "despot": "lesample_cli.methods.despot:DESPOT",
}


def method(name: str) -> Callable[[MethodContext], Method]:
    return load(METHODS, name, "method")


__all__ = ["METHODS", "Decision", "Method", "MethodContext", "method"]
