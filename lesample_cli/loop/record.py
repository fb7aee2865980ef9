"""The run record: what one episode did, with everything needed to run it again.

One type, written here and read here, by ``loop --json-out``, the bench's results file, the
report and its claims. ``RunRecord.from_dict`` checks the header and every field a reader
relies on, so a damaged results file is refused with the line and the field at fault rather
than failing deep inside a table.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, fields
from typing import Any

from lesample.errors import FormatError
from lesample.fileio import check_header

FORMAT, VERSION = "lesample-run", 1

# The result fields the report reads, and their types (bool counts as a number: a flag).
RESULT_NUMBERS = ("items_packed", "items_total", "mistakes", "actions", "failed_actions",
                  "plan_calls", "decisions", "planning_time", "motion_time", "robot_time",
                  "episode_time", "wall_time", "time_per_action")
RESULT_FLAGS = ("success", "timed_out")


@dataclass
class RunRecord:
    method: str
    scene: str
    entropy: float
    noise: str
    seed: int
    wrong_top: float | None = None
    recovery: str = "hold"
    sim: str = "symbolic"
    perception: str = "synthetic"
    result: dict[str, Any] | None = None  # EpisodeResult.to_dict(); None when it raised
    error: str | None = None  # why the episode could not run
    config: dict[str, Any] = field(default_factory=dict)
    versions: dict[str, str] = field(default_factory=dict)
    lesample: str | None = None
    scene_path: str | None = None
    run: int | None = None  # the bench's run number and key, when it came from a bench
    key: str | None = None

    @property
    def succeeded(self) -> bool:
        return bool(self.result and self.result["success"])

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"format": FORMAT, "version": VERSION}
        for f in fields(self):
            value = copy.deepcopy(getattr(self, f.name))
            if value is not None or f.name in ("result", "wrong_top"):
                data[f.name] = value
        return data

    @classmethod
    def from_dict(cls, data: Any, source: str) -> "RunRecord":
        check_header(data, FORMAT, VERSION, source, "run record")
        known = {f.name for f in fields(cls)}
        values = {k: v for k, v in data.items() if k in known}
        for name, kind in (("method", str), ("scene", str), ("noise", str), ("recovery", str)):
            if name in values and not isinstance(values[name], kind):
                raise FormatError(f"field {name!r}: expected a string", source=source)
        for name in ("method", "scene", "entropy", "noise", "seed"):
            if name not in values:
                raise FormatError(f"field {name!r} is missing", source=source)
        _number(values, "entropy", source)
        if values.get("wrong_top") is not None:
            _number(values, "wrong_top", source)
        if not isinstance(values["seed"], int) or isinstance(values["seed"], bool):
            raise FormatError("field 'seed': expected an integer", source=source)
        result = values.get("result")
        if result is not None:
            if not isinstance(result, dict):
                raise FormatError("field 'result': expected an object", source=source)
            for name in RESULT_NUMBERS + RESULT_FLAGS:
                if name not in result:
                    raise FormatError(f"field 'result.{name}' is missing", source=source)
                _number(result, name, source, prefix="result.")
        elif not values.get("error"):
            raise FormatError("neither a result nor an error", source=source)
        return cls(**values)


def _number(values: dict[str, Any], name: str, source: str, prefix: str = "") -> None:
    value = values[name]
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise FormatError(f"field '{prefix}{name}': expected a finite number, got {value!r}",
                          source=source)
