"""The report of a run: ``DIR/report.html``, one self-contained offline page.

It shows the scenario, its margins, the plan, the certification and the audit, the figures
(`mccd.plots`, embedded as PNG), the interactive view (`mccd.interactive`, plotly.js inline once),
the animation when ``DIR/flight.gif`` exists (embedded) and the timings; nothing is fetched at
view time. A run that failed (not certified, audit failed, no plan) says so at the top, in red.

The page is a Jinja2 template (``templates/report.html.j2``) with autoescaping: scenario, cluster
and NFZ names are user text. The same run gives the same file: ``mccd report DIR``
(`mccd.render.rerender`) writes again what ``mccd run`` wrote. Only the timings of the stages
before the report are shown (the report cannot show how long it took itself; ``summary.json`` records that).
"""

from __future__ import annotations

import base64
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from mccd import __version__, _core, style
from mccd._core import InvalidInputError
from mccd.atomic_write import write_text
from mccd.audit import AuditResult, audit
from mccd.plan_io import Plan, PlanSearch
from mccd.planning import OMPL_PREFIX
from mccd.progress import Progress
from mccd.run_dir import (
    ANIMATION_FILE,
    FIGURES_DIR,
    FLIGHT_VIEW_FILE,
    PLAN_FILE,
    RENDER_STAGES,
    REPORT_FILE,
    SCENARIO_FILE,
    SIM_FILE,
    SUMMARY_FILE,
    Run,
    RunDurations,
    RunStatus,
)
from mccd.tables import AUDIT_COLUMNS, MARGINS_COLUMNS, audit_notes, audit_rows, margins_rows

__all__ = ["report_html", "write_report"]

_TEMPLATE = "report.html.j2"


@dataclass(frozen=True)
class _Badge:
    label: str
    text: str
    ok: bool | None  # None: not run, or not shown


@dataclass(frozen=True)
class _RunVerdict:
    """What the top of the report says: the banner (``state``, ``headline``, ``alerts``) and the
    badges, all from `_verdict`, so the banner never claims what a badge does not show."""

    state: Literal["ok", "failed", "incomplete"]
    headline: str
    badges: tuple[_Badge, ...]
    alerts: tuple[str, ...]


def _point(p: Any) -> str:
    return f"({float(p[0]):g}, {float(p[1]):g})"


def _triangle(points: Any) -> str:
    return " ".join(_point(p) for p in points)


def _data_uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _verdict(run: Run, result: AuditResult | None) -> _RunVerdict:
    """The one verdict of the run shown: green only when the plan, its certificate and the audit of
    its simulation are all shown and all passed; red when any of them failed (or ``summary.json``
    records a status other than ok); otherwise an incomplete run directory, saying what is missing."""
    plan = run.summary.get("plan", {})
    recorded_audit = run.summary.get("audit")
    badges = [_Badge("plan", str(plan.get("status", "-")), run.plan is not None)]
    failures: list[str] = []
    missing: list[str] = []
    if run.plan is None:
        failures.append(f"no plan: the planner ended with status '{plan.get('status', '?')}'")
        if plan.get("diagnosis"):
            failures.append(str(plan["diagnosis"]))
    verification = run.summary.get("verification")
    if verification is None:
        badges.append(_Badge("certification", "not run", None))
        if run.plan is not None:
            missing.append(f"{SUMMARY_FILE} records no certification of {PLAN_FILE}")
    else:
        certified = bool(verification["certified"])
        badges.append(_Badge("certification", "certified" if certified else "NOT certified", certified))
        if not certified:
            failures.append(f"NOT certified: {len(verification['violations'])} violation(s)")
            failures += [f"  {v}" for v in verification["violations"]]
    if result is not None:
        badges.append(_Badge("audit", "passed" if result.passed else "FAILED", result.passed))
        if not result.passed:
            failures.append(f"audit FAILED: {len(result.failures)} check(s)")
            failures += [f"  {c.describe()}" for c in result.failures_by_time]
    elif isinstance(recorded_audit, dict):  # audited, but the simulation is gone
        passed = bool(recorded_audit.get("passed"))
        said = "passed" if passed else "FAILED"
        badges.append(_Badge("audit", f"not shown (no {SIM_FILE}; {SUMMARY_FILE} records {said})", None))
        line = f"no {SIM_FILE}: the simulation and its audit cannot be shown ({SUMMARY_FILE} records the audit {said})"
        (missing if passed else failures).append(line)
    else:
        badges.append(_Badge("audit", "not run", None))
        if run.plan is not None:
            missing.append(f"no {SIM_FILE} and no audit in {SUMMARY_FILE}: the plan's flight was not audited")
    if run.plan is not None:
        try:
            run.step_durations()
        except InvalidInputError as exc:
            missing.append(str(exc))
    if run.status != RunStatus.OK and not failures:
        failures.append(f"{SUMMARY_FILE} records the status '{run.status}'")
    if failures:
        headline = (
            f"This run FAILED: {run.status}"
            if run.status != RunStatus.OK
            else f"This run FAILED, although {SUMMARY_FILE} records the status 'ok'"
        )
        return _RunVerdict("failed", headline, tuple(badges), tuple(failures + missing))
    if missing:
        headline = f"Incomplete run directory: not everything the run recorded can be shown (status {run.status})"
        return _RunVerdict("incomplete", headline, tuple(badges), tuple(missing))
    return _RunVerdict("ok", "Plan certified and simulation audit passed", tuple(badges), ())


