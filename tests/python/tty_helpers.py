"""A stream that says it is a terminal, for the tests of what is drawn only on one (progress bars)."""

from __future__ import annotations


class Terminal:
    """Wraps a stream; ``isatty()`` is True, everything else is the stream's."""

    def __init__(self, stream):
        self._stream = stream

    def isatty(self) -> bool:
        return True

    def __getattr__(self, name):
        return getattr(self._stream, name)
