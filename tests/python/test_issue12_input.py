"""Issue 12, bad input: files that are not files, tracebacks, misleading output, data loss and a
public API that accepted nonsense. Each case failed (hung, crashed, or answered wrongly) before."""

from __future__ import annotations

import enum
import io
import json
import os
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

import mccd
from mccd.cli.app import main
from mccd.exit_codes import ExitCode
from mccd.file_input import InputFileError, read_input
from scenario_helpers import SCENARIOS, tiny, tiny_walled, write

TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _cli(*argv: str, timeout: float = 60, **kwargs) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mccd", *argv], capture_output=True, text=True, timeout=timeout, **kwargs
    )


def _plan(tmp_path, capsys, data=None, name="plan.json"):
    scenario = write(tmp_path, tiny() if data is None else data)
    plan = tmp_path / name
    code, _, err = _run(capsys, "plan", str(scenario), "--out", str(plan))
    assert code == 0, err
    return scenario, plan


# --------------------------------------------------------------------------------------------
# 1. Files that are not regular files, and files that are too large


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
@pytest.mark.parametrize("command", ["check", "plan"])
def test_a_device_is_refused_at_once(capsys, tmp_path, command):
    argv = [command, "/dev/zero"] + (["--out", str(tmp_path / "p.json")] if command == "plan" else [])
    started = time.perf_counter()
    code, _, err = _run(capsys, *argv)
    assert time.perf_counter() - started < 5
    assert code == ExitCode.BAD_INPUT
    assert "/dev/zero" in err and "not a regular file (a character device)" in err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "scenario.toml"
    os.mkfifo(fifo)
    done = _cli("check", str(fifo), timeout=30)  # blocked forever before
    assert done.returncode == ExitCode.BAD_INPUT
    assert f"{fifo}" in done.stderr and "FIFO" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("reader", [mccd.read_plan, mccd.load_npz, mccd.load_run])
def test_every_reader_refuses_a_fifo(tmp_path, reader):
    fifo = tmp_path / "input"
    os.mkfifo(fifo)
    target = tmp_path if reader is mccd.load_run else fifo
    if reader is mccd.load_run:
        os.rename(fifo, tmp_path / "summary.json")
    with pytest.raises(mccd.InvalidInputError, match="FIFO"):
        reader(target)


def test_a_directory_is_refused_naming_it(tmp_path):
    with pytest.raises(InputFileError, match=f"{tmp_path}: not a regular file \\(a directory\\)") as caught:
        read_input(tmp_path, limit=10)
    assert caught.value.code == mccd.ErrorCode.IO


def test_size_limit_of_files_and_of_standard_input(tmp_path):
    big = tmp_path / "big.json"
    big.write_bytes(b" " * 11)
    with pytest.raises(InputFileError, match=r"big\.json: file has 11 bytes, more than 10") as caught:
        read_input(big, limit=10)
    assert caught.value.code == mccd.ErrorCode.FILE_TOO_LARGE
    assert read_input(big, limit=11) == b" " * 11
    # Standard input has no size to check first: it is read to the limit and no further.
    done = subprocess.run(
        [sys.executable, "-c", "from mccd.file_input import read_input; read_input('-', limit=1000)"],
        input=b"x" * 5000,
        capture_output=True,
    )
    assert done.returncode != 0 and b"more than 1000" in done.stderr


def test_an_endless_standard_input_is_cut_at_the_limit():
    # /dev/zero as stdin: 8 GB in 5 s before; now the scenario limit (10 MiB) ends it.
    with open("/dev/zero", "rb") as zero:
        started = time.perf_counter()
        done = _cli("check", "-", stdin=zero, timeout=60)
    assert time.perf_counter() - started < 30
    assert done.returncode == ExitCode.BAD_INPUT
    assert "<stdin>" in done.stderr and "more than" in done.stderr


# --------------------------------------------------------------------------------------------
# 2. Tracebacks


