"""Seeded follower layouts with large Theorem 1 margins (``docs/deformation.md#theorem-1-margins``).

`generate_followers` places ``count`` followers inside a leading triangle so that
``delta_max = min((d_s - 2 eps)/2, d_b - eps) = min(d_s/2, d_b) - eps`` is as large as it can
make it, then picks each follower's three in-neighbours so that its weights are positive and
``A`` is Hurwitz:

1. *Placement* maximises ``t = min(d_s/2, d_b)`` (a circle packing in the triangle) by
   soft-min gradient ascent from several starts at once: the barycentric triangular lattice
   and seeded farthest-point samples. The best start wins.
2. *Layering*: followers are ordered from the triangle's boundary inwards; each one takes its
   in-neighbours among the leaders and the followers *before* it, so the follower graph is a
   DAG reached from the leaders, ``A = -I + (strictly lower triangular)`` and every eigenvalue
   of ``A`` is -1 (Hurwitz). The leading triangle always contains the follower, so a triple
   always exists; among the nearby triples with a minimum weight of at least
   ``min_weight`` the most local one is chosen.
"""

from __future__ import annotations

import math
import sys
from itertools import combinations

import numpy as np

from mccd import _core
from mccd._core import ErrorCode

__all__ = ["generate_followers", "layout_margin", "max_followers_bound"]

_SEARCH_NEIGHBOURS = 10  # nearest available UAVs considered for a follower's triple


def _points(value: object, field: str) -> np.ndarray:
    """``value`` as a float (N, 2) array; InvalidInputError (naming ``field``) when it is none."""
    try:
        points = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise _core.InvalidInputError(
            f"{field} must be an (N, 2) array of numbers: {exc}", ErrorCode.INVALID_ARGUMENT, field=field
        ) from None
    if points.ndim == 1 and points.size % 2 == 0:  # a flat list of coordinates
        points = points.reshape(-1, 2)
    if points.ndim != 2 or points.shape[1] != 2:
        raise _core.InvalidInputError(
            f"{field} must have shape (N, 2), got {points.shape}", ErrorCode.BAD_SHAPE, field=field
        )
    return points


def layout_margin(leaders: np.ndarray, followers: np.ndarray, eps: float) -> float:
    """``delta_max`` of the layout (m), computed by ``mccd._core`` (P35)."""
    positions = np.vstack([_points(leaders, "leaders"), _points(followers, "followers")])
    d_s = _core.min_pairwise_distance(positions)
    d_b = _core.min_follower_edge_distance(positions) if positions.shape[0] > 3 else np.inf
    return float(min((d_s - 2.0 * eps) / 2.0, d_b - eps))


def max_followers_bound(leaders: np.ndarray, eps: float, min_delta_max: float = 0.0) -> int:
    """An upper bound on the followers any layout of the triangle ``leaders`` can hold with
    ``delta_max > min_delta_max`` (>= 0): with r = eps + min_delta_max such a layout has every
    follower farther than r from the edges and than 2 r from every other UAV, so the followers'
    open disks of radius r are disjoint and inside the triangle, and their total area pi r^2 per
    follower is less than the triangle's."""
    leaders = np.asarray(leaders, dtype=float)
    area = abs(float(_cross(leaders[1] - leaders[0], leaders[2] - leaders[0]))) / 2.0
    radius = eps + max(min_delta_max, 0.0)
    ratio = area / math.pi / radius / radius
    return max(0, math.ceil(ratio) - 1) if math.isfinite(ratio) else sys.maxsize


