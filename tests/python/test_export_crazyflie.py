"""Crazyflie export: the files Crazyswarm2 loads reproduce the desired trajectory (float64 and the
firmware's float32), pieces join C2-continuously, holds merge, and a UAV past the firmware's 31
pieces is refused."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import mccd
from export_helpers import (
    STAY_DURATIONS,
    STAY_WAYPOINTS,
    back_and_forth,
    stay_scenario,
    timing_record,
    write_run,
)
from mccd import ErrorCode
from mccd.export import export_run
from mccd.export.crazyflie import COLUMNS, FLEET_FILE, MAX_PIECES
from scenario_helpers import tiny

NAMES = ["a_L1", "a_L2", "a_L3", "a_F4"]


@pytest.fixture(scope="module")
def stay_run(tmp_path_factory):
    return mccd.load_run(write_run(tmp_path_factory.mktemp("cf") / "run", stay_scenario(), STAY_WAYPOINTS))


@pytest.fixture(scope="module")
def exported(stay_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("cf_out")
    return export_run(stay_run, "crazyflie", out), out


def _load(path):
    """As crazyflie_py.uav_trajectory.Trajectory.loadcsv reads a file."""
    return np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(33), ndmin=2)


def _evaluate(pieces, times, dtype=np.float64, derivative=0):
    """An independent evaluator: numpy's polyval (or its derivative) of the piece each time falls in."""
    ends = np.cumsum(pieces[:, 0])
    which = np.minimum(np.searchsorted(ends, times, side="right"), len(pieces) - 1)
    out = np.empty((len(times), 3))
    for j in range(len(pieces)):
        tau = (times[which == j] - (ends[j] - pieces[j, 0])).astype(dtype)
        for axis in range(3):
            c = pieces[j, 1 + 8 * axis : 9 + 8 * axis].astype(dtype)
            c = np.polynomial.polynomial.polyder(c, derivative) if derivative else c
            out[which == j, axis] = np.polynomial.polynomial.polyval(tau, c)
    return out


def test_the_file_layout_is_crazyswarm2s(exported, stay_run):
    result, out = exported
    header = (out / "a_L1.csv").read_text().splitlines()[0].split(",")
    assert header == list(COLUMNS) and len(header) == 33 and header[:3] == ["Duration", "x^0", "x^1"]
    assert header[-1] == "yaw^7"
    assert sorted(p.name for p in result.files) == sorted([f"{n}.csv" for n in NAMES] + [FLEET_FILE, "manifest.json"])
    pieces = _load(out / "a_L3.csv")
    assert pieces.shape == (5, 33)
    np.testing.assert_allclose(pieces[:, 0], STAY_DURATIONS)  # leader 3 moves or holds alone: no merge
    assert np.all(pieces[:, 7:9] == 0) and np.all(pieces[:, 25:] == 0)  # degree 5 padded; yaw 0


def test_the_polynomials_match_the_desired_trajectory_at_1khz_in_float64_and_float32(exported, stay_run):
    result, out = exported
    flight = mccd.export.Flight.from_run(stay_run)
    times = np.arange(0, flight.duration * 1000 + 1) / 1000
    desired = flight.desired.positions(times)
    for i, name in enumerate(NAMES):
        pieces = _load(out / f"{name}.csv")
        assert abs(pieces[:, 0].sum() - sum(STAY_DURATIONS)) < 1e-12
        assert np.max(np.linalg.norm(_evaluate(pieces, times) - desired[:, i], axis=1)) < 1e-6
        assert np.max(np.linalg.norm(_evaluate(pieces, times, np.float32) - desired[:, i], axis=1)) < 1e-3
    assert result.facts["fit_error_m"] < 1e-6 and result.facts["fit_error_float32_m"] < 1e-3
    assert result.facts["fit_samples"] == len(times)
    assert result.tolerances["fit_rate_hz"] == 1000.0 and result.warnings == ()


def test_pieces_join_c2_continuously(exported):
    _result, out = exported
    for name in NAMES:
        pieces = _load(out / f"{name}.csv")
        boundaries = np.cumsum(pieces[:, 0])[:-1]
        for order in range(3):
            before = _evaluate(pieces, boundaries - 1e-9, derivative=order)
            after = _evaluate(pieces, boundaries + 1e-9, derivative=order)
            assert np.max(np.abs(after - before)) < 1e-6, (name, order)
        # the quintic is at rest at every waypoint: velocity and acceleration 0 at each boundary
        for order in (1, 2):
            assert np.max(np.abs(_evaluate(pieces, np.concatenate([[0.0], boundaries]), derivative=order))) < 1e-9


