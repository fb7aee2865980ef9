"""Typed fields of the files the stages exchange: each check names the field it rejects.

``fail`` is a function from a message to the FormatError to raise (it adds the file, and
the place in it, such as ``objects[3]``).
"""

from __future__ import annotations

import math
from typing import Any, Callable

Fail = Callable[[str], Exception]


def number(value: Any, what: str, fail: Fail) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise fail(f"{what}: expected a finite number")
    return float(value)


def numbers(value: Any, what: str, length: int, fail: Fail) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise fail(f"{what}: expected a list of {length} numbers")
    return tuple(number(v, what, fail) for v in value)


def count(value: Any, what: str, low: int, high: int, fail: Fail) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise fail(f"{what}: expected an integer from {low} to {high}")
    return value


def text(value: Any, what: str, fail: Fail, default: str | None = None) -> str:
    if value is None and default is not None:
        return default
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise fail(f"{what}: expected a name")
    return str(value)


def flag(value: Any, what: str, fail: Fail, default: bool = False) -> bool:
    if value is None:
        return default
    if not isinstance(value, bool):
        raise fail(f"{what}: expected true or false")
    return value


def plain(value: Any, what: str, fail: Fail, depth: int = 0) -> Any:
    """Data kept as is (simulator state, provenance): JSON-like only, no dates, shallow."""
    if depth > 8:
        raise fail(f"{what}: nested too deeply")
    if isinstance(value, dict):
        return {text(k, what, fail): plain(v, f"{what}.{k}", fail, depth + 1)
                for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v, what, fail, depth + 1) for v in value]
    if value is None or isinstance(value, (str, bool, int)):
        return value
    if isinstance(value, float) and math.isfinite(value):
        return value
    raise fail(f"{what}: expected plain data (text, numbers, lists, mappings)")
