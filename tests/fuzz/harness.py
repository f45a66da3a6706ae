"""What the atheris fuzz targets share: the rule for what may come out, quiet output, temp files.

A target is a function ``one_input(data: bytes) -> None``; `fuzz` hands it to atheris (libFuzzer
flags and corpus directories come from the command line, see tests/fuzz/README.md). Only
`mccd.MccdError` subclasses may escape from the library (`library_call`), and from the CLI only a
return code or argparse's SystemExit (`tests/fuzz/fuzz_cli.py`): anything else propagates, which
atheris reports as a crash and saves the input under the artifact prefix.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import pkgutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import atheris

# Coverage feedback for mccd's own Python (every module, including the CLI's lazily imported
# ones) and the parsers it relies on; the C++ core is not instrumented (its sanitizer run is
# make test-sanitize).
with atheris.instrument_imports(include=["mccd", "tomllib", "json", "zipfile"]):
    import mccd

    for _module in pkgutil.walk_packages(mccd.__path__, "mccd."):
        if not _module.name.endswith("__main__"):  # that one runs the command line
            importlib.import_module(_module.name)

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"

#: One scratch directory per fuzzing process; each input overwrites the same files in it.
SCRATCH = Path(tempfile.mkdtemp(prefix="mccd-fuzz-"))


def scratch_file(name: str, data: bytes) -> Path:
    """Writes ``data`` to SCRATCH/name (replacing the previous input) and returns the path."""
    path = SCRATCH / name
    path.write_bytes(data)
    return path


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Standard output and error go nowhere, standard input is empty (a "-" scenario reads it)."""
    sink = io.StringIO()
    stdin = io.TextIOWrapper(io.BytesIO(b""), encoding="utf-8")
    saved = sys.stdin
    sys.stdin = stdin
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            yield
    finally:
        sys.stdin = saved


def library_call(function: Callable[[], object]) -> object | None:
    """Calls ``function``; an MccdError (bad input, reported cleanly) gives None, anything else escapes."""
    try:
        return function()
    except mccd.MccdError:
        return None


def fuzz(one_input: Callable[[bytes], None]) -> None:
    """Runs atheris on ``one_input`` with this process's command line (libFuzzer flags, corpora)."""
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
