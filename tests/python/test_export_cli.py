"""``mccd export``: every format exits 0 on a planned run; bad input exits 2 with a message."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys

import pytest

import mccd
from export_helpers import back_and_forth, planned_run, write_run
from mccd.cli import main
from scenario_helpers import SCENARIOS, tiny, write

ORIGIN = "47.3769,8.5417,408"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return planned_run(tmp_path_factory.mktemp("cli") / "run", tiny())


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    ("fmt", "extra", "files"),
    [
        ("csv", [], ["trajectories.csv"]),
        ("csv", ["--source", "sim"], ["trajectories.csv"]),
        ("crazyflie", ["--crazyflie-offset", "0,0,-9"], ["a_L1.csv", "a_F4.csv", "crazyflies.yaml"]),
        ("qgc", ["--origin", ORIGIN, "--vehicle-type", "hexarotor"], ["a_L1.plan", "a_L3.plan"]),
        ("ros2", ["--rate", "2", "--frame-id", "world"], ["a_L1.yaml", "a_F4.yaml"]),
    ],
)
def test_every_format_exits_0(capsys, run_dir, tmp_path, fmt, extra, files):
    code, out, err = _run(capsys, "export", str(run_dir), "--format", fmt, "--out", str(tmp_path / "out"), *extra)
    assert code == 0, err
    assert all((tmp_path / "out" / name).is_file() for name in files)
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert list(manifest["exports"]) == [fmt]
    assert f"{fmt} export" in out and "read back and checked within" in out and err == ""


def test_qgc_without_an_origin_exits_2_naming_the_option(capsys, run_dir, tmp_path):
    code, _, err = _run(capsys, "export", str(run_dir), "--format", "qgc", "--out", str(tmp_path))
    assert code == 2 and "--origin" in err and not any(tmp_path.iterdir())
    code, _, err = _run(capsys, "export", str(run_dir), "--format", "qgc", "--out", str(tmp_path), "--origin", "47,8")
    assert code == 2 and "LAT,LON,ALT" in err


@pytest.mark.parametrize("damage", ["missing", "empty", "file"])
def test_a_bad_run_directory_exits_2(capsys, tmp_path, damage):
    target = tmp_path / "run"
    if damage == "empty":
        target.mkdir()
    elif damage == "file":
        target.write_text("x")
    code, _, err = _run(capsys, "export", str(target), "--format", "csv", "--out", str(tmp_path / "out"))
    assert code == 2 and err.startswith("error: ") and "Traceback" not in err


def test_a_crazyflie_limit_exits_2_with_the_count(capsys, tmp_path):
    run = write_run(tmp_path / "run", tiny(), back_and_forth(32), simulate=False)
    code, _, err = _run(capsys, "export", str(run), "--format", "crazyflie", "--out", str(tmp_path / "out"))
    assert code == 2 and "32 trajectory pieces" in err and "31" in err and not (tmp_path / "out").exists()


def test_an_option_of_another_format_is_named_and_ignored(capsys, run_dir, tmp_path):
    code, _, err = _run(capsys, "export", str(run_dir), "--format", "csv", "--out", str(tmp_path), "--origin", ORIGIN)
    assert code == 0 and "warning: --origin does not apply to --format csv" in err


def test_the_help_documents_every_option(capsys):
    code, out, _ = _run(capsys, "export", "--help")
    assert code == 0 and "(default: None)" not in out
    lines = out.splitlines()
    for k, line in enumerate(lines):
        if line.startswith("  --") and len(line.split()) <= 2:
            assert lines[k + 1].startswith(" " * 10), f"{line.strip()} has no help"
    code, out, _ = _run(capsys, "--help")
    assert "export" in out


def test_check_imports_no_export_dependency():
    script = (
        "import sys\n"
        "from mccd.cli import main\n"
        f"code = main(['check', {str(SCENARIOS / 'paper_case2.toml')!r}])\n"
        "print(code, sorted(m for m in ('yaml', 'pymap3d') if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.strip().splitlines()[-1] == "0 []"


@pytest.fixture(scope="module")
def auto_run(tmp_path_factory):
    """``mccd run --timing auto`` of ``tiny`` (no report), whose flight is not the scenario's fixed timing."""
    directory = tmp_path_factory.mktemp("auto") / "run"
    argv = ["run", str(write(directory.parent, tiny())), "--out", str(directory), "--timing", "auto", "--no-report"]
    assert main([*argv, "--no-progress"]) == 0
    return directory


def _crazyflie_flight_time(out_dir) -> float:
    """Seconds of a Crazyflie export: the sum of a UAV's piece durations."""
    with open(out_dir / "a_L1.csv", newline="") as handle:
        return sum(float(row["Duration"]) for row in csv.DictReader(handle))


def test_a_run_without_its_simulation_exports_the_timing_it_flew(capsys, auto_run, tmp_path):
    # issue 26: the scenario's fixed timing was exported, exit 0, when sim.npz was missing
    copy = tmp_path / "run"
    shutil.copytree(auto_run, copy)
    (copy / "sim.npz").unlink()
    summary = json.loads((copy / "summary.json").read_text())
    flown = summary["timing"]["flight_time_s"]
    fixed = mccd.load_scenario(copy / "scenario.toml").step_durations(summary["timing"]["num_steps"]).sum()
    assert abs(flown - fixed) > 1.0
    code, out, err = _run(capsys, "export", str(copy), "--format", "crazyflie", "--out", str(tmp_path / "out"))
    assert code == 0, err
    assert _crazyflie_flight_time(tmp_path / "out") == pytest.approx(flown, rel=1e-9)
    assert "durations from summary.json" in out
    code, out, err = _run(capsys, "export", str(auto_run), "--format", "crazyflie", "--out", str(tmp_path / "sim"))
    assert code == 0 and _crazyflie_flight_time(tmp_path / "sim") == pytest.approx(flown, rel=1e-9)


def test_a_run_whose_timing_cannot_be_recovered_exits_2_saying_why(capsys, auto_run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(auto_run, copy)
    (copy / "sim.npz").unlink()
    summary = json.loads((copy / "summary.json").read_text())
    del summary["timing"]
    (copy / "summary.json").write_text(json.dumps(summary))
    for fmt, extra in (("crazyflie", []), ("csv", []), ("qgc", ["--origin", ORIGIN]), ("ros2", [])):
        code, _, err = _run(capsys, "export", str(copy), "--format", fmt, "--out", str(tmp_path / fmt), *extra)
        assert code == 2, fmt
        assert "step durations of the flight cannot be recovered" in err and "timing.durations_s" in err
        assert not (tmp_path / fmt).exists()
