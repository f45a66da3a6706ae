"""`export_run`: one format's files of a run, written atomically, read back and checked, and listed
with what was found in ``manifest.json``."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any, Unpack

from mccd import _core
from mccd._core import ErrorCode, InvalidInputError
from mccd.atomic_write import refuse_to_overwrite_inputs, refuse_unwritable, write_text
from mccd.export import crazyflie, csv_table, qgc, ros2
from mccd.export.result import Built, ExportOptions, ExportResult, FormatSpec
from mccd.export.trajectory import Flight
from mccd.run_dir import PLAN_FILE, SCENARIO_FILE, SIM_FILE, SUMMARY_FILE, Run, load_run
from mccd.simulation import plan_hash, scenario_hash

__all__ = ["FORMATS", "MANIFEST_FILE", "MANIFEST_FORMAT", "export_run"]

#: The export formats by name, in the order the CLI lists them.
FORMATS: dict[str, FormatSpec] = {f.name: f for f in (csv_table.FORMAT, crazyflie.FORMAT, qgc.FORMAT, ros2.FORMAT)}
MANIFEST_FILE = "manifest.json"
#: The ``format`` of ``manifest.json``.
MANIFEST_FORMAT = "mccd-export/1"


def export_run(run: Run | str | Path, fmt: str, out_dir: str | Path, **options: Unpack[ExportOptions]) -> ExportResult:
    """Exports ``run`` (a `Run` from `mccd.load_run`, or its directory) in format ``fmt`` (a key of
    `FORMATS`) into ``out_dir``, created if needed; ``options`` are the format's (`ExportOptions`).

    Nothing is written unless the whole export can be made: options are checked, limits enforced
    (a Crazyflie UAV past 31 pieces raises InvalidInputError with code ``export-limit``) and no
    file of the run directory is overwritten nor is ``out_dir`` the run directory (code
    ``output-is-input``); an ``out_dir`` that cannot be written is refused before any work (code
    ``io``). Every file is then written atomically, read back and compared with what it should
    hold (NumericalError past a tolerance, after removing the export's files), and
    ``manifest.json`` lists the files, source, tolerances and measurements (one entry per format,
    so several formats can share a directory).
    """
    if not isinstance(run, Run):
        run = load_run(run)
    spec = FORMATS.get(fmt)
    if spec is None:
        raise InvalidInputError(
            f"export format must be one of {', '.join(FORMATS)}, got {fmt!r}", ErrorCode.UNKNOWN_NAME, field="format"
        )
    for name in options:
        if name not in spec.options:
            raise InvalidInputError(
                f"the {fmt} export takes the options {', '.join(spec.options)}; not '{name}'",
                ErrorCode.UNKNOWN_NAME,
                field=name,
            )
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"{out} is not a directory", ErrorCode.INVALID_ARGUMENT, field="out")
    # The run directory is an input too: exported into, it would hold files of no run (and mccd
    # run would refuse to run into it again).
    refuse_to_overwrite_inputs([out], [run.directory], field="out")
    refuse_unwritable([out / MANIFEST_FILE], given=out, makes_directories=True)
    flight = Flight.from_run(run)
    built = spec.build(flight, options)
    _run_notes(run, flight, built)

    inputs = [run.directory / name for name in (SCENARIO_FILE, PLAN_FILE, SIM_FILE, SUMMARY_FILE)]
    refuse_to_overwrite_inputs([out / name for name in (*built.files, MANIFEST_FILE)], inputs, field="out")
    out.mkdir(parents=True, exist_ok=True)
    try:
        for name, text in built.files.items():
            write_text(out / name, text)
        spec.check(out, built, flight, options)
    except BaseException:
        _discard(out, list(built.files), fmt)  # no file that did not read back stays behind
        raise

    manifest = out / MANIFEST_FILE
    write_text(manifest, json.dumps(_manifest(manifest, run, fmt, built, flight), indent=2, allow_nan=False) + "\n")
    return ExportResult(
        format=fmt,
        out_dir=out,
        files=(*(out / name for name in built.files), manifest),
        manifest=manifest,
        source=built.source,
        durations_from=flight.durations_from,
        options=built.options,
        tolerances=built.tolerances,
        facts=built.facts,
        per_uav=built.per_uav,
        notes=tuple(built.notes),
        warnings=tuple(built.warnings),
    )


def _run_notes(run: Run, flight: Flight, built: Built) -> None:
    """What the run itself tells the user of any export of it."""
    if flight.durations_from == SIM_FILE:
        built.notes.append(f"time 0 is waypoint 0; step durations from {SIM_FILE}, the simulated timing")
    else:
        built.notes.append(
            f"time 0 is waypoint 0; the run has no {SIM_FILE}, so the step durations come from "
            f"{flight.durations_from}, the timing the run chose"
        )
    if run.status != "ok":
        built.warnings.append(
            f"the run's status is '{run.status}' (not certified or the audit failed): check it before flying"
        )


def _discard(out: Path, names: list[str], fmt: str) -> None:
    """Removes this export's files and its entry in the manifest (which would list them)."""
    for name in names:
        (out / name).unlink(missing_ok=True)
    path = out / MANIFEST_FILE
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
        if isinstance(manifest, dict) and isinstance(manifest.get("exports"), dict) and fmt in manifest["exports"]:
            del manifest["exports"][fmt]
            write_text(path, json.dumps(manifest, indent=2, allow_nan=False) + "\n")
    except (OSError, ValueError):
        pass


def _files(out: Path, names: list[str]) -> list[dict[str, Any]]:
    entries = []
    for name in names:
        data = (out / name).read_bytes()
        entries.append({"name": name, "bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()})
    return entries


def _manifest(path: Path, run: Run, fmt: str, built: Built, flight: Flight) -> dict[str, Any]:
    """The manifest with this export's entry, added to the entries of earlier exports of the same
    run into the same directory (an other run's manifest is replaced)."""
    assert run.plan is not None  # Flight.from_run refused a run without one
    identity = {
        "directory": str(run.directory),
        "scenario": run.scenario.name,
        "scenario_hash": scenario_hash(run.scenario),
        "plan_hash": plan_hash(run.plan),
        "status": run.status,
    }
    exports: dict[str, Any] = {}
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
        same_run = isinstance(old, dict) and old.get("format") == MANIFEST_FORMAT and isinstance(old.get("run"), dict)
        if same_run and all(old["run"].get(k) == identity[k] for k in ("scenario_hash", "plan_hash")):
            exports = dict(old.get("exports", {}))
        elif same_run:
            built.warnings.append(f"{path} listed an export of another run; replaced (its files may remain)")
    except (OSError, ValueError):
        pass
    exports[fmt] = {
        "files": _files(path.parent, list(built.files)),
        "source": built.source,
        "durations_from": flight.durations_from,
        "options": built.options,
        "tolerances": built.tolerances,
        "facts": built.facts,
        "per_uav": built.per_uav,
        "notes": built.notes,
        "warnings": built.warnings,
    }
    return {"format": MANIFEST_FORMAT, "mccd_version": _core.__version__, "run": identity, "exports": exports}