def _scenario_section(run: Run) -> dict[str, Any]:
    scenario = run.scenario
    a, g = scenario.spec.airspace, scenario.spec.grid
    nx, ny = scenario.grid.shape
    durations = scenario.spec.timing.step_duration
    return {
        "description": scenario.spec.description,
        "facts": [
            ("airspace", f"[{a.xmin:g}, {a.xmax:g}] x [{a.ymin:g}, {a.ymax:g}] m at z = {a.z:g} m"),
            ("grid", f"x0 = {g.x0:g}, y0 = {g.y0:g}, dx = {g.dx:g} m, dy = {g.dy:g} m: {nx} x {ny} nodes"),
            ("moves", str(scenario.spec.planner.moves)),
            (
                "step duration",
                f"{durations:g} s"
                if not isinstance(durations, list)
                else ", ".join(f"{d:g}" for d in durations) + " s",
            ),
            ("seed", str(scenario.seed)),
        ],
        "nfzs": [(nfz.name, _triangle(nfz.vertices)) for nfz in scenario.spec.nfz],
        "clusters": [
            (
                c.name,
                str(c.num_uavs),
                f"{c.eps:g}",
                f"{c.delta:.4g}",
                f"{c.lambda_min:.4g}",
                _triangle(c.start),
                _triangle(c.goal),
            )
            for c in scenario.clusters
        ],
    }


def _number(value: Any) -> str:
    return f"{value:#.6g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else "-"


def _percent(gap: Any) -> str:
    return f"{100 * gap:.3g} %" if isinstance(gap, (int, float)) else "-"


def _search_facts(search: PlanSearch | None, planner: str) -> str:
    """The search's own result: its plan and its proven bound on its own (lattice) problem."""
    if search is None:
        return "not recorded"
    if search.steps is None and search.cost is None:
        text = "no plan"
    else:
        steps = "" if search.steps is None else f"{search.steps} steps, "
        text = f"{steps}cost {_number(search.cost)} (P44)"
        if search.cost_kind != _core.CostKind.JOINT:
            text += f", objective {_number(search.objective)} ({search.cost_kind} cost)"
    if search.lower_bound is not None:
        text += (
            f"; proven bound on its own optimum ({planner}'s lattice, {search.cost_kind} cost) "
            f"{_number(search.lower_bound)}, gap {_percent(search.gap)}"
        )
    elif planner.startswith(OMPL_PREFIX):
        text += "; no bound of its own (a sampling-based planner)"
    return text


def _plan_summary(plan: Plan) -> str:
    """One line: the search's plan -> the refined plan, and the proven bound and gap of the plan in the file,
    e.g. "astar 9 steps, 210.711 -> refined 2 steps, 190.274; lower bound 190.270, gap 0.00166 %"."""
    search = plan.search
    found = plan.planner
    if search is not None and (search.steps is not None or search.cost is not None):
        found += f" {search.steps} steps," if search.steps is not None else ""
        found += f" {_number(search.cost)}"
    here = f"{plan.num_steps} steps, {_number(plan.cost)}"
    if plan.refinement is not None:
        r = plan.refinement
        if search is None:
            found = f"{r['input_planner']} {_number(r['input_cost'])}"
        seed = r.get("seed", r["input_planner"])
        origin = "" if seed == r["input_planner"] else f" (from the {seed} seed)"
        text = f"{found} \u2192 refined{origin} {here}"
    else:
        text = f"{plan.planner} {here}, not refined"
    if plan.lower_bound is not None:
        text += f"; lower bound {_number(plan.lower_bound)}, gap {_percent(plan.gap)}"
    return text


