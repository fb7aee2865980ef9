"""Reading and writing the files the stages exchange: ``-`` is stdin/stdout, writes are atomic.

Every command writes through ``write_text``/``write_bytes``/``write_files``, and checks its
outputs first with ``check_output``, so every output path is judged the same way:

* a regular file (or a missing one) is written atomically: a temporary file beside it, then a
  rename over it; the file gets the mode the user's umask gives a new file (an existing
  file keeps its mode);
* a symlink is followed: its target is what is written;
* anything else (``/dev/null``, ``/dev/stdout``, a FIFO, a terminal) is written through, never
  replaced (a rename over ``/dev/null`` run as root would replace the device node);
* ``''``, a directory, a parent that is a file, an unwritable directory, a full disk: a
  FileError that names the path (exit 30), and no file is left behind.

Inputs are bounded (``MAX_INPUT_BYTES``), YAML anchors and aliases are refused (a 1 KB alias
bomb expands to hundreds of MB), and a JSON document nested too deeply is a FormatError.
"""

from __future__ import annotations

import json
import os
import stat
import sys
import tempfile
from pathlib import Path
from typing import Any, Mapping

import yaml

from lesample.errors import FileError, FormatError

STDIO = "-"
MAX_INPUT_BYTES = 64 * 1024 * 1024  # no file the stages exchange comes near this


def display_name(path: str | os.PathLike, output: bool = False) -> str:
    return ("<stdout>" if output else "<stdin>") if str(path) == STDIO else str(path)


def _read_error(err: OSError) -> str:
    return f"cannot read: {err.strerror or err}"


def require_file(path: str | os.PathLike, what: str) -> None:
    """A FileError naming ``path`` unless it is a file: "is a folder, expected a {what}" or
    "no such {what}" (``what``: "image file", "weights file", ...)."""
    source = str(path)
    if Path(source).is_dir():
        article = "an" if what[:1] in "aeiou" else "a"
        raise FileError(f"is a folder, expected {article} {what}", source=source)
    if not Path(source).is_file():
        raise FileError(f"no such {what}", source=source)


