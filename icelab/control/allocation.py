"""Control allocation: turn a moment (angular-acceleration) increment into effector deflections.

Pure functions and frozen objects. Every allocator is a callable

    allocate(B, d_nu, delta0_deg, box) -> delta_deg

with B (3, m) rad/s^2 per deg, d_nu (3,) the desired increment in rad/s^2, delta0_deg (m,) the deflections the
increment is taken from, and box = (lo, hi) the admissible deflections (position limits intersected with the
rate limits over one step, `admissible_box`). ALLOCATORS maps the config name (`controller.indipi.allocator`) to
a builder that freezes what the allocator may know of the ADP's cost (`AllocationCost`) into it:

- ``pinv``: delta0 + B^+ d_nu, clipped (knows neither R nor the limits beyond the final clip);
- ``rpi``: redistributed pseudo-inverse, R-weighted (knows R's weights and the box);
- ``wls``: weighted least squares over the box by an active-set method (knows R, its origin and the box).

One law: each allocator is a compiled function (``*_into``, numba) that INDIPI's law (icelab.control.indipi) calls
on both engines; the functions above are their readable entry points on numpy arrays. Effector counts come
from the arrays' shapes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from icelab import schema
from icelab.aero.kernels import njit
from icelab.choices import AXIS_WEIGHTS
from icelab.control.registry import ALLOCATORS

Box = tuple[np.ndarray, np.ndarray]
WLS_MAX_ITER = 100  # active-set iterations (Härkegård's default); the iterate is feasible whenever it stops
PINV_RCOND = 1e-10


@dataclass(frozen=True)
class EffectorLimits:
    """Position limits (deg) and rate limits (deg/s) of the effectors, schema order."""

    lo_deg: np.ndarray
    hi_deg: np.ndarray
    rate_dps: np.ndarray

    @classmethod
    def from_schema(cls) -> EffectorLimits:
        return cls(
            lo_deg=np.array(schema.EFFECTOR_MIN_DEG),
            hi_deg=np.array(schema.EFFECTOR_MAX_DEG),
            rate_dps=np.array(schema.EFFECTOR_RATE_DPS),
        )


@dataclass(frozen=True)
class AllocationCost:
    """What an allocator may know of the ADP's cost, eq. (31): delta^T R delta, delta measured from delta_p.

    R_deg (m,): diag R per deg^2 (R * unit^2, unit = 1 for `adp.delta_units=deg`, pi/180 for rad).
    delta_p_deg (m,): the cost origin (trim, or zeros with `adp.delta_origin=zero`).
    gamma: weight of the moment error relative to mean(R_deg) (`indipi.wls_gamma`).
    axis_weight: W_v, `control_power` (1 / ||B_i||) or `equal` (1 / mean_i ||B_i||), `axis_weights`.
    """

    R_deg: np.ndarray
    delta_p_deg: np.ndarray
    gamma: float = 1e6
    axis_weight: str = "control_power"


def admissible_box(limits: EffectorLimits, prev_cmd_deg: np.ndarray | None, dt_s: float) -> Box:
    """(lo, hi): position limits, intersected with prev_cmd +- rate * dt when a previous command is given
    (admissible_box_into)."""
    if prev_cmd_deg is None:
        return limits.lo_deg, limits.hi_deg
    lo, hi = np.empty(len(prev_cmd_deg)), np.empty(len(prev_cmd_deg))
    admissible_box_into(_f(limits.lo_deg), _f(limits.hi_deg), _f(limits.rate_dps), _f(prev_cmd_deg), float(dt_s),
                        lo, hi)  # fmt: skip
    return lo, hi


def _f(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def pinv_allocate(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: Box) -> np.ndarray:
    """Pure pseudo-inverse: delta = clip(delta0 + B^+ d_nu), B^+ = Moore-Penrose (min 2-norm, deg), by pinv_into.

    No redistribution: a clipped effector's share of d_nu is lost (the classic pseudo-inverse behaviour).
    """
    u = np.empty(B.shape[1])
    pinv_into(_f(B), _f(d_nu), _f(delta0_deg), _f(box[0]), _f(box[1]), u)
    return u


def rpi_allocate(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: Box, R_deg: np.ndarray) -> np.ndarray:
    """Redistributed pseudo-inverse, R-weighted (rpi_into)."""
    u = np.empty(B.shape[1])
    rpi_into(_f(B), _f(d_nu), _f(delta0_deg), _f(box[0]), _f(box[1]), _f(R_deg), u)
    return u


def axis_weights(B: np.ndarray, mode: str) -> np.ndarray:
    """W_v (3,) per rad/s^2: moment errors in 'deg of effector' (1 / ||B_i||) or one weight for all axes."""
    if mode not in AXIS_WEIGHTS:
        raise ValueError(f"axis weight must be one of {AXIS_WEIGHTS}, not {mode!r}")
    w = np.empty(3)
    axis_weights_into(_f(B), AXIS_WEIGHTS.index(mode), w)
    return w


def wls_problem(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, cost: AllocationCost):
    """(A, b) with ||A delta - b||^2 = gamma mean(R) ||W_v (B (delta - delta0) - d_nu)||^2
    + (delta - delta_p)^T R (delta - delta_p), by wls_problem_into."""
    m = B.shape[1]
    A, b = np.zeros((3 + m, m)), np.empty(3 + m)
    mode = AXIS_WEIGHTS.index(cost.axis_weight)
    wls_problem_into(_f(B), _f(d_nu), _f(delta0_deg), _f(cost.R_deg), _f(cost.delta_p_deg), float(cost.gamma), mode,
                     A, b)  # fmt: skip
    return A, b


def active_set_lsq(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, u0: np.ndarray) -> np.ndarray:
    """min ||A u - b|| over lo <= u <= hi (A of full column rank), by active_set_into."""
    u = np.empty(A.shape[1])
    active_set_into(_f(A), _f(b), _f(lo), _f(hi), _f(u0), u)
    return u


def wls_allocate(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: Box, cost: AllocationCost) -> np.ndarray:
    """Weighted least squares over the box (module docstring, `wls_problem`), started at clip(delta0): wls_into."""
    u = np.empty(B.shape[1])
    mode = AXIS_WEIGHTS.index(cost.axis_weight)
    wls_into(_f(B), _f(d_nu), _f(delta0_deg), _f(box[0]), _f(box[1]), _f(cost.R_deg), _f(cost.delta_p_deg),
             float(cost.gamma), mode, u)  # fmt: skip
    return u


# The compiled laws (numba): both engines call these; `.py_func` steps through them in a debugger. Shapes come
# from the arrays (m effectors = B.shape[1]). The numpy formulations they replaced are oracles in tests/.

AXIS_CONTROL_POWER = AXIS_WEIGHTS.index("control_power")
GRAM_COND_MIN = 1e-6  # det(G) / trace(G)^3 <= lambda_min / lambda_max of G = B B^T: below, use the SVD


@njit(cache=True, inline="always")
def box_bounds(lo_lim, hi_lim, rate, prev, dt):
    """One effector's admissible (lo, hi): its position limits intersected with prev +- rate * dt."""
    lo = max(lo_lim, prev - rate * dt)
    return lo, max(min(hi_lim, prev + rate * dt), lo)


