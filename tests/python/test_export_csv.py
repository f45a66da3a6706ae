"""CSV export and what every export shares: the long table round-trips, UAVs are named stably,
timing comes from the simulation, nothing of the run is overwritten, and the manifest lists it all."""

from __future__ import annotations

import csv
import dataclasses
import json
import shutil

import numpy as np
import pytest

import mccd
from export_helpers import STAY_DURATIONS, STAY_WAYPOINTS, stay_scenario, write_run
from mccd import ErrorCode
from mccd.export import MANIFEST_FORMAT, export_run, uav_names
from mccd.run_dir import PLAN_FILE

NAMES = ["a_L1", "a_L2", "a_L3", "a_F4"]
TOLERANCE = 1e-12  # numbers are written in their shortest exact form


@pytest.fixture(scope="module")
def stay_dir(tmp_path_factory):
    return write_run(tmp_path_factory.mktemp("csv") / "run", stay_scenario(), STAY_WAYPOINTS)


@pytest.fixture(scope="module")
def stay_run(stay_dir):
    return mccd.load_run(stay_dir)


def _table(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return rows


def test_the_long_table_round_trips_the_desired_trajectory(stay_run, tmp_path):
    result = export_run(stay_run, "csv", tmp_path, rate=2.0)
    rows = _table(tmp_path / "trajectories.csv")
    assert list(rows[0]) == ["uav", "cluster", "time_s", "x_m", "y_m", "z_m", "yaw_rad", "vx_m_s", "vy_m_s", "vz_m_s"]
    flight = mccd.export.Flight.from_run(stay_run)
    times = np.arange(0, sum(STAY_DURATIONS) * 2 + 1) / 2
    samples = flight.desired.samples(times, 1)
    assert [r["uav"] for r in rows] == [n for n in NAMES for _ in times] and {r["cluster"] for r in rows} == {"a"}
    numbers = np.array([[float(r[k]) for k in list(r)[2:]] for r in rows]).reshape(len(NAMES), len(times), 8)
    for i in range(len(NAMES)):
        assert np.max(np.abs(numbers[i, :, 0] - times)) <= TOLERANCE
        assert np.max(np.abs(numbers[i, :, 1:4] - samples[:, 0, i])) <= TOLERANCE
        assert np.all(numbers[i, :, 4] == 0.0)
        assert np.max(np.abs(numbers[i, :, 5:8] - samples[:, 1, i])) <= TOLERANCE
    assert result.source == "desired" and result.facts["rows"] == len(rows)
    assert any("the default" in note for note in result.notes)


def test_the_simulated_states(stay_run, tmp_path):
    result = export_run(stay_run, "csv", tmp_path, source="sim")
    rows = _table(tmp_path / "trajectories.csv")
    sim = stay_run.sim
    follower = np.array(
        [[float(r[k]) for k in ("time_s", "x_m", "y_m", "z_m", "vx_m_s")] for r in rows if r["uav"] == "a_F4"]
    )
    np.testing.assert_array_equal(follower[:, 0], sim.sample_time)
    np.testing.assert_array_equal(follower[:, 1:4], sim.positions[:, 3])
    np.testing.assert_array_equal(follower[:, 4], sim.velocities[:, 3, 0])
    assert any("does not record yaw" in note for note in result.notes) and result.options["rate"] == 10.0


def test_timing_comes_from_the_simulation_else_from_the_runs_record(stay_run, tmp_path):
    assert export_run(stay_run, "csv", tmp_path).durations_from == "sim.npz"
    # A run timed otherwise than its scenario's [timing] (--timing auto, say): without its sim.npz,
    # the durations summary.json records are the flight's (issue 26: the scenario's were exported).
    flown = [d / 2 for d in STAY_DURATIONS]
    summary = {**stay_run.summary, "timing": {**stay_run.summary["timing"], "durations_s": flown}}
    no_sim = mccd.Run(stay_run.directory, stay_run.scenario, summary, stay_run.plan, None)
    result = export_run(no_sim, "csv", tmp_path / "b")
    assert result.durations_from == "summary.json" and any("no sim.npz" in note for note in result.notes)
    times = sorted({float(r["time_s"]) for r in _table(tmp_path / "b" / "trajectories.csv")})
    assert times[-1] == pytest.approx(sum(flown))
    with pytest.raises(mccd.InvalidInputError, match=r"no sim\.npz"):
        export_run(no_sim, "csv", tmp_path / "c", source="sim")


def test_a_run_whose_timing_cannot_be_recovered_is_refused(stay_run, tmp_path):
    summary = {k: v for k, v in stay_run.summary.items() if k != "timing"}
    no_record = mccd.Run(stay_run.directory, stay_run.scenario, summary, stay_run.plan, None)
    with pytest.raises(
        mccd.InvalidInputError, match=r"cannot be recovered.*no sim\.npz.*timing\.durations_s"
    ) as caught:
        export_run(no_record, "csv", tmp_path / "out")
    assert caught.value.code == ErrorCode.RUN_DIRECTORY and caught.value.field == "timing.durations_s"
    assert not (tmp_path / "out").exists()
    for bad in ([1.0], [*STAY_DURATIONS[:-1], -1.0], "20"):  # one per step, each > 0 s
        summary = {**stay_run.summary, "timing": {"durations_s": bad}}
        run = mccd.Run(stay_run.directory, stay_run.scenario, summary, stay_run.plan, None)
        with pytest.raises(mccd.InvalidInputError, match=r"must be 5 finite durations > 0 s"):
            export_run(run, "csv", tmp_path / "out")


def test_a_summary_whose_timing_is_not_the_simulations_is_refused(stay_dir, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(stay_dir, copy)
    summary = json.loads((copy / "summary.json").read_text())
    summary["timing"]["durations_s"][0] += 1.0
    (copy / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(mccd.InvalidInputError, match=r"timing\.durations_s is not the timing sim\.npz flew"):
        mccd.load_run(copy)


def test_uav_names_are_stable_file_and_ros_names():
    assert uav_names(["a"], [4]) == NAMES
    assert uav_names(["cluster 1", "cluster-1", "2b"], [3, 3, 4]) == [
        "cluster_1_1_L1",
        "cluster_1_1_L2",
        "cluster_1_1_L3",
        "cluster_1_2_L1",
        "cluster_1_2_L2",
        "cluster_1_2_L3",
        "c2b_L1",
        "c2b_L2",
        "c2b_L3",
        "c2b_F4",
    ]


def test_nothing_of_the_run_is_overwritten(stay_dir, stay_run, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "trajectories.csv").symlink_to(stay_dir / PLAN_FILE)
    before = (stay_dir / PLAN_FILE).read_bytes()
    with pytest.raises(mccd.InvalidInputError) as caught:
        export_run(stay_run, "csv", out)
    assert caught.value.code == ErrorCode.OUTPUT_IS_INPUT and (stay_dir / PLAN_FILE).read_bytes() == before


def test_the_manifest_lists_every_export_into_a_directory(stay_dir, tmp_path):
    export_run(stay_dir, "csv", tmp_path)  # a run directory works as well as a loaded run
    result = export_run(stay_dir, "crazyflie", tmp_path)
    manifest = json.loads(result.manifest.read_text())
    assert manifest["format"] == MANIFEST_FORMAT and manifest["run"]["plan_hash"] == mccd.plan_hash(
        mccd.read_plan(stay_dir / PLAN_FILE)
    )
    assert set(manifest["exports"]) == {"csv", "crazyflie"}
    entry = manifest["exports"]["crazyflie"]
    assert entry["facts"]["fit_error_float32_m"] < 1e-3 and entry["tolerances"]["fit_float32_m"] == 1e-3
    assert entry["source"] == "desired" and entry["durations_from"] == "sim.npz"
    for item in entry["files"]:
        assert (tmp_path / item["name"]).stat().st_size == item["bytes"]


def test_unknown_formats_and_options_are_refused(stay_run, tmp_path):
    with pytest.raises(mccd.InvalidInputError) as caught:
        export_run(stay_run, "kml", tmp_path)
    assert (caught.value.code, caught.value.field) == (ErrorCode.UNKNOWN_NAME, "format")
    with pytest.raises(mccd.InvalidInputError, match="takes the options source, rate") as caught:
        export_run(stay_run, "csv", tmp_path, frame_id="map")
    assert caught.value.field == "frame_id"
    with pytest.raises(mccd.InvalidInputError) as caught:
        export_run(stay_run, "csv", tmp_path, source="plan")
    assert caught.value.code == ErrorCode.UNKNOWN_NAME


def test_files_that_do_not_read_back_are_removed(stay_run, tmp_path, monkeypatch):
    export_run(stay_run, "csv", tmp_path)
    export_run(stay_run, "ros2", tmp_path, rate=1.0)

    def misread(out_dir, built, flight, options):
        raise mccd.NumericalError("read back wrong", ErrorCode.NUMERICAL)

    spec = mccd.export.FORMATS["csv"]
    monkeypatch.setitem(mccd.export.FORMATS, "csv", dataclasses.replace(spec, check=misread))
    with pytest.raises(mccd.NumericalError):
        export_run(stay_run, "csv", tmp_path)
    assert not (tmp_path / "trajectories.csv").exists() and (tmp_path / "a_L1.yaml").is_file()
    assert set(json.loads((tmp_path / "manifest.json").read_text())["exports"]) == {"ros2"}
