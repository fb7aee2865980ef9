"""Reading and writing the files the stages exchange: ``-`` is stdin/stdout, writes are atomic."""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, Mapping

import yaml

from lesample.errors import FileError, FormatError

STDIO = "-"


def display_name(path: str | os.PathLike) -> str:
    return "<stdin>" if str(path) == STDIO else str(path)


def read_text(path: str | os.PathLike) -> str:
    """The whole text of ``path``, or of stdin for ``-``; a FileError names the file."""
    if str(path) == STDIO:
        return sys.stdin.read()
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileError("no such file", source=str(path)) from None
    except IsADirectoryError:
        raise FileError("is a directory, expected a file", source=str(path)) from None
    except UnicodeDecodeError as err:
        raise FileError(f"cannot read: not UTF-8 text (byte {err.start})", source=str(path)) from None
    except OSError as err:
        raise FileError(f"cannot read: {err.strerror or err}", source=str(path)) from None


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a temporary file, then a rename); ``-`` is stdout."""
    if str(path) == STDIO:
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as err:
        raise FileError(f"cannot write: {err.strerror or err}", source=str(path)) from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def check_header(data: Any, fmt: str, version: int, source: str, what: str) -> None:
    """The one check of a versioned file's header: its ``format`` names it and its ``version``
    is the one this lesample reads. ``what`` names the kind of file in the error."""
    if not isinstance(data, Mapping) or data.get("format") != fmt:
        raise FormatError(f"not a {what} (expected format {fmt!r})", source=source)
    if data.get("version") != version:
        raise FormatError(f"{what} version {data.get('version')!r}, this lesample reads "
                          f"version {version}", source=source)


def load_yaml(path: str | os.PathLike, text: str | None = None) -> Any:
    text = read_text(path) if text is None else text
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise FormatError(f"{where}not valid YAML ({problem})", source=display_name(path)) from None


def load_json(path: str | os.PathLike, text: str | None = None) -> Any:
    text = read_text(path) if text is None else text
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise FormatError(
            f"line {err.lineno}: not valid JSON ({err.msg})", source=display_name(path)
        ) from None


def dump_json(data: Any) -> str:
    return json.dumps(data, indent=2) + "\n"
