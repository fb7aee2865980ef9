"""A results file that survives interruption: finished episodes are appended to a JSON-lines
file one line at a time, flushed and synced; a rerun reads the file back, drops a torn last
line, and runs only what is missing."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from lesample.errors import FileError, FormatError
from lesample.loop.record import RunRecord


class ResultsFile:
    """An append-only JSON-lines file of episode records."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)

    def load(self, repair: bool = False) -> list[dict[str, Any]]:
        """The records so far. A torn last line (an interrupted write) is ignored, and with
        ``repair`` (only the writer may) cut off the file, so the next append starts clean."""
        return [record for _, record in self._numbered(repair)]

    def _numbered(self, repair: bool = False) -> list[tuple[int, dict[str, Any]]]:
        if not self.path.exists():
            return []
        try:
            data = self.path.read_bytes()
        except OSError as err:
            raise FileError(f"cannot read: {err.strerror}", source=str(self.path)) from None
        end = data.rfind(b"\n") + 1
        if repair and end < len(data):
            with open(self.path, "r+b") as handle:
                handle.truncate(end)
        records = []
        for number, line in enumerate(data[:end].decode().splitlines(), 1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as err:
                raise FormatError(f"line {number}: not JSON ({err.msg})",
                                  source=str(self.path)) from None
            if not isinstance(record, dict) or "key" not in record:
                raise FormatError(f"line {number}: not a bench record (no 'key')",
                                  source=str(self.path))
            records.append((number, record))
        return records

    def runs(self) -> list[RunRecord]:
        """The records as run records, each checked; a bad one is refused with its line."""
        out = []
        for number, record in self._numbered():
            try:
                out.append(RunRecord.from_dict(record, str(self.path)))
            except FormatError as err:
                message = str(err).removeprefix(f"{self.path}: ")
                raise FormatError(f"line {number}: {message}", source=str(self.path)) from None
        return out

    def done(self) -> set[str]:
        """The keys already run; repairs a torn last line."""
        return {r["key"] for r in self.load(repair=True)}

    def append(self, record: dict[str, Any]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "a") as handle:
            handle.write(json.dumps(record, sort_keys=True) + "\n")
            handle.flush()
            os.fsync(handle.fileno())
