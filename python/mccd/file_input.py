"""Reading input files safely: the one reader behind scenarios, plans, simulation files and run
directories.

A path given by a user may name anything: ``/dev/zero`` (endless, ``st_size`` 0), a FIFO (an open
blocks until a writer comes), a directory, a terminal, or a huge file. `open_input` opens without
blocking, refuses whatever is not a regular file and whatever is larger than the caller's limit,
and gives a handle that never reads past that limit; `read_input` reads it whole. ``"-"`` is
standard input, read up to the same limit. Errors are `InputFileError` (an InvalidInputError)
naming the file: code ``io`` (unreadable, not a regular file) or ``file-too-large``.
"""

from __future__ import annotations

import io
import os
import stat
import sys
from pathlib import Path
from typing import BinaryIO

from mccd import _core
from mccd._core import ErrorCode

__all__ = ["STDIN", "InputFileError", "open_input", "read_input"]

#: The path that means standard input.
STDIN = "-"

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


class InputFileError(_core.InvalidInputError):
    """An input file cannot be read: the message names the file (code ``io`` or ``file-too-large``)."""

    def __init__(self, source: str, message: str, code: ErrorCode = ErrorCode.IO):
        super().__init__(f"{source}: {message}", code)
        #: The file, as the message names it (``<stdin>`` for standard input).
        self.source = source
        #: The message without the file name.
        self.reason = message


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _too_large(source: str, size: int, limit: int) -> InputFileError:
    return InputFileError(source, f"file has {size} bytes, more than {limit}", ErrorCode.FILE_TOO_LARGE)


class _Limited(io.RawIOBase):
    """A read-only stream over ``raw`` that raises InputFileError once more than ``limit`` bytes
    were read (a file that grows after the size check, or standard input)."""

    def __init__(self, raw: BinaryIO, source: str, limit: int, *, owned: bool = True, regular: bool = True):
        super().__init__()
        self._raw, self._source, self._limit, self._count, self._owned = raw, source, limit, 0, owned
        # A regular file is counted by its position (readers seek about in it); anything else by
        # the bytes read (a device such as /dev/zero seeks, but its position stays 0).
        self._by_position = regular and raw.seekable()

    def readable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return self._by_position

    def seek(self, offset: int, whence: int = io.SEEK_SET) -> int:
        return self._raw.seek(offset, whence)

    def tell(self) -> int:
        return self._raw.tell()

    def readinto(self, buffer: bytearray | memoryview) -> int:  # type: ignore[override]
        view = memoryview(buffer).cast("B")
        # Read at most one byte past the limit: that byte tells the limit is exceeded.
        end = self._raw.tell() if self._by_position else self._count
        data = self._raw.read(max(0, min(len(view), self._limit + 1 - end)))
        self._count = end + len(data)
        if self._count > self._limit:
            raise InputFileError(self._source, f"more than {self._limit} bytes", ErrorCode.FILE_TOO_LARGE)
        view[: len(data)] = data
        return len(data)

    def close(self) -> None:
        if self._owned:  # standard input stays open
            self._raw.close()
        super().close()


def open_input(path: str | Path, *, limit: int, source: str | None = None) -> BinaryIO:
    """A binary handle on the regular file at ``path`` (``"-"``: standard input) that refuses to
    read more than ``limit`` bytes. Raises InputFileError for a missing or unreadable file, one that
    is not a regular file (checked before anything is read, so a FIFO or device never blocks) or
    one larger than ``limit``. ``source`` names the file in messages (default: the path)."""
    if str(path) == STDIN:
        name = source or "<stdin>"
        stream = sys.stdin.buffer if sys.stdin is not None else None
        if stream is None:
            raise InputFileError(name, "cannot read the file: there is no standard input")
        try:
            regular = stat.S_ISREG(os.fstat(stream.fileno()).st_mode)
        except (OSError, ValueError, io.UnsupportedOperation):
            regular = False
        return io.BufferedReader(_Limited(stream, name, limit, owned=False, regular=regular))
    name = source or str(path)
    try:
        # O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise InputFileError(name, f"cannot read the file: {exc.strerror or exc}") from None
    try:
        status = os.fstat(fd)
        if not stat.S_ISREG(status.st_mode):
            raise InputFileError(name, f"not a regular file ({_kind(status.st_mode)})")
        if status.st_size > limit:
            raise _too_large(name, status.st_size, limit)
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        raw = os.fdopen(fd, "rb", buffering=0)
    except BaseException:
        os.close(fd)
        raise
    return io.BufferedReader(_Limited(raw, name, limit))


def read_input(path: str | Path, *, limit: int, source: str | None = None) -> bytes:
    """The whole content of the file at ``path`` (``"-"``: standard input), at most ``limit`` bytes;
    see `open_input` for what is refused."""
    name = source or ("<stdin>" if str(path) == STDIN else str(path))
    with open_input(path, limit=limit, source=source) as handle:
        try:
            return handle.read()
        except OSError as exc:
            raise InputFileError(name, f"cannot read the file: {exc.strerror or exc}") from None
