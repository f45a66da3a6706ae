"""Exact-arithmetic oracle and adversarial step generators for the certifier (tests and benchmarks).

Independent of the C++ code: the slack of every condition is evaluated exactly with
fractions.Fraction at chosen rational betas (the ends, a grid, and the beta where a generator
planted its contact). A negative exact slack is a proven violation, so a "valid" verdict on such
a step is a false valid. The float inputs are taken as exact rationals; the clearances r and the
deformation bound are the float values the checker was built with.
"""

from __future__ import annotations

import decimal
import math
import os
from dataclasses import dataclass, field
from fractions import Fraction as F

import numpy as np
import sympy

import mccd

DELTA, EPS, LAMBDA_MIN = 0.25, 0.5, 0.5


def fr(x: float) -> F:
    return F(float(x))


def orient(a, b, c) -> F:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def seg_dist_sq(p, a, b) -> F:
    """Exact squared distance from p to segment ab."""
    ab = (b[0] - a[0], b[1] - a[1])
    ap = (p[0] - a[0], p[1] - a[1])
    ll = ab[0] * ab[0] + ab[1] * ab[1]
    t = (ap[0] * ab[0] + ap[1] * ab[1]) / ll if ll else F(0)
    t = min(max(t, F(0)), F(1))
    dx, dy = ap[0] - t * ab[0], ap[1] - t * ab[1]
    return dx * dx + dy * dy


def overlap(a, b) -> bool:
    """Closed convex polygons a, b (vertex lists) intersect: no separating edge axis."""
    for p, q in ((a, b), (b, a)):
        n = len(p)
        for i in range(n):
            e0, e1 = p[i], p[(i + 1) % n]
            ax = (-(e1[1] - e0[1]), e1[0] - e0[0])
            pp = [v[0] * ax[0] + v[1] * ax[1] for v in p]
            qq = [v[0] * ax[0] + v[1] * ax[1] for v in q]
            if max(pp) < min(qq) or max(qq) < min(pp):
                return False
    return True


def dist_sq(a, b) -> F:
    if overlap(a, b):
        return F(0)
    best = None
    for p, q in ((a, b), (b, a)):
        for v in p:
            for k in range(len(q)):
                d = seg_dist_sq(v, q[k], q[(k + 1) % len(q)])
                best = d if best is None or d < best else best
    return best


def at(frm, to, beta: F):
    return [((1 - beta) * f[0] + beta * t[0], (1 - beta) * f[1] + beta * t[1]) for f, t in zip(frm, to, strict=True)]


@dataclass
class Case:
    """One adversarial step: initial triangles, NFZs, from/to configurations, planted betas."""

    generator: str
    initial: list
    nfzs: list
    frm: np.ndarray
    to: np.ndarray
    betas: list = field(default_factory=list)
    lambda_min: float = LAMBDA_MIN


def _slacks(case: Case, beta, num):
    """Yield each condition's slack at beta (distances squared): deformation, NFZ and pair values
    whose sign is the verdict. `num` converts a float input (Fraction for exact, float for the
    prefilter); the same code runs in both arithmetics."""
    m = case.frm.shape[0]
    # The bound certified (docs/safety.md#deformation-bound): lambda_min itself, exactly.
    c = num(case.lambda_min)
    r_nfz, r_pair = num(DELTA + EPS), num(DELTA + DELTA + EPS + EPS)
    tris = []
    for j in range(m):
        tris.append(
            [
                ((1 - beta) * num(f[0]) + beta * num(t[0]), (1 - beta) * num(f[1]) + beta * num(t[1]))
                for f, t in zip(case.frm[j], case.to[j], strict=True)
            ]
        )
    for j, t in enumerate(tris):
        t0 = [(num(p[0]), num(p[1])) for p in case.initial[j]]
        a, b = t0[1][0] - t0[0][0], t0[2][0] - t0[0][0]
        cc, d = t0[1][1] - t0[0][1], t0[2][1] - t0[0][1]
        det0 = a * d - b * cc
        inv = ((d / det0, -b / det0), (-cc / det0, a / det0))
        D = ((t[1][0] - t[0][0], t[2][0] - t[0][0]), (t[1][1] - t[0][1], t[2][1] - t[0][1]))
        Q = [[D[r][0] * inv[0][k] + D[r][1] * inv[1][k] for k in range(2)] for r in range(2)]
        det = Q[0][0] * Q[1][1] - Q[0][1] * Q[1][0]
        s_ = sum(Q[r][k] ** 2 for r in range(2) for k in range(2))
        yield "det", det, abs(Q[0][0] * Q[1][1]) + abs(Q[0][1] * Q[1][0])
        yield "s", s_ - 2 * c * c, s_ + 2 * c * c
        yield "quartic", det * det - c * c * s_ + c**4, det * det + c * c * s_ + c**4
        for v in case.nfzs:
            o = [(num(p[0]), num(p[1])) for p in v]
            scale = max(abs(x) for p in t + o for x in p) + 1
            yield "nfz", dist_sq(t, o) - r_nfz * r_nfz, scale * scale
        for k in range(j + 1, m):
            scale = max(abs(x) for p in t + tris[k] for x in p) + 1
            yield "pair", dist_sq(t, tris[k]) - r_pair * r_pair, scale * scale


