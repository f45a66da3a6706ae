"""Adversarial certifier suite (issue 12) against the exact-arithmetic oracle in certifier_oracle.

Default: 10^4 steps, each certified in both directions by the fast predicate and by the full
certificate: the exact oracle on every step said valid, symmetry and the certificate's
verdict/margin consistency on every step, every margin against the exact slack at its beta on
every 5th; MCCD_LONG=1 runs 10^6 steps (margins on every 25th).
benchmarks/bench_certifier_adversarial.py prints the per-generator table.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mccd
from certifier_oracle import (
    GENERATORS,
    SCALES,
    Case,
    checker_for,
    exact_deformation_holds,
    exact_violation,
    long_mode,
    run_suite,
)

#: The margin a certificate reports is the slack at its beta_at_min evaluated in floats: it agrees with
#: the exact slack there to rounding. Near a contact (a witness beta, where the shapes almost touch)
#: the distance is the square root of a rounded squared distance, so its error can reach
#: sqrt(u) times the scale; measured worst 1.3e-11 of the scale, ~1e-15 away from contacts.
MARGIN_RELATIVE_ERROR = 1e-9


def _check(tallies):
    for name, t in tallies.items():
        assert t.false_valid == 0, f"{name}: {t.false_valid} false valids"
        assert t.asymmetric == 0, f"{name}: {t.asymmetric} steps certified differently in the two directions"
        assert t.inconsistent == 0, f"{name}: {t.inconsistent} self-inconsistent certificates"
        assert t.margins_checked > 0, name
        assert t.worst_relative_margin_error <= MARGIN_RELATIVE_ERROR, f"{name}: margin error {t}"
        # margin_lower is a proven lower bound: never above the exact slack.
        assert t.worst_lower_excess <= 0, f"{name}: margin_lower above the exact slack by {t.worst_lower_excess}"
        # The deformation verdict is exact (issue 26): never wrong either way.
        assert t.deformation_wrong == 0, (
            f"{name}: {t.deformation_wrong} of {t.deformation_checked} deformation verdicts"
        )


@pytest.mark.parametrize("seed", [0, 1])
def test_adversarial_suite(seed):
    # 2 x 5000 steps, each certified both ways; MCCD_LONG=1: 2 x 500,000.
    n = 500_000 if long_mode() else 5_000
    tallies = run_suite(
        n, seed=seed, certify_every=1, margin_every=25 if long_mode() else 5, deformation_every=50 if long_mode() else 5
    )
    _check(tallies)
    assert sum(t.deformation_checked for t in tallies.values()) > 100
    # The generators do produce both outcomes, so the test can fail.
    assert sum(t.violations for t in tallies.values()) > 20
    assert sum(t.valid for t in tallies.values()) > 100


def _one(initial, nfzs, frm, to, lambda_min=0.5):
    case = Case(
        "x",
        [np.asarray(t, float) for t in initial],
        [np.asarray(v, float) for v in nfzs],
        np.asarray(frm, float),
        np.asarray(to, float),
        [0.5],
        lambda_min,
    )
    return case, checker_for(case)


def test_tiny_reference_triangle_fold_is_not_valid():
    # Issue 12: a 1e-80 m reference triangle makes Q ~ 1e80 and the quartic overflow (inf - inf =
    # NaN), which every old `b < tol` test let through.
    ref = [[0, 0], [1e-80, 0], [0, 1e-80]]
    a = [[[0, 0], [1, 0], [0, 1]]]
    b = [[[0, 0], [1, 0], [0, -1]]]
    _, ch = _one([ref], [], a, b)
    for f, t in ((a, b), (b, a)):
        cert = ch.certify_step(np.asarray(f, float), np.asarray(t, float))
        assert not cert.valid
        assert not ch.is_valid_step(np.asarray(f, float), np.asarray(t, float))
        assert cert.inconsistency == ""
        deformation = next(c for c in cert.conditions if c.kind == "deformation")
        assert not deformation.satisfied


def test_huge_nfz_with_triangle_ending_inside_is_not_valid():
    big = 1e153
    nfz = [[-big, 10], [big, 10], [big, big], [-big, big]]
    a = np.array([[[0, 0], [1, 0], [0, 1]]], float)
    b = a + [0, 20]
    case, ch = _one([a[0]], [nfz], a, b)
    assert exact_violation(case)[0]
    for f, t in ((a, b), (b, a)):
        cert = ch.certify_step(f, t)
        assert not cert.valid and not ch.is_valid_step(f, t)
        assert cert.inconsistency == ""


@pytest.mark.parametrize("h", [1e3, 1e4, 1e5, 1e6])
@pytest.mark.parametrize("gap", [-3.4e-8, -1e-9])
def test_long_step_whose_end_overlaps_is_not_valid(h, gap):
    # Issue 12: the beta = 1 value was a float sum of Bernstein coefficients of ~h^4 magnitude.
    tri = np.array([[0, 0], [4, 0], [0, 4]], float)
    right = np.array([[0, 0], [4, 0], [4, 4]], float)
    r = 2 * (0.25 + 0.5)
    a_to, b_to = tri, right + [4 + r + gap, 0]
    frm = np.stack([a_to - [h, 0.3 * h], b_to + [h, -0.3 * h]])
    to = np.stack([a_to, b_to])
    case, ch = _one([tri, right], [], frm, to)
    assert exact_violation(case)[0]
    for f, t in ((frm, to), (to, frm)):
        assert not ch.certify_step(f, t).valid
        assert not ch.is_valid_step(f, t)


@pytest.mark.parametrize("h", [1e5, 1e6])
def test_long_step_deformation_violation_at_the_end_is_not_valid(h):
    # lambda1 ends at lambda_min (1 - 2e-5): a violation of 1e-5 at the end of a 1e5 m step.
    tri = np.array([[0, 0], [4, 0], [0, 4]], float)
    frm = np.stack([tri + [-h, h]])
    to = np.stack([tri * (0.5 * (1 - 2e-5)) + [h, 0]])
    case, ch = _one([tri], [], frm, to)
    assert exact_violation(case)[0]
    for f, t in ((frm, to), (to, frm)):
        assert not ch.certify_step(f, t).valid
        assert not ch.is_valid_step(f, t)


def test_reversed_step_gets_the_same_verdict_and_mirrored_betas():
    rng = np.random.default_rng(3)
    for gen in GENERATORS:
        for scale in SCALES:
            case = gen(rng, scale)
            ch = checker_for(case)
            fwd, back = ch.certify_step(case.frm, case.to), ch.certify_step(case.to, case.frm)
            assert fwd.valid == back.valid
            for c1, c2 in zip(fwd.conditions, back.conditions, strict=True):
                assert c1.satisfied == c2.satisfied
                assert c1.margin == c2.margin
                assert c1.beta_at_min == pytest.approx(1 - c2.beta_at_min, abs=1e-12)


def test_oracle_finds_the_planted_violations():
    # The oracle itself must see a mid-step crossing and a deformation dip (else the suite can't fail).
    rng = np.random.default_rng(0)
    from certifier_oracle import gen_mid_cross

    assert exact_violation(gen_mid_cross(rng, 10.0))[0]
    tri = np.array([[0, 0], [4, 0], [0, 4]], float)
    assert not exact_violation(Case("ok", [tri], [], np.stack([tri]), np.stack([tri + 1]), []))[0]


def test_scenario_beyond_the_certifier_domain_is_refused(tmp_path):
    from mccd.scenario import ScenarioError, load_scenario

    text = (Path(__file__).resolve().parents[2] / "scenarios" / "paper_case1.toml").read_text()
    limit = mccd.CERTIFIER_MAX_COORDINATE
    assert limit >= 1e6
    bad = tmp_path / "far.toml"
    bad.write_text(text.replace("xmax = ", f"xmax = {2 * limit:g} # ", 1))
    with pytest.raises(ScenarioError, match=r"airspace\.xmax"):
        load_scenario(bad)


def test_rigid_motions_at_lambda_min_one_are_decided_exactly():
    # Issue 12 accepted these by a relative tolerance (lambda1 >= lambda_min (1 - 1e-6)); issue 26
    # decides them exactly. With lambda_min = 1 the reference configuration (Q = I) and exact
    # translations are valid; a translation by a float offset rounds the edges, so it is valid exactly
    # when exact arithmetic says so, which both outcomes show.
    rng = np.random.default_rng(5)
    outcomes = set()
    for _ in range(120):
        theta, k = rng.uniform(0, 2 * np.pi), 10 ** rng.uniform(-1, 2)
        rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
        tri = k * np.array([[0.0, 0.0], [1.0, 0.0], [0.4, 0.9]]) @ rot.T + rng.uniform(-100, 100, 2)
        moved = tri + rng.uniform(-50, 50, 2)
        case = Case("rigid", [tri], [], np.stack([tri]), np.stack([moved]), [], 1.0)
        ch = checker_for(case)
        assert ch.is_valid_configuration(case.frm)
        valid = ch.is_valid_step(case.frm, case.to)
        assert valid == exact_deformation_holds(tri, tri, moved, 1.0)
        outcomes.add(valid)
        grid = np.round(tri * 8) / 8  # dyadic coordinates: the translation by 2.5 keeps every edge exactly
        if mccd.is_degenerate_triangle(grid):
            continue
        exact_case = Case("rigid", [grid], [], np.stack([grid]), np.stack([grid + [2.5, -7.25]]), [], 1.0)
        assert checker_for(exact_case).is_valid_step(exact_case.frm, exact_case.to)
    assert outcomes == {True, False}


# ---------------------------------------------------------------------------------------------
# Exact thresholds (issue 26): lambda1 >= lambda_min itself, decided exactly by the filtered
# predicate's exact stages (docs/safety.md#exact-decisions), whatever the rounding.

_START = np.array([[10.0, 10.0], [40.0, 30.0], [10.0, 50.0]])  # paper_case1, cluster 1


def _threshold_checker(lambda_min):
    cluster = mccd.ClusterSafety(_START, lambda_min, 0.2472, 0.5)
    return mccd.StepChecker(mccd.SafetyProblem(mccd.Airspace(-1e3, 1e3, -1e3, 1e3), [cluster], []))


def _grid_triangles_at_half():
    """Every triangle with leaders on paper_case1's 10 m grid whose lambda1 is 0.5 exactly, found in
    integer arithmetic: with M = D adj(D0) and d0 = det D0, sigma_min(Q) = 1/2 exactly iff
    d0^4 - 4 d0^2 |M|^2 + 16 det(M)^2 = 0 with 2 |M|^2 >= d0^2 (the smaller root), det M d0 > 0."""
    s = _START.astype(np.int64)
    d = np.array([[s[1, 0] - s[0, 0], s[2, 0] - s[0, 0]], [s[1, 1] - s[0, 1], s[2, 1] - s[0, 1]]])
    d0 = int(d[0, 0] * d[1, 1] - d[0, 1] * d[1, 0])
    adj = np.array([[d[1, 1], -d[0, 1]], [-d[1, 0], d[0, 0]]])
    points = np.array([(x, y) for x in range(0, 111, 10) for y in range(0, 111, 10)], dtype=np.int64)
    p = points[np.array(np.meshgrid(*[np.arange(len(points))] * 3, indexing="ij")).reshape(3, -1).T]
    m = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2) @ adj
    det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
    fro = (m**2).sum(axis=(1, 2))
    exact = (d0**4 - 4 * d0**2 * fro + 16 * det**2 == 0) & (2 * fro >= d0**2) & (det * d0 > 0)
    return p[exact].astype(float)


def test_configurations_exactly_at_the_bound_are_all_accepted():
    # Before issue 12: 95 of the trial's 158 such grid triangles accepted, by the luck of rounding.
    triangles = _grid_triangles_at_half()
    assert len(triangles) == 2696
    checker = _threshold_checker(0.5)
    assert all(checker.is_valid_configuration(t[None]) for t in triangles)


def test_steps_to_the_bound_are_accepted_exactly_when_they_hold_exactly():
    # The verdict on each step from the start to a triangle at the bound equals the exact truth over
    # the whole step (sympy, certifier_oracle.exact_deformation_holds), and both outcomes occur.
    triangles = _grid_triangles_at_half()[::18]
    checker = _threshold_checker(0.5)
    verdicts = [checker.is_valid_step(_START[None], t[None]) for t in triangles]
    assert 20 < sum(verdicts) < len(triangles) - 20
    for triangle, valid in zip(triangles, verdicts, strict=True):
        assert valid == exact_deformation_holds(_START, _START, triangle, 0.5), triangle


def test_the_exact_stages_decide_the_touches_and_are_counted():
    # Grid steps onto the bound are exact touches: the float stages cannot decide them, the exact
    # ones do (docs/safety.md#exact-decisions). The counts say which stage gave each verdict.
    triangles = _grid_triangles_at_half()[::18]
    checker = _threshold_checker(0.5)
    mccd.reset_decision_stage_counts()
    mccd.set_decision_stage_counting(True)
    try:
        for t in triangles:
            checker.is_valid_step(_START[None], t[None])
        far = _START * 1.5
        checker.is_valid_step(_START[None], far[None])  # clearly valid: the filter
    finally:
        mccd.set_decision_stage_counting(False)
    counts = mccd.decision_stage_counts()
    assert sum(counts.values()) == len(triangles) + 1
    assert counts["filter"] >= 1
    assert counts["exact_ends"] + counts["exact_roots"] > len(triangles) // 2
    mccd.reset_decision_stage_counts()
    assert sum(mccd.decision_stage_counts().values()) == 0


def test_rigid_motions_at_lambda_min_one_are_accepted_exactly_when_they_are_rigid():
    # Issue 26: exact. The reference configuration and translations by grid offsets keep every edge
    # exactly (valid); a float rotation rounds them, so it is valid exactly when its lambda1 >= 1.
    checker = _threshold_checker(1.0)
    rng = np.random.default_rng(0)
    centre = _START.mean(axis=0)
    outcomes = set()
    for _ in range(150):
        theta = rng.uniform(-np.pi, np.pi)
        rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
        rotated = (_START - centre) @ rotation.T + centre
        valid = checker.is_valid_configuration(rotated[None])
        assert valid == exact_deformation_holds(_START, rotated, rotated, 1.0)
        outcomes.add(valid)
        assert checker.is_valid_step(_START[None], (_START + 10 * rng.integers(-2, 3, 2))[None])
    assert outcomes == {True, False}
    assert checker.is_valid_configuration(_START[None])


@pytest.mark.parametrize("lambda_min", [5e-4, 1e-4])
def test_a_near_collapse_far_above_a_small_bound_is_decided(lambda_min):
    # Issue 12 (over-conservative): the triangle turns from +89.95 to -89.95 degrees, so mid-step Q is
    # cos(89.95 deg) I: lambda1 = 8.7e-4, 1.7x and 8.7x the bound. The quartic is then ~1e-13 of its
    # largest coefficient, below the old subdivision allowance (1e-12 of it): undecided before.
    ref = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    phi = np.radians(89.95)

    def turned(angle):
        return ref @ np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]).T

    cluster = mccd.ClusterSafety(ref, lambda_min, 0.01, 0.01)
    checker = mccd.StepChecker(mccd.SafetyProblem(mccd.Airspace(-100, 100, -100, 100), [cluster], []))
    a, b = turned(phi)[None], turned(-phi)[None]
    assert checker.is_valid_step(a, b) and checker.is_valid_step(b, a)
    deformation = next(c for c in checker.certify_step(a, b).conditions if c.kind == "deformation")
    assert deformation.satisfied and deformation.decided
    assert deformation.margin == pytest.approx(np.cos(phi) - lambda_min, rel=1e-3)
