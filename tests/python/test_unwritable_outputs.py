"""An output that cannot be written is refused before any work, by the path the user gave (issue 26),
and an export into the run directory itself is refused like every output that is an input."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import mccd
from export_helpers import planned_run
from mccd.atomic_write import write_text
from mccd.cli import main
from mccd.export.run_export import export_run
from scenario_helpers import SCENARIOS, tiny, write


def _cannot_make_files(directory: Path) -> bool:
    try:
        (directory / ".probe").write_text("x")
    except OSError:
        return True
    (directory / ".probe").unlink()
    return False


@pytest.fixture
def unwritable(tmp_path: Path):
    """A directory that takes no new file: read-only by its mode, or, for root (whom modes do not
    stop), /proc/self (procfs makes no files)."""
    directory = tmp_path / "read-only"
    directory.mkdir()
    directory.chmod(0o555)
    try:
        if _cannot_make_files(directory):
            yield directory
        elif Path("/proc/self").is_dir() and _cannot_make_files(Path("/proc/self")):
            yield Path("/proc/self")
        else:
            pytest.skip("no directory here refuses new files (root, and no procfs)")
    finally:
        directory.chmod(0o755)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    return planned_run(tmp_path_factory.mktemp("run") / "run", tiny())


def _refuses_before_work(monkeypatch, capsys, argv: list[str], work: tuple[object, str], given: Path) -> str:
    """Runs ``argv`` with ``work`` (module, attribute) replaced by a function that fails the test:
    the command must exit 2 first, naming ``given`` and no temporary file."""

    def started(*args: object, **kwargs: object) -> None:
        raise AssertionError(f"{argv[0]}: the work started before the output was checked")

    monkeypatch.setattr(*work, started)
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert f"error: {given}: cannot be written" in err, err
    assert ".tmp" not in err, err
    return err


def _cases(run: Path, target: Path, sweep: Path) -> dict[str, tuple[list[object], tuple[object, str], Path]]:
    """command -> (argv, the work that must not start, the path named), writing into ``target``."""
    import mccd.animation
    import mccd.bench.benchmark
    import mccd.cli.generate_followers
    import mccd.cli.plan
    import mccd.cli.simulate
    import mccd.export.run_export
    import mccd.generator
    import mccd.pipeline
    import mccd.render
    import mccd.sweep.engine

    scenario, plan = run / "scenario.toml", run / "plan.json"
    return {
        "plan": (["plan", scenario, "--out", target / "plan.json"], (mccd.cli.plan, "plan"), target / "plan.json"),
        "simulate": (
            ["simulate", scenario, "--plan", plan, "--out", target / "sim.npz"],
            (mccd.cli.simulate, "verify_plan"),
            target / "sim.npz",
        ),
        "run": (["run", scenario, "--out", target / "run"], (mccd.pipeline, "plan"), target / "run"),
        "animate": (
            ["animate", run, "--out", target / "flight.gif"],
            (mccd.animation, "flight_frames"),
            target / "flight.gif",
        ),
        "export": (
            ["export", run, "--format", "csv", "--out", target / "csv"],
            (mccd.export.run_export.Flight, "from_run"),
            target / "csv",
        ),
        "new": (
            ["new", "--clusters", "1", "--nfz", "0", "--size", "100,100", "--seed", "1", "--out", target / "new.toml"],
            (mccd.generator, "generate_scenario"),
            target / "new.toml",
        ),
        "sweep": (["sweep", sweep, "--out", target / "sweep"], (mccd.sweep.engine, "load_sweep"), target / "sweep"),
        "bench": (
            ["bench", scenario, "--planners", "astar-8", "--budgets", "1", "--out", target / "bench"],
            (mccd.bench.benchmark, "execute_runs"),
            target / "bench",
        ),
    }


COMMANDS = ["plan", "simulate", "run", "animate", "export", "new", "sweep", "bench"]


def _sweep_file(tmp_path: Path) -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(f'name = "s"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n[axes]\nmoves = [4, 8]\n')
    return path


@pytest.mark.parametrize("command", COMMANDS)
def test_a_read_only_output_directory_is_refused_before_any_work(
    command, unwritable, run_dir, tmp_path, monkeypatch, capsys
):
    argv, work, given = _cases(run_dir, unwritable, _sweep_file(tmp_path))[command]
    err = _refuses_before_work(monkeypatch, capsys, argv, work, given)
    assert f"cannot make a file in {unwritable}" in err


@pytest.mark.parametrize("command", COMMANDS)
def test_an_output_under_a_file_is_refused_before_any_work(command, run_dir, tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory\n")
    argv, work, given = _cases(run_dir, blocker, _sweep_file(tmp_path))[command]
    err = _refuses_before_work(monkeypatch, capsys, argv, work, given)
    assert f"{blocker} is not a directory" in err


@pytest.mark.parametrize("command", ["plan", "simulate", "animate", "new"])
def test_a_file_in_a_missing_directory_is_refused_before_any_work(command, run_dir, tmp_path, monkeypatch, capsys):
    missing = tmp_path / "no-such-directory"
    argv, work, given = _cases(run_dir, missing, _sweep_file(tmp_path))[command]
    err = _refuses_before_work(monkeypatch, capsys, argv, work, given)
    assert f"the directory {missing} does not exist" in err


def test_report_and_generate_followers_refuse_a_read_only_directory(tmp_path, monkeypatch, capsys):
    """Both write into the run directory (the report its files, generate-followers the scenario in
    place); the directory refuses new files as a read-only one does, for any user (root too)."""
    import tempfile

    import mccd.cli.generate_followers
    import mccd.render

    run = planned_run(tmp_path / "run", tiny())
    scenario = write(run, tiny(), "copy.toml")
    mkstemp = tempfile.mkstemp

    def read_only(*args, dir=None, **kwargs):  # tempfile's own keyword
        if dir is not None and Path(dir).resolve() == run.resolve():
            raise PermissionError(13, "Permission denied", str(dir))
        return mkstemp(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    err = _refuses_before_work(monkeypatch, capsys, ["report", run], (mccd.render, "render_run"), run)
    assert f"cannot make a file in {run}: Permission denied" in err
    argv = ["generate-followers", scenario, "--count", "2"]
    _refuses_before_work(monkeypatch, capsys, argv, (mccd.cli.generate_followers, "generate_followers"), scenario)


def test_a_writer_that_fails_names_its_target_not_a_temporary_file(tmp_path):
    target = tmp_path / "missing" / "plan.json"
    with pytest.raises(FileNotFoundError) as info:
        write_text(target, "{}")
    assert str(target) in str(info.value) and ".tmp" not in str(info.value)


# ------------------------------------------------------------------------ export into the run


@pytest.mark.parametrize("name", ["same", "link", "dot"])
def test_an_export_into_the_run_directory_itself_is_refused(name, tmp_path, capsys):
    run = planned_run(tmp_path / "run", tiny())
    before = sorted(p.name for p in run.iterdir())
    out = {"same": run, "link": tmp_path / "alias", "dot": run / "."}[name]
    if name == "link":
        os.symlink(run, out)
    code = main(["export", str(run), "--format", "csv", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert f"{out} is an input of this command ({run}); refusing to write into it" in err
    assert sorted(p.name for p in run.iterdir()) == before  # still a run directory, and only one
    assert main(["run", str(write(tmp_path, tiny())), "--out", str(run), "--no-report"]) == 0  # it reruns
    with pytest.raises(mccd.InvalidInputError, match="is an input of this command") as info:
        export_run(run, "csv", out)
    assert info.value.code == mccd.ErrorCode.OUTPUT_IS_INPUT
