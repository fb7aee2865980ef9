"""A results file that survives interruption: finished episodes are appended to a JSON-lines
file one line at a time, flushed and synced; a rerun reads the file back and runs only what is
missing.

A file is judged whole before anything is written to it: one that is not ours (not UTF-8, a
line that is not a bench record, a FIFO or a device) is refused untouched. A last line without
its newline is either a complete record (the newline is added) or a write cut short, which is
moved aside to ``<file>.torn`` (never silently dropped) before the bench appends again.
"""

from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path
from typing import Any

from lesample.errors import FileError, FormatError
from lesample.fileio import STDIO, write_bytes
from lesample.loop.record import RunRecord

RECORD_FORMAT = "lesample-run"
# The fields of a finished episode's result that the report reads, with their types.
RESULT_FIELDS = {"success": bool, "timed_out": bool, "items_packed": int, "mistakes": int,
                 "actions": int, "plan_calls": int, "decisions": int, "episode_time": float,
                 "time_per_action": float, "planning_time": float, "motion_time": float,
                 "robot_time": float, "wall_time": float, "items_total": int}
# Fields the report reads when they hold a value (null: not counted, or an older record)
OPTIONAL_FIELDS = {"put_downs": int, "wasted_actions": int}
KEY_FIELDS = {"method": str, "scene": str, "noise": str, "key": str}


def _type_error(value: Any, kind: type) -> str | None:
    """What is wrong with ``value`` as a ``kind``, or None."""
    if kind is bool:
        return None if isinstance(value, bool) else "expected true or false"
    if kind is str:
        return None if isinstance(value, str) else "expected a string"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return "expected a number"
    if kind is int and not float(value).is_integer():
        return "expected an integer"
    if not math.isfinite(value) or value < 0:
        return "expected a finite number >= 0"
    return None


def check_record(record: Any, number: int, source: str) -> None:
    """A FormatError 'line N: field: what is wrong' unless ``record`` is a bench record the
    report can read (an error record has ``result`` null and an ``error`` string)."""
    def fail(message: str) -> FormatError:
        return FormatError(f"line {number}: {message}", source=source)

    if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT or "key" not in record:
        raise fail("not a bench record (expected a lesample-run record with a 'key')")
    fields = {**KEY_FIELDS, "entropy": float, "run": int}
    for name, kind in fields.items():
        if name not in record:
            raise fail(f"{name}: missing")
        why = _type_error(record[name], kind)
        if why:
            raise fail(f"{name}: {why}")
    if not 0 <= record["entropy"] <= 1:
        raise fail("entropy: expected a number in [0, 1]")
    _check_task(record, fail)
    result = record.get("result")
    if result is None:
        if not isinstance(record.get("error"), str):
            raise fail("result: missing (and no 'error' saying why)")
        return
    if not isinstance(result, dict):
        raise fail("result: expected a mapping")
    for name, kind in RESULT_FIELDS.items():
        if name not in result:
            raise fail(f"result.{name}: missing")
        why = _type_error(result[name], kind)
        if why:
            raise fail(f"result.{name}: {why}")
    for name, kind in OPTIONAL_FIELDS.items():
        if name == "wasted_actions" and not result["success"]:
            continue  # not read for an episode that did not pack (older records count it)
        why = None if result.get(name) is None else _type_error(result[name], kind)
        if why:
            raise fail(f"result.{name}: {why}")
    if result.get("put_downs") is None:  # an older record: the report counts them in its trace
        trace = result.get("trace", [])
        if not isinstance(trace, list) or not all(isinstance(s, dict) for s in trace):
            raise fail("result.trace: expected a list of steps (mappings)")


def _check_task(record: dict, fail) -> None:
    """The fields the report rebuilds a task from: they must name known parts."""
    from lesample.core.entropy import NOISE_MODELS
    from lesample.loop.world import SIMULATORS

    seed = record.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("seed: expected an integer >= 0")
    if record["noise"] not in NOISE_MODELS:
        raise fail(f"noise: unknown noise model {record['noise'][:40]!r}")
    sim, perception = record.get("sim", "symbolic"), record.get("perception", "synthetic")
    if not isinstance(sim, str) or sim not in SIMULATORS:
        raise fail(f"sim: unknown simulator {str(sim)[:40]!r}")
    if not isinstance(perception, str) or perception not in SIMULATORS[sim].perceptions:
        raise fail(f"perception: {str(perception)[:40]!r} cannot perceive the {sim} world")
    config = record.get("config", {})
    if not isinstance(config, dict):
        raise fail("config: expected a mapping")
    if not isinstance(config.get("planner", {}), dict):
        raise fail("config.planner: expected a mapping")
    timeout = config.get("timeout", 900)
    if (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
            or not math.isfinite(timeout)):
        raise fail("config.timeout: expected a finite number")
    for name in ("sim", "perception"):
        if not isinstance(config.get(name, ""), str):
            raise fail(f"config.{name}: expected a name")