_DECIMAL = decimal.Context(prec=60)


def _sqrt(x: F) -> decimal.Decimal:
    return _DECIMAL.divide(decimal.Decimal(x.numerator), decimal.Decimal(x.denominator)).sqrt(_DECIMAL)


@dataclass
class MarginError:
    """A certificate's margin against the exact slack at the same beta (m, or lambda for deformation)."""

    kind: str
    margin: float
    margin_lower: float
    exact: float
    scale: float

    @property
    def error(self) -> float:
        return abs(self.margin - self.exact)

    @property
    def lower_excess(self) -> float:
        """How far the proven lower bound lies above the exact slack (> 0 would be unsound)."""
        return self.margin_lower - self.exact


def margin_errors(case: Case, cert) -> list[MarginError]:
    """Every deformation, NFZ and cluster-pair margin of ``cert`` (a certificate of case.frm ->
    case.to) against the exact slack at its beta_at_min: the distance (exact squared, square root
    to 60 digits; 0 when the shapes touch or overlap) less the clearance, or the signed smallest
    singular value of Q less the bound (c = lambda_min)."""
    out = []
    c = fr(case.lambda_min)
    r_nfz, r_pair = fr(DELTA + EPS), fr(DELTA + DELTA + EPS + EPS)
    for cond in cert.conditions:
        kind = str(cond.kind)
        if kind == "airspace" or not math.isfinite(cond.margin):
            continue
        beta = fr(cond.beta_at_min)
        tri = at(
            [(fr(x), fr(y)) for x, y in case.frm[cond.cluster]],
            [(fr(x), fr(y)) for x, y in case.to[cond.cluster]],
            beta,
        )
        if kind == "deformation":
            t0 = [(fr(x), fr(y)) for x, y in case.initial[cond.cluster]]
            a, b = t0[1][0] - t0[0][0], t0[2][0] - t0[0][0]
            cc, d = t0[1][1] - t0[0][1], t0[2][1] - t0[0][1]
            det0 = a * d - b * cc
            inv = ((d / det0, -b / det0), (-cc / det0, a / det0))
            dd = ((tri[1][0] - tri[0][0], tri[2][0] - tri[0][0]), (tri[1][1] - tri[0][1], tri[2][1] - tri[0][1]))
            q = [[dd[r][0] * inv[0][k] + dd[r][1] * inv[1][k] for k in range(2)] for r in range(2)]
            det = q[0][0] * q[1][1] - q[0][1] * q[1][0]
            frob = sum(q[r][k] ** 2 for r in range(2) for k in range(2))
            # sigma_min^2 = (s - sqrt(s^2 - 4 det^2)) / 2, to 60 digits
            disc = _sqrt(frob * frob - 4 * det * det)
            s_dec = _DECIMAL.divide(decimal.Decimal(frob.numerator), decimal.Decimal(frob.denominator))
            sigma = _DECIMAL.multiply(_DECIMAL.subtract(s_dec, disc), decimal.Decimal("0.5")).sqrt(_DECIMAL)
            signed = sigma if det >= 0 else -sigma
            exact = float(signed - _DECIMAL.divide(decimal.Decimal(c.numerator), decimal.Decimal(c.denominator)))
            # Q's rounding comes from the coordinates times |D0^-1| as well as from |Q| itself.
            coordinates = max(abs(float(x)) for p in tri for x in p)
            scale = 1.0 + float(s_dec.sqrt(_DECIMAL)) + coordinates * max(abs(float(x)) for row in inv for x in row)
        else:
            if kind == "nfz":
                other = [(fr(x), fr(y)) for x, y in case.nfzs[cond.other]]
                r = r_nfz
            else:
                other = at(
                    [(fr(x), fr(y)) for x, y in case.frm[cond.other]],
                    [(fr(x), fr(y)) for x, y in case.to[cond.other]],
                    beta,
                )
                r = r_pair
            distance = _sqrt(dist_sq(tri, other))
            exact = float(distance - _DECIMAL.divide(decimal.Decimal(r.numerator), decimal.Decimal(r.denominator)))
            scale = 1.0 + max(abs(float(x)) for p in tri + other for x in p)
        out.append(MarginError(kind, cond.margin, cond.margin_lower, exact, scale))
    return out


