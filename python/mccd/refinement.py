"""Certified convex refinement of a plan off the grid (``docs/planning.md#refinement``).

A plan's waypoints are moved, start and goal fixed, to shorten its joint (P44) path length while
every step stays certified. Sequential convex programming: around the current waypoints every
condition of a valid step (docs/safety.md#a-valid-step) is replaced, per step, by a convex inner approximation
in the leader positions:

* deformation: ``sym(R^T Q) >= c I`` with ``R`` the polar rotation of the step's mid-point
  Jacobian. For unit v, ``|Q v| = |R^T Q v| >= v^T sym(R^T Q) v >= c``, so ``sigma_min(Q) >= c``;
  and a 2x2 matrix with a positive definite symmetric part has ``det > 0``, so ``det Q > 0``.
  ``Q`` is linear in the leaders and a 2x2 PSD condition is a 3-D second-order cone;
* NFZ clearance: a unit normal ``n`` per (cluster, NFZ) with ``n . p >= h_O(n) + delta + eps``
  for the three leaders (``h_O`` the NFZ's support function) puts the leading triangle (their
  convex hull) in a half-plane at that distance from the NFZ;
* cluster pairs: a unit normal and a free offset per pair separate the two triangles by the
  required gap; airspace: bounds on every coordinate.

Both ends of a step satisfy the same linear and conic constraints, so every point of the straight
step does (convexity), for every beta; the search for the shortest such path is a second-order-cone
program. A step whose current ends do not lie in its convex set (a grazing or rotating grid step)
keeps its ends fixed. Every accepted iterate is re-certified step by step by the C++ ``StepChecker``
(the solver's tolerance is not a certificate); a step that does not certify is fixed to the current
certified waypoints and the program re-solved. So the result is certified and never longer than
its input.

Solver: Clarabel (interior point, sparse, second-order cones native; a maintained Rust solver with
a direct scipy.sparse API, so the problem data is built with numpy and no modelling layer).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from mccd import _core, planning
from mccd._core import ErrorCode
from mccd.plan_io import Plan
from mccd.scenario import Scenario

__all__ = [
    "STRAIGHT_SEED",
    "SUM_SEED",
    "RefineSettings",
    "Refinement",
    "default_seeds",
    "refine",
    "refine_if_joint",
    "refine_plan",
]


@dataclass(frozen=True)
class RefineSettings:
    """Knobs of :func:`refine`; the defaults are what ``mccd run`` uses."""

    max_iterations: int = 40  #: convex programs solved (the certification re-solves included)
    tolerance: float = 3e-5  #: stop when an iteration shortens the path by less than this fraction
    #: each iteration moves every coordinate at most this fraction of the airspace diagonal, so
    #: conditions with a larger slack than the motion can use are left out of the program
    trust_region: float = 0.1
    min_segments: int = 12  #: steps longer than cost / min_segments are split first
    margin: float = 1e-7  #: extra clearance, as a fraction of the airspace diagonal (solver tolerance)
    #: the programs ask lambda1 >= lambda_min (1 + this), inside the certifier's exact lambda1 >= lambda_min, so
    #: that the solver's tolerance does not put a step a hair outside it
    lambda_slack: float = 5e-7

    def __post_init__(self) -> None:
        for name in ("max_iterations", "min_segments"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise _core.InvalidInputError(
                    f"refine: {name} must be an integer >= 1, got {value!r}", ErrorCode.INVALID_ARGUMENT, field=name
                )
        for name, top in (("tolerance", 1.0), ("margin", 1e-3), ("lambda_slack", 1e-6), ("trust_region", 10.0)):
            value = getattr(self, name)
            if not isinstance(value, float | int) or isinstance(value, bool) or not 0 <= value < top:
                raise _core.InvalidInputError(
                    f"refine: {name} must be a small non-negative number, got {value!r}",
                    ErrorCode.INVALID_ARGUMENT,
                    field=name,
                )


@dataclass(frozen=True, eq=False)
class Refinement:
    """The refined waypoints (K, m, 3, 2), every step certified, and how they were found."""

    waypoints: np.ndarray
    cost: float  #: P44 cost of ``waypoints``
    input_cost: float  #: P44 cost of the input waypoints
    iterations: int  #: convex programs solved
    time_s: float
    history: list[float] = field(default_factory=list)  #: cost after each accepted iterate
    fixed_steps: int = 0  #: steps whose ends stayed fixed in the last program (not convexifiable)

    @property
    def improvement(self) -> float:
        """Fraction of the input cost removed."""
        return 0.0 if self.input_cost == 0 else 1.0 - self.cost / self.input_cost


def refine(
    scenario: Scenario,
    waypoints: np.ndarray,
    settings: RefineSettings | None = None,
    *,
    checker: _core.StepChecker | None = None,
    shortcut: bool = True,
) -> Refinement:
    """Shortens the certified plan ``waypoints`` (K, m, 3, 2) by sequential convex programming.

    ``shortcut`` (default) finally drops the waypoints whose neighbours a certified step joins.
    Raises InvalidInputError when the input is not a certified plan from the scenario's start to
    its goal (refinement never repairs a plan; it keeps one certified).
    """
    settings = RefineSettings() if settings is None else settings
    checker = scenario.step_checker() if checker is None else checker
    began = time.perf_counter()
    x = np.array(waypoints, dtype=float)
    m = scenario.num_clusters
    if x.ndim != 4 or x.shape[1:] != (m, 3, 2) or x.shape[0] < 1:
        raise _core.InvalidInputError(
            f"refine: waypoints must have shape (K, {m}, 3, 2), got {x.shape}", ErrorCode.BAD_SHAPE, field="waypoints"
        )
    valid = checker.valid_steps(x)
    if not bool(np.all(valid)):
        raise _core.InvalidInputError(
            f"refine: the input plan is not certified (step {int(np.argmin(valid)) + 1} is not valid)",
            ErrorCode.INVALID_ARGUMENT,
            field="waypoints",
        )
    input_cost = _cost(x)
    if x.shape[0] < 2 or input_cost == 0:
        return Refinement(x, input_cost, input_cost, 0, time.perf_counter() - began, [input_cost])
    given = x
    x = _subdivide(_merge_straight_runs(x), input_cost / settings.min_segments)
    if not bool(np.all(checker.valid_steps(x))):  # same path in exact arithmetic, but rounded
        x = given
    model = _Model(scenario, settings)
    cost = _cost(x)
    history = [cost]
    iterations = 0
    fixed_steps = 0
    hold = np.zeros(x.shape[0] - 1, dtype=bool)  # steps whose ends must stay: they did not certify
    while iterations < settings.max_iterations:
        iterations += 1
        candidate, fixed_steps = model.solve(x, hold)
        if candidate is None:
            break
        ok = checker.valid_steps(candidate)
        if not bool(np.all(ok)):
            hold |= ~ok  # fall back to the certified steps there, then solve again
            continue
        new_cost = _cost(candidate)
        if not new_cost < cost:
            break
        x, improved, cost = candidate, cost - new_cost, new_cost
        history.append(cost)
        hold[:] = False
        if improved < settings.tolerance * cost:
            break
    if shortcut:
        x = _shortcut(x, checker)
    if not bool(np.all(checker.valid_steps(x))):  # cannot happen: every kept step was certified
        x = given
    cost = _cost(x)
    return Refinement(x, cost, input_cost, iterations, time.perf_counter() - began, history, fixed_steps)


def _cost(x: np.ndarray) -> float:
    return float(_core.path_cost(x, _core.CostKind.JOINT))


def _subdivide(x: np.ndarray, longest: float) -> np.ndarray:
    """Splits every step longer than ``longest`` into equal parts (sub-steps of a certified straight
    step are certified: they cover part of its beta range)."""
    lengths = np.linalg.norm((x[1:] - x[:-1]).reshape(x.shape[0] - 1, -1), axis=1)
    parts = np.maximum(1, np.ceil(lengths / longest - 1e-9)).astype(int)
    step = np.repeat(np.arange(len(parts)), parts)
    frac = np.concatenate([np.arange(p) / p for p in parts])[:, None, None, None]
    points = x[step] + frac * (x[step + 1] - x[step])
    return np.concatenate([points, x[-1:]])


def _merge_straight_runs(x: np.ndarray) -> np.ndarray:
    """Drops the waypoints inside straight runs (a grid plan repeating a move): the same path as a
    point set, so every step stays certified, with fewer waypoints to optimise; the subdivision
    then spreads them evenly."""
    d = (x[1:] - x[:-1]).reshape(x.shape[0] - 1, -1)
    length = np.linalg.norm(d, axis=1)
    dot = np.einsum("ki,ki->k", d[:-1], d[1:])
    straight = dot >= length[:-1] * length[1:] * (1 - 1e-12)
    keep = np.concatenate([[True], ~straight, [True]])
    out: np.ndarray = x[keep]
    return out


def _shortcut(x: np.ndarray, checker: _core.StepChecker) -> np.ndarray:
    """Drops every waypoint whose neighbours (the last kept one and the next) are joined by a
    certified step: fewer stops, and by the triangle inequality never a longer path."""
    keep = [0]
    for k in range(1, x.shape[0] - 1):
        if not checker.is_valid_step(x[keep[-1]], x[k + 1]):
            keep.append(k)
    keep.append(x.shape[0] - 1)
    return x[keep]


def _polar_rotation(Q: np.ndarray) -> np.ndarray:
    """(..., 2, 2) rotation of the polar decomposition Q = R U (det Q > 0)."""
    theta = np.arctan2(Q[..., 1, 0] - Q[..., 0, 1], Q[..., 0, 0] + Q[..., 1, 1])
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def _perpendiculars(points: np.ndarray) -> np.ndarray:
    """(..., P, 2) -> (..., P (P - 1), 2): both normals of every line through two of the points."""
    i, j = np.triu_indices(points.shape[-2], 1)
    d = points[..., j, :] - points[..., i, :]
    n = np.stack([-d[..., 1], d[..., 0]], -1)
    return np.concatenate([n, -n], axis=-2)


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    out: np.ndarray = np.divide(v, norm, out=np.zeros_like(v), where=norm > 0)
    return out


def _best_normal(points: np.ndarray, other: np.ndarray, candidates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For convex hulls A = hull(points) (..., P, 2) and B = hull(other) (..., V, 2), the unit n among
    ``candidates`` (..., C, 2) maximising min_a n.a - max_b n.b, and that value. With the vertex
    differences and both hulls' edge normals among the candidates this is the exact separation
    (the distance when disjoint, minus the penetration depth when not)."""
    n = _unit(candidates)
    lo = np.einsum("...cd,...pd->...cp", n, points).min(-1)
    hi = np.einsum("...cd,...vd->...cv", n, other).max(-1)
    value = np.where(np.linalg.norm(n, axis=-1) > 0, lo - hi, -np.inf)
    best = value.argmax(-1)
    return np.take_along_axis(n, best[..., None, None], -2)[..., 0, :], np.take_along_axis(value, best[..., None], -1)[
        ..., 0
    ]


