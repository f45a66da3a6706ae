"""Deformation numerics against independent oracles: numpy SVD, scipy's polar decomposition."""

import hypothesis.extra.numpy as hnp
import hypothesis.strategies as st
import numpy as np
import pytest
import scipy.linalg
import shapely
from hypothesis import given

import mccd


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20261213)


def test_singular_values_match_numpy_svd(rng):
    for _ in range(2000):
        Q = rng.uniform(-5, 5, size=(2, 2))
        lam1, lam2 = mccd.singular_values(Q)
        s = np.linalg.svd(Q, compute_uv=False)
        assert lam1 <= lam2
        np.testing.assert_allclose([lam1, lam2], s[::-1], rtol=1e-10, atol=1e-12)


def test_polar_decomposition_matches_scipy(rng):
    checked = 0
    for _ in range(2000):
        Q = rng.uniform(-5, 5, size=(2, 2))
        if np.linalg.det(Q) <= 1e-6:
            continue
        R, U = mccd.polar_decomposition(Q)
        R_ref, U_ref = scipy.linalg.polar(Q, side="right")
        np.testing.assert_allclose(R, R_ref, atol=1e-9)
        np.testing.assert_allclose(U, U_ref, atol=1e-9)
        np.testing.assert_allclose(np.linalg.eigvalsh(U), mccd.singular_values(Q), rtol=1e-9)
        checked += 1
    assert checked > 500


def test_polar_decomposition_rejects_a_fold():
    with pytest.raises(mccd.InvalidInputError, match="folds the cluster"):
        mccd.polar_decomposition(np.array([[1.0, 0.0], [0.0, -1.0]]))


def test_affine_map_equals_the_paper_six_by_six_system(rng):
    """Q = D D0^-1 and d solve the same linear system as P12 (solved here by numpy)."""
    for _ in range(200):
        t0 = rng.uniform(-20, 20, size=(3, 2))
        t1 = rng.uniform(-20, 20, size=(3, 2))
        e1, e2 = t0[1] - t0[0], t0[2] - t0[0]
        if abs(e1[0] * e2[1] - e1[1] * e2[0]) < 1:
            continue
        Q, d = mccd.affine_map(t0, t1)
        # Unknowns (Q11, Q12, Q21, Q22, d1, d2): Q r0_l + d = r_l for the three leaders.
        A = np.zeros((6, 6))
        b = t1.reshape(-1)
        for l in range(3):
            A[2 * l, [0, 1, 4]] = [t0[l, 0], t0[l, 1], 1]
            A[2 * l + 1, [2, 3, 5]] = [t0[l, 0], t0[l, 1], 1]
        x = np.linalg.solve(A, b)
        np.testing.assert_allclose(Q.reshape(-1), x[:4], atol=1e-9)
        np.testing.assert_allclose(d, x[4:], atol=1e-8)


def test_barycentric_reconstructs_the_point(rng):
    tri = np.array([[0.0, 0.0], [7.0, 1.0], [2.0, 6.0]])
    for _ in range(100):
        p = rng.uniform(-3, 8, size=2)
        a = mccd.barycentric(tri, p)
        assert a.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(a @ tri, p, atol=1e-12)


def test_weights_wl_matches_alpha_and_is_minus_a_inverse_b():
    positions = np.array([[0, 0], [12, 0], [0, 12], [4, 4], [2, 6], [6, 2]], dtype=float)
    nb = np.array([[0, 1, 2], [0, 2, 3], [0, 1, 3]])
    cw = mccd.communication_weights(positions, nb, "c1")
    np.testing.assert_allclose(cw.W_L, -np.linalg.solve(cw.A, cw.B), atol=1e-12)
    np.testing.assert_allclose(cw.W_L, cw.alpha, atol=1e-12)
    np.testing.assert_allclose(cw.W, np.hstack([cw.B, cw.A]))
    assert cw.hurwitz and np.all(np.linalg.eigvals(cw.A).real < 0)
    np.testing.assert_allclose(np.sort_complex(cw.eigenvalues_A), np.sort_complex(np.linalg.eigvals(cw.A)), atol=1e-12)


@pytest.mark.parametrize(
    "nb, phrase",
    [
        ([[0, 1, 2], [0, 2, 9], [0, 1, 3]], "out of range"),
        ([[0, 1, 2], [0, 2, 4], [0, 1, 3]], "itself"),
        ([[0, 1, 2], [1, 2, 3], [0, 1, 3]], "does not strictly contain"),
        ([[0, 1, 2], [0, 0, 3], [0, 1, 3]], "twice"),
    ],
)
def test_weights_reject_bad_in_neighbours(nb, phrase):
    positions = np.array([[0, 0], [12, 0], [0, 12], [4, 4], [2, 6], [6, 2]], dtype=float)
    with pytest.raises(mccd.InvalidInputError, match=phrase) as info:
        mccd.communication_weights(positions, np.array(nb), "cluster 2")
    assert isinstance(info.value, ValueError)
    assert "cluster 2: follower" in str(info.value)


