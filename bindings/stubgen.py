#!/usr/bin/env python3
"""Generates ``python/mccd/_core.pyi``, the typed stubs of the compiled ``mccd._core``, or checks them.

    python bindings/stubgen.py            # (re)write the stubs from the installed mccd._core
    python bindings/stubgen.py --check    # exit 1 when the checked-in stubs differ (make lint)

pybind11-stubgen writes the functions and classes from the bindings' signatures. Three things it
cannot read from the module are then written from the module itself, so that type checkers see
what Python code sees: the StrEnum classes (members as ``NAME = "value"``), the exception classes
(their ``__init__`` and the code and location attributes the translator sets) and the types of tuple
constants. Build-dependent values (``HAVE_OMPL``, ``OMPL_VERSION``, ``__version__``) are left out: the
stubs are the same for every build.
"""

from __future__ import annotations

import argparse
import difflib
import enum
import importlib
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
STUB = ROOT / "python" / "mccd" / "_core.pyi"
MODULE = "mccd._core"

_EXCEPTION_BODY = """    default_code: typing.ClassVar[ErrorCode]
    code: ErrorCode
    field: str | None
    cluster: int | None
    uav: int | None
    index: int | None
    def __init__(
        self,
        message: str = "",
        code: ErrorCode | str | None = None,
        *,
        field: str | None = None,
        cluster: int | None = None,
        uav: int | None = None,
        index: int | None = None,
    ) -> None: ...
"""


def _docstring(obj: Any, indent: str) -> str:
    doc = (obj.__doc__ or "").strip()
    return f'{indent}"""\n{indent}{doc}\n{indent}"""\n' if doc else ""


def _enum_class(cls: type[enum.StrEnum]) -> str:
    lines = [f"class {cls.__name__}(enum.StrEnum):\n", _docstring(cls, "    ")]
    lines += [f"    {member.name} = {member.value!r}\n" for member in cls]
    return "".join(lines)


def _exception_class(cls: type[BaseException]) -> str:
    bases = ", ".join(base.__name__ for base in cls.__bases__)
    return f"class {cls.__name__}({bases}):\n" + _docstring(cls, "    ") + _EXCEPTION_BODY


def _type_of(value: Any) -> str:
    """The type of a literal constant: tuple[T, ...] for homogeneous tuples, tuple[A, B] otherwise."""
    if isinstance(value, tuple):
        kinds = [_type_of(v) for v in value]
        if kinds and len(set(kinds)) == 1:
            return f"tuple[{kinds[0]}, ...]"
        return f"tuple[{', '.join(kinds)}]" if kinds else "tuple[()]"
    return type(value).__name__


def _replace_blocks(text: str, module: Any) -> str:
    """Rewrites every top-level class block that is a StrEnum or an exception."""
    out: list[str] = []
    blocks = re.split(r"(?m)^(?=\S)", text)
    for block in blocks:
        match = re.match(r"class (\w+)\(", block)
        cls = getattr(module, match.group(1), None) if match else None
        if isinstance(cls, type) and issubclass(cls, enum.StrEnum):
            out.append(_enum_class(cls))
        elif isinstance(cls, type) and issubclass(cls, BaseException):
            out.append(_exception_class(cls))
        else:
            out.append(block)
    return "".join(out)


def _type_constants(text: str, module: Any) -> str:
    """Tuple constants of the module and its classes get element types, from their runtime values
    (pybind11-stubgen writes them as a bare ``tuple`` and loses the comma of 1-tuples)."""
    out = []
    owner: Any = module
    for line in text.splitlines(keepends=True):
        top = re.match(r"class (\w+)[(:]", line)
        if top:
            owner = getattr(module, top.group(1), module)
        elif line[:1].strip():
            owner = module
        match = re.match(r"^(\s*)(\w+): (tuple|typing\.ClassVar\[tuple\]) = ", line)
        if match:
            indent, name, annotation = match.groups()
            value = getattr(owner if indent else module, name)
            kind = _type_of(value)
            if annotation.startswith("typing.ClassVar"):
                kind = f"typing.ClassVar[{kind}]"
            line = f"{indent}{name}: {kind} = {value!r}\n"
        out.append(line)
    return "".join(out)


def _drop_build_values(text: str) -> str:
    return re.sub(r"(?m)^(HAVE_OMPL|OMPL_VERSION|__version__): (\w+) = .*$", r"\1: \2", text)


def generate() -> str:
    """The stub text of the installed mccd._core, with its classes as pybind11 built them (mccd
    guards them in place at import, which would hide their signatures: MCCD_STUBGEN)."""
    os.environ["MCCD_STUBGEN"] = "1"
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [sys.executable, "-m", "pybind11_stubgen", MODULE, "-o", tmp, "--exit-code"],
            check=True,
            capture_output=True,
            text=True,
        )
        text = (Path(tmp) / "mccd" / "_core.pyi").read_text(encoding="utf-8")
    module = importlib.import_module(MODULE)
    text = _replace_blocks(text, module)
    text = _type_constants(text, module)
    text = _drop_build_values(text)
    header = "# Generated by bindings/stubgen.py from the compiled module; do not edit (make stubs).\n"
    return header + text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the checked-in stubs instead of writing")
    args = parser.parse_args(argv)
    try:
        text = generate()
    except subprocess.CalledProcessError as exc:
        print(f"pybind11-stubgen failed:\n{exc.stdout}{exc.stderr}", file=sys.stderr)
        return 1
    if not args.check:
        STUB.write_text(text, encoding="utf-8")
        print(f"wrote {STUB.relative_to(ROOT)}")
        return 0
    current = STUB.read_text(encoding="utf-8") if STUB.exists() else ""
    if current == text:
        print(f"{STUB.relative_to(ROOT)} matches the built module")
        return 0
    diff = difflib.unified_diff(current.splitlines(True), text.splitlines(True), "checked in", "built module", n=1)
    sys.stderr.writelines(list(diff)[:80])
    print(f"\n{STUB.relative_to(ROOT)} is stale: run 'make stubs' and commit it", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