@njit(cache=True)
def admissible_box_into(lo_lim, hi_lim, rate, prev, dt, lo, hi):
    """admissible_box into (lo, hi), by box_bounds."""
    for j in range(lo.shape[0]):
        lo[j], hi[j] = box_bounds(lo_lim[j], hi_lim[j], rate[j], prev[j], dt)


@njit(cache=True)
def min_norm_step(B, r, out):
    """out = B^+ r for a 3 x m B of full row rank, in closed form: B^T y with (B B^T) y = r (Cramer's rule).

    The same as the pseudo-inverse up to rounding of order eps * cond(B B^T); returns False (out untouched)
    when B B^T is too ill-conditioned for that (cond > 1 / GRAM_COND_MIN), for the caller's SVD."""
    g00 = g01 = g02 = g11 = g12 = g22 = 0.0
    for j in range(B.shape[1]):
        b0, b1, b2 = B[0, j], B[1, j], B[2, j]
        g00 += b0 * b0
        g01 += b0 * b1
        g02 += b0 * b2
        g11 += b1 * b1
        g12 += b1 * b2
        g22 += b2 * b2
    c00, c01, c02 = g11 * g22 - g12 * g12, g02 * g12 - g01 * g22, g01 * g12 - g02 * g11
    det = g00 * c00 + g01 * c01 + g02 * c02
    tr = g00 + g11 + g22
    if not (tr > 0.0 and det > GRAM_COND_MIN * tr * tr * tr):
        return False
    c11, c12, c22 = g00 * g22 - g02 * g02, g01 * g02 - g00 * g12, g00 * g11 - g01 * g01
    y0 = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det
    y1 = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det
    y2 = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det
    for j in range(B.shape[1]):
        out[j] = B[0, j] * y0 + B[1, j] * y1 + B[2, j] * y2
    return True


