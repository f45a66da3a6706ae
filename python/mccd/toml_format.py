"""Writing scenario mappings back to TOML (tomli_w), with short arrays kept on one line."""

from __future__ import annotations

import re
import tomllib
from typing import Any

import tomli_w

__all__ = ["dumps_toml"]

# An array whose elements are scalars, one per line, as tomli_w writes it: "[\n  1,\n  2,\n]".
_SCALAR_ARRAY = re.compile(r"\[\n((?:[ \t]+[^\[\]\n]+,\n)+)[ \t]*\]")


def _one_line(match: re.Match[str]) -> str:
    items = [line.strip().removesuffix(",") for line in match.group(1).splitlines()]
    return "[" + ", ".join(items) + "]"


def dumps_toml(data: dict[str, Any]) -> str:
    """TOML text for ``data``; arrays of scalars (points, index triples) each take one line.

    The compact form is used only when it parses back to exactly ``data``.
    """
    text = tomli_w.dumps(data)
    compact = _SCALAR_ARRAY.sub(_one_line, text)
    return compact if tomllib.loads(compact) == tomllib.loads(text) else text
