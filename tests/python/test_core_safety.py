"""The certified step checker against a dense-sampling oracle, negative controls and invariances."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import mccd
from safety_oracle import make_checker, orientation, sampled_slacks

UNIT = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
WALL = [[4.9, -20], [5.1, -20], [5.1, 20], [4.9, 20]]

# Centimetre coordinates: no subnormal or near-coincident vertices from the generator.
coord = st.integers(-1200, 1200).map(lambda v: v / 100)
point = st.tuples(coord, coord)


@st.composite
def triangles(draw, centre=(0.0, 0.0), spread=4.0):
    c = st.integers(int(-100 * spread), int(100 * spread)).map(lambda v: v / 100)
    pts = draw(st.lists(st.tuples(c, c), min_size=3, max_size=3))
    t = np.array(pts) + np.array(centre)
    if abs(orientation(t)) < 1.0:
        t = np.array([[0, 0], [3, 0], [0, 3]], float) + np.array(centre)
    return t


@st.composite
def convex_polygons(draw):
    pts = np.array(draw(st.lists(point, min_size=3, max_size=8)))
    hull = shapely.MultiPoint(pts).convex_hull
    if hull.geom_type != "Polygon" or hull.area < 1.0:
        return np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    coords = np.array(hull.simplify(1e-2).exterior.coords)[:-1]
    try:
        mccd.ConvexPolygon(coords)
    except mccd.InvalidInputError:  # nearly collinear after rounding: use a plain square
        return np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    return coords


def test_convex_polygon_distance_matches_shapely():
    rng = np.random.default_rng(1)
    for _ in range(500):
        a = shapely.MultiPoint(rng.uniform(-5, 5, (6, 2))).convex_hull
        b = shapely.MultiPoint(rng.uniform(-5, 5, (6, 2)) + rng.uniform(-8, 8, 2)).convex_hull
        va, vb = np.array(a.exterior.coords)[:-1], np.array(b.exterior.coords)[:-1]
        assert mccd._core.convex_polygon_distance(va, vb) == pytest.approx(a.distance(b), abs=1e-9)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    a0=triangles((-10, 0)),
    b0=triangles((10, 0)),
    nfz=convex_polygons(),
    da=st.lists(point, min_size=3, max_size=3),
    db=st.lists(point, min_size=3, max_size=3),
)
def test_certified_valid_step_has_no_violation_at_10001_samples(a0, b0, nfz, da, db):
    initial = [a0, b0]
    nfz = nfz + np.array([0.0, 9.0])  # near the clusters' paths, not on top of them
    frm = np.stack(initial)
    to = frm + np.stack([np.array(da) * 0.3, np.array(db) * 0.3])
    checker = make_checker(initial, [nfz], lambda_min=0.25, delta=0.2, eps=0.3)
    if checker.is_valid_step(frm, to):
        event("certified valid")
        slack = sampled_slacks(initial, [nfz], frm, to, 0.25, 0.2, 0.3)
        assert min(slack.values()) >= -1e-9, slack
    else:
        cert = checker.certify_step(frm, to)
        v = cert.first_violation
        assert v is not None and not cert.valid
        event(f"rejected: {v.kind}")
        assert 0.0 <= v.violation_beta <= 1.0
        assert v.margin < 1e-9 or not v.decided


def test_random_steps_both_verdicts_and_margins_bracket_the_sampled_minimum():
    rng = np.random.default_rng(7)
    nfz = np.array([[-2, -3], [3, -4], [4, 1], [-1, 2]], float)
    valid = invalid = 0
    for _ in range(120):
        a0 = rng.uniform(-12, -5, (3, 2))
        b0 = rng.uniform(5, 12, (3, 2))
        if abs(orientation(a0)) < 2 or abs(orientation(b0)) < 2:
            continue
        initial = [a0, b0]
        frm = np.stack(initial)
        to = frm + rng.uniform(-4, 4, frm.shape)
        checker = make_checker(initial, [nfz], lambda_min=0.3, delta=0.2, eps=0.4)
        cert = checker.certify_step(frm, to)
        assert cert.valid == checker.is_valid_step(frm, to)
        valid += cert.valid
        invalid += not cert.valid
        slack = sampled_slacks(initial, [nfz], frm, to, 0.3, 0.2, 0.4, n=2001)
        for c in cert.conditions:
            if c.kind == "airspace":
                continue
            kind_min = min(x.margin for x in cert.conditions if x.kind == c.kind)
            if c.margin == kind_min:
                # certified lower bound <= true minimum <= any sample; the found minimum is close.
                assert c.margin_lower <= slack[c.kind] + 1e-9
                assert c.margin == pytest.approx(slack[c.kind], abs=2e-3)
    assert valid > 15 and invalid > 15


def test_negative_control_pair_touching_only_mid_step():
    a0, a1 = UNIT, UNIT + [10, 0]
    b0, b1 = UNIT + [10, 2.5], UNIT + [0, 2.5]
    frm, to = np.stack([a0, b0]), np.stack([a1, b1])
    certified = make_checker([a0, b0])
    paper = make_checker([a0, b0], mode="paper")
    assert paper.is_valid_step(frm, to)
    cert = certified.certify_step(frm, to)
    assert not cert.valid
    v = cert.first_violation
    assert v.kind == "cluster_pair" and (v.cluster, v.other) == (0, 1)
    assert 0.2 < v.violation_beta < 0.6
    assert v.margin == pytest.approx(0.5 - 1.5, abs=1e-6)
    # Coarse sampling at 0, 1/4, ..., 1 misses it: the contact window is narrow.
    assert all(certified.is_valid_configuration((1 - b) * frm + b * to) for b in (0, 0.25, 0.75, 1))


def test_negative_control_edge_sweeps_through_wall():
    frm, to = UNIT[None], (UNIT + [8, 0])[None]
    certified = make_checker([UNIT], [WALL])
    paper = make_checker([UNIT], [WALL], mode="paper")
    assert paper.is_valid_step(frm, to)
    cert = certified.certify_step(frm, to)
    assert not cert.valid
    assert cert.first_violation.kind == "nfz"
    assert cert.first_violation.violation_beta == pytest.approx((4.9 - 0.75 - 2) / 8, abs=1e-6)
    assert cert.first_violation.margin == pytest.approx(-0.75, abs=1e-6)


def test_negative_control_deformation_dip_between_waypoints():
    rotated = np.array([[0.0, 0.0], [0.0, 2.0], [-2.0, 0.0]])
    frm, to = UNIT[None], rotated[None]
    certified = make_checker([UNIT], lambda_min=0.8, delta=0.1)
    paper = make_checker([UNIT], lambda_min=0.8, delta=0.1, mode="paper")
    assert paper.is_valid_step(frm, to)
    cert = certified.certify_step(frm, to)
    assert not cert.valid and cert.first_violation.kind == "deformation"
    dip = next(c for c in cert.conditions if c.kind == "deformation")
    assert dip.margin == pytest.approx(np.sqrt(0.5) - 0.8, abs=1e-6)
    assert dip.beta_at_min == pytest.approx(0.5, abs=1e-3)


def test_counterexample_nfz_swallows_a_leader_paper_mode_says_safe():
    big = np.array([[-3.0, 0.0], [3.0, 0.0], [0.0, 3.0]])
    blob = [[2.8, -0.5], [3.5, -0.5], [3.5, 0.5], [2.8, 0.5]]
    cfg = big[None]
    assert make_checker([big], [blob], mode="paper").is_valid_configuration(cfg)
    cert = make_checker([big], [blob]).certify_configuration(cfg)
    assert not cert.valid and cert.first_violation.kind == "nfz"


@settings(max_examples=60, deadline=None)
@given(
    a0=triangles((-8, 0)),
    b0=triangles((8, 0)),
    nfz=convex_polygons(),
    angle=st.floats(0, 2 * np.pi),
    shift=point,
    da=st.lists(point, min_size=3, max_size=3),
)
def test_rigid_motion_leaves_margins_unchanged(a0, b0, nfz, angle, shift, da):
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])

    def move(x):
        return np.asarray(x) @ R.T + np.array(shift)

    frm = np.stack([a0, b0])
    to = frm + np.stack([np.array(da) * 0.5, np.zeros((3, 2))])
    base = make_checker([a0, b0], [nfz]).certify_step(frm, to)
    moved = make_checker([move(a0), move(b0)], [move(nfz)]).certify_step(move(frm), move(to))
    for x, y in zip(base.conditions, moved.conditions, strict=True):
        assert x.kind == y.kind
        if x.kind == "airspace":
            continue
        assert x.margin == pytest.approx(y.margin, abs=1e-5)
        if x.decided and y.decided and abs(x.margin) > 1e-6:
            assert x.satisfied == y.satisfied


@settings(max_examples=60, deadline=None)
@given(
    a0=triangles((-5, 0)),
    b0=triangles((5, 0)),
    da=st.lists(point, min_size=3, max_size=3),
    db=st.lists(point, min_size=3, max_size=3),
)
def test_pair_check_is_symmetric(a0, b0, da, db):
    frm = np.stack([a0, b0])
    to = frm + np.stack([np.array(da), np.array(db)]) * 0.6
    ab = make_checker([a0, b0]).certify_step(frm, to)
    ba = make_checker([b0, a0]).certify_step(frm[::-1].copy(), to[::-1].copy())
    pab = next(c for c in ab.conditions if c.kind == "cluster_pair")
    pba = next(c for c in ba.conditions if c.kind == "cluster_pair")
    assert pab.satisfied == pba.satisfied
    assert pab.margin == pytest.approx(pba.margin, abs=1e-6)


def test_bad_shapes_and_values_raise_value_errors():
    checker = make_checker([UNIT])
    with pytest.raises(mccd.InvalidInputError, match=r"shape \(1, 3, 2\)"):
        checker.is_valid_step(UNIT, UNIT)
    with pytest.raises(ValueError, match="not finite"):
        checker.is_valid_step(np.full((1, 3, 2), np.nan), UNIT[None])
    with pytest.raises(mccd.InvalidInputError, match="certified' or 'paper"):
        make_checker([UNIT], mode="sampled")
    with pytest.raises(mccd.InvalidInputError, match="not convex"):
        mccd.ConvexPolygon(np.array([[0, 0], [2, 0], [1, 0.2], [1, 2]], float))
    with pytest.raises(mccd.InvalidInputError, match="self-intersecting"):
        mccd.ConvexPolygon(np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float))
