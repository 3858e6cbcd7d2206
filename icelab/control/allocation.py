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
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from icelab import schema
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
    """(lo, hi): position limits, intersected with prev_cmd +- rate * dt when a previous command is given."""
    if prev_cmd_deg is None:
        return limits.lo_deg, limits.hi_deg
    lo = np.maximum(limits.lo_deg, prev_cmd_deg - limits.rate_dps * dt_s)
    hi = np.minimum(limits.hi_deg, prev_cmd_deg + limits.rate_dps * dt_s)
    return lo, np.maximum(hi, lo)


def clip_to_box(delta_deg: np.ndarray, box: Box) -> np.ndarray:
    return np.minimum(np.maximum(delta_deg, box[0]), box[1])


def pinv_allocate(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: Box) -> np.ndarray:
    """Pure pseudo-inverse: delta = clip(delta0 + B^+ d_nu), B^+ = Moore-Penrose (min 2-norm, deg).

    No redistribution: a clipped effector's share of d_nu is lost (the classic pseudo-inverse behaviour).
    """
    return clip_to_box(delta0_deg + np.linalg.pinv(B, rcond=PINV_RCOND) @ d_nu, box)


def rpi_allocate(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: Box, R_deg: np.ndarray) -> np.ndarray:
    """Redistributed pseudo-inverse, R-weighted: Delta = S (B S)^+ r with S = R^-1/2 minimises Delta^T R Delta
    subject to B Delta = r (Delta = delta - delta0). The effectors that leave the box are clipped and fixed, the
    moment they no longer deliver is redistributed over the free ones; repeat until none leaves the box or none
    is free. With R = r I and nothing saturated it is pinv_allocate.
    """
    lo, hi = box
    s = 1.0 / np.sqrt(R_deg)
    delta = np.array(delta0_deg, dtype=float)
    fixed = np.zeros(B.shape[1], dtype=bool)
    while not fixed.all():
        free = np.flatnonzero(~fixed)
        r = d_nu - B[:, fixed] @ (delta[fixed] - delta0_deg[fixed])
        cand = delta0_deg[free] + s[free] * (np.linalg.pinv(B[:, free] * s[free], rcond=PINV_RCOND) @ r)
        out = (cand < lo[free]) | (cand > hi[free])
        delta[free] = np.minimum(np.maximum(cand, lo[free]), hi[free])
        if not out.any():
            break
        fixed[free[out]] = True
    return delta


def axis_weights(B: np.ndarray, mode: str) -> np.ndarray:
    """W_v (3,) per rad/s^2: moment errors in 'deg of effector' (1 / ||B_i||) or one weight for all axes."""
    norms = np.sqrt(np.sum(B * B, axis=1))
    floor = max(1e-12 * float(np.max(norms)), np.finfo(float).tiny)
    if mode == "control_power":
        return 1.0 / np.maximum(norms, floor)
    if mode == "equal":
        return np.full(3, 1.0 / max(float(np.mean(norms)), floor))
    raise ValueError(f"axis weight must be one of {AXIS_WEIGHTS}, not {mode!r}")


def wls_problem(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, cost: AllocationCost):
    """(A, b) with ||A delta - b||^2 = gamma mean(R) ||W_v (B (delta - delta0) - d_nu)||^2
    + (delta - delta_p)^T R (delta - delta_p)."""
    g = np.sqrt(cost.gamma * float(np.mean(cost.R_deg))) * axis_weights(B, cost.axis_weight)
    r = np.sqrt(cost.R_deg)
    A = np.vstack([g[:, None] * B, np.diag(r)])
    b = np.concatenate([g * (d_nu + B @ delta0_deg), r * cost.delta_p_deg])
    return A, b


def active_set_lsq(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, u0: np.ndarray) -> np.ndarray:
    """min ||A u - b|| over lo <= u <= hi (A of full column rank) by the primal active-set method of
    Härkegård (2002), "Efficient active set algorithms for solving constrained least squares problems in
    aircraft control allocation", CDC. Working set ws: -1 at lo, +1 at hi, 0 free. Starts from clip(u0); stops
    when every multiplier ws_i (A^T (b - A u))_i is >= -tol (after WLS_MAX_ITER, the feasible iterate).
    """
    u = np.minimum(np.maximum(u0, lo), hi)
    ws = np.where(u <= lo, -1, np.where(u >= hi, 1, 0))
    tol = 1e-13 * float(np.max(np.abs(A).T @ (np.abs(b) + np.abs(A) @ np.maximum(np.abs(lo), np.abs(hi)))))
    for _ in range(WLS_MAX_ITER):
        d = b - A @ u
        free = np.flatnonzero(ws == 0)
        p = np.zeros_like(u)
        if free.size:
            p[free] = np.linalg.lstsq(A[:, free], d, rcond=None)[0]
        u_opt = u + p
        if np.all((u_opt[free] >= lo[free]) & (u_opt[free] <= hi[free])):
            u = u_opt
            lam = ws * (A.T @ (b - A @ u))
            i = int(np.argmin(lam))
            if lam[i] >= -tol:
                return u
            ws[i] = 0
            continue
        # step to the first bound on the way, and add it to the working set
        dist = np.ones_like(u)
        neg, pos = free[p[free] < 0.0], free[p[free] > 0.0]
        dist[neg] = (lo[neg] - u[neg]) / p[neg]
        dist[pos] = (hi[pos] - u[pos]) / p[pos]
        i = int(np.argmin(dist))
        u = u + dist[i] * p
        u[i] = lo[i] if p[i] < 0.0 else hi[i]
        ws[i] = -1 if p[i] < 0.0 else 1
    return np.minimum(np.maximum(u, lo), hi)


def wls_allocate(B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: Box, cost: AllocationCost) -> np.ndarray:
    """Weighted least squares over the box (module docstring, `wls_problem`), started at clip(delta0)."""
    A, b = wls_problem(B, d_nu, delta0_deg, cost)
    return active_set_lsq(A, b, box[0], box[1], delta0_deg)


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
