"""The planning methods, by name. A test loops over this registry, so a method added here is
tested the day it is added.

A method sees only the belief (and its own history of observations), never the world. Each
round it returns a Decision: the hypothesis it planned for, the actions, and how many of
them to execute before asking it again (None: all, until Validate fails).
"""

from __future__ import annotations

from typing import Callable

from lesample.methods.base import Decision, Method, MethodContext
from lesample.registry import load

METHODS: dict[str, str] = {
    "lesample": "lesample.methods.lesample:LESample",
    "ffreplan": "lesample.methods.ffreplan:FFReplan",
    "bpstream": "lesample.methods.bpstream:BPStream",
    "pomcp-er": "lesample.methods.pomcp_er:POMCPER",
    "despot": "lesample.methods.despot:DESPOT",
}


def method(name: str) -> Callable[[MethodContext], Method]:
    return load(METHODS, name, "method")


__all__ = ["METHODS", "Decision", "Method", "MethodContext", "method"]
