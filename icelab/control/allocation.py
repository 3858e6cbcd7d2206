"""Control allocation: turn a moment (angular-acceleration) increment into effector deflections.

Pure functions and frozen objects. Every allocator has the signature

    allocate(B, d_nu, delta0_deg, box) -> delta_deg

with B (3, m) rad/s^2 per deg, d_nu (3,) the desired increment in rad/s^2, delta0_deg (m,) the deflections the
increment is taken from, and box = (lo, hi) the admissible deflections (position limits intersected with the
rate limits over one step, `admissible_box`). New allocators (WLS, redistributed pseudo-inverse) register in
ALLOCATORS under their config name (`controller.indipi.allocator`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from icelab import schema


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


def admissible_box(
    limits: EffectorLimits, prev_cmd_deg: np.ndarray | None, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi): position limits, intersected with prev_cmd +- rate * dt when a previous command is given."""
    if prev_cmd_deg is None:
        return limits.lo_deg, limits.hi_deg
    lo = np.maximum(limits.lo_deg, prev_cmd_deg - limits.rate_dps * dt_s)
    hi = np.minimum(limits.hi_deg, prev_cmd_deg + limits.rate_dps * dt_s)
    return lo, np.maximum(hi, lo)


def clip_to_box(delta_deg: np.ndarray, box: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    return np.minimum(np.maximum(delta_deg, box[0]), box[1])


def pinv_allocate(
    B: np.ndarray, d_nu: np.ndarray, delta0_deg: np.ndarray, box: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """Pure pseudo-inverse: delta = clip(delta0 + B^+ d_nu), B^+ = Moore-Penrose (min 2-norm, deg).

    No redistribution: a clipped effector's share of d_nu is lost (the classic pseudo-inverse behaviour).
    """
    return clip_to_box(delta0_deg + np.linalg.pinv(B, rcond=1e-10) @ d_nu, box)


Allocator = Callable[[np.ndarray, np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]], np.ndarray]

ALLOCATORS: dict[str, Allocator] = {"pinv": pinv_allocate}


def get_allocator(name: str) -> Allocator:
    try:
        return ALLOCATORS[name]
    except KeyError:
        raise ValueError(f"unknown allocator {name!r}; known: {sorted(ALLOCATORS)}") from None