def exact_violation(case: Case, grid: int = 2) -> tuple[bool, dict]:
    """(a violation is proven, where). Each slack is evaluated in floats first; only the ones not
    clearly positive there (within 1e-9 of their magnitude scale, far above float error) are
    evaluated again exactly, and only an exact negative value (exact zero for det) counts."""
    betas = sorted({F(k, grid) for k in range(grid + 1)} | {fr(b) for b in case.betas if 0 <= b <= 1})
    for beta in betas:
        floats = list(_slacks(case, float(beta), float))
        if all(v > 1e-9 * scale for _, v, scale in floats):
            continue
        for kind, v in ((k, v) for k, v, _ in _slacks(case, beta, fr)):
            if v < 0 or (kind == "det" and v == 0):
                return True, {"beta": beta, "kind": kind}
    return False, {}


def _nonnegative_on_unit(poly: sympy.Poly) -> bool:
    """p >= 0 on [0, 1], exactly. With p = c prod f_i^k_i (square-free factors), p has the sign of c
    times the odd-multiplicity factors' product O away from roots; O is square-free, so it changes
    sign at each of its roots: p >= 0 iff O has no root in the open interval and c O(1/2) > 0."""
    if poly.is_zero:
        return True
    coeff, factors = poly.sqf_list()
    odd = sympy.Poly(1, poly.gen, domain="QQ")
    for f, k in factors:
        if k % 2:
            odd = odd * f
    if odd.degree() > 0:
        inside = odd.count_roots(0, 1) - (odd.eval(0) == 0) - (odd.eval(1) == 0)
        if inside > 0:
            return False
    return coeff * odd.eval(sympy.Rational(1, 2)) > 0


def exact_deformation_holds(initial, frm3, to3, lambda_min: float) -> bool:
    """The deformation condition of one cluster over a whole step, exactly: for every beta in [0, 1],
    lambda1(Q(beta)) >= lambda_min and det Q(beta) > 0. Independent of the C++ (which works with
    D^T D - c^2 D0^T D0 and Sturm sequences): here Q = D D0^-1 with exact rationals, the conditions
    s - 2 c^2 >= 0 and det^2 - c^2 s + c^4 >= 0 (s = |Q|_F^2), and sympy's exact square-free
    factorisation and real-root counting for each polynomial in beta."""
    beta = sympy.Symbol("beta")
    q = lambda x: sympy.Rational(F(float(x)))  # noqa: E731 - every float is a rational
    t0 = [(q(x), q(y)) for x, y in initial]
    a, b = t0[1][0] - t0[0][0], t0[2][0] - t0[0][0]
    cc, d = t0[1][1] - t0[0][1], t0[2][1] - t0[0][1]
    det0 = a * d - b * cc
    inv = ((d / det0, -b / det0), (-cc / det0, a / det0))
    pts = [
        ((1 - beta) * q(f[0]) + beta * q(t[0]), (1 - beta) * q(f[1]) + beta * q(t[1]))
        for f, t in zip(frm3, to3, strict=True)
    ]
    dd = ((pts[1][0] - pts[0][0], pts[2][0] - pts[0][0]), (pts[1][1] - pts[0][1], pts[2][1] - pts[0][1]))
    qm = [[sympy.expand(dd[r][0] * inv[0][k] + dd[r][1] * inv[1][k]) for k in range(2)] for r in range(2)]
    det = sympy.expand(qm[0][0] * qm[1][1] - qm[0][1] * qm[1][0])
    s_ = sympy.expand(sum(qm[r][k] ** 2 for r in range(2) for k in range(2)))
    c = q(lambda_min)
    if not det.subs(beta, 0) > 0:
        return False
    trace_gap = sympy.Poly(s_ - 2 * c * c, beta, domain="QQ")
    quartic = sympy.Poly(sympy.expand(det * det - c * c * s_ + c**4), beta, domain="QQ")
    return _nonnegative_on_unit(trace_gap) and _nonnegative_on_unit(quartic)