@njit(cache=True, inline="always")  # inlined into the fused loop: a call passing its arrays costs ~0.3 us
def pinv_into(B, d_nu, pos, lo, hi, u):
    """pinv_allocate into u: clip(pos + B^+ d_nu) to [lo, hi]; B^+ d_nu by min_norm_step, or by the SVD
    pseudo-inverse (rcond PINV_RCOND) when B is near rank-deficient."""
    m = B.shape[1]
    if not min_norm_step(B, d_nu, u):
        Bp = np.linalg.pinv(B, rcond=PINV_RCOND)
        for j in range(m):
            u[j] = Bp[j, 0] * d_nu[0] + Bp[j, 1] * d_nu[1] + Bp[j, 2] * d_nu[2]
    for j in range(m):
        u[j] = min(max(pos[j] + u[j], lo[j]), hi[j])


@njit(cache=True)
def rpi_into(B, d_nu, pos, lo, hi, R, u):
    """Redistributed pseudo-inverse, R-weighted, into u: Delta = S (B S)^+ r with S = R^-1/2 minimises
    Delta^T R Delta subject to B Delta = r (Delta = delta - pos). The effectors that leave the box are clipped
    and fixed, the moment they no longer deliver is redistributed over the free ones; repeat until none leaves
    the box or none is free. With R = r I and nothing saturated it is pinv_allocate."""
    m = B.shape[1]
    s = 1.0 / np.sqrt(R)
    u[:] = pos
    fixed = np.zeros(m, dtype=np.bool_)
    for _ in range(m):
        free = np.flatnonzero(~fixed)
        if free.size == 0:
            break
        r = d_nu.copy()
        for j in range(m):
            if fixed[j]:
                for i in range(3):
                    r[i] -= B[i, j] * (u[j] - pos[j])
        M = np.empty((3, free.size))
        for k in range(free.size):
            for i in range(3):
                M[i, k] = B[i, free[k]] * s[free[k]]
        P = np.linalg.pinv(M, rcond=PINV_RCOND)
        out = False
        for k in range(free.size):
            j = free[k]
            c = pos[j] + s[j] * (P[k, 0] * r[0] + P[k, 1] * r[1] + P[k, 2] * r[2])
            if c < lo[j] or c > hi[j]:
                fixed[j] = True
                out = True
            u[j] = min(max(c, lo[j]), hi[j])
        if not out:
            break


@njit(cache=True)
def axis_weights_into(B, mode, w):
    """W_v into w (3,): 1 / ||B_i|| (mode AXIS_CONTROL_POWER) or 1 / mean_i ||B_i||, floored at 1e-12 of the
    largest row norm."""
    norms = np.empty(3)
    for i in range(3):
        acc = 0.0
        for j in range(B.shape[1]):
            acc += B[i, j] * B[i, j]
        norms[i] = math.sqrt(acc)
    floor = max(1e-12 * norms.max(), 2.2250738585072014e-308)
    if mode == AXIS_CONTROL_POWER:
        w[:] = 1.0 / np.maximum(norms, floor)
    else:
        w[:] = 1.0 / max(norms.mean(), floor)


@njit(cache=True)
def wls_problem_into(B, d_nu, pos, R, dp, gamma, axis_mode, A, b):
    """The stacked WLS problem into A (3 + m, m, zeros off the pattern) and b (3 + m,): ||A delta - b||^2 =
    gamma mean(R) ||W_v (B (delta - pos) - d_nu)||^2 + (delta - dp)^T R (delta - dp). axis_mode: an
    AXIS_WEIGHTS index."""
    m = B.shape[1]
    w = np.empty(3)
    axis_weights_into(B, axis_mode, w)
    g = math.sqrt(gamma * R.mean()) * w
    for i in range(3):
        acc = d_nu[i]
        for j in range(m):
            A[i, j] = g[i] * B[i, j]
            acc += B[i, j] * pos[j]
        b[i] = g[i] * acc
    for j in range(m):
        r = math.sqrt(R[j])
        A[3 + j, j] = r
        b[3 + j] = r * dp[j]


@njit(cache=True)
def wls_into(B, d_nu, pos, lo, hi, R, dp, gamma, axis_mode, u):
    """wls_allocate into u: the stacked problem of wls_problem_into, then active_set_into from clip(pos)."""
    m = B.shape[1]
    A = np.zeros((3 + m, m))
    b = np.empty(3 + m)
    wls_problem_into(B, d_nu, pos, R, dp, gamma, axis_mode, A, b)
    active_set_into(A, b, lo, hi, pos, u)


