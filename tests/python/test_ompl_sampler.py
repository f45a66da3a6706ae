"""The OMPL runs' deformation-aware state sampler (OmplSettings.sampler, docs/planning.md#ompl-planners).

Oracles: numpy's SVD for the deformation bound of every drawn triangle; the certifier for the
fraction of valid states; the plans themselves, re-certified.
"""

from __future__ import annotations

import numpy as np
import pytest

import mccd
from mccd import _core
from scenario_helpers import SCENARIOS

pytestmark = pytest.mark.skipif(not mccd.HAVE_OMPL, reason="this build has no OMPL")


@pytest.fixture(scope="module")
def four() -> mccd.Scenario:
    return mccd.load_scenario(SCENARIOS / "four_clusters_square_swap.toml")


def _jacobians(scenario: mccd.Scenario, states: np.ndarray) -> np.ndarray:
    """(N, m, 2, 2) Q = D D0^-1 of every drawn triangle."""
    d0_inv = np.linalg.inv(np.stack([(c.start[1:] - c.start[0]).T for c in scenario.clusters]))
    d = np.swapaxes(states[:, :, 1:] - states[:, :, :1], -1, -2)
    return d @ d0_inv


def test_deformation_samples_meet_the_bound_and_stay_in_the_airspace(four: mccd.Scenario) -> None:
    checker = four.step_checker()
    states = _core.sample_ompl_states(checker, four.start, four.goal, "deformation", 2000, 7)
    assert states.shape == (2000, four.num_clusters, 3, 2)
    q = _jacobians(four, states)
    sigma = np.linalg.svd(q, compute_uv=False)  # (N, m, 2), descending
    lam = np.array([c.lambda_min for c in four.clusters])
    deformed = np.all(sigma[..., -1] >= lam * (1 - 1e-12), axis=1) & np.all(np.linalg.det(q) > 0, axis=1)
    # One sample in ten is uniform (kUniformShare); the rest meet the bound in every cluster.
    assert 0.85 <= deformed.mean() <= 0.95
    a = four.airspace
    assert np.all((states[..., 0] >= a.xmin) & (states[..., 0] <= a.xmax))
    assert np.all((states[..., 1] >= a.ymin) & (states[..., 1] <= a.ymax))
    # Not a constant: centroids and rotations spread over the airspace.
    assert np.ptp(states[..., 0].mean(-1), axis=0).min() > 0.5 * (a.xmax - a.xmin)


def test_uniform_samples_are_what_they_were(four: mccd.Scenario) -> None:
    """The old sampler stays available: uniform coordinates, most of them breaking the bound."""
    checker = four.step_checker()
    states = _core.sample_ompl_states(checker, four.start, four.goal, "uniform", 2000, 7)
    sigma = np.linalg.svd(_jacobians(four, states), compute_uv=False)[..., -1]
    lam = np.array([c.lambda_min for c in four.clusters])
    assert np.mean(np.all(sigma >= lam, axis=1)) < 0.2


def test_the_deformation_sampler_draws_many_more_valid_states(four: mccd.Scenario) -> None:
    checker = four.step_checker()
    valid = {}
    for sampler in ("uniform", "deformation"):
        states = _core.sample_ompl_states(checker, four.start, four.goal, sampler, 3000, 3)
        valid[sampler] = sum(checker.is_valid_configuration(s) for s in states)
    assert valid["deformation"] >= 20 * max(valid["uniform"], 1), valid


def test_samples_repeat_from_their_seed(four: mccd.Scenario) -> None:
    checker = four.step_checker()
    a = _core.sample_ompl_states(checker, four.start, four.goal, "deformation", 50, 11)
    b = _core.sample_ompl_states(checker, four.start, four.goal, "deformation", 50, 11)
    c = _core.sample_ompl_states(checker, four.start, four.goal, "deformation", 50, 12)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    with pytest.raises(mccd.InvalidInputError, match="count"):
        _core.sample_ompl_states(checker, four.start, four.goal, "deformation", -1, 1)
    with pytest.raises(mccd.InvalidInputError):
        _core.sample_ompl_states(checker, four.start, four.goal, "gaussian", 5, 1)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_rrt_connect_with_the_new_sampler_solves_four_clusters(four: mccd.Scenario, seed: int) -> None:
    """With uniform samples RRT-Connect solved 0 of 10 seeds in 60 s (planner report 2026-12-13)."""
    result = mccd.plan(four, planner="ompl-rrtconnect", sampler="deformation", seed=seed, time_limit=20)
    assert result.solved, result.status
    plan = mccd.plan_result_to_plan(four, result, planner="ompl-rrtconnect")
    assert mccd.verify_plan(four, plan).valid
    assert plan.lower_bound is not None and plan.lower_bound <= plan.cost


def test_the_sampler_is_a_setting_of_the_run() -> None:
    assert _core.OmplSettings().sampler == "deformation"
    assert _core.OmplSettings(sampler="uniform").sampler == "uniform"
    assert list(_core.OmplSampler) == ["uniform", "deformation"]