def test_a_deeply_nested_plan_is_bad_input(capsys, tmp_path):
    scenario = write(tmp_path, tiny())
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    code, _, err = _run(capsys, "verify", str(scenario), "--plan", str(deep))
    assert code == ExitCode.BAD_INPUT  # a RecursionError traceback and exit 1 before
    assert "deep.json" in err and "nested too deeply" in err


def test_a_deeply_nested_scenario_is_bad_input(capsys, tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("a = " + "[" * 50_000 + "]" * 50_000 + "\n")
    code, _, err = _run(capsys, "check", str(path))
    assert code == ExitCode.BAD_INPUT
    assert "deep.toml" in err and "nested too deeply" in err


@pytest.mark.skipif(not mccd.HAVE_OMPL, reason="needs OMPL")
def test_a_huge_ompl_seed_is_bad_input(capsys, tmp_path):
    scenario = write(tmp_path, tiny())
    code, _, err = _run(
        capsys, "plan", str(scenario), "--planner", "ompl-rrtconnect", "--seed", "99999999999999999999",
        "--out", str(tmp_path / "p.json"),
    )  # fmt: skip
    assert code == ExitCode.BAD_INPUT and "seed" in err


def test_a_huge_seed_through_the_api_is_invalid_input():
    scenario = mccd.load_scenario(SCENARIOS / "paper_case1.toml")
    for planner in ["astar", *(["ompl-rrtconnect"] if mccd.HAVE_OMPL else [])]:
        with pytest.raises(mccd.InvalidInputError, match="seed"):
            mccd.plan(scenario, planner=planner, seed=99999999999999999999)


_CTRL_C = """
import os, signal, sys, threading
signal.signal(signal.SIGINT, signal.default_int_handler)  # a shell's `&` starts pytest ignoring SIGINT
from mccd.cli.app import main
threading.Timer(float(sys.argv[1]), os.kill, (os.getpid(), signal.SIGINT)).start()
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("command", ["plan", "run"])
def test_ctrl_c_is_one_line_and_exit_130(tmp_path, command):
    scenario = SCENARIOS / "eight_sparse_clusters_uneven.toml"  # minutes of 4-move A*
    out = tmp_path / ("p.json" if command == "plan" else "run")
    done = subprocess.run(
        [sys.executable, "-c", _CTRL_C, "2.0", command, str(scenario), "--moves", "4", "--time-limit", "1e6",
         "--out", str(out)],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert done.returncode == ExitCode.INTERRUPTED == 130
    assert "Traceback" not in done.stderr and "KeyboardInterrupt" not in done.stderr
    assert done.stderr.strip().splitlines()[-1] == "interrupted"


# --------------------------------------------------------------------------------------------
# 3. An .npz of random bytes


@pytest.mark.parametrize(
    "content",
    [bytes(np.random.default_rng(3).integers(0, 256, 4096, dtype=np.uint8)), b"\x93NUMPY garbage", b""],
)
def test_random_bytes_are_not_a_simulation_file(tmp_path, content):
    path = tmp_path / "sim.npz"
    path.write_bytes(content)
    with pytest.raises(mccd.SimFileError, match="not a simulation file") as caught:
        mccd.load_npz(path)
    assert str(path) in str(caught.value) and "pickle" not in str(caught.value)


def test_a_pickled_member_is_not_a_simulation_file(tmp_path):
    path = tmp_path / "sim.npz"
    np.savez(path, metadata=np.array([{"a": 1}], dtype=object))
    with pytest.raises(mccd.SimFileError, match="not a simulation file"):
        mccd.load_npz(path)
    assert zipfile.is_zipfile(path)


def test_a_zip_bomb_is_refused_before_it_is_decompressed(tmp_path, monkeypatch):
    # 64 MB of zeros compress to ~64 kB; with the limit lowered to 1 MB the archive is refused by
    # its declared sizes, before a byte is inflated.
    path = tmp_path / "sim.npz"
    np.savez_compressed(path, metadata=np.array("{}"), zeros=np.zeros(8 * 1024 * 1024))
    assert path.stat().st_size < 1024 * 1024
    monkeypatch.setattr(mccd.simulation, "MAX_SIM_FILE_BYTES", 1024 * 1024)
    with pytest.raises(mccd.SimFileError, match=r"decompress to \d+ bytes, more than the limit"):
        mccd.load_npz(path)


def test_an_array_header_larger_than_its_member_is_refused(tmp_path):
    # numpy allocates what an array header claims before it reads: 8 TB here.
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)})
    path = tmp_path / "sim.npz"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("positions.npy", header.getvalue() + b"\0" * 64)
    with pytest.raises(mccd.SimFileError, match="claims 8000000000000 bytes"):
        mccd.load_npz(path)


# --------------------------------------------------------------------------------------------
# 4. The public API at its boundary

NAN_TRIANGLE = np.array([[0.0, 0.0], [np.nan, 0.0], [0.0, 1.0]])
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
FAR_SQUARE = SQUARE + 5.0


def test_a_neighbour_index_does_not_wrap_around():
    positions = np.vstack([TRIANGLE, [[0.25, 0.25]]])
    with pytest.raises(mccd.InvalidInputError, match="out of range"):
        mccd.communication_weights(positions, np.array([[0, 1, 2**32 + 2]]), "c")  # read as 2 before


@pytest.mark.parametrize("vertex", [0, 1, 2, 3])
def test_polygon_distance_of_a_nan_polygon_is_refused(vertex):
    polygon = SQUARE.copy()
    polygon[vertex, 0] = np.nan  # 0.0 or 6.40 before
    with pytest.raises(mccd.InvalidInputError, match="not finite"):
        mccd.convex_polygon_distance(polygon, FAR_SQUARE)
    with pytest.raises(mccd.InvalidInputError, match="not finite"):
        mccd.convex_polygon_distance(FAR_SQUARE, polygon)


def test_singular_values_of_nan_are_refused():
    with pytest.raises(mccd.InvalidInputError, match="not finite"):
        mccd.singular_values(np.array([[np.nan, 0.0], [0.0, 1.0]]))


def test_plan_arguments_are_checked():
    scenario = mccd.load_scenario(SCENARIOS / "paper_case1.toml")
    with pytest.raises(mccd.InvalidInputError, match="max_expansions"):
        mccd.plan(scenario, max_expansions=-1)  # solved (no limit) before
    with pytest.raises(mccd.InvalidInputError, match="planner"):
        mccd.plan(scenario, planner=None)  # AttributeError before
    with pytest.raises(mccd.InvalidInputError, match="moves"):
        mccd.plan(scenario, moves="8")
    with pytest.raises(mccd.InvalidInputError, match="time_limit"):
        mccd.plan(scenario, time_limit=float("nan"))
    with pytest.raises(mccd.InvalidInputError, match="cost"):
        mccd.plan(scenario, cost=None)
    assert mccd.plan(scenario, max_expansions=0).status == mccd.PlanStatus.EXPANSION_LIMIT
    with pytest.raises(mccd.InvalidInputError, match="progress"):
        mccd.plan(scenario, progress="yes")


def test_progress_false_means_no_progress_in_plan_as_in_simulate():
    scenario = mccd.load_scenario(SCENARIOS / "paper_case2.toml")
    quiet = mccd.plan(scenario, progress=False)
    assert quiet.status == mccd.PlanStatus.SOLVED
    assert quiet.objective == mccd.plan(scenario, progress=None).objective


_BAD_ARRAYS = {
    "nan": lambda shape: np.full(shape, np.nan),
    "inf": lambda shape: np.full(shape, np.inf),
    "string": lambda shape: "abc",
    "strings": lambda shape: np.full(shape, "x"),
    "none": lambda shape: None,
}

#: Each public function of the compiled core that takes numbers, with its well-formed arguments
#: and which argument gets the bad value (its shape).
_CALLS = {
    "affine_map": (lambda bad: mccd.affine_map(TRIANGLE, bad), (3, 2)),
    "barycentric": (lambda bad: mccd.barycentric(TRIANGLE, bad), (2,)),
    "barycentric triangle": (lambda bad: mccd.barycentric(bad, np.array([0.2, 0.2])), (3, 2)),
    "communication_weights": (
        lambda bad: mccd.communication_weights(bad, np.array([[0, 1, 2]]), "c"),
        (4, 2),
    ),
    "compute_margins": (lambda bad: mccd.compute_margins(bad, 0.01, 0.5, None, "c"), (4, 2)),
    "convex_polygon_distance": (lambda bad: mccd.convex_polygon_distance(bad, FAR_SQUARE), (4, 2)),
    "is_degenerate_triangle": (lambda bad: mccd.is_degenerate_triangle(bad), (3, 2)),
    "min_follower_edge_distance": (lambda bad: mccd.min_follower_edge_distance(bad), (4, 2)),
    "min_pairwise_distance": (lambda bad: mccd.min_pairwise_distance(bad), (4, 2)),
    "polar_decomposition": (lambda bad: mccd.polar_decomposition(bad), (2, 2)),
    "singular_values": (lambda bad: mccd.singular_values(bad), (2, 2)),
    "generate_followers": (lambda bad: mccd.generate_followers(bad, 1, 0.01), (3, 2)),
    "layout_margin": (lambda bad: mccd.layout_margin(TRIANGLE, bad, 0.01), (1, 2)),
}


@pytest.mark.parametrize("bad", list(_BAD_ARRAYS))
@pytest.mark.parametrize("name", list(_CALLS))
def test_every_public_function_refuses_bad_numbers_with_an_mccd_error(name, bad):
    call, shape = _CALLS[name]
    with pytest.raises(mccd.MccdError) as caught:
        call(_BAD_ARRAYS[bad](shape))
    assert isinstance(caught.value, (mccd.InvalidInputError, mccd.NumericalError))


@pytest.mark.parametrize(
    "call",
    [
        lambda: mccd.compute_margins(np.vstack([TRIANGLE, [[0.25, 0.25]]]), float("nan"), 0.5, None, "c"),
        lambda: mccd.compute_margins(np.vstack([TRIANGLE, [[0.25, 0.25]]]), "0.01", 0.5, None, "c"),
        lambda: mccd.delta_from_lambda_min(float("nan"), TRIANGLE, 0.01),
        lambda: mccd.lambda_min_from_delta("x", TRIANGLE, 0.01),
        lambda: mccd.generate_followers(TRIANGLE, 2**70, 0.01),
        lambda: mccd.generate_followers(TRIANGLE, 1, float("inf")),
        lambda: mccd.communication_weights(np.vstack([TRIANGLE, [[0.25, 0.25]]]), "0 1 2", "c"),
        lambda: mccd.communication_weights(np.vstack([TRIANGLE, [[0.25, 0.25]]]), np.array([[0, 1, -(2**40)]]), "c"),
    ],
    ids=["eps nan", "eps string", "lambda nan", "delta string", "count 2^70", "eps inf", "index string", "index -2^40"],
)
def test_bad_scalars_are_mccd_errors(call):
    with pytest.raises(mccd.MccdError):
        call()


_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])

#: Class constructors and methods of the compiled core given numbers of the wrong type.
_CLASS_CALLS = {
    "ConvexPolygon strings": lambda: mccd.ConvexPolygon(np.full((4, 2), "x")),
    "ConvexPolygon str": lambda: mccd.ConvexPolygon("abc"),
    "ClusterSafety leaders": lambda: mccd.ClusterSafety("x", 0.5, 0.1, 0.1),
    "ClusterSafety lambda": lambda: mccd.ClusterSafety(TRIANGLE, "a", 0.1, 0.1),
    "Airspace": lambda: mccd.Airspace("a", 1, 0, 1),
    "Grid spacing": lambda: setattr(mccd.Grid(), "spacing", "1"),
    "PlannerSettings": lambda: setattr(mccd.PlannerSettings(), "max_expansions", "x"),
    "PlannerSettings 2^70": lambda: setattr(mccd.PlannerSettings(), "max_expansions", 2**70),
    "Airspace.clearance": lambda: mccd.Airspace(0, 1, 0, 1).clearance("far"),
    "StepChecker.is_valid_step": lambda: mccd.StepChecker(
        mccd.SafetyProblem(mccd.Airspace(-9, 9, -9, 9), [mccd.ClusterSafety(TRIANGLE, 0.5, 0.01, 0.01)], [])
    ).is_valid_step("a", "b"),
}


@pytest.mark.parametrize("name", list(_CLASS_CALLS))
def test_class_constructors_and_methods_refuse_wrong_types_with_an_mccd_error(name):
    # Issue 12: strings as coordinates raised pybind11's bare TypeError.
    with pytest.raises(mccd.InvalidInputError, match="arguments of the wrong type"):
        _CLASS_CALLS[name]()


def test_every_compiled_class_is_guarded():
    # Every constructor of mccd._core refuses an argument it cannot convert with an mccd error
    # (classes without a Python constructor say so in pybind11's words and are left alone).
    constructed = 0
    for name, cls in vars(mccd._core).items():
        if not isinstance(cls, type) or issubclass(cls, (BaseException, enum.Enum)):
            continue
        try:
            cls(object(), object(), object(), object(), object(), object())
        except mccd.InvalidInputError as exc:
            assert exc.code == mccd.ErrorCode.INVALID_ARGUMENT, name
            constructed += 1
        except TypeError as exc:
            assert "No constructor defined" in str(exc), f"{name}: {exc}"
    assert constructed >= 10


# --------------------------------------------------------------------------------------------
# 5. Data loss and misleading output


def test_a_full_disk_leaves_the_old_plan(tmp_path, capsys):
    scenario, plan = _plan(tmp_path, capsys)
    good = plan.read_bytes()
    script = (
        "import resource, signal, sys; signal.signal(signal.SIGXFSZ, signal.SIG_IGN); "
        "resource.setrlimit(resource.RLIMIT_FSIZE, (64, 64)); "
        "from mccd.cli.app import main; sys.exit(main(sys.argv[1:]))"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, "plan", str(scenario), "--out", str(plan)], capture_output=True, text=True
    )
    assert done.returncode == ExitCode.BAD_INPUT and "Traceback" not in done.stderr
    assert plan.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_plan_and_simulate_refuse_to_overwrite_their_inputs(tmp_path, capsys):
    scenario, plan = _plan(tmp_path, capsys)
    before = scenario.read_bytes(), plan.read_bytes()
    assert _run(capsys, "plan", str(scenario), "--out", str(scenario))[0] == ExitCode.BAD_INPUT
    assert _run(capsys, "simulate", str(scenario), "--plan", str(plan), "--out", str(plan))[0] == ExitCode.BAD_INPUT
    assert (scenario.read_bytes(), plan.read_bytes()) == before


def test_run_replaces_an_earlier_run_and_refuses_other_files(tmp_path, capsys):
    out = tmp_path / "run"
    good = write(tmp_path, tiny(), "good.toml")
    walled = write(tmp_path, tiny_walled(), "walled.toml")
    assert _run(capsys, "run", str(good), "--out", str(out), "--no-report")[0] == 0
    assert (out / "plan.json").is_file() and (out / "sim.npz").is_file()
    # An earlier run's directory: its files are replaced, none is left beside a no_solution summary.
    assert _run(capsys, "run", str(walled), "--out", str(out), "--no-report")[0] == ExitCode.NO_SOLUTION
    assert sorted(p.name for p in out.iterdir()) == ["scenario.toml", "summary.json"]
    # A directory with someone else's file: refused, untouched, unless --force.
    (out / "notes.txt").write_text("mine")
    before = sorted(p.name for p in out.iterdir())
    code, _, err = _run(capsys, "run", str(good), "--out", str(out), "--no-report")
    assert code == ExitCode.BAD_INPUT and "notes.txt" in err and "--force" in err
    assert sorted(p.name for p in out.iterdir()) == before
    assert _run(capsys, "run", str(good), "--out", str(out), "--no-report", "--force")[0] == 0
    assert (out / "notes.txt").read_text() == "mine" and (out / "plan.json").is_file()


def test_simulate_refuses_an_uncertified_plan_unless_forced(tmp_path, capsys):
    scenario, plan = _plan(tmp_path, capsys)
    data = json.loads(plan.read_text())
    data["waypoints"] = data["waypoints"][:-1]  # incomplete: stops before the goal
    short = tmp_path / "short.json"
    short.write_text(json.dumps(data))
    sim = tmp_path / "sim.npz"
    code, _, err = _run(capsys, "simulate", str(scenario), "--plan", str(short), "--out", str(sim))
    assert code == ExitCode.NOT_VALID and "not certified" in err and "--force" in err
    assert not sim.exists()
    code, _, err = _run(capsys, "simulate", str(scenario), "--plan", str(short), "--out", str(sim), "--force")
    assert code == 0 and "warning" in err and sim.is_file()
    assert _run(capsys, "simulate", str(scenario), "--plan", str(plan), "--out", str(sim))[0] == 0


def test_paper_mode_says_it_is_not_a_certificate(tmp_path, capsys):
    scenario, plan = _plan(tmp_path, capsys)
    code, out, _ = _run(capsys, "verify", str(scenario), "--plan", str(plan), "--mode", "paper")
    assert code == 0 and "NOT a safety certificate" in out and not out.startswith("certified")
    code, out, _ = _run(capsys, "verify", str(scenario), "--plan", str(plan), "--mode", "paper", "--json")
    doc = json.loads(out)
    assert doc["certified"] is False and "NOT a safety certificate" in doc["note"]
    code, out, _ = _run(capsys, "verify", str(scenario), "--plan", str(plan), "--json")
    doc = json.loads(out)
    assert doc["certified"] is True and doc["note"] is None


# --------------------------------------------------------------------------------------------
# 6. generate-followers beyond what fits


def test_too_many_followers_fail_at_once_with_the_bound(tmp_path, capsys):
    path = write(tmp_path, tiny())
    started = time.perf_counter()
    code, _, err = _run(capsys, "generate-followers", str(path), "--count", "1000")
    assert time.perf_counter() - started < 5  # minutes before
    assert code == ExitCode.BAD_INPUT and "at most" in err


def test_the_follower_bound_is_a_bound():
    # The bound is necessary: a count above it never fits, and disks of radius eps around any
    # layout that has delta_max > 0 are disjoint inside the triangle (brute force on small cases).
    rng = np.random.default_rng(12)
    for _ in range(20):
        eps = rng.uniform(0.05, 0.2)
        bound = mccd.layout.max_followers_bound(TRIANGLE, eps)
        assert bound < 0.5 / (np.pi * eps * eps)
        if bound >= 1:
            try:
                positions, _ = mccd.generate_followers(TRIANGLE, min(bound, 6), eps)
            except mccd.InvalidInputError:
                continue
            assert len(positions) * np.pi * eps**2 < 0.5
    with pytest.raises(mccd.InvalidInputError, match="at most 0"):
        mccd.generate_followers(TRIANGLE, 1, 0.4)


# --------------------------------------------------------------------------------------------
# 7. Polygons: far from the origin, and large


@pytest.mark.parametrize("offset, size", [(5e6, 3.0), (1e9, 300.0)])
def test_a_small_polygon_far_away_has_an_area(offset, size):
    polygon = mccd.ConvexPolygon(offset + size * SQUARE)  # rejected as zero area before
    assert polygon.vertices.shape == (4, 2)


def test_a_large_polygon_is_validated_quickly():
    n = 100_000
    angle = 2 * np.pi * np.arange(n) / n
    started = time.perf_counter()
    polygon = mccd.ConvexPolygon(np.column_stack([np.cos(angle), np.sin(angle)]) * 1000.0)
    assert time.perf_counter() - started < 2.0  # more than 120 s before
    assert polygon.vertices.shape == (n, 2)
