"""The flight animation: GIF and MP4 files, red violations, frame data from the audit, errors, the CLI."""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import mccd
from mccd.animation import MAX_GIF_FPS, VIOLATION_RED, ffmpeg_exe, frame_count, write_animation
from mccd.audit import AuditCheckKind
from mccd.cli import main
from mccd.flight_frames import flight_frames, frame_windows
from mccd.run_dir import ANIMATION_FILE, PLAN_FILE, SIM_FILE
from scenario_helpers import SCENARIOS, tiny, write

# Small and quick: 6 frames of a 6 in high figure at 30 dpi.
FPS, LENGTH_S, DPI = 4.0, 1.5, 30
FRAMES = 6
HEIGHT_PX = 16 * math.ceil(6 * DPI / 16)


def _has_ffmpeg() -> bool:
    try:
        ffmpeg_exe()
    except mccd.NotAvailableError:
        return False
    return True


needs_ffmpeg = pytest.mark.skipif(not _has_ffmpeg(), reason="no ffmpeg (pip install imageio-ffmpeg)")


def _make_run(tmp_path_factory: pytest.TempPathFactory, name: str, step_duration: float) -> mccd.Run:
    directory = tmp_path_factory.mktemp(name)
    data = tiny()
    data["timing"] = {"step_duration": step_duration}
    outcome = mccd.run_pipeline(write(directory, data), directory / "run", progress=False)
    assert outcome.audit is not None and outcome.audit.passed == (name == "passing")
    return mccd.load_run(directory / "run")


@pytest.fixture(scope="module")
def passing(tmp_path_factory: pytest.TempPathFactory) -> mccd.Run:
    return _make_run(tmp_path_factory, "passing", 20.0)


@pytest.fixture(scope="module")
def failing(tmp_path_factory: pytest.TempPathFactory) -> mccd.Run:
    """Steps of 3 s instead of 20 s: the deviation exceeds delta (as in test_cli_run._short_steps)."""
    return _make_run(tmp_path_factory, "failing", 3.0)


def _copy(run: mccd.Run, tmp_path) -> mccd.Run:
    shutil.copytree(run.directory, tmp_path / "run")
    return mccd.load_run(tmp_path / "run")


def _gif_frames(path) -> list[np.ndarray]:
    with Image.open(path) as image:
        frames = []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")).astype(int))
    return frames


