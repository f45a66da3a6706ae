"""Bad input to the compiled core raises typed errors; it never crashes the interpreter."""

import numpy as np
import pytest

import mccd
from mccd import _core

TRI = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
BAD_ARRAYS = [
    np.zeros((0,)),
    np.zeros((0, 2)),
    np.zeros((2, 2)),
    np.zeros((3, 3)),
    np.zeros((1, 3, 2)),
    np.full((3, 2), np.nan),
    np.full((3, 2), np.inf),
    np.zeros((3, 2)),  # degenerate triangle
]


def test_error_hierarchy():
    assert issubclass(mccd.InvalidInputError, mccd.MccdError)
    assert issubclass(mccd.InvalidInputError, ValueError)
    assert issubclass(mccd.NumericalError, RuntimeError)
    assert issubclass(mccd.NotAvailableError, RuntimeError)
    assert issubclass(mccd.NotAvailableError, mccd.MccdError)


@pytest.mark.parametrize("bad", BAD_ARRAYS, ids=lambda a: f"{a.shape}")
def test_triangle_functions_reject_bad_arrays(bad):
    def checker_for(initial):
        cluster = mccd.ClusterSafety(initial, 0.5, 0.1, 0.5)
        return mccd.StepChecker(mccd.SafetyProblem(mccd.Airspace(-9, 9, -9, 9), [cluster]))

    for call in (
        lambda: mccd.affine_map(bad, TRI),
        lambda: mccd.barycentric(bad, np.zeros(2)),
        lambda: checker_for(bad),
    ):
        with pytest.raises(mccd.MccdError):
            call()


@pytest.mark.parametrize("bad", BAD_ARRAYS, ids=lambda a: f"{a.shape}")
def test_step_checker_rejects_bad_configurations(bad):
    checker = mccd.StepChecker(
        mccd.SafetyProblem(mccd.Airspace(-9, 9, -9, 9), [mccd.ClusterSafety(TRI, 0.5, 0.1, 0.5)])
    )
    good = TRI[None]
    if bad.shape == (1, 3, 2):
        bad = np.full((1, 3, 2), np.nan)
    for call in (
        lambda: checker.is_valid_step(bad, good),
        lambda: checker.certify_step(good, bad),
        lambda: checker.certify_configuration(bad),
        lambda: checker.is_valid_configuration(bad),
    ):
        with pytest.raises(mccd.InvalidInputError):
            call()


def test_other_functions_reject_bad_input():
    with pytest.raises(mccd.InvalidInputError):
        mccd.singular_values(np.zeros(3))
    with pytest.raises(mccd.InvalidInputError):
        mccd.polar_decomposition(np.full((2, 2), np.nan))
    with pytest.raises(mccd.InvalidInputError):
        mccd.ConvexPolygon(np.zeros((0, 2)))
    with pytest.raises(mccd.InvalidInputError):
        _core.convex_polygon_distance(np.zeros((0, 2)), TRI)
    with pytest.raises(mccd.InvalidInputError):
        mccd.communication_weights(np.zeros((2, 2)), np.zeros((0, 3), int))
    with pytest.raises(mccd.InvalidInputError, match="shape"):
        mccd.communication_weights(np.vstack([TRI, [[0.5, 0.5]]]), np.zeros((2, 3), int))
    with pytest.raises(mccd.InvalidInputError):
        mccd.compute_margins(np.full((4, 2), np.nan), 0.5, lambda_min=0.5)
    with pytest.raises(mccd.InvalidInputError, match="eps"):
        mccd.compute_margins(np.vstack([TRI * 10, [[5, 5]]]), -1.0, lambda_min=0.5)
    with pytest.raises(mccd.InvalidInputError):
        mccd.Airspace(0, -1, 0, 1)
    with pytest.raises(mccd.InvalidInputError):
        mccd.Airspace(0, np.nan, 0, 1)
    with pytest.raises(mccd.InvalidInputError, match="at least one cluster"):
        mccd.SafetyProblem(mccd.Airspace(0, 1, 0, 1), [])
    with pytest.raises(mccd.InvalidInputError, match="wrong type"):  # pybind's TypeError before (issue 12)
        mccd.singular_values("not a matrix")
