"""Writing files atomically: a reader finds the old file or the whole new one, never half of one.

Every writer of mccd (plans, simulations, summaries, benchmark tables and figures, rewritten
scenarios) goes through this module: the data is written to a temporary file beside the target,
flushed to disk, given the target's permissions (those of the file it replaces, else the umask's
default) and renamed over the target; a target that is a symbolic link is written through it (the
file it points to is replaced). On any error the temporary file is removed and the target is
untouched.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import BinaryIO, TextIO

from mccd import _core

__all__ = [
    "atomic_binary",
    "atomic_path",
    "atomic_text",
    "refuse_to_overwrite_inputs",
    "refuse_unwritable",
    "write_bytes",
    "write_text",
]


def refuse_to_overwrite_inputs(
    outputs: Iterable[str | Path], inputs: Iterable[str | Path | None], *, field: str = "out"
) -> None:
    """Raises InvalidInputError (code output-is-input) when an output would replace one of the
    inputs: the same file by any name (a symbolic or hard link counts), or an output directory is
    an input directory (a run directory exported into). An input ``"-"`` is
    standard input: the file it is redirected from, if any, counts. Commands call it before they
    do any work, so a mistyped --out never costs a plan nor destroys a scenario."""
    sources: list[tuple[str, os.stat_result]] = []
    for p in inputs:
        if p is None:
            continue
        status = _stdin_status() if str(p) == "-" else _status(Path(p))
        if status is not None:
            sources.append(("standard input" if str(p) == "-" else str(p), status))
    for out in map(Path, outputs):
        status = _status(out)
        if status is None:
            continue  # a new file is nobody's input
        for name, source in sources:
            if os.path.samestat(status, source):
                action = "write into it" if stat.S_ISDIR(status.st_mode) else "overwrite it"
                raise _core.InvalidInputError(
                    f"{out} is an input of this command ({name}); refusing to {action}",
                    _core.ErrorCode.OUTPUT_IS_INPUT,
                    field=field,
                )


def refuse_unwritable(
    outputs: Iterable[str | Path],
    *,
    given: str | Path | None = None,
    makes_directories: bool = False,
    field: str = "out",
) -> None:
    """Raises InvalidInputError (code io) when an output could not be written: its directory is
    missing (unless the writer ``makes_directories``; then the nearest directory above that
    exists must take new files), is not a directory, or does not take new files (read-only,
    permissions: tried by making a temporary file there, as the atomic writers do). The message
    names ``given``, the path the user gave (default: the output itself). Commands call it with
    `refuse_to_overwrite_inputs`, before any work, so an output that cannot be written never costs
    a plan; the writers' own errors also name the output, not their temporary file (`_replacing`)."""
    tried: set[Path] = set()
    for out in map(Path, outputs):
        shown = out if given is None else Path(given)
        if out.is_dir():
            raise _core.InvalidInputError(
                f"{shown}: cannot write {out}: it is a directory", _core.ErrorCode.IO, field=field
            )
        directory = out.parent
        while makes_directories and not directory.exists() and not directory.is_symlink():
            directory = directory.parent  # the first directory the writer will not have to make
        if directory in tried:
            continue
        tried.add(directory)
        reason = None
        if not directory.exists():
            reason = f"the directory {directory} does not exist"
        elif not directory.is_dir():
            reason = f"{directory} is not a directory"
        else:
            try:
                fd, probe = tempfile.mkstemp(dir=directory, prefix=".mccd-write-check.", suffix=".tmp")
                os.close(fd)
                os.unlink(probe)
            except OSError as exc:
                reason = f"cannot make a file in {directory}: {exc.strerror or exc}"
        if reason is not None:
            raise _core.InvalidInputError(f"{shown}: cannot be written: {reason}", _core.ErrorCode.IO, field=field)


def _status(path: Path) -> os.stat_result | None:
    """os.stat of ``path`` (links followed), None when there is no such file."""
    try:
        return path.stat()
    except OSError:
        return None


def _stdin_status() -> os.stat_result | None:
    """os.fstat of standard input (the file it is redirected from, or a pipe or terminal), None without one."""
    try:
        return os.fstat(sys.stdin.fileno()) if sys.stdin is not None else None
    except (OSError, ValueError):  # closed, or replaced by an object without a descriptor
        return None


def _new_file_mode() -> int:
    """0o666 filtered by the process's umask: the mode open() gives a new file. Read from the kernel
    where it tells (Linux), so the umask is never changed; elsewhere set and restored."""
    try:
        for line in Path("/proc/self/status").read_text(encoding="ascii").splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


@contextmanager
def _replacing(path: str | Path, suffix: str = "") -> Iterator[str]:
    """A temporary path beside ``path`` (its name ending in ``suffix``) that replaces it when the
    block ends without an error."""
    target = Path(os.path.realpath(path))
    try:
        file_mode = stat.S_IMODE(target.stat().st_mode)
    except FileNotFoundError:
        file_mode = _new_file_mode()
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{suffix}")
    except OSError as exc:  # name the file the caller asked for, not a temporary one it never saw
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, file_mode)  # mkstemp creates 0600
        os.replace(tmp, target)
    except BaseException:
        with suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextmanager
def atomic_text(path: str | Path, *, newline: str | None = None) -> Iterator[TextIO]:
    """A UTF-8 text handle whose content replaces ``path`` when the block ends without an error."""
    with _replacing(path) as tmp, open(tmp, "w", encoding="utf-8", newline=newline) as handle:
        yield handle
        handle.flush()
        os.fsync(handle.fileno())


@contextmanager
def atomic_binary(path: str | Path) -> Iterator[BinaryIO]:
    """A binary handle whose content replaces ``path`` when the block ends without an error."""
    with _replacing(path) as tmp, open(tmp, "wb") as handle:
        yield handle
        handle.flush()
        os.fsync(handle.fileno())


@contextmanager
def atomic_path(path: str | Path, *, suffix: str = "") -> Iterator[Path]:
    """The name of an empty temporary file beside ``path``, ending in ``suffix``, for a writer that
    needs a file name rather than a handle (ffmpeg picks the container by the suffix); what it
    wrote there replaces ``path`` when the block ends without an error."""
    with _replacing(path, suffix) as tmp:
        yield Path(tmp)
        with open(tmp, "rb") as written:
            os.fsync(written.fileno())


def write_text(path: str | Path, text: str) -> None:
    """Writes ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_text(path) as handle:
        handle.write(text)


def write_bytes(path: str | Path, data: bytes) -> None:
    """Writes ``data`` to ``path`` atomically."""
    with atomic_binary(path) as handle:
        handle.write(data)