def _flown_durations(run: Run) -> RunDurations | None:
    """The step durations the run flew; None when it has no plan or they cannot be recovered (the
    verdict says why)."""
    try:
        return run.step_durations() if run.plan is not None else None
    except InvalidInputError:
        return None


def _plan_section(run: Run) -> dict[str, Any]:
    """The plan in the run's plan.json (refined or not) and, apart, what the search returned. A run
    without a plan shows its search from summary.json (written before ``search`` existed: the
    search's ``stats`` and ``cost_kind`` at the plan record's top)."""
    record = run.summary.get("plan", {})
    plan = run.plan
    if plan is not None:
        search = plan.search
        planner, status, moves = plan.planner, plan.status, plan.moves
        cost_kind = search.cost_kind if search is not None else "-"
        stats = search.stats if search is not None else {}
    else:
        searched = record.get("search") or record
        planner, status, moves = str(record.get("planner", "-")), str(record.get("status", "-")), record.get("moves")
        cost_kind = str(searched.get("cost_kind", "-"))
        stats = searched.get("stats") or {}
    facts = [
        ("planner", planner),
        ("status", status),
        ("moves", "-" if moves is None else str(moves)),
        ("cost kind", cost_kind),
    ]
    if plan is not None:
        facts += [
            ("plan", _plan_summary(plan)),
            ("steps", str(plan.num_steps)),
            ("cost (P44, m)", _number(plan.cost)),
            ("lower bound (P44, m)", f"{_number(plan.lower_bound)}: no certified plan costs less"),
            ("gap", f"{_percent(plan.gap)}: the plan is at most this far above the optimum"),
            ("search", _search_facts(plan.search, plan.planner)),
        ]
        if plan.refinement is not None:
            r = plan.refinement
            seed = r.get("seed", r["input_planner"])
            kept = "" if seed == r["input_planner"] else f"; the result kept is the refined {seed} seed"
            facts.append(
                (
                    "refinement",
                    f"{r['iterations']} convex programs, {r['time_s']:.3g} s, from the {r['input_planner']} plan "
                    f"(cost {_number(r['input_cost'])}){kept}",
                )
            )
        else:
            facts.append(("refinement", "not refined"))
    facts += [
        ("expanded / generated", f"{stats.get('expanded', '-')} / {stats.get('generated', '-')}"),
        ("planner time", f"{stats['time_s']:.4g} s" if isinstance(stats.get("time_s"), (int, float)) else "-"),
    ]
    waypoints: list[tuple[str, ...]] = []
    columns: list[str] = []
    if run.plan is not None:
        w = run.plan.waypoints
        times = ["0"] + ["-"] * run.plan.num_steps  # the durations the run flew, "-" when not recorded
        flown = _flown_durations(run)
        if run.plan.num_steps > 0 and flown is not None:
            times[1:] = [f"{t:g}" for t in flown.durations.cumsum()]
        columns = ["k", "t (s)"] + [c.name for c in run.scenario.clusters]
        waypoints = [(str(k), times[k], *(_triangle(w[k, j]) for j in range(w.shape[1]))) for k in range(w.shape[0])]
    return {"facts": facts, "columns": columns, "waypoints": waypoints}


def _simulation_section(run: Run) -> dict[str, Any] | None:
    sim = run.summary.get("simulation")
    if sim is None:
        return None
    facts = [
        ("UAVs", str(sim["num_uavs"])),
        ("dt", f"{sim['dt']:g} s: {sim['num_steps']} RK4 steps, one in {sim['decimation']} stored"),
        ("flight time", f"{sim['duration_s']:.6g} s"),
        ("wall time", f"{sim['wall_time_s']:.3g} s ({sim['real_time_factor']:.4g}x real time)"),
        ("forced", "yes" if sim["forced"] else "no"),
    ]
    columns = ("cluster", "min lambda1", "max lambda2", "min thrust (m/s^2)", "max thrust (m/s^2)", "max tilt (deg)")
    keys = ("min_lambda1", "max_lambda2", "min_thrust", "max_thrust", "max_tilt_deg")
    rows = [(c["name"], *(f"{c[k]:.4g}" if c.get(k) is not None else "-" for k in keys)) for c in sim["clusters"]]
    return {"facts": facts, "columns": columns, "rows": rows}