def checker_for(case: Case) -> mccd.StepChecker:
    clusters = [mccd.ClusterSafety(np.asarray(t, float), case.lambda_min, DELTA, EPS) for t in case.initial]
    polys = [mccd.ConvexPolygon(np.asarray(v, float)) for v in case.nfzs]
    return mccd.StepChecker(mccd.SafetyProblem(mccd.Airspace(-1e300, 1e300, -1e300, 1e300), clusters, polys))


TRI = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]])
R_PAIR = 2 * (DELTA + EPS)
R_NFZ = DELTA + EPS


def _rot(theta: float) -> np.ndarray:
    return np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])


def gen_near_tangent(rng, scale):
    """Cluster 2 passes cluster 1's vertex at distance R_PAIR + gap exactly at mid-step."""
    gap = rng.choice([-1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-3]) * rng.uniform(0.5, 2)
    h = scale * rng.uniform(0.5, 2)
    beta = rng.uniform(0.1, 0.9)
    a = TRI + [0.0, 0.0]
    # cluster 2's bottom edge (y = y0) passes vertex (0, 4) of cluster 1 from left to right
    y = 4.0 + R_PAIR + gap
    b_mid = TRI + [-2.0, y]
    d = np.array([h, 0.0])
    frm = np.stack([a, b_mid - beta * d])
    to = np.stack([a, b_mid + (1 - beta) * d])
    return Case("near_tangent", [TRI, TRI], [], frm, to, [beta])


def gen_mid_cross(rng, scale):
    """Two clusters swap sides: apart at both ends, crossing only mid-step."""
    h = scale * rng.uniform(0.5, 2)
    off = rng.uniform(-1, 1)
    frm = np.stack([TRI + [-h, 0], TRI + [h, off]])
    to = np.stack([TRI + [h, 0], TRI + [-h, off]])
    return Case("mid_cross", [TRI, TRI], [], frm, to, [0.5])


def gen_nfz_edge_sweep(rng, scale):
    """A triangle edge sweeps past an NFZ corner at clearance R_NFZ + gap mid-step."""
    gap = rng.choice([-1e-7, 0.0, 1e-7, 1e-4]) * rng.uniform(0.5, 2)
    h = scale * rng.uniform(0.5, 2)
    beta = rng.uniform(0.1, 0.9)
    corner = np.array([2.0, 2.0 + R_NFZ + gap])  # above the hypotenuse x + y = 4 at distance ...
    # place NFZ so its lowest corner is at distance R_NFZ+gap from the hypotenuse at mid-step
    n = np.array([1.0, 1.0]) / np.sqrt(2)
    corner = np.array([2.0, 2.0]) + (R_NFZ + gap) * n
    nfz = [corner, corner + [3, 1], corner + [1, 3]]
    d = np.array([h, -h])  # slide along the hypotenuse direction
    frm = np.stack([TRI - beta * d])
    to = np.stack([TRI + (1 - beta) * d])
    return Case("nfz_edge_sweep", [TRI], [np.array(nfz)], frm, to, [beta])


def gen_sliver_jump(rng, scale):
    """A leader jumps over a sliver NFZ (width 1e-6 .. 1e-3) between the two waypoints."""
    w = 10 ** rng.uniform(-6, -3)
    h = scale * rng.uniform(0.5, 2) + 10
    nfz = np.array([[0.0, -50.0], [w, -50.0], [w, 50.0], [0.0, 50.0]])
    frm = np.stack([TRI + [-h / 2 - 5, 0]])
    to = np.stack([TRI + [h / 2 + 1, 0]])
    return Case("sliver_jump", [TRI], [nfz], frm, to, [0.5])