def test_not_hurwitz_is_reported():
    positions = np.array([[0, 0], [12, 0], [0, 12], [3, 3], [4, 3], [3, 4], [3.3, 3.3]])
    nb = np.array([[4, 5, 6], [3, 5, 6], [3, 4, 6], [3, 4, 5]])
    with pytest.raises(mccd.InvalidInputError, match="not Hurwitz"):
        mccd.communication_weights(positions, nb, "c")


def test_paper_deltas_from_theorem_1():
    eps = 0.5
    dmax1 = (2.989 - 2 * eps) / 2
    dmax2 = min((2.4789 - 2 * eps) / 2, 2.0206 - eps)
    assert mccd.delta_from_lambda_min(0.5, dmax1, eps) == pytest.approx(0.2472, abs=1e-4)
    assert mccd.delta_from_lambda_min(0.5, dmax2, eps) == pytest.approx(0.1198, abs=1e-4)
    assert mccd.lambda_min_from_delta(0.2472, dmax1, eps) == pytest.approx(0.5, abs=1e-4)


def test_margins_against_brute_force(rng):
    import shapely

    leaders = np.array([[0.0, 0.0], [20.0, 0.0], [5.0, 18.0]])
    followers = np.array([[6.0, 4.0], [9.0, 7.0], [12.0, 3.0], [7.0, 10.0]])
    P = np.vstack([leaders, followers])
    m = mccd.compute_margins(P, 0.5, lambda_min=0.6)
    diffs = np.linalg.norm(P[:, None] - P[None], axis=-1) + np.eye(len(P)) * 1e9
    assert m.d_s == pytest.approx(diffs.min())
    ring = shapely.LinearRing(leaders)
    assert m.d_b == pytest.approx(min(ring.distance(shapely.Point(p)) for p in followers))
    assert m.delta_max == pytest.approx(min((m.d_s - 1) / 2, m.d_b - 0.5))
    assert m.delta == pytest.approx(0.6 * (m.delta_max + 0.5) - 0.5)
    with pytest.raises(mccd.InvalidInputError, match="inconsistent with Theorem 1"):
        mccd.compute_margins(P, 0.5, lambda_min=0.6, delta=m.delta + 0.01)


def _degenerate_oracle(tri: np.ndarray) -> bool:
    """The rule in words: |twice the area| <= tolerance * (longest edge)^2 (shapely for the area)."""
    area = shapely.Polygon(tri).area
    longest = max(np.sum((tri[[1, 2, 2]] - tri[[0, 0, 1]]) ** 2, axis=1))
    return not 2 * area > mccd.DEGENERATE_TRIANGLE_TOLERANCE * longest


@given(
    hnp.arrays(np.float64, (3, 2), elements=st.floats(-1e3, 1e3, allow_nan=False)),
    st.floats(1e-6, 1e6),
)
def test_degenerate_triangle_rule_is_scale_free_and_matches_the_oracle(tri, scale):
    verdict = mccd.is_degenerate_triangle(tri)
    longest = max(np.sum((tri[[1, 2, 2]] - tri[[0, 0, 1]]) ** 2, axis=1))
    ratio = 2 * shapely.Polygon(tri).area / longest if longest > 0 else 0.0
    if abs(ratio - mccd.DEGENERATE_TRIANGLE_TOLERANCE) > 1e-12:  # away from the boundary, round-off cannot flip it
        assert verdict == _degenerate_oracle(tri)
        assert mccd.is_degenerate_triangle(tri * scale) == verdict
    assert mccd.degenerate_triangles(tri[None]).tolist() == [verdict]


def test_degenerate_triangle_needles_and_non_finite():
    needle = np.array([[0.0, 0.0], [1000.0, 0.0], [500.0, 1e-7]])  # ratio 1e-10
    fat = np.array([[0.0, 0.0], [1000.0, 0.0], [500.0, 1e-5]])  # ratio 1e-8
    assert mccd.is_degenerate_triangle(needle) and not mccd.is_degenerate_triangle(fat)
    assert mccd.is_degenerate_triangle(np.zeros((3, 2)))
    np.testing.assert_array_equal(mccd.degenerate_triangles(np.stack([needle, fat])), [True, False])
    # non-finite vertices are bad input for both, never a verdict (the boundary rejects them)
    with pytest.raises(mccd.InvalidInputError, match="not finite"):
        mccd.is_degenerate_triangle(np.array([[0.0, 0.0], [1.0, 0.0], [np.nan, 1.0]]))
    with pytest.raises(mccd.InvalidInputError):
        mccd.degenerate_triangles(np.full((1, 3, 2), np.inf))


def test_every_rule_rejects_the_same_needle():
    """The layout, the cluster weights, affine_map and the safety problem share one degeneracy rule."""
    needle = np.array([[0.0, 0.0], [1000.0, 0.0], [500.0, 1e-7]])
    ok = np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 8.0]])
    for call in (
        lambda: mccd.affine_map(needle, ok),
        lambda: mccd.barycentric(needle, np.zeros(2)),
        lambda: mccd.communication_weights(needle, np.zeros((0, 3), dtype=np.int64), "c"),
        lambda: mccd.generate_followers(needle, 1, eps=0.1),
    ):
        with pytest.raises(mccd.InvalidInputError) as info:
            call()
        assert info.value.code == mccd.ErrorCode.DEGENERATE_TRIANGLE
