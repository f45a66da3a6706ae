"""The machine a benchmark ran on, for its records (OMPL's benchmark logs keep the host and CPU too)."""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

from mccd import _core

__all__ = ["cpu_model", "machine_info"]


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo (platform.processor() elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_info() -> dict[str, Any]:
    """Platform, host, CPU model, core counts, Python, mccd and OMPL versions."""
    from mccd import __version__

    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {
        "platform": platform.platform(),
        "host": platform.node(),
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "usable_cores": usable,
        "python": platform.python_version(),
        "mccd": __version__,
        "have_ompl": bool(_core.HAVE_OMPL),
        "ompl_version": str(_core.OMPL_VERSION),
    }