def _audit_section(result: AuditResult | None) -> dict[str, Any] | None:
    if result is None:
        return None
    return {
        "title": f"{result.num_steps} steps, {result.duration:.6g} s",
        "passed": result.passed,
        "columns": AUDIT_COLUMNS,
        "rows": [(row, c.passed) for row, c in zip(audit_rows(result), result.checks, strict=True)],
        "notes": audit_notes(result),
        "failures": [c.describe() for c in result.failures_by_time],
    }


def _timings(run: Run) -> list[tuple[str, str]]:
    timings = run.summary.get("timings_s") or {}
    return [
        (stage, f"{seconds:.3f}")
        for stage, seconds in timings.items()
        if stage not in RENDER_STAGES and stage != "total" and isinstance(seconds, (int, float))
    ]


def _files(run: Run, figures: list[str]) -> list[str]:
    """The run directory's files (relative links), those there and those this report comes with."""
    names = [SCENARIO_FILE, PLAN_FILE, SIM_FILE, SUMMARY_FILE, FLIGHT_VIEW_FILE, ANIMATION_FILE]
    present = [n for n in names if (run.directory / n).is_file()]
    return present + figures


def _figure_files(run: Run, name: str) -> list[str]:
    return [
        f"{FIGURES_DIR}/{name}.{fmt}"
        for fmt in ("png", "svg", "pdf")
        if (run.directory / FIGURES_DIR / f"{name}.{fmt}").is_file()
    ]


def report_html(
    run: Run,
    *,
    figures: Mapping[str, bytes] | None = None,
    flight_view: str | None = None,
    progress: Progress = True,
) -> str:
    """The report of ``run`` as HTML. ``figures``: the PNG of each figure by name (rendered here when
    None); ``flight_view``: `mccd.interactive.flight_view_html` without a page (made here when None)."""
    import jinja2
    from markupsafe import Markup

    from mccd.interactive import flight_view_html
    from mccd.plots import FIGURES, render_figures

    if figures is None:
        figures = {name: files["png"] for name, files in render_figures(run, progress=progress).items()}
    if flight_view is None:
        flight_view = flight_view_html(run, full_html=False)

    result = audit(run.sim, run.scenario) if run.sim is not None else None
    animation = run.directory / ANIMATION_FILE
    status = run.status
    figure_items = [
        {
            "name": name,
            "title": FIGURES[name].title,
            "caption": FIGURES[name].caption,
            "src": _data_uri("image/png", figures[name]),
            "files": _figure_files(run, name),
        }
        for name in FIGURES
        if name in figures
    ]
    context = {
        "name": run.scenario.name,
        "source": str(run.summary["scenario"].get("source", "")),
        "status": status,
        "exit_code": run.summary.get("exit_code"),
        "verdict": _verdict(run, result),
        "scenario": _scenario_section(run),
        "margins": {"columns": MARGINS_COLUMNS, "rows": margins_rows(run.scenario)},
        "plan": _plan_section(run),
        "verification": run.summary.get("verification"),
        "simulation": _simulation_section(run),
        "audit": _audit_section(result),
        "figures": figure_items,
        "flight_view": Markup(flight_view),  # plotly's own HTML; it escapes the names it holds
        "animation": _data_uri("image/gif", animation.read_bytes()) if animation.is_file() else None,
        "animation_file": ANIMATION_FILE,
        "timings": _timings(run),
        "files": _files(run, [f for item in figure_items for f in item["files"]]),
        "version": __version__,
        "colours": {"fail": style.FAIL_COLOUR, "ok": style.OK_COLOUR, "warn": style.WARN_COLOUR},  # one palette
    }
    template_text = resources.files("mccd").joinpath("templates", _TEMPLATE).read_text(encoding="utf-8")
    environment = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return environment.from_string(template_text).render(context)


def write_report(
    run: Run,
    *,
    figures: Mapping[str, bytes] | None = None,
    flight_view: str | None = None,
    progress: Progress = True,
) -> Path:
    """Writes ``DIR/report.html`` (`report_html`) atomically and returns its path."""
    path = run.directory / REPORT_FILE
    write_text(path, report_html(run, figures=figures, flight_view=flight_view, progress=progress))
    return path