def _separation(points: np.ndarray, other: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Best separating unit normal (pointing from ``other`` to ``points``) and its separation."""
    diffs = (points[..., :, None, :] - other[..., None, :, :]).reshape(*points.shape[:-2], -1, 2)
    candidates = np.concatenate([diffs, _perpendiculars(points), _perpendiculars(other)], axis=-2)
    return _best_normal(points, other, candidates)


#: Weight of the squared step lengths against the path length, relative: about this fraction of the
#: objective on an evenly spread path.
REGULARISATION = 1e-3
#: Interior-point iterations per program (a well-posed one takes 20 to 30).
MAX_SOLVER_ITERATIONS = 60


class _Model:
    """Builds and solves one convex program around the current waypoints."""

    def __init__(self, scenario: Scenario, settings: RefineSettings):
        self.m = scenario.num_clusters
        self.settings = settings
        a = scenario.airspace
        self.lower = np.array([a.xmin, a.ymin])
        self.upper = np.array([a.xmax, a.ymax])
        diagonal = math.hypot(a.xmax - a.xmin, a.ymax - a.ymin)
        self.margin = settings.margin * diagonal
        self.reach = settings.trust_region * diagonal
        margins = scenario.margins
        self.c = np.array([mg.lambda_min for mg in margins]) * (1 + settings.lambda_slack)
        self.clearance = np.array([mg.delta + c.eps for mg, c in zip(margins, scenario.clusters, strict=True)])
        # Q = D D0^-1 = sum_l p_l w_l^T: w (m, 3, 2) from each cluster's initial leading triangle.
        d0 = np.stack([c.start[1:] - c.start[0] for c in scenario.clusters], 0).transpose(0, 2, 1)
        d0_inv = np.linalg.inv(d0)  # (m, 2, 2)
        self.w = np.concatenate([-(d0_inv[:, 0:1] + d0_inv[:, 1:2]), d0_inv], axis=1)  # (m, 3, 2)
        self.nfz = [np.asarray(p.vertices, dtype=float) for p in scenario.nfzs]
        self.pairs = np.array([(i, j) for i in range(self.m) for j in range(i + 1, self.m)], dtype=int).reshape(-1, 2)

    # -- the convex sets around x --------------------------------------------------------------
    def jacobians(self, x: np.ndarray) -> np.ndarray:
        """(..., m, 3, 2) leaders -> (..., m, 2, 2) Q."""
        q: np.ndarray = np.einsum("...jlr,jlb->...jrb", x, self.w)
        return q

    def solve(self, x: np.ndarray, hold: np.ndarray) -> tuple[np.ndarray | None, int]:
        """The shortest path in the convex sets around ``x`` (None when the solver fails), and the
        number of steps whose ends were fixed."""
        steps = x.shape[0] - 1
        m, n = self.m, 6 * self.m
        ends = np.stack([x[:-1], x[1:]], 1)  # (S, 2, m, 3, 2)
        mid = 0.5 * (ends[:, 0] + ends[:, 1])
        rot = _polar_rotation(self.jacobians(mid))  # (S, m, 2, 2)
        # sym(R^T Q) at both ends; its smallest eigenvalue is the deformation slack's base.
        rq = np.einsum("sjra,sejrb->sejab", rot, self.jacobians(ends))
        sym = 0.5 * (rq + np.swapaxes(rq, -1, -2))
        tr, diff, off = sym[..., 0, 0] + sym[..., 1, 1], sym[..., 0, 0] - sym[..., 1, 1], 2 * sym[..., 0, 1]
        eig_min = 0.5 * (tr - np.hypot(diff, off))  # (S, 2, m)
        convex = np.all(eig_min >= self.c, axis=(1, 2))
        cluster_pts = ends.transpose(0, 2, 1, 3, 4).reshape(steps, m, 6, 2)  # both ends' leaders per cluster
        # A point moves at most sqrt(2) reach (the trust region), so a hull by as much (every point of
        # the new hull is a convex combination of moved points): a condition with more slack than
        # the motion can use holds without its rows.
        move = math.sqrt(2) * self.reach * (1 + 1e-9) + self.margin
        nfz_rows = []
        for vertices in self.nfz:
            normal, sep = _separation(cluster_pts, np.broadcast_to(vertices, (steps, m, *vertices.shape)))
            slack = sep - self.clearance
            convex &= np.all(slack >= 0, axis=1)
            support = (normal @ vertices.T).max(-1)  # (S, m)
            rhs = support + self.clearance + np.minimum(self.margin, np.maximum(slack, 0))
            nfz_rows.append((slack <= move, normal, rhs))
        pair_rows = None
        if len(self.pairs):
            p1, p2 = cluster_pts[:, self.pairs[:, 0]], cluster_pts[:, self.pairs[:, 1]]
            normal, sep = _separation(p1, p2)
            gap = self.clearance[self.pairs[:, 0]] + self.clearance[self.pairs[:, 1]]
            slack = sep - gap
            convex &= np.all(slack >= 0, axis=1)
            pair_rows = (slack <= 2 * move, normal, gap + np.minimum(self.margin, np.maximum(slack, 0)))
        fixed = ~convex | hold
        free = np.ones(steps + 1, dtype=bool)
        free[[0, -1]] = False
        free[:-1] &= ~fixed
        free[1:] &= ~fixed
        if not free.any():
            return None, int(fixed.sum())
        builder = _Program(x.reshape(steps + 1, n), free)
        builder.cost_cones(REGULARISATION * steps / max(_cost(x), 1e-300))
        builder.box(self.lower, self.upper, self.reach)
        active = ~fixed
        for near, normal, rhs in nfz_rows:
            builder.halfplanes(active[:, None] & near, normal, rhs)
        if pair_rows is not None:
            near, normal, gap = pair_rows
            builder.separations(active[:, None] & near, self.pairs, normal, gap)
        builder.deformation(active, rot, self.w, self.c)
        z = builder.solve()
        if z is None:
            return None, int(fixed.sum())
        return z.reshape(x.shape), int(fixed.sum())


class _Program:
    """Rows of A z + s = b, s in the cones, over the free waypoints' coordinates, the steps' length
    epigraphs and the pairs' offsets; fixed waypoints are constants."""

    def __init__(self, x: np.ndarray, free: np.ndarray):
        import scipy.sparse as sp  # scipy and Clarabel load on first use: start-up time

        self.x = x  # (K, n) current waypoints, flat
        self.K, self.n = x.shape
        self.free = free
        # Column of waypoint k's coordinate i, or -1 when fixed.
        index = np.full((self.K, self.n), -1, dtype=np.int64)
        index[free] = np.arange(int(free.sum()) * self.n).reshape(-1, self.n)
        self.index = index
        self.num_vars = int(free.sum()) * self.n
        self.t0 = self.num_vars  # epigraph t_k, one per step
        self.num_vars += self.K - 1
        self.nonneg: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []  # (rows, cols, vals, b)
        self.socs: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]] = []
        self.q = np.zeros(0)
        self.P = sp.csc_matrix((0, 0))

    def _affine(
        self, k: np.ndarray, coord: np.ndarray, coef: np.ndarray, const: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Rows g = sum_t coef[r, t] x[k[r, t], coord[r, t]] + const[r] (each row r a sum over terms t),
        as (row, col, -coef, b) entries with constants of fixed waypoints folded into b."""
        cols = self.index[k, coord]
        fixed = cols < 0
        b = const + (coef * np.where(fixed, self.x[k, coord], 0.0)).sum(-1)
        rows = np.broadcast_to(np.arange(coef.shape[0])[:, None], coef.shape)
        keep = ~fixed & (coef != 0)
        return rows[keep], cols[keep], -coef[keep], b

    def cost_cones(self, regularisation: float) -> None:
        """t_k >= |x_{k+1} - x_k| per step (minimise sum t_k), plus ``regularisation`` times the sum of
        squared step lengths: it makes the optimum unique (spare waypoints spread evenly along
        straight stretches instead of piling up at the cone's apex, where interior-point methods
        slow down); the acceptance of an iterate looks at its true length only."""
        import scipy.sparse as sp

        steps, n = self.K - 1, self.n
        self.q = np.zeros(self.num_vars)
        self.q[self.t0 :] = 1.0
        step, coord = np.meshgrid(np.arange(steps), np.arange(n), indexing="ij")  # row r = step * n + coord
        k = np.stack([step.ravel(), step.ravel() + 1], -1)
        cc = np.stack([coord.ravel(), coord.ravel()], -1)
        coef = np.tile([-1.0, 1.0], (k.shape[0], 1))
        rows, cols, vals, b = self._affine(k, cc, coef, np.zeros(k.shape[0]))
        # The differences d = b - A z; their squares as 1/2 z^T P z + q^T z (constants dropped).
        diff = sp.csc_matrix((vals, (rows, cols)), shape=(k.shape[0], self.num_vars))
        self.P = 2 * regularisation * (diff.T @ diff)
        self.q -= 2 * regularisation * (diff.T @ b)
        # Cone block of step s: [t_s, its n differences].
        to_block = (np.arange(k.shape[0]) // n) * (n + 1) + 1 + np.arange(k.shape[0]) % n
        block_b = np.zeros(steps * (n + 1))
        block_b[to_block] = b
        self.socs.append(
            (
                np.concatenate([to_block[rows], np.arange(steps) * (n + 1)]),
                np.concatenate([cols, self.t0 + np.arange(steps)]),
                np.concatenate([vals, -np.ones(steps)]),
                block_b,
                n + 1,
            )
        )

    def box(self, lower: np.ndarray, upper: np.ndarray, reach: float) -> None:
        """The airspace and the trust region: every free coordinate within ``reach`` of its value."""
        k = np.repeat(np.flatnonzero(self.free), self.n)
        coord = np.tile(np.arange(self.n), int(self.free.sum()))
        xy = coord % 2
        now = self.x[k, coord]
        one = np.ones((len(k), 1))
        self._add_nonneg(k[:, None], coord[:, None], one, -np.maximum(lower[xy], now - reach))
        self._add_nonneg(k[:, None], coord[:, None], -one, np.minimum(upper[xy], now + reach))

    def _add_nonneg(self, k: np.ndarray, coord: np.ndarray, coef: np.ndarray, const: np.ndarray) -> None:
        if len(const):
            self.nonneg.append(self._affine(k, coord, coef, const))

    def halfplanes(self, active: np.ndarray, normal: np.ndarray, rhs: np.ndarray) -> None:
        """n_{s,j} . p >= rhs_{s,j} where active[s, j]: both ends of step s, the three leaders of cluster j."""
        s, j = np.nonzero(active)
        end, leader = np.meshgrid(np.arange(2), np.arange(3), indexing="ij")
        e, leg = end.ravel(), leader.ravel()
        k = (s[:, None] + e[None, :]).ravel()
        base = (6 * j[:, None] + 2 * leg[None, :]).ravel()
        nrm = np.repeat(normal[s, j], 6, axis=0)
        self._add_nonneg(np.stack([k, k], -1), np.stack([base, base + 1], -1), nrm, -np.repeat(rhs[s, j], 6))

    def separations(self, active: np.ndarray, pairs: np.ndarray, normal: np.ndarray, gap: np.ndarray) -> None:
        """n . p_first - b >= gap and b - n . p_second >= 0, with a free offset b per active (step, pair)."""
        s, q = np.nonzero(active)
        if len(s) == 0:
            return
        offset = self.num_vars + np.arange(len(s))
        self.num_vars += len(s)
        self.q = np.concatenate([self.q, np.zeros(len(s))])
        end, leader = np.meshgrid(np.arange(2), np.arange(3), indexing="ij")
        e, leg = end.ravel(), leader.ravel()
        k = (s[:, None] + e[None, :]).reshape(-1)
        nrm = np.repeat(normal[s, q], 6, axis=0)
        for side, sign, rhs in ((0, 1.0, np.repeat(gap[s, q], 6)), (1, -1.0, np.zeros(6 * len(s)))):
            base = (6 * pairs[q, side][:, None] + 2 * leg[None, :]).reshape(-1)
            rows, cols, vals, b = self._affine(np.stack([k, k], -1), np.stack([base, base + 1], -1), sign * nrm, -rhs)
            # the offset term: -b for the first cluster, +b for the second
            rows = np.concatenate([rows, np.arange(len(b))])
            cols = np.concatenate([cols, np.repeat(offset, 6)])
            vals = np.concatenate([vals, np.full(len(b), sign)])
            self.nonneg.append((rows, cols, vals, b))

    def deformation(self, active: np.ndarray, rot: np.ndarray, w: np.ndarray, c: np.ndarray) -> None:
        """(M00 + M11 - 2c, M00 - M11, M01 + M10) in the 3-D cone, M = R^T Q, at both ends of every
        active step, for every cluster."""
        s, j = np.nonzero(active[:, None] & np.ones(w.shape[0], dtype=bool))
        if len(s) == 0:
            return
        # coefficient of p_{l, r} in M_ab: R_ra w_lb
        coef = np.einsum("nra,nlb->nablr", rot[s, j], w[j])  # (N, 2, 2, 3, 2)
        rows3 = np.stack(
            [coef[:, 0, 0] + coef[:, 1, 1], coef[:, 0, 0] - coef[:, 1, 1], coef[:, 0, 1] + coef[:, 1, 0]], 1
        ).reshape(len(s), 3, 6)
        const = np.stack([-2 * c[j], np.zeros(len(s)), np.zeros(len(s))], 1)
        coords = 6 * j[:, None] + np.arange(6)[None, :]
        for e in (0, 1):
            k = np.broadcast_to((s + e)[:, None, None], (len(s), 3, 6)).reshape(-1, 6)
            cc = np.broadcast_to(coords[:, None, :], (len(s), 3, 6)).reshape(-1, 6)
            rows, cols, vals, b = self._affine(k, cc, rows3.reshape(-1, 6), const.reshape(-1))
            self.socs.append((rows, cols, vals, b, 3))

    def solve(self) -> np.ndarray | None:
        import clarabel
        import scipy.sparse as sp

        blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        cones: list[object] = []
        nonneg_rows = 0
        for rows, cols, vals, b in self.nonneg:
            blocks.append((rows + nonneg_rows, cols, vals, b))
            nonneg_rows += len(b)
        if nonneg_rows:
            cones.append(clarabel.NonnegativeConeT(nonneg_rows))
        offset = nonneg_rows
        for rows, cols, vals, b, dim in self.socs:
            blocks.append((rows + offset, cols, vals, b))
            offset += len(b)
            cones.extend(clarabel.SecondOrderConeT(dim) for _ in range(len(b) // dim))
        A = sp.csc_matrix(
            (
                np.concatenate([blk[2] for blk in blocks]),
                (np.concatenate([blk[0] for blk in blocks]), np.concatenate([blk[1] for blk in blocks])),
            ),
            shape=(offset, self.num_vars),
        )
        b = np.concatenate([blk[3] for blk in blocks])
        P = sp.block_diag([self.P, sp.csc_matrix((self.num_vars - self.P.shape[0],) * 2)], format="csc")
        P = sp.triu(P, format="csc")  # Clarabel reads the upper triangle
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        # qdldl: 4.5x faster than the "auto" choice (faer, threaded) on these KKT systems, and one
        # thread keeps a sweep's workers to their core.
        settings.direct_solve_method = "qdldl"
        settings.max_threads = 1
        settings.max_iter = MAX_SOLVER_ITERATIONS
        q = np.concatenate([self.q, np.zeros(self.num_vars - len(self.q))])
        solution = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
        z = np.asarray(solution.x)
        # An inaccurate solution is still a candidate: the certifier and the true length judge it.
        if str(solution.status) not in ("Solved", "AlmostSolved", "MaxIterations") or not np.all(np.isfinite(z)):
            return None
        out = self.x.copy()
        out[self.free] = z[: int(self.free.sum()) * self.n].reshape(-1, self.n)
        return out


# --------------------------------------------------------------------------------------------
# Plans


#: Rounds every seed gets in :func:`refine_plan` before only the shortest goes on.
RACE_ROUNDS = 1
#: Seed names of :func:`refine_plan` besides the plan itself.
SUM_SEED = "astar-sum"
STRAIGHT_SEED = "straight-line"


#: The ``sum``-cost seed's search budget (s): milliseconds where the clusters never meet, but about
#: 60 s on paper_case1, where a longer budget would only delay ``mccd run``.
SUM_SEED_TIME_LIMIT_S = 0.25


def default_seeds(scenario: Scenario, *, time_limit: float = SUM_SEED_TIME_LIMIT_S) -> list[tuple[str, np.ndarray]]:
    """The extra seeds of ``mccd run``'s refinement: the straight line when it is certified (then it
    is optimal), and the ``sum``-cost grid plan (independence detection, usually milliseconds) when
    it is found within ``time_limit``."""
    seeds: list[tuple[str, np.ndarray]] = []
    checker = scenario.step_checker()
    if checker.is_valid_step(scenario.start, scenario.goal):
        seeds.append((STRAIGHT_SEED, np.stack([scenario.start, scenario.goal])))
    result = planning.plan(scenario, cost=_core.CostKind.SUM, time_limit=time_limit)
    if result.has_plan:
        seeds.append((SUM_SEED, np.asarray(result.waypoints)))
    return seeds


def refine_if_joint(scenario: Scenario, plan: Plan, cost_kind: str) -> Plan:
    """``plan`` refined from itself and the default seeds when it optimises the joint (P44) cost
    (the only cost refinement shortens), else ``plan`` unchanged: what ``mccd run`` and
    ``mccd plan --refine`` do."""
    if _core.CostKind(cost_kind) != _core.CostKind.JOINT:
        return plan
    refined, _ = refine_plan(scenario, plan, seeds=default_seeds(scenario))
    return refined


def refine_plan(
    scenario: Scenario,
    plan: Plan,
    *,
    seeds: list[tuple[str, np.ndarray]] | None = None,
    settings: RefineSettings | None = None,
) -> tuple[Plan, Refinement]:
    """Refines ``plan`` and every extra seed (name, waypoints), keeps the shortest result.

    The returned plan keeps ``plan``'s metadata, with the refined waypoints, their cost and gap and
    a ``refinement`` record (input planner and cost, iterations, time). Seeds that are not certified
    plans are skipped; ``plan`` itself must be one (InvalidInputError otherwise).
    """
    settings = RefineSettings() if settings is None else settings
    checker = scenario.step_checker()
    began = time.perf_counter()
    # Race: a few rounds from every seed (most of the gain comes in the first), then only the
    # shortest goes on to convergence.
    heats = dataclasses.replace(settings, max_iterations=min(RACE_ROUNDS, settings.max_iterations))
    best_name, best = plan.planner, refine(scenario, plan.waypoints, heats, checker=checker, shortcut=False)
    iterations = best.iterations
    for name, waypoints in seeds or []:
        if not bool(np.all(checker.valid_steps(waypoints))):
            continue
        candidate = refine(scenario, waypoints, heats, checker=checker, shortcut=False)
        iterations += candidate.iterations
        if candidate.cost < best.cost:
            best_name, best = name, candidate
    rest = settings.max_iterations - heats.max_iterations
    # The winner goes on where its heat stopped (a converged heat just gets its shortcut).
    final = dataclasses.replace(settings, max_iterations=max(1, rest))
    more = refine(scenario, best.waypoints, final, checker=checker)
    iterations += more.iterations
    if more.cost <= best.cost:
        best = more
    input_cost = _cost(plan.waypoints)
    if not best.cost < input_cost:  # never worse than the input
        best_name, best = plan.planner, Refinement(plan.waypoints, input_cost, input_cost, iterations, 0.0)
    record = {
        "input_planner": plan.planner,
        "input_cost": input_cost,
        "iterations": iterations,
        "time_s": time.perf_counter() - began,
        "seed": best_name,
    }
    bound = plan.lower_bound if plan.lower_bound is not None else planning.lower_bound(scenario, checker)
    refined = dataclasses.replace(
        plan,
        waypoints=best.waypoints,
        cost=best.cost,
        lower_bound=bound,
        gap=planning.optimality_gap(best.cost, bound),
        refinement=record,
    )
    return refined, best
