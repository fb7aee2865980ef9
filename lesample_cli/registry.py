"""Registries of pluggable parts (methods, simulators, detectors): name -> "module:attribute",
imported only when asked for, so a light part never pays for a heavy one's imports."""

from __future__ import annotations

import importlib
from typing import Any, Mapping


def load(registry: Mapping[str, str], name: str, kind: str) -> Any:
    if name not in registry:
        raise ValueError(f"unknown {kind} {name!r} (known: {', '.join(registry)})")
    module, attr = registry[name].split(":")
    return getattr(importlib.import_module(module), attr)