def gen_deformation_dip(rng, scale):
    """Affine motion whose lambda1 dips to lambda_min * (1 + gap) only mid-step."""
    gap = rng.choice([-1e-6, -1e-9, 0.0, 1e-9, 1e-6]) * rng.uniform(0.5, 2)
    lam_mid = LAMBDA_MIN * (1 + gap)
    # Q(beta) = diag(1, q(beta)) with q linear: q0 = 1 at start ... dipping is not possible with a
    # linear q; use Q0 = diag(1, 1) rotated vs Q1 = diag(1, 1) reflected-rotated: a shear path.
    # A shear Q(b) = [[1, k(b)], [0, 1]] has lambda1 = f(k); linear k from -K to K dips at b = 1/2.
    k_mid = 0.0
    # lambda1 of [[1,k],[0,1]] = (sqrt(k^2+4) - |k|)/2 : largest at k=0 (=1). Dip instead with
    # Q(b) = [[1, 0], [0, y(b)]] ... use Q(b) = R0 (1 - b) + R1 b for two rotations: the average of
    # rotations by +-phi is cos(phi) I: lambda1 = cos(phi) at b = 1/2.
    phi = float(np.arccos(lam_mid))
    del k_mid
    s = scale * rng.uniform(0.5, 2)
    shift0 = rng.uniform(-1, 1, 2) * s
    shift1 = shift0 + rng.uniform(-1, 1, 2) * s
    frm = np.stack([TRI @ _rot(phi).T + shift0])
    to = np.stack([TRI @ _rot(-phi).T + shift1])
    return Case("deformation_dip", [TRI], [], frm, to, [0.5])


def gen_flip(rng, scale):
    """The triangle flips (det Q changes sign) mid-step: one leader crosses the opposite edge."""
    s = scale * rng.uniform(0.5, 2)
    shift = rng.uniform(-1, 1, 2) * s
    frm = np.stack([TRI + shift])
    to_tri = TRI.copy()
    to_tri[2] = [rng.uniform(0, 4), -rng.uniform(0.1, 4)]
    to = np.stack([to_tri + shift + rng.uniform(-1, 1, 2) * s])
    return Case("flip", [TRI], [], frm, to, [0.5])


def gen_collinear_slide(rng, scale):
    """Two clusters with collinear edges at distance R_PAIR + gap slide along their common line."""
    gap = rng.choice([-1e-9, 0.0, 1e-9, 1e-6]) * rng.uniform(0.5, 2)
    h = scale * rng.uniform(0.5, 2)
    a = TRI
    b = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, -4.0]]) + [0.0, -(R_PAIR + gap)]
    frm = np.stack([a, b + [-h, 0]])
    to = np.stack([a, b + [h, 0]])
    return Case("collinear_slide", [TRI, np.array([[0.0, 0.0], [4.0, 0.0], [0.0, -4.0]])], [], frm, to, [0.5])


def gen_end_touch(rng, scale):
    """Long step whose end configuration is apart by R_PAIR + gap exactly (beta = 1 precision)."""
    gap = rng.choice([-3.4e-8, -1e-9, 0.0, 1e-9, 3.4e-8, 1e-5]) * rng.uniform(0.5, 2)
    h = scale * rng.uniform(0.5, 2)
    base = rng.uniform(-1, 1, 2) * scale
    a_to = TRI + base
    b_to = TRI + base + [4.0 + R_PAIR + gap, 0.0]  # b's left vertex line x = 4 + R + gap vs a's (4, 0)
    b_to = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]) + base + [4.0 + R_PAIR + gap, 0.0]
    a_from = a_to - [h, 0.3 * h]
    b_from = b_to + [h, -0.3 * h]
    reverse = rng.random() < 0.5
    frm, to = np.stack([a_from, b_from]), np.stack([a_to, b_to])
    if reverse:
        frm, to = to, frm
    return Case("end_touch", [TRI, np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])], [], frm, to, [0.0, 1.0])


def gen_random(rng, scale):
    """Random pairs of clusters and an NFZ near each other."""
    s = scale
    c1 = TRI @ _rot(rng.uniform(0, 0.3)).T + rng.uniform(-1, 1, 2) * s
    c2 = TRI @ _rot(rng.uniform(0, 0.3)).T + rng.uniform(-1, 1, 2) * s + [8, 0]
    frm = np.stack([c1, c2])
    to = frm + rng.uniform(-1, 1, (2, 1, 2)) * s
    nfz = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]) + rng.uniform(-1, 1, 2) * s + [4, 10]
    return Case("random", [TRI, TRI], [nfz], frm, to, [])