def _read_video(path) -> tuple[tuple[int, int], float, np.ndarray]:
    """(width, height), frame rate and (frames, H, W, 3) RGB, decoded by ffmpeg: an independent decoder.
    (imageio_ffmpeg.read_frames leaves its pipes open, which pytest reports as a ResourceWarning.)"""
    done = subprocess.run(
        [ffmpeg_exe(), "-hide_banner", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
        capture_output=True,
        check=True,
    )
    info = done.stderr.decode(errors="replace")
    width, height = map(int, re.search(r"Video: .*?, (\d+)x(\d+)", info).groups())
    fps = float(re.search(r"([0-9.]+) fps", info).group(1))
    return (width, height), fps, np.frombuffer(done.stdout, np.uint8).reshape(-1, height, width, 3)


def _red_pixels(rgb: np.ndarray) -> int:
    red = VIOLATION_RED
    return int(np.sum(np.all(np.abs(rgb - np.array(red)) <= 40, axis=-1)))


def _animate(run: mccd.Run, path, **options):
    settings = {"fps": FPS, "length_s": LENGTH_S, "dpi": DPI, "progress": False, **options}
    return write_animation(run, path, **settings)


def _cli(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _left_behind(directory) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


# --------------------------------------------------------------------------------------------
# GIF


def test_gif_has_the_frames_size_and_delays_asked_for(passing, tmp_path):
    path = _animate(passing, tmp_path / "flight.gif")
    assert path == tmp_path / "flight.gif"
    with Image.open(path) as image:
        assert image.format == "GIF" and image.n_frames == FRAMES == frame_count(FPS, LENGTH_S)
        width, height = image.size
        delays = []
        for k in range(image.n_frames):
            image.seek(k)
            delays.append(image.info["duration"])
    assert height == HEIGHT_PX and width % 16 == 0 and width > height  # the map and the panel beside it
    assert delays == [250] * FRAMES  # 4 fps
    frames = _gif_frames(path)
    assert not np.array_equal(frames[0], frames[-1])
    # The time stamp (the panel's top inch, right of the map) changes from frame to frame.
    top_right = [f[:DPI, width // 2 :] for f in frames]
    assert all(not np.array_equal(a, b) for a, b in itertools.pairwise(top_right))
    assert _left_behind(tmp_path) == []


def test_gif_delays_keep_the_frame_rate_in_whole_centiseconds(passing, tmp_path):
    path = _animate(passing, tmp_path / "flight.gif", fps=15.0, length_s=0.4)  # 6 frames of 6.67 cs
    with Image.open(path) as image:
        delays = []
        for k in range(image.n_frames):
            image.seek(k)
            delays.append(image.info["duration"])
    assert delays == [70, 60, 70, 70, 60, 70]
    assert sum(delays) == 400


@needs_ffmpeg
def test_gif_decodes_with_ffmpeg_too(passing, tmp_path):
    """An independent decoder reads the same frames."""
    path = _animate(passing, tmp_path / "flight.gif")
    size, _, frames = _read_video(path)
    with Image.open(path) as image:
        assert size == image.size
    assert len(frames) == FRAMES
    np.testing.assert_array_equal(frames[-1], _gif_frames(path)[-1])


def test_violations_are_red_and_a_passing_flight_has_no_red(passing, failing, tmp_path):
    good = [_red_pixels(f) for f in _gif_frames(_animate(passing, tmp_path / "good.gif"))]
    bad_frames = _gif_frames(_animate(failing, tmp_path / "bad.gif"))
    bad = [_red_pixels(f) for f in bad_frames]
    assert good == [0] * FRAMES
    frames = flight_frames(failing.sim, failing.scenario, FRAMES)
    assert frames.uav_violation.any()
    # A frame with red UAVs has red in the map (left of the panel), a frame without has none there.
    map_width = bad_frames[0].shape[1] * 6 // 10
    for f in range(FRAMES):
        in_map = _red_pixels(bad_frames[f][:, :map_width])
        assert (in_map > 20) == bool(frames.uav_violation[f].any()), (f, in_map)
    # The failed verdict is red in every frame, and a frame with violations has more red than that.
    assert min(bad) > 0 and max(bad) > 3 * min(bad)


def test_default_file_is_in_the_run_directory(passing, tmp_path):
    run = _copy(passing, tmp_path)
    path = write_animation(run, fps=FPS, length_s=0.5, dpi=DPI, progress=False)
    assert path == run.directory / ANIMATION_FILE and path.is_file()


def test_progress_callable_reaches_one(passing, tmp_path):
    seen: list[float] = []
    _animate(passing, tmp_path / "flight.gif", progress=seen.append)
    assert len(seen) == FRAMES and seen[-1] == pytest.approx(1.0) and seen == sorted(seen)


# --------------------------------------------------------------------------------------------
# MP4


@needs_ffmpeg
def test_mp4_is_written_and_readable(passing, tmp_path):
    path = _animate(passing, tmp_path / "flight.mp4", fps=8.0, length_s=1.0)
    (width, height), fps, frames = _read_video(path)
    assert height == HEIGHT_PX and width % 16 == 0
    assert fps == pytest.approx(8.0)
    assert len(frames) == 8
    assert np.abs(frames[0].astype(int) - frames[-1]).max() > 100  # the swarm moved
    assert _left_behind(tmp_path) == []


@pytest.mark.parametrize("missing", ["no exe", "no package"])
def test_mp4_without_ffmpeg_is_not_available(passing, tmp_path, monkeypatch, capsys, missing):
    if missing == "no package":
        monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import raises ImportError
    else:
        imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

        def nothing() -> str:
            raise RuntimeError("No ffmpeg exe could be found.")

        monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", nothing)
    with pytest.raises(mccd.NotAvailableError) as caught:
        _animate(passing, tmp_path / "flight.mp4")
    assert caught.value.code == mccd.ErrorCode.NOT_AVAILABLE
    message = str(caught.value)
    assert "pip install imageio-ffmpeg" in message and "IMAGEIO_FFMPEG_EXE" in message
    assert list(tmp_path.iterdir()) == []

    code, _, err = _cli(capsys, "animate", passing.directory, "--out", tmp_path / "flight.mp4", "--length", "1")
    assert code == 2 and "pip install imageio-ffmpeg" in err
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------------------------
# Bad input and errors


def test_bad_suffix_is_invalid_input(passing, tmp_path, capsys):
    with pytest.raises(mccd.InvalidInputError) as caught:
        _animate(passing, tmp_path / "flight.avi")
    assert caught.value.field == "path" and ".gif or .mp4" in str(caught.value)
    code, _, err = _cli(capsys, "animate", passing.directory, "--out", tmp_path / "flight.png")
    assert code == 2 and "not '.png'" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("option", "value", "field"),
    [("fps", 0.0, "fps"), ("fps", MAX_GIF_FPS + 1, "fps"), ("length_s", math.inf, "length_s"), ("dpi", 5, "dpi")],
)
def test_bad_settings_name_their_field(passing, tmp_path, option, value, field):
    with pytest.raises(mccd.InvalidInputError) as caught:
        _animate(passing, tmp_path / "flight.gif", **{option: value})
    assert caught.value.field == field and caught.value.code == mccd.ErrorCode.OUT_OF_RANGE


def test_run_without_a_simulation_is_bad_input(passing, tmp_path, capsys):
    run = _copy(passing, tmp_path)
    for name in (SIM_FILE, PLAN_FILE, ANIMATION_FILE):  # mccd run rendered the copied animation
        (run.directory / name).unlink()
    with pytest.raises(mccd.InvalidInputError, match="no simulation") as caught:
        write_animation(mccd.load_run(run.directory), progress=False)
    assert caught.value.code == mccd.ErrorCode.RUN_DIRECTORY
    code, _, err = _cli(capsys, "animate", run.directory)
    assert code == 2 and "no simulation" in err
    assert not (run.directory / ANIMATION_FILE).exists()


def test_animate_a_directory_that_is_no_run_exits_2(tmp_path, capsys):
    code, _, err = _cli(capsys, "animate", tmp_path)
    assert code == 2 and "not a run directory" in err
    code, _, err = _cli(capsys, "animate", tmp_path / "missing")
    assert code == 2 and "is not a directory" in err
    assert list(tmp_path.iterdir()) == []


def test_animate_refuses_to_overwrite_the_run(passing, tmp_path, capsys):
    run = _copy(passing, tmp_path)
    before = (run.directory / SIM_FILE).read_bytes()
    code, _, err = _cli(capsys, "animate", run.directory, "--out", run.directory / SIM_FILE)
    assert code == 2 and "refusing to overwrite" in err
    assert (run.directory / SIM_FILE).read_bytes() == before


@pytest.mark.parametrize("suffix", [".gif", pytest.param(".mp4", marks=needs_ffmpeg)])
@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError])
def test_an_interrupted_animation_leaves_nothing_behind(passing, tmp_path, suffix, error):
    target = tmp_path / f"flight{suffix}"
    target.write_bytes(b"the previous animation")

    def stop(fraction: float) -> None:
        if fraction >= 0.5:
            raise error("stop")

    with pytest.raises(error):
        _animate(passing, target, progress=stop)
    assert target.read_bytes() == b"the previous animation"
    assert _left_behind(tmp_path) == []


# --------------------------------------------------------------------------------------------
# The CLI


def test_cli_animate_writes_the_default_file(passing, tmp_path, capsys):
    run = _copy(passing, tmp_path)
    code, out, err = _cli(capsys, "animate", run.directory, "--fps", "4", "--length", "1", "--dpi", str(DPI))
    assert code == 0, out + err
    assert "4 frames at 4 fps" in out and str(run.directory / ANIMATION_FILE) in out
    with Image.open(run.directory / ANIMATION_FILE) as image:
        assert image.n_frames == 4 and image.size[1] == HEIGHT_PX


def test_cli_without_animating_imports_no_plotting_or_video_library():
    script = (
        "import sys\n"
        "from mccd.cli import main\n"
        f"code = main(['check', {str(SCENARIOS / 'paper_case2.toml')!r}])\n"
        "heavy = ('matplotlib', 'PIL', 'imageio_ffmpeg', 'imageio')\n"
        "print(code, sorted(m for m in sys.modules if m.split('.')[0] in heavy))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.strip().splitlines()[-1] == "0 []"


# --------------------------------------------------------------------------------------------
# Frame data: times, positions, and violations from the audit's own records


def test_frame_windows_give_every_time_to_its_nearest_frame():
    times = np.linspace(0.0, 10.0, 101)
    frame_times = np.linspace(0.0, 10.0, 7)
    starts = frame_windows(times, frame_times)
    owner = np.searchsorted(starts, np.arange(times.size), side="right") - 1
    nearest = np.abs(times[:, None] - frame_times[None, :]).argmin(axis=1)
    # Ties (a time exactly between two frames) go to the later frame.
    tie = np.isclose(np.abs(times - frame_times[owner]), np.abs(times - frame_times[nearest]))
    assert np.all((owner == nearest) | tie)
    # More frames than times: every frame still has a time, the next one.
    dense = frame_windows(np.array([0.0, 1.0, 2.0]), np.linspace(0.0, 2.0, 9))
    assert dense.tolist() == [0, 1, 1, 1, 1, 2, 2, 2, 2]


def test_frames_interpolate_the_stored_positions(passing):
    sim = passing.sim
    frames = flight_frames(sim, passing.scenario, 7)
    assert frames.times[0] == sim.sample_time[0] and frames.times[-1] == sim.sample_time[-1]
    np.testing.assert_allclose(np.diff(frames.times), np.diff(frames.times)[0])
    np.testing.assert_array_equal(frames.positions(0), sim.positions[0, :, :2])
    np.testing.assert_array_equal(frames.positions(6), sim.positions[-1, :, :2])
    for f in range(7):
        expected = [
            [np.interp(frames.times[f], sim.sample_time, sim.positions[:, i, axis]) for axis in (0, 1)]
            for i in range(sim.num_uavs)
        ]
        np.testing.assert_allclose(frames.positions(f), expected, atol=1e-9)


def _with_arrays(sim: mccd.SimOutput, **changes: np.ndarray) -> mccd.SimOutput:
    return dataclasses.replace(sim, arrays={**sim.arrays, **changes})


def test_a_failure_at_one_step_between_frames_shows_at_the_nearest_frame(passing):
    sim, scenario = passing.sim, passing.scenario
    frames = flight_frames(sim, scenario, 5)
    assert not frames.cluster_violation.any() and not frames.uav_violation.any()
    k = int(np.searchsorted(sim.step_time, 0.4 * sim.duration))  # between frames 1 and 2, nearer 2
    nearest = int(np.abs(frames.times - sim.step_time[k]).argmin())
    for kind, name, value in [
        (AuditCheckKind.DEVIATION, "max_deviation", 1.0),  # > delta = 0.2
        (AuditCheckKind.DISTANCE_ACROSS, "min_distance_across", 0.9),  # < 2 eps = 1
        (AuditCheckKind.NFZ, "min_nfz_distance", 0.3),  # < eps = 0.5
        (AuditCheckKind.CONTAINMENT, "min_barycentric", -0.01),
        (AuditCheckKind.CONTAINMENT, "min_barycentric", np.nan),  # NaN fails, as in the audit
    ]:
        values = np.array(sim.arrays[name])
        values[k, 0] = value
        changed = _with_arrays(sim, **{name: values})
        assert not mccd.audit(changed, scenario).check(kind, 0).passed  # the audit agrees it fails
        frames = flight_frames(changed, scenario, 5)
        assert frames.check_failed[kind][:, 0].tolist() == [f == nearest for f in range(5)]
        assert frames.cluster_violation[:, 0].tolist() == [f == nearest for f in range(5)]
        assert not frames.worst_margin[kind][nearest, 0] > 0
        # Distances and no-fly zones are known per cluster: all its UAVs; the others per UAV.
        per_cluster = kind in (AuditCheckKind.DISTANCE_ACROSS, AuditCheckKind.NFZ)
        assert frames.uav_violation[nearest].all() == per_cluster


def test_a_uav_is_red_by_its_own_samples(passing):
    sim, scenario = passing.sim, passing.scenario
    deviation = np.array(sim.deviation)
    s = int(np.searchsorted(sim.sample_time, 0.7 * sim.duration))
    deviation[s, 1] = 0.25  # leader 2 only, over delta = 0.2
    barycentric = np.array(sim.barycentric)
    barycentric[s, 0, 2] = -0.001  # the follower (UAV 3) just outside its triangle
    frames = flight_frames(_with_arrays(sim, deviation=deviation, barycentric=barycentric), scenario, 5)
    nearest = int(np.abs(frames.times - sim.sample_time[s]).argmin())
    expected = np.zeros((5, sim.num_uavs), bool)
    expected[nearest, [1, 3]] = True
    np.testing.assert_array_equal(frames.uav_violation, expected)


def test_frame_margins_are_the_audits(failing):
    """Over all frames, the worst margin of each check is the audit's worst margin."""
    frames = flight_frames(failing.sim, failing.scenario, 9)
    result = mccd.audit(failing.sim, failing.scenario)
    for check in result.checks:
        assert np.min(frames.worst_margin[check.kind][:, check.cluster]) == pytest.approx(check.margin)
        assert frames.check_failed[check.kind][:, check.cluster].any() == (not check.passed)


# Sends SIGINT to itself once the animation (thousands of frames, far longer than the guard) is
# being written to its temporary file.
_INTERRUPTED_ANIMATION = """
import os, signal, sys, threading, time
from pathlib import Path
import mccd
signal.signal(signal.SIGINT, signal.default_int_handler)  # a shell's `&` starts pytest ignoring SIGINT
from mccd.animation import write_animation
run, target = mccd.load_run(sys.argv[1]), Path(sys.argv[2])

def interrupt():
    while not any(p.name.startswith("." + target.name) for p in target.parent.iterdir()):
        time.sleep(0.01)
    time.sleep(0.2)
    print("writing")
    os.kill(os.getpid(), signal.SIGINT)

threading.Thread(target=interrupt, daemon=True).start()
try:
    write_animation(run, target, fps=10, length_s=10000, dpi=20, progress=False)
    print("finished")
except KeyboardInterrupt:
    print("interrupted")
"""


@pytest.mark.parametrize("suffix", [".gif", pytest.param(".mp4", marks=needs_ffmpeg)])
def test_ctrl_c_leaves_no_half_written_animation(passing, tmp_path, suffix):
    target = tmp_path / f"flight{suffix}"
    done = subprocess.run(
        [sys.executable, "-c", _INTERRUPTED_ANIMATION, str(passing.directory), str(target)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["writing", "interrupted"], done.stdout
    assert list(tmp_path.iterdir()) == []
