"""Registries of pluggable parts (methods, simulators, detectors): name -> an entry that says
everything about the part, its factory named as "module:attribute" and imported only when
asked for, so a light part never pays for a heavy one's imports."""

from __future__ import annotations

import importlib
from typing import Any, Mapping, Protocol


class Entry(Protocol):
    factory: str  # "module:attribute"
    help: str  # one line for the command line's --help


def load(registry: Mapping[str, Entry], name: str, kind: str) -> Any:
    if name not in registry:
        raise ValueError(f"unknown {kind} {name!r} (known: {', '.join(registry)})")
    module, attr = registry[name].factory.split(":")
    return getattr(importlib.import_module(module), attr)


def choices_help(registry: Mapping[str, Entry]) -> str:
    """The entries' one-line help, for a click option over the registry."""
    return "; ".join(f"{name}: {entry.help}" for name, entry in registry.items())