def generate_followers(
    leaders: np.ndarray,
    count: int,
    eps: float,
    seed: int = 0,
    *,
    starts: int = 8,
    iterations: int = 2000,
    min_weight: float = 0.1,
    decimals: int = 4,
    min_delta_max: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Followers for the leading triangle ``leaders`` (3, 2) (m).

    Returns ``positions`` (count, 2) rounded to ``decimals`` places and ``in_neighbours``
    (count, 3), **1-based** UAV numbers as in scenario files (1..3 leaders, 4.. followers).
    Deterministic for a given ``seed`` and numpy build (between builds the last digits of the
    relaxation, about 1e-4 m, can differ, and with them the order of near-tied followers). Throws
    InvalidInputError for bad arguments or when the triangle cannot hold ``count`` followers with
    ``delta_max > 0``; a count above `max_followers_bound` (with ``min_delta_max``, the margin the
    caller will need, e.g. for its lambda_min and delta) is refused before any work.
    """
    leaders = _points(leaders, "leaders")
    if leaders.shape != (3, 2) or not np.all(np.isfinite(leaders)):
        raise _core.InvalidInputError(
            f"leaders must be a finite (3, 2) array, got shape {leaders.shape}",
            ErrorCode.BAD_SHAPE if leaders.shape != (3, 2) else ErrorCode.NOT_FINITE,
            field="leaders",
        )
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
        raise _core.InvalidInputError(
            f"count must be a non-negative integer, got {count!r}", ErrorCode.OUT_OF_RANGE, field="count"
        )
    number = isinstance(eps, (int, float, np.floating, np.integer)) and not isinstance(eps, bool)
    if not (number and np.isfinite(eps) and eps > 0):
        raise _core.InvalidInputError(
            f"eps must be positive and finite, got {eps!r}",
            ErrorCode.OUT_OF_RANGE,
            field="eps",
        )
    if starts < 1 or iterations < 0:
        raise _core.InvalidInputError(
            f"need starts >= 1 and iterations >= 0, got {starts} and {iterations}",
            ErrorCode.OUT_OF_RANGE,
            field="starts" if starts < 1 else "iterations",
        )
    if not 0 < min_weight < 1 / 3:
        raise _core.InvalidInputError(
            f"min_weight must lie in (0, 1/3), got {min_weight!r}", ErrorCode.OUT_OF_RANGE, field="min_weight"
        )
    if _core.is_degenerate_triangle(leaders):
        raise _core.InvalidInputError(
            "the leading triangle is degenerate",
            ErrorCode.DEGENERATE_TRIANGLE,
            field="leaders",
        )
    if count == 0:
        return np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64)
    if not (np.isfinite(min_delta_max) and min_delta_max >= 0):
        raise _core.InvalidInputError(
            f"min_delta_max must be finite and >= 0, got {min_delta_max!r}",
            ErrorCode.OUT_OF_RANGE,
            field="min_delta_max",
        )
    most = max_followers_bound(leaders, eps, min_delta_max)
    if count > most:  # refused at once: the relaxation would take minutes to find out
        need = f"delta_max >= {min_delta_max:.6g} m and " if min_delta_max > 0 else ""
        raise _core.InvalidInputError(
            f"the leading triangle cannot hold {count} followers with {need}eps = {eps:g}: at most {most} fit "
            f"(each needs a disk of radius {eps + min_delta_max:.6g} m inside the triangle, disjoint from the others)",
            ErrorCode.DELTA_MAX_NOT_POSITIVE,
            field="count",
        )

    scale = float(np.sqrt(abs(_cross(leaders[1] - leaders[0], leaders[2] - leaders[0])) / 2.0))
    rng = np.random.default_rng(seed)
    centre = leaders.mean(axis=0)
    unit = (leaders - centre) / scale  # the triangle scaled to unit area
    initial = _initial_layouts(unit, count, starts, rng)
    relaxed = _relax(unit, initial, iterations)
    best = relaxed[int(np.argmax(_objective(unit, relaxed)))]
    positions = np.round(best * scale + centre, decimals)

    order = _layer_order(leaders, positions)
    positions = positions[order]
    in_neighbours = _choose_in_neighbours(np.vstack([leaders, positions]), min_weight)

    margin = layout_margin(leaders, positions, eps)
    if not margin > 0:
        raise _core.InvalidInputError(
            f"the leading triangle cannot hold {count} followers of radius eps = {eps:g}: "
            f"best delta_max = {margin:.6g} <= 0",
            ErrorCode.DELTA_MAX_NOT_POSITIVE,
            field="count",
        )
    weights = _core.communication_weights(np.vstack([leaders, positions]), in_neighbours, "generated layout")
    if not weights.hurwitz:  # guaranteed by the DAG construction; checked all the same
        raise _core.NumericalError("generated follower graph is not Hurwitz", ErrorCode.NOT_HURWITZ)
    return positions, in_neighbours + 1


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])


def _edges(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inward unit normals (3, 2) and offsets (3,) with ``n . x - c`` = signed distance inside."""
    a, b = tri, np.roll(tri, -1, axis=0)
    direction = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    normals = np.stack([-direction[:, 1], direction[:, 0]], axis=1)
    if _cross(tri[1] - tri[0], tri[2] - tri[0]) < 0:  # clockwise: flip to point inside
        normals = -normals
    return normals, np.sum(normals * a, axis=1)


def _terms(tri: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For layouts x (S, K, 2): half pair distances (S, K, K), half leader distances (S, K, 3),
    edge distances (S, K, 3)."""
    normals, offsets = _edges(tri)
    diff = x[:, :, None, :] - x[:, None, :, :]
    pair = 0.5 * np.sqrt(np.sum(diff**2, axis=-1))
    lead = 0.5 * np.sqrt(np.sum((x[:, :, None, :] - tri[None, None]) ** 2, axis=-1))
    edge = x @ normals.T - offsets
    return pair, lead, edge


def _objective(tri: np.ndarray, x: np.ndarray) -> np.ndarray:
    """t = min(d_s/2, d_b) of each layout (S,), leader-leader pairs excluded (they are fixed)."""
    pair, lead, edge = _terms(tri, x)
    k = x.shape[1]
    pair = pair + np.where(np.eye(k, dtype=bool), np.inf, 0.0)
    return np.asarray(np.minimum(np.minimum(pair.min(axis=(1, 2)), lead.min(axis=(1, 2))), edge.min(axis=(1, 2))))


def _initial_layouts(tri: np.ndarray, count: int, starts: int, rng: np.random.Generator) -> np.ndarray:
    """(starts, count, 2): the barycentric lattice first, then seeded farthest-point samples."""
    layouts = [_lattice(tri, count, rng)]
    pool_size = max(64 * count, 2048)
    normals, offsets = _edges(tri)
    for _ in range(starts - 1):
        pool = rng.dirichlet(np.ones(3), size=pool_size) @ tri
        # Farthest-point sampling where the boundary counts as taken: spread and away from edges.
        gap = 2.0 * np.min(pool @ normals.T - offsets, axis=1)
        gap = np.minimum(gap, np.min(np.linalg.norm(pool[:, None] - tri[None], axis=-1), axis=1))
        chosen = np.empty((count, 2))
        for i in range(count):
            pick = int(np.argmax(gap + 1e-12 * rng.random(pool_size)))
            chosen[i] = pool[pick]
            gap = np.minimum(gap, np.linalg.norm(pool - pool[pick], axis=1))
        layouts.append(chosen)
    return np.stack(layouts)


def _lattice(tri: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` interior points of the barycentric lattice with the fewest subdivisions that has
    enough, a seeded choice when it has more."""
    n = 3
    while (n - 1) * (n - 2) // 2 < count:
        n += 1
    bary = np.array([(a, b, n - a - b) for a in range(1, n) for b in range(1, n - a)], dtype=float) / n
    if bary.shape[0] > count:
        bary = bary[np.sort(rng.choice(bary.shape[0], size=count, replace=False))]
    return np.asarray(bary @ tri)


def _relax(tri: np.ndarray, x: np.ndarray, iterations: int) -> np.ndarray:
    """Soft-min gradient ascent of t over all layouts at once; returns the best iterate of each."""
    normals, _ = _edges(tri)
    k = x.shape[1]
    off_diagonal = ~np.eye(k, dtype=bool)
    best = x.copy()
    best_t = _objective(tri, x)
    for it in range(iterations):
        progress = it / max(iterations - 1, 1)
        t_now = np.maximum(_objective(tri, x), 1e-3)[:, None, None]
        sharpness = (20.0 * (100.0**progress)) / t_now  # soft-min temperature, annealed
        step = (0.05 * (0.01**progress)) * t_now  # step length, annealed

        pair, lead, edge = _terms(tri, x)
        pair = np.where(off_diagonal, pair, np.inf)
        low = np.minimum(np.minimum(pair.min(axis=(1, 2)), lead.min(axis=(1, 2))), edge.min(axis=(1, 2)))
        low = low[:, None, None]
        w_pair = np.exp(-sharpness * (pair - low))
        w_lead = np.exp(-sharpness * (lead - low))
        w_edge = np.exp(-sharpness * (edge - low))
        total = w_pair.sum(axis=(1, 2)) + w_lead.sum(axis=(1, 2)) + w_edge.sum(axis=(1, 2))

        diff = x[:, :, None, :] - x[:, None, :, :]
        unit_pair = diff / np.maximum(4.0 * pair[..., None], 1e-12)  # d(|xi-xj|/2)/dxi
        grad = np.sum((w_pair + np.swapaxes(w_pair, 1, 2))[..., None] * unit_pair, axis=2)
        diff_lead = x[:, :, None, :] - tri[None, None]
        grad += np.sum(w_lead[..., None] * diff_lead / np.maximum(4.0 * lead[..., None], 1e-12), axis=2)
        grad += w_edge @ normals
        grad /= total[:, None, None]

        norm = np.max(np.linalg.norm(grad, axis=-1), axis=1)[:, None, None]
        x = x + step * grad / np.maximum(norm, 1e-300)
        t = _objective(tri, x)
        better = t > best_t
        best[better] = x[better]
        best_t = np.where(better, t, best_t)
    return best


def _layer_order(leaders: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Followers from the boundary inwards (distance to the nearest edge, then angle), stable."""
    normals, offsets = _edges(leaders)
    depth = np.min(positions @ normals.T - offsets, axis=1)
    centre = leaders.mean(axis=0)
    angle = np.arctan2(positions[:, 1] - centre[1], positions[:, 0] - centre[0])
    return np.lexsort((angle, np.round(depth, 6)))


def _choose_in_neighbours(points: np.ndarray, min_weight: float) -> np.ndarray:
    """(K, 3) 0-based in-neighbours for points[3:], each among the points before it."""
    count = points.shape[0] - 3
    rows = np.empty((count, 3), dtype=np.int64)
    for f in range(count):
        me = 3 + f
        available = np.arange(me)
        dist = np.linalg.norm(points[available] - points[me], axis=1)
        near = available[np.argsort(dist, kind="stable")[:_SEARCH_NEIGHBOURS]]
        candidates = np.array([*list(combinations(np.sort(near), 3)), (0, 1, 2)], dtype=np.int64)
        weights = _barycentric_many(points[candidates], points[me])
        lowest = weights.min(axis=1)
        reach = np.max(np.linalg.norm(points[candidates] - points[me], axis=-1), axis=1)
        good = lowest >= min_weight
        if np.any(good):
            score = np.where(good, reach, np.inf)  # most local triple among the well-inside ones
        else:
            score = -lowest  # the most interior one (the leaders' triple always contains it)
        rows[f] = candidates[int(np.argmin(score))]
    return rows


def _barycentric_many(triangles: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (T, 3) of p in each triangle (T, 3, 2); -inf rows for degenerate ones."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    area = _cross(b - a, c - a)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.stack([_cross(b - p, c - p), _cross(c - p, a - p), _cross(a - p, b - p)], axis=1) / area[:, None]
    w[_core.degenerate_triangles(triangles)] = -np.inf
    return np.asarray(w)