def test_consecutive_holds_merge_into_one_piece(exported, stay_run, tmp_path):
    result, out = exported
    # leaders 1 and 2 hold in steps 2 and 3 (one merged piece); leader 3 and the follower never hold twice in a row
    assert {n: result.per_uav[n]["pieces"] for n in NAMES} == {"a_L1": 4, "a_L2": 4, "a_L3": 5, "a_F4": 5}
    np.testing.assert_allclose(_load(out / "a_L1.csv")[:, 0], [20.0, 25.0, 20.0, 25.0])
    assert result.facts["merged_pieces"] == 2
    unmerged = export_run(stay_run, "crazyflie", tmp_path, merge_holds=False)
    assert all(unmerged.per_uav[n]["pieces"] == 5 for n in NAMES) and unmerged.facts["fit_error_m"] < 1e-6


def test_the_fleet_file_names_every_uav_and_its_trajectory(exported, stay_run):
    _result, out = exported
    fleet = yaml.safe_load((out / FLEET_FILE).read_text())
    assert list(fleet["robots"]) == NAMES
    start = stay_run.scenario.clusters[0].positions
    for i, (name, robot) in enumerate(fleet["robots"].items()):
        assert robot["enabled"] is True and robot["type"] == "cf21" and robot["uri"].startswith("radio://")
        assert robot["initial_position"] == [start[i, 0], start[i, 1], 0.0]
        assert (out / robot["trajectory"]).is_file() and robot["trajectory"] == f"{name}.csv"
    assert len({robot["uri"] for robot in fleet["robots"].values()}) == len(NAMES)


def test_an_offset_shifts_every_position(stay_run, tmp_path, exported):
    _result, out = exported
    shifted = export_run(stay_run, "crazyflie", tmp_path, offset=(1.0, -2.0, -9.0))
    plain, moved = _load(out / "a_F4.csv"), _load(tmp_path / "a_F4.csv")
    np.testing.assert_allclose(moved[:, [1, 9, 17]] - plain[:, [1, 9, 17]], np.tile([1.0, -2.0, -9.0], (4 + 1, 1)))
    np.testing.assert_array_equal(moved[:, 2:9], plain[:, 2:9])
    assert shifted.facts["z_min_m"] == shifted.facts["z_max_m"] == 1.0 and shifted.facts["fit_error_m"] < 1e-6
    fleet = yaml.safe_load((tmp_path / FLEET_FILE).read_text())
    assert fleet["robots"]["a_L1"]["initial_position"] == [11.0, 8.0, 0.0]


def _run_of(tmp_path, waypoints):
    scenario = mccd.scenario_from_dict(tiny())
    plan = mccd.Plan(np.asarray(waypoints, dtype=float)[:, None])
    return mccd.Run(tmp_path, scenario, {"status": "ok", "timing": timing_record(scenario, plan)}, plan, None)


def test_a_uav_past_31_pieces_is_refused_before_anything_is_written(tmp_path):
    assert MAX_PIECES == 31 == 4096 // 132
    result = export_run(_run_of(tmp_path, back_and_forth(31)), "crazyflie", tmp_path / "ok")
    assert result.facts["max_pieces"] == 31 and result.durations_from == "summary.json"
    with pytest.raises(mccd.InvalidInputError) as caught:
        export_run(_run_of(tmp_path, back_and_forth(32)), "crazyflie", tmp_path / "out")
    error = caught.value
    assert error.code == ErrorCode.EXPORT_LIMIT and (error.field, error.cluster, error.uav) == ("pieces", 0, 0)
    assert "'a_L1' needs 32 trajectory pieces" in str(error) and "31" in str(error)
    assert not (tmp_path / "out").exists()


def test_merged_holds_bring_a_long_plan_under_the_limit(tmp_path):
    run = _run_of(tmp_path, back_and_forth(20, holds=20))  # 40 steps, the last 20 holding still
    assert export_run(run, "crazyflie", tmp_path / "merged").facts["max_pieces"] == 21
    with pytest.raises(mccd.InvalidInputError, match="needs 40 trajectory pieces") as caught:
        export_run(run, "crazyflie", tmp_path / "unmerged", merge_holds=False)
    assert caught.value.code == ErrorCode.EXPORT_LIMIT


def test_bad_options_are_refused(stay_run, tmp_path):
    for options, code in (
        ({"offset": (1.0, 2.0)}, ErrorCode.BAD_SHAPE),
        ({"offset": (1.0, 2.0, float("nan"))}, ErrorCode.NOT_FINITE),
        ({"origin": (1.0, 2.0, 3.0)}, ErrorCode.UNKNOWN_NAME),
    ):
        with pytest.raises(mccd.InvalidInputError) as caught:
            export_run(stay_run, "crazyflie", tmp_path, **options)
        assert caught.value.code == code