class ResultsFile:
    """An append-only JSON-lines file of episode records."""

    def __init__(self, path: str | os.PathLike):
        if str(path) in ("", STDIO):
            raise FileError("a results file must be a file (it is appended to and read back)",
                            source=repr(str(path)) if not str(path) else str(path))
        self.path = Path(path)
        self.name = str(path)
        self.torn: bytes = b""  # a last line cut short, kept aside by repair()
        self.torn_line = 0

    def _bytes(self) -> bytes | None:
        try:
            st = os.stat(self.path)
        except FileNotFoundError:
            return None
        except OSError as err:
            raise FileError(f"cannot read: {err.strerror or err}", source=self.name) from None
        if stat.S_ISDIR(st.st_mode):
            raise FileError("is a directory, expected a results file", source=self.name)
        if not stat.S_ISREG(st.st_mode):
            raise FileError("not a regular file (a results file is appended to and read "
                            "back); refused", source=self.name)
        try:
            return self.path.read_bytes()
        except OSError as err:
            raise FileError(f"cannot read: {err.strerror or err}", source=self.name) from None

    def runs(self) -> list[RunRecord]:
        """The records as run records: the whole file checked field by field (``load(strict)``,
        'line N: field: what is wrong'), then typed."""
        return [RunRecord.from_dict(record, self.name) for record in self.load(strict=True)]

    def load(self, strict: bool = False) -> list[dict[str, Any]]:
        """The records so far, the whole file checked (``strict``: every field the report
        reads, too); a file that is not a results file is refused, as it is. A torn last line
        is set aside in ``self.torn``."""
        data = self._bytes()
        if not data:
            return []
        lines = data.split(b"\n")
        last = lines.pop()  # b"" when the file ends with a newline
        records = [self._record(line, n, strict) for n, line in enumerate(lines, 1)
                   if line.strip()]
        if last.strip():
            try:
                records.append(self._record(last, len(lines) + 1, strict))
                self.torn = b""
            except FormatError:
                if not last.startswith(b"{"):  # not a record of ours cut short: not our file
                    raise
                self.torn, self.torn_line = last, len(lines) + 1
        return records

    def _record(self, line: bytes, number: int, strict: bool) -> dict[str, Any]:
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError as err:
            raise FormatError(f"line {number}: not UTF-8 text (byte {err.start}): not a "
                              "lesample results file; left untouched", source=self.name) from None
        try:
            record = json.loads(text)
        except (ValueError, RecursionError) as err:
            raise FormatError(f"line {number}: not JSON ({getattr(err, 'msg', 'too deep')}): not "
                              "a lesample results file; left untouched", source=self.name) from None
        if strict:
            check_record(record, number, self.name)
        elif not isinstance(record, dict) or not isinstance(record.get("key"), str):
            raise FormatError(f"line {number}: not a bench record (no 'key'): not a lesample "
                              "results file; left untouched", source=self.name)
        return record

    def repair(self) -> None:
        """Make the file end with a newline: a complete last record gets its newline; a torn
        last line is moved to ``<file>.torn`` and cut off."""
        data = self._bytes()
        if not data or data.endswith(b"\n"):
            return
        if self.torn:
            aside = self.path.with_name(self.path.name + ".torn")
            previous = aside.read_bytes() if aside.is_file() else b""
            write_bytes(aside, previous + self.torn + b"\n")
            with open(self.path, "r+b") as handle:
                handle.truncate(len(data) - len(self.torn))
            self.torn = b""
        else:
            with open(self.path, "ab") as handle:
                handle.write(b"\n")

    def done(self) -> set[str]:
        """The keys already run; a torn last line is kept aside first (see repair)."""
        keys = {r["key"] for r in self.load()}
        self.repair()
        return keys

    def same_weights(self, digest: str) -> None:
        """Refuse (FormatError) to go on with episodes perceived through the detector weights
        ``digest`` in a file whose episodes name other weights; records from before the
        digest was kept say nothing, and are taken as they are."""
        other = sorted({r.get("versions", {}).get("detector_weights") for r in self.load()}
                       - {None, digest})
        if other:
            raise FormatError(f"holds episodes perceived with other detector weights "
                              f"({', '.join(other)}; these are {digest}): write to another "
                              "file", source=self.name)

    def append(self, record: dict[str, Any]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            with open(self.path, "a") as handle:
                handle.write(json.dumps(record, sort_keys=True) + "\n")
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as err:
            raise FileError(f"cannot write: {err.strerror or err}", source=self.name) from None