GENERATORS = [
    gen_near_tangent,
    gen_mid_cross,
    gen_nfz_edge_sweep,
    gen_sliver_jump,
    gen_deformation_dip,
    gen_flip,
    gen_collinear_slide,
    gen_end_touch,
    gen_random,
]
SCALES = [1e-3, 1.0, 1e2, 1e4, 1e5, 1e6]


@dataclass
class Tally:
    cases: int = 0
    violations: int = 0
    valid: int = 0
    undecided: int = 0
    false_valid: int = 0
    asymmetric: int = 0
    inconsistent: int = 0
    margins_checked: int = 0
    worst_margin_error: float = 0.0  # m (lambda for deformation), against the exact slack at beta_at_min
    worst_relative_margin_error: float = 0.0  # the same over the coordinate scale (1 + |largest coordinate|)
    worst_lower_excess: float = -math.inf  # max(margin_lower - exact): > 0 would be an unsound lower bound
    deformation_checked: int = 0  # deformation verdicts compared with the exact truth over the whole step
    deformation_wrong: int = 0  # ... that disagreed with it (either way: the verdict is exact)


def run_suite(
    n_cases: int,
    seed: int = 0,
    exact_every: int = 50,
    certify_every: int = 1,
    margin_every: int = 1,
    deformation_every: int = 0,
) -> dict[str, Tally]:
    """n_cases adversarial steps, both directions. The fast predicate runs on every step (symmetry,
    and the exact oracle on every step it says valid); the full certificate, whose margin search
    is ~1000x slower, on every certify_every-th step (symmetry and verdict/margin consistency).
    The oracle also runs on every exact_every-th step to count the violations planted, and the
    certificate's margins are compared with the exact slacks on every margin_every-th certified step,
    and (deformation_every > 0) every deformation verdict of every deformation_every-th certified
    step with the exact truth over the whole step (exact_deformation_holds)."""
    rng = np.random.default_rng(seed)
    tallies: dict[str, Tally] = {g.__name__[4:]: Tally() for g in GENERATORS}
    for i in range(n_cases):
        gen = GENERATORS[i % len(GENERATORS)]
        case = gen(rng, SCALES[(i // len(GENERATORS)) % len(SCALES)])
        tally = tallies[case.generator]
        ch = checker_for(case)
        fast = ch.is_valid_step(case.frm, case.to)
        fast_back = ch.is_valid_step(case.to, case.frm)
        said_valid = fast or fast_back
        tally.cases += 1
        tally.valid += fast
        asymmetric = fast != fast_back
        if i % certify_every == 0:
            cert = ch.certify_step(case.frm, case.to)
            back = ch.certify_step(case.to, case.frm)
            said_valid = said_valid or cert.valid or back.valid
            asymmetric = asymmetric or cert.valid != back.valid or (cert.valid and not fast)
            tally.undecided += any(not c.satisfied and not c.decided for c in cert.conditions)
            tally.inconsistent += bool(cert.inconsistency or back.inconsistency)
            if deformation_every and i % (certify_every * deformation_every) == 0:
                for cond in cert.conditions:
                    if cond.kind == "deformation":
                        j = cond.cluster
                        truth = exact_deformation_holds(case.initial[j], case.frm[j], case.to[j], case.lambda_min)
                        tally.deformation_checked += 1
                        tally.deformation_wrong += cond.satisfied != truth
            if i % margin_every == 0:
                for e in margin_errors(case, cert):
                    tally.margins_checked += 1
                    tally.worst_margin_error = max(tally.worst_margin_error, e.error)
                    tally.worst_relative_margin_error = max(tally.worst_relative_margin_error, e.error / e.scale)
                    tally.worst_lower_excess = max(tally.worst_lower_excess, e.lower_excess)
        tally.asymmetric += asymmetric
        # A false valid needs a "valid" somewhere: the oracle runs on every such step.
        if said_valid or i % exact_every == 0:
            violated, _ = exact_violation(case)
            tally.violations += violated
            tally.false_valid += violated and said_valid
    return tallies


def long_mode() -> bool:
    return os.environ.get("MCCD_LONG") == "1"