def read_bytes(path: str | os.PathLike, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of ``path`` (stdin for ``-``), at most ``limit`` of them."""
    source = display_name(path)
    try:
        if str(path) == STDIO:
            data = sys.stdin.buffer.read(limit + 1)
        else:
            if str(path) == "":
                raise FileError("empty file name", source="''")
            with open(path, "rb") as handle:
                data = handle.read(limit + 1)
    except FileNotFoundError:
        raise FileError("no such file", source=source) from None
    except IsADirectoryError:
        raise FileError("is a directory, expected a file", source=source) from None
    except OSError as err:
        raise FileError(_read_error(err), source=source) from None
    if len(data) > limit:
        raise FileError(f"larger than {limit // (1024 * 1024)} MB", source=source)
    return data


def read_text(path: str | os.PathLike, limit: int = MAX_INPUT_BYTES) -> str:
    """The whole text of ``path``, or of stdin for ``-``; a FileError names the file."""
    data = read_bytes(path, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise FileError(f"cannot read: not UTF-8 text (byte {err.start})",
                        source=display_name(path)) from None


# --- writing -------------------------------------------------------------------------------

def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _write_error(path: str, err: OSError) -> FileError:
    return FileError(f"cannot write: {err.strerror or err}", source=path)


def check_output(path: str | os.PathLike) -> None:
    """Judge an output path before any work is done: FileError (naming it) unless a file
    can be written there. ``-`` (stdout) is always fine."""
    _Target(path)


class _Target:
    """Where the bytes for one output path go: a real file replaced by a rename, or a special
    file written through."""

    def __init__(self, path: str | os.PathLike):
        self.name = str(path)
        self.stdout = self.name == STDIO
        self.through = False
        self.tmp: str | None = None
        if self.stdout:
            return
        if self.name == "":
            raise FileError("empty file name", source="''")
        if "\0" in self.name:
            raise FileError("a file name cannot hold a NUL byte", source=self.name)
        try:
            st = os.stat(self.name)  # follows symlinks, and /dev/stdout's link to a pipe
        except FileNotFoundError:
            st = None
        except OSError as err:
            raise _write_error(self.name, err) from None
        if st is not None and stat.S_ISDIR(st.st_mode):
            raise FileError("is a directory, expected a file", source=self.name)
        self.mode = stat.S_IMODE(st.st_mode) if st else None
        # a device, FIFO or terminal, or a file reached through /dev or /proc (/dev/stdout
        # redirected to a file is the shell's file: written through, as `>` would)
        self.through = st is not None and (not stat.S_ISREG(st.st_mode)
                                           or self.name.startswith(("/dev/", "/proc/")))
        if self.through:
            self.real = Path(self.name)
            if not os.access(self.name, os.W_OK):
                raise FileError("cannot write: permission denied", source=self.name)
            return
        real = Path(os.path.realpath(self.name))  # a symlink is followed, dangling or not
        self.real = real
        self._check_parent(real.parent)

    def _check_parent(self, parent: Path) -> None:
        probe = parent
        while not probe.exists():  # missing folders are made; the first existing one decides
            if probe.is_symlink():
                raise FileError(f"cannot write: {probe} is a dangling symlink", source=self.name)
            probe = probe.parent
        if not probe.is_dir():
            raise FileError(f"cannot write: {probe} is not a directory", source=self.name)
        if not os.access(probe, os.W_OK | os.X_OK):
            raise FileError(f"cannot write: permission denied in {probe}", source=self.name)

    def prepare(self, data: bytes) -> None:
        """Stage ``data``: a written temporary file for a real file (nothing for the others)."""
        self.data = data
        if self.stdout or self.through:
            return
        try:
            self.real.parent.mkdir(parents=True, exist_ok=True)
            fd, self.tmp = tempfile.mkstemp(dir=self.real.parent, prefix=f".{self.real.name}.",
                                            suffix=".tmp")
        except OSError as err:
            raise _write_error(self.name, err) from None
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
                handle.flush()
                os.fchmod(handle.fileno(), self.mode if self.mode is not None
                          else 0o666 & ~_umask())
        except OSError as err:
            self.discard()
            raise _write_error(self.name, err) from None

    def commit(self) -> None:
        if self.stdout:
            sys.stdout.flush()
            sys.stdout.buffer.write(self.data)
            sys.stdout.buffer.flush()
            return
        try:
            if self.through:
                with open(self.real, "wb") as handle:  # a device, FIFO or terminal
                    handle.write(self.data)
                return
            os.replace(self.tmp, self.real)
            self.tmp = None
        except OSError as err:
            self.discard()
            raise _write_error(self.name, err) from None

    def discard(self) -> None:
        if self.tmp is not None:
            Path(self.tmp).unlink(missing_ok=True)
            self.tmp = None


def write_files(outputs: Mapping[str | os.PathLike, str | bytes]) -> None:
    """Write several files as one: every path is checked and every real file staged before
    the first is renamed into place, so a failure leaves none of them (special files and
    stdout, which cannot be staged, are written last)."""
    targets = [(_Target(path), data.encode("utf-8") if isinstance(data, str) else data)
               for path, data in outputs.items()]
    names = [str(p) for p in outputs]
    if len({t.real for t, _ in targets if not t.stdout}) < sum(not t.stdout for t, _ in targets):
        raise FileError("the same file is given for two outputs", source=names[-1])
    try:
        for target, data in targets:
            target.prepare(data)
        for target, _ in sorted(targets, key=lambda td: td[0].through or td[0].stdout):
            target.commit()
    finally:
        for target, _ in targets:
            target.discard()


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    write_files({path: data})


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see the module's docstring); ``-`` is stdout."""
    write_files({path: text})


# --- parsing -------------------------------------------------------------------------------

def check_header(data: Any, fmt: str, version: int, source: str, what: str) -> None:
    """The one check of a versioned file's header: its ``format`` names it and its ``version``
    is the one this lesample reads. ``what`` names the kind of file in the error."""
    if not isinstance(data, Mapping) or data.get("format") != fmt:
        article = "an" if what[:1] in "aeiou" else "a"
        raise FormatError(f"not {article} {what} (expected format {fmt!r})", source=source)
    if data.get("version") != version:
        raise FormatError(f"{what} version {repr(data.get('version'))[:40]}, this lesample "
                          f"reads version {version}", source=source)


class _NoAliasLoader(yaml.SafeLoader):
    """safe_load without anchors and aliases: no file of ours needs them, and they let 1 KB
    expand to hundreds of MB."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent) or getattr(self.peek_event(), "anchor", None):
            mark = self.peek_event().start_mark
            raise yaml.MarkedYAMLError(problem="anchors and aliases are not allowed",
                                       problem_mark=mark)
        return super().compose_node(parent, index)


def load_yaml(path: str | os.PathLike, text: str | None = None) -> Any:
    text = read_text(path) if text is None else text
    source = display_name(path)
    try:
        return yaml.load(text, Loader=_NoAliasLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise FormatError(f"{where}not valid YAML ({problem})", source=source) from None
    except ValueError as err:  # an integer of more than 4300 digits
        raise FormatError(f"not valid YAML ({str(err)[:80]})", source=source) from None
    except RecursionError:
        raise FormatError("not valid YAML (nested too deeply)", source=source) from None


def load_json(path: str | os.PathLike, text: str | None = None) -> Any:
    text = read_text(path) if text is None else text
    source = display_name(path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise FormatError(f"line {err.lineno}: not valid JSON ({err.msg})", source=source) from None
    except ValueError as err:  # an integer of more than 4300 digits
        raise FormatError(f"not valid JSON ({str(err)[:80]})", source=source) from None
    except RecursionError:
        raise FormatError("not valid JSON (nested too deeply)", source=source) from None


def dump_json(data: Any) -> str:
    return json.dumps(data, indent=2) + "\n"