@njit(cache=True)
def _atv(A, v):
    """A^T v."""
    out = np.zeros(A.shape[1])
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            out[j] += A[i, j] * v[i]
    return out


@njit(cache=True)
def active_set_into(A, b, lo, hi, u0, u):
    """min ||A u - b|| over lo <= u <= hi (A of full column rank) into u, by the primal active-set method of
    Härkegård (2002), "Efficient active set algorithms for solving constrained least squares problems in
    aircraft control allocation", CDC. Working set ws: -1 at lo, +1 at hi, 0 free. Starts from clip(u0); stops
    when every multiplier ws_i (A^T (b - A u))_i is >= -tol (after WLS_MAX_ITER, the feasible iterate)."""
    n, m = A.shape
    for j in range(m):
        u[j] = min(max(u0[j], lo[j]), hi[j])
    ws = np.zeros(m, dtype=np.int64)
    for j in range(m):
        ws[j] = -1 if u[j] <= lo[j] else (1 if u[j] >= hi[j] else 0)
    Aa = np.abs(A)
    tol = 1e-13 * np.max(_atv(Aa, np.abs(b) + Aa @ np.maximum(np.abs(lo), np.abs(hi))))
    p = np.empty(m)
    for _ in range(WLS_MAX_ITER):
        d = b - A @ u
        free = np.flatnonzero(ws == 0)
        p[:] = 0.0
        if free.size:
            Af = np.empty((n, free.size))
            for k in range(free.size):
                Af[:, k] = A[:, free[k]]
            pf = np.linalg.lstsq(Af, d)[0]
            for k in range(free.size):
                p[free[k]] = pf[k]
        feasible = True
        for k in range(free.size):
            j = free[k]
            if not (lo[j] <= u[j] + p[j] <= hi[j]):
                feasible = False
        if feasible:
            for j in range(m):
                u[j] += p[j]
            lam = ws * _atv(A, b - A @ u)
            i = np.argmin(lam)
            if lam[i] >= -tol:
                return
            ws[i] = 0
            continue
        # step to the first bound on the way, and add it to the working set
        dist = np.ones(m)
        for k in range(free.size):
            j = free[k]
            if p[j] < 0.0:
                dist[j] = (lo[j] - u[j]) / p[j]
            elif p[j] > 0.0:
                dist[j] = (hi[j] - u[j]) / p[j]
        i = np.argmin(dist)
        a = dist[i]
        for j in range(m):
            u[j] += a * p[j]
        u[i] = lo[i] if p[i] < 0.0 else hi[i]
        ws[i] = -1 if p[i] < 0.0 else 1
    for j in range(m):
        u[j] = min(max(u[j], lo[j]), hi[j])


@dataclass(frozen=True)
class RPIAllocator:
    """rpi_allocate with R frozen in."""

    cost: AllocationCost
    name: ClassVar[str] = "rpi"

    def __call__(self, B, d_nu, delta0_deg, box):
        return rpi_allocate(B, d_nu, delta0_deg, box, self.cost.R_deg)


@dataclass(frozen=True)
class WLSAllocator:
    """wls_allocate with R, delta_p, gamma and W_v frozen in."""

    cost: AllocationCost
    name: ClassVar[str] = "wls"

    def __call__(self, B, d_nu, delta0_deg, box):
        return wls_allocate(B, d_nu, delta0_deg, box, self.cost)


Allocator = Callable[[np.ndarray, np.ndarray, np.ndarray, Box], np.ndarray]

# The registry lives in icelab.control.registry (config validation reads its names without importing this module).
ALLOCATORS.update(
    {
        "pinv": lambda cost: pinv_allocate,
        "rpi": RPIAllocator,
        "wls": WLSAllocator,
    }
)


def make_allocator(name: str, cost: AllocationCost) -> Allocator:
    """The allocator registered as `name`, with what it may know of the cost frozen in."""
    try:
        build = ALLOCATORS[name]
    except KeyError:
        raise ValueError(f"unknown allocator {name!r}; known: {sorted(ALLOCATORS)}") from None
    if cost.axis_weight not in AXIS_WEIGHTS:
        raise ValueError(f"controller.indipi.wls_axis_weight must be one of {AXIS_WEIGHTS}, not {cost.axis_weight!r}")
    if not (np.all(cost.R_deg > 0) and cost.gamma > 0):
        raise ValueError("allocation weights R and gamma must be > 0")
    return build(cost)
