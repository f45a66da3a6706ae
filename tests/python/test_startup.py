"""Start-up: `import mccd` and the command line load the pure-Python layer on first use
(mccd/__init__.py's TYPE_CHECKING block), and heavy libraries only where they are needed."""

from __future__ import annotations

import subprocess
import sys

import pytest

import mccd

#: Libraries neither `import mccd` nor `mccd plan`'s start-up may load.
HEAVY = ("scipy", "clarabel", "matplotlib", "plotly", "imageio", "dask", "pymap3d")


def _modules_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys\nprint('\\n'.join(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return set(out.split())


def test_every_exported_name_resolves_and_is_listed():
    for name in mccd.__all__:
        assert getattr(mccd, name) is not None, name
    assert set(mccd.__all__) <= set(dir(mccd))
    assert set(mccd._LAZY_EXPORTS) <= set(mccd.__all__)  # the lazy list is part of the API list
    assert callable(mccd.audit) and callable(mccd.plan)  # functions, not their submodules


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_name"):
        mccd.no_such_name  # noqa: B018


def test_import_and_the_command_line_do_not_load_heavy_libraries():
    for code in ("import mccd", "import mccd.cli.app"):
        loaded = {name.split(".")[0] for name in _modules_after(code)}
        assert loaded.isdisjoint(HEAVY), (code, sorted(loaded & set(HEAVY)))
    assert "mccd.pipeline" not in _modules_after("import mccd")
