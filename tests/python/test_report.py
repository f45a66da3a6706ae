"""``mccd run`` writes the report of the run; ``mccd report DIR`` writes it again, identically.

report.html is one offline page (nothing fetched: no http(s) script, style or image, plotly.js
inline once); a failing run says so at the top; user text is escaped.
"""

from __future__ import annotations

import json
import re
import shutil

import numpy as np
import pytest

import mccd
from mccd.cli import main
from mccd.render import RENDER_STAGES
from mccd.run_dir import FIGURE_NAMES, FIGURES_DIR, FLIGHT_VIEW_FILE, REPORT_FILE
from scenario_helpers import SCENARIOS, tiny, tiny_failing_audit, tiny_walled, write

# Scenario and cluster names are user text: HTML, a quote and mathtext's dollar must show as text.
NASTY = 'tiny <script>alert("x")</script> & $5'
NASTY_CLUSTER = "<b>a</b>"


def _cli(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


@pytest.fixture(scope="module")
def passing(tmp_path_factory):
    root = tmp_path_factory.mktemp("passing")
    data = tiny()
    data["name"] = NASTY
    data["cluster"][0]["name"] = NASTY_CLUSTER
    code = main(["run", str(write(root, data)), "--out", str(root / "run")])
    assert code == 0
    return root / "run"


@pytest.fixture(scope="module")
def failing(tmp_path_factory):
    root = tmp_path_factory.mktemp("failing")
    code = main(["run", str(write(root, tiny_failing_audit())), "--out", str(root / "run")])
    assert code == mccd.ExitCode.NOT_VALID
    return root / "run"


def _external(html: str) -> list[str]:
    """Scripts, style sheets and images the page would fetch."""
    pattern = r"<(?:script|img)\b[^>]*\bsrc\s*=\s*[\"']?([^\"'\s>]+)|<link\b[^>]*\bhref\s*=\s*[\"']?([^\"'\s>]+)"
    return [a or b for a, b in re.findall(pattern, html, flags=re.IGNORECASE)]


def test_mccd_run_writes_a_self_contained_report(passing):
    html = (passing / REPORT_FILE).read_text(encoding="utf-8")
    assert _external(html) == [] or all(src.startswith("data:") for src in _external(html))
    assert not re.search(r"<(script|img)\b[^>]*\bsrc\s*=\s*[\"']?(https?:)?//", html, flags=re.IGNORECASE)
    assert not re.search(r"<link\b[^>]*\bhref\s*=\s*[\"']?(https?:)?//", html, flags=re.IGNORECASE)
    images = re.findall(r"<img\b[^>]*\bsrc=\"([^\"]+)\"", html)
    pngs = [src for src in images if src.startswith("data:image/png;base64,")]
    gifs = [src for src in images if src.startswith("data:image/gif;base64,")]  # the animation, rendered by the run
    assert len(pngs) == len(FIGURE_NAMES) and len(gifs) == 1 and len(images) == len(pngs) + 1
    assert len(re.findall(r"\* plotly\.js v\d", html)) == 1  # plotly.js inline, once
    assert 'id="mccd-flight-view"' in html
    for name in FIGURE_NAMES:
        for fmt in ("png", "svg"):
            assert (passing / FIGURES_DIR / f"{name}.{fmt}").stat().st_size > 1000
    view = (passing / FLIGHT_VIEW_FILE).read_text(encoding="utf-8")
    assert view.lower().startswith("<!doctype html>") and len(re.findall(r"\* plotly\.js v\d", view)) == 1
    assert not re.search(r"<(script|img)\b[^>]*\bsrc\s*=", view, flags=re.IGNORECASE)
    summary = json.loads((passing / "summary.json").read_text())
    assert set(RENDER_STAGES) <= set(summary["timings_s"])
    # sections, verdicts and tables of the run
    for text in ("Margins", "Waypoints", "Certification", "Simulation audit", "audit: passed", "certified"):
        assert text in html
    assert "This run FAILED" not in html and "deviation &lt;= delta" in html


def test_user_text_is_escaped(passing):
    html = (passing / REPORT_FILE).read_text(encoding="utf-8")
    assert NASTY not in html and NASTY_CLUSTER not in html
    assert "tiny &lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt; &amp; $5" in html
    assert "&lt;b&gt;a&lt;/b&gt;" in html
    assert "<script>alert" not in html  # not even in the view's data (plotly escapes < as \u003c)


def test_a_failed_audit_says_so_at_the_top_in_red(failing):
    html = (failing / REPORT_FILE).read_text(encoding="utf-8")
    result = mccd.audit(mccd.load_run(failing).sim, mccd.load_run(failing).scenario)
    first = result.first_failure
    assert first is not None
    header = html[html.index("<body>") : html.index('<section id="scenario">')]
    assert 'class="alert"' in header and "This run FAILED: audit_failed" in header
    assert "audit FAILED: 1 check(s)" in header
    assert f"FAILED first at t = {first.first_failure_time:.6g} s" in header
    assert first.short_label.replace("<", "&lt;") in html  # the failed check's name, in the audit table
    assert '<tr class="fail">' in html
    assert ".alert { border: 2px solid var(--fail)" in html and "--fail: #D62728" in html


def test_mccd_report_rebuilds_the_same_files(failing, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(failing, copy)
    for name in (REPORT_FILE, FLIGHT_VIEW_FILE):
        (copy / name).unlink()
    shutil.rmtree(copy / FIGURES_DIR)
    code, out, err = _cli(capsys, "report", copy)
    assert code == 0, out + err
    assert f"report -> {copy / REPORT_FILE}" in out
    written = sorted(p.relative_to(failing).as_posix() for p in failing.rglob("*") if p.is_file())
    again = sorted(p.relative_to(copy).as_posix() for p in copy.rglob("*") if p.is_file())
    assert again == written
    for name in written:  # byte for byte, although summary.json now has the rendering timings
        assert (copy / name).read_bytes() == (failing / name).read_bytes(), name


def test_mccd_report_never_writes_over_the_run_it_reads(failing, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(failing, copy)
    (copy / REPORT_FILE).unlink()
    (copy / REPORT_FILE).symlink_to(copy / "scenario.toml")
    before = (copy / "scenario.toml").read_bytes()
    code, _, err = _cli(capsys, "report", copy)
    assert code == mccd.ExitCode.BAD_INPUT and "refusing to overwrite" in err
    assert (copy / "scenario.toml").read_bytes() == before


def test_mccd_report_refuses_what_is_not_a_run_directory(tmp_path, capsys):
    code, _, err = _cli(capsys, "report", tmp_path)
    assert code == mccd.ExitCode.BAD_INPUT and "not a run directory (no summary.json" in err
    code, _, err = _cli(capsys, "report", tmp_path / "missing")
    assert code == mccd.ExitCode.BAD_INPUT and "is not a directory" in err
    assert not (tmp_path / REPORT_FILE).exists()


def test_a_run_without_a_plan_has_a_report_of_its_scenario(tmp_path, capsys):
    code, out, _ = _cli(capsys, "run", write(tmp_path, tiny_walled()), "--out", tmp_path / "run")
    assert code == mccd.ExitCode.NO_SOLUTION and f"-> {tmp_path / 'run' / REPORT_FILE}" in out
    html = (tmp_path / "run" / REPORT_FILE).read_text(encoding="utf-8")
    assert "This run FAILED: no_solution" in html and "no plan: the planner ended with status" in html
    assert len(re.findall(r"<img\b", html)) == 1 and "figure-paths" in html
    assert sorted(p.name for p in (tmp_path / "run" / FIGURES_DIR).iterdir()) == ["paths.png", "paths.svg"]


def test_the_animation_is_embedded_when_the_run_has_one(tmp_path):
    run_dir = tmp_path / "run"
    mccd.run_pipeline(mccd.scenario_from_dict(tiny_walled()), run_dir, report=False, progress=False)
    gif = b"GIF89a\x01\x00\x01\x00\x00\x00\x00;"  # the smallest GIF: its bytes must come back in the page
    (run_dir / mccd.run_dir.ANIMATION_FILE).write_bytes(gif)
    from mccd.report import write_report

    html = write_report(mccd.load_run(run_dir), progress=False).read_text(encoding="utf-8")
    assert 'src="data:image/gif;base64,R0lGODlhAQABAAAAADs="' in html and 'id="animation"' in html


def test_a_new_run_removes_the_rendered_files_of_an_earlier_one(failing, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(failing, copy)
    (copy / mccd.run_dir.ANIMATION_FILE).write_bytes(b"GIF89a")
    mccd.run_pipeline(mccd.scenario_from_dict(tiny()), copy, report=False, progress=False)
    left = sorted(p.name for p in copy.rglob("*") if p.is_file())
    assert left == ["plan.json", "scenario.toml", "sim.npz", "summary.json"]


def _old_layout(run_dir) -> None:
    """Rewrites a run's plan.json and summary.json as mccd wrote them before ``search`` (466ee78):
    the search's stats, objective and cost_kind at the top, beside the refined plan's cost."""
    plan_path, summary_path = run_dir / "plan.json", run_dir / "summary.json"
    data = json.loads(plan_path.read_text())
    search = data.pop("search")
    data.update(stats=search["stats"], cost_kind=search["cost_kind"], objective=search["objective"])
    plan_path.write_text(json.dumps(data))
    summary = json.loads(summary_path.read_text())
    summary["format"] = "mccd-run/1"
    record = summary["plan"]
    search = record.pop("search")
    record.update({k: search[k] for k in ("stats", "cost_kind", "objective", "seed", "cost_trace", "notes")})
    record["planner_cost"] = search["cost"]
    summary_path.write_text(json.dumps(summary))


def test_the_plan_table_says_the_plan_was_refined_and_from_what(tmp_path):
    """Issue 26: the Plan table showed the refined plan's cost with the A*'s objective and lattice
    bound under the plan's names. It now gives the search's plan, the refined one and its bound."""
    from mccd.report import _plan_section

    run_dir = tmp_path / "run"
    mccd.run_pipeline(SCENARIOS / "paper_case2.toml", run_dir, report=False, progress=False)
    facts = dict(_plan_section(mccd.load_run(run_dir))["facts"])
    assert re.fullmatch(
        r"astar 9 steps, 210\.711 \u2192 refined 2 steps, 190\.27\d; lower bound 190\.270, gap 0\.00\d+ %",
        facts["plan"],
    ), facts["plan"]
    assert facts["steps"] == "2" and facts["cost (P44, m)"].startswith("190.27")
    assert facts["lower bound (P44, m)"].startswith("190.270: ")
    assert facts["search"].startswith("9 steps, cost 210.711 (P44); proven bound on its own optimum")
    assert (
        facts["refinement"].startswith("3 convex programs")
        and "from the astar plan (cost 210.711)" in facts["refinement"]
    )
    assert facts["expanded / generated"] == "9 / 390"
    # An earlier run directory, of the layout before `search`, gives the same table (the old files
    # do not record the search's steps of a refined plan).
    _old_layout(run_dir)
    old = dict(_plan_section(mccd.load_run(run_dir))["facts"])
    assert old["plan"] == facts["plan"].replace("astar 9 steps, ", "astar ")
    assert {k: v for k, v in old.items() if k not in ("plan", "search")} == {
        k: v for k, v in facts.items() if k not in ("plan", "search")
    }


def test_a_run_without_a_plan_shows_its_search_in_either_layout(tmp_path):
    from mccd.report import _plan_section

    run_dir = tmp_path / "run"
    mccd.run_pipeline(mccd.scenario_from_dict(tiny_walled()), run_dir, report=False, progress=False)
    facts = dict(_plan_section(mccd.load_run(run_dir))["facts"])
    assert facts["status"] == "no_solution" and "plan" not in facts and facts["cost kind"] == "joint"
    summary = json.loads((run_dir / "summary.json").read_text())
    expanded = summary["plan"]["search"]["stats"]["expanded"]
    assert facts["expanded / generated"].startswith(f"{expanded} / ")
    record = summary["plan"]
    search = record.pop("search")
    record.update(stats=search["stats"], cost_kind=search["cost_kind"])
    (run_dir / "summary.json").write_text(json.dumps(summary))
    assert dict(_plan_section(mccd.load_run(run_dir))["facts"]) == facts


def _header(html: str) -> str:
    return html[html.index("<body>") : html.index("<nav>")]


def _badges(header: str) -> list[tuple[str, str]]:
    """(class, text) of each verdict badge at the top."""
    return re.findall(r'<li class="(ok|fail|none)">([^<]*)</li>', header)


def _page(run_dir) -> str:
    from mccd.report import report_html

    return report_html(mccd.load_run(run_dir), figures={}, flight_view="", progress=False)


def test_an_incomplete_run_directory_is_not_reported_as_passed(passing, tmp_path):
    # issue 26: "Plan certified and simulation audit passed" in green beside "audit: not run"
    copy = tmp_path / "copy"
    shutil.copytree(passing, copy)
    (copy / "sim.npz").unlink()
    header = _header(_page(copy))
    assert "banner-ok" not in header and "simulation audit passed" not in header
    assert 'class="banner-incomplete"' in header and "Incomplete run directory" in header
    assert "no sim.npz: the simulation and its audit cannot be shown (summary.json records the audit passed)" in header
    assert ("none", "audit: not shown (no sim.npz; summary.json records passed)") in _badges(header)


def test_a_recorded_failure_stays_red_without_its_simulation(failing, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(failing, copy)
    (copy / "sim.npz").unlink()
    header = _header(_page(copy))
    assert 'class="alert"' in header and "This run FAILED: audit_failed" in header
    assert "summary.json records the audit FAILED" in header and "banner-ok" not in header


def test_a_summary_that_says_ok_over_a_failing_simulation_is_red(failing, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(failing, copy)
    summary = json.loads((copy / "summary.json").read_text())
    summary.update(status="ok", exit_code=0)
    (copy / "summary.json").write_text(json.dumps(summary))
    header = _header(_page(copy))
    assert "This run FAILED, although summary.json records the status &#39;ok&#39;" in header
    assert "audit FAILED: 1 check(s)" in header and "banner-ok" not in header


def test_the_banner_and_the_badges_are_one_verdict(passing, failing, tmp_path):
    """Green exactly when every badge is green, red exactly when a badge is red or the run's status
    is a failure, on every kind of run directory."""
    directories = [passing, failing]
    for source in (passing, failing):  # each without its simulation
        copy = tmp_path / f"{source.parent.name}_no_sim"
        shutil.copytree(source, copy)
        (copy / "sim.npz").unlink()
        directories.append(copy)
    mccd.run_pipeline(mccd.scenario_from_dict(tiny_walled()), tmp_path / "walled", report=False, progress=False)
    directories.append(tmp_path / "walled")
    seen = set()
    for directory in directories:
        header = _header(_page(directory))
        kinds = [kind for kind, _text in _badges(header)]
        status = json.loads((directory / "summary.json").read_text())["status"]
        green, red = "banner-ok" in header, 'class="alert"' in header
        assert len(kinds) == 3 and green + red + ("banner-incomplete" in header) == 1, directory
        assert green == all(kind == "ok" for kind in kinds), directory
        assert red == ("fail" in kinds or status != "ok"), directory
        seen.add("green" if green else "red" if red else "incomplete")
    assert seen == {"green", "red", "incomplete"}


def _waypoint_times(html: str) -> list[str]:
    table = html[html.index("<h3>Waypoints") :]
    table = table[: table.index("</table>")]
    return re.findall(r"<tr><td class=\"num\">\d+</td><td class=\"num\">([^<]*)</td>", table)


def test_the_waypoint_times_are_those_the_run_flew(tmp_path):
    # issue 26: the table gave the scenario's fixed times beside a --timing auto flight
    run_dir = tmp_path / "run"
    mccd.run_pipeline(mccd.scenario_from_dict(tiny()), run_dir, timing_mode="auto", report=False, progress=False)
    run = mccd.load_run(run_dir)
    flown = np.cumsum(run.summary["timing"]["durations_s"])
    assert not np.allclose(flown, np.cumsum(run.scenario.step_durations(run.plan.num_steps)))
    expected = ["0", *(f"{t:g}" for t in flown)]
    assert _waypoint_times(_page(run_dir)) == expected
    (run_dir / "sim.npz").unlink()  # then summary.json's record gives them
    assert _waypoint_times(_page(run_dir)) == expected
