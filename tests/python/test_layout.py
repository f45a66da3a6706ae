"""Follower layout generator: determinism, valid weights, Hurwitz A, the paper's margins."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import mccd
from scenario_helpers import SCENARIOS

PAPER_1 = ((10.0, 10.0), (40.0, 30.0), (10.0, 50.0))
PAPER_2 = ((100.0, 10.0), (100.0, 40.0), (70.0, 30.0))
EPS = 0.5


@cache
def _generated(leaders: tuple, count: int = 15, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    return mccd.generate_followers(np.array(leaders), count, EPS, seed)


def _check_layout(leaders: np.ndarray, positions: np.ndarray, in_neighbours: np.ndarray) -> None:
    count = positions.shape[0]
    assert positions.shape == (count, 2) and in_neighbours.shape == (count, 3)
    assert in_neighbours.dtype.kind == "i"
    # 1-based; each follower only uses leaders and followers before it (a DAG from the leaders).
    own = np.arange(4, count + 4)[:, None]
    assert np.all(in_neighbours >= 1) and np.all(in_neighbours < own)
    assert all(len(set(row)) == 3 for row in in_neighbours.tolist())
    for p in positions:
        assert np.all(mccd.barycentric(leaders, p) > 0)  # strictly inside the leading triangle
    weights = mccd.communication_weights(np.vstack([leaders, positions]), in_neighbours - 1, "generated")
    assert np.all(weights.weights > 0)
    np.testing.assert_allclose(weights.weights.sum(axis=1), 1.0, atol=1e-12)
    assert weights.hurwitz and weights.max_real_eigenvalue < 0


@pytest.mark.parametrize(("leaders", "target"), [(PAPER_1, 0.9944), (PAPER_2, 0.7395)], ids=["cluster1", "cluster2"])
def test_paper_triangles_reach_the_spec_margins(leaders, target):
    positions, in_neighbours = _generated(leaders)
    leaders_array = np.array(leaders)
    _check_layout(leaders_array, positions, in_neighbours)
    delta_max = mccd.layout_margin(leaders_array, positions, EPS)
    assert delta_max >= target  # docs/deformation.md#paper-case-studies
    assert delta_max >= 2.0 * target  # and by a wide margin ("several metres"): regression guard
    margins = mccd.compute_margins(np.vstack([leaders_array, positions]), EPS, 0.5, None, "c")
    assert margins.delta_max == pytest.approx(delta_max)


def test_generator_is_deterministic():
    a = _generated(PAPER_1, 15, 3)
    b = mccd.generate_followers(np.array(PAPER_1), 15, EPS, 3)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])


def test_positions_are_rounded_to_the_requested_decimals():
    positions, _ = _generated(PAPER_2)
    np.testing.assert_array_equal(positions, np.round(positions, 4))


@pytest.mark.parametrize("case", ["paper_case1", "paper_case2"])
def test_paper_files_hold_the_generated_layout(case):
    """The stored followers are what ``mccd generate-followers --count 15`` makes from the file's seed,
    up to the numpy build: the relaxation's last digits move between builds (about 1e-4 m), which
    can swap two mirror-image followers of paper case 1's symmetric triangle in the layering order.
    So the positions are compared as sets (within 5 mm: the packing's radius is metres), the margins
    must agree, and the stored graph must be a valid layout."""
    scenario = mccd.load_scenario(SCENARIOS / f"{case}.toml")
    for cluster, leaders in zip(scenario.clusters, (PAPER_1, PAPER_2), strict=True):
        positions, _ = _generated(leaders, 15, scenario.seed)
        stored = cluster.positions[3:]
        distance = np.linalg.norm(stored[:, None] - positions[None], axis=-1)
        match = distance.argmin(axis=1)
        assert sorted(match.tolist()) == list(range(15))  # a one-to-one matching
        assert distance[np.arange(15), match].max() <= 5e-3
        generated_margin = mccd.layout_margin(np.array(leaders), positions, EPS)
        assert mccd.layout_margin(np.array(leaders), stored, EPS) == pytest.approx(generated_margin, abs=5e-3)
        _check_layout(np.array(leaders), stored, cluster.in_neighbours + 1)


@pytest.mark.parametrize("count", [1, 2, 7, 40])
def test_other_counts_and_a_clockwise_triangle(count):
    leaders = np.array(PAPER_2[::-1])  # clockwise
    positions, in_neighbours = mccd.generate_followers(leaders, count, EPS, seed=1, iterations=300, starts=3)
    _check_layout(leaders, positions, in_neighbours)
    assert mccd.layout_margin(leaders, positions, EPS) > 0


def test_zero_followers():
    positions, in_neighbours = mccd.generate_followers(np.array(PAPER_1), 0, EPS)
    assert positions.shape == (0, 2) and in_neighbours.shape == (0, 3)


@pytest.mark.parametrize(
    "kwargs,phrase",
    [
        (dict(leaders=[[0, 0], [1, 0], [2, 0]], count=3, eps=0.5), "degenerate"),
        (dict(leaders=[[0, 0], [1, 0]], count=3, eps=0.5), "(3, 2)"),
        (dict(leaders=PAPER_1, count=-1, eps=0.5), "non-negative integer"),
        (dict(leaders=PAPER_1, count=2.0, eps=0.5), "non-negative integer"),
        (dict(leaders=PAPER_1, count=3, eps=0.0), "eps must be positive"),
        (dict(leaders=[[0, 0], [3, 0], [0, 3]], count=30, eps=0.5), "cannot hold 30 followers"),
    ],
)
def test_bad_arguments(kwargs, phrase):
    kwargs["leaders"] = np.array(kwargs["leaders"], dtype=float)
    with pytest.raises(mccd.InvalidInputError, match=phrase.replace("(", r"\(").replace(")", r"\)")):
        mccd.generate_followers(**kwargs, iterations=50, starts=2)
