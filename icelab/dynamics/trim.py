"""Trim: level (or steady climbing) flight at a given V and h.

Unknowns: alpha, thrust and the deflections (the ICE's 11, or another aircraft's effectors). Equations:
V_dot = gamma_dot = beta_dot = p_dot = q_dot = r_dot = 0 with beta = mu = p = q = r = 0. Among the deflection
sets that satisfy them we take the one of minimum Euclidean norm (deg), within the position limits: Newton
steps on the linearised equality constraints, each solving the minimum-norm KKT system, with surfaces that
would cross a limit held there.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from icelab import schema
from icelab.dynamics.plant import Plant, plant_derivative
from icelab.layout import PQR, X
from icelab.units import DEG

RESIDUAL_ROWS = (0, 2, 4, 6, 7, 8)  # V, beta, gamma, p, q, r derivatives


@dataclass(frozen=True)
class TrimPoint:
    alpha_deg: float
    beta_deg: float
    mu_deg: float
    V_fps: float
    h_ft: float
    gamma_deg: float
    thrust_lbf: float
    delta_deg: dict[str, float]
    residual_norm: float
    iterations: int

    @property
    def delta(self) -> np.ndarray:
        return np.array(list(self.delta_deg.values()))  # the plant's effector order (schema.EFFECTORS for the ICE)

    def state(self) -> np.ndarray:
        """The trimmed plant state vector (schema layout)."""
        return make_state(
            self.V_fps,
            self.alpha_deg * DEG,
            self.beta_deg * DEG,
            self.mu_deg * DEG,
            self.gamma_deg * DEG,
            0.0,
            np.zeros(3),
            self.h_ft,
            self.delta,
        )

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("iterations")
        return d


def make_state(V_fps, alpha, beta, mu, gamma, chi, pqr_rps, h_ft, delta_deg) -> np.ndarray:
    delta_deg = np.asarray(delta_deg, dtype=float)
    x = np.zeros(schema.N_RIGID + 2 * delta_deg.size)
    x[X.V_fps : X.chi_rad + 1] = (V_fps, alpha, beta, mu, gamma, chi)
    x[PQR] = pqr_rps
    x[X.h_ft] = h_ft
    x[schema.act_slices(delta_deg.size)[0]] = delta_deg
    return x


def _residual(z: np.ndarray, plant: Plant, V: float, h: float, gamma: float) -> np.ndarray:
    delta = z[2:]
    x = make_state(V, z[0], 0.0, 0.0, gamma, 0.0, np.zeros(3), h, delta)
    xdot = plant_derivative(x, delta, z[1], np.zeros(3), plant)
    return xdot[list(RESIDUAL_ROWS)]


def _jacobian(z: np.ndarray, plant: Plant, V: float, h: float, gamma: float) -> np.ndarray:
    steps = np.concatenate([[1e-6, 1e-2], np.full(z.size - 2, 1e-5)])
    A = np.empty((len(RESIDUAL_ROWS), z.size))
    for j, s in enumerate(steps):
        zp, zm = z.copy(), z.copy()
        zp[j] += s
        zm[j] -= s
        A[:, j] = (_residual(zp, plant, V, h, gamma) - _residual(zm, plant, V, h, gamma)) / (2 * s)
    return A


def _min_norm_step(z, r, A, held):
    """Solve min 0.5 ||delta_free||^2 s.t. A (z_new - z) = -r, with held deflections fixed."""
    free = np.concatenate([[True, True], ~held])
    n = int(free.sum())
    H = np.zeros((n, n))
    H[2:, 2:] = np.eye(n - 2)  # alpha and thrust carry no cost
    Af = A[:, free]
    rhs = np.concatenate([np.zeros(n), Af @ z[free] - r])
    rhs[2:n] = 0.0
    K = np.block([[H, Af.T], [Af, np.zeros((Af.shape[0], Af.shape[0]))]])
    sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
    z_new = z.copy()
    z_new[free] = sol[:n]
    return z_new


def trim(
    plant: Plant, V_fps: float, h_ft: float, gamma_deg: float = 0.0, tol: float = 1e-11, max_iter: int = 60
) -> TrimPoint:
    """Trim the plant; raises RuntimeError if no trim is found within the limits.

    residual_norm is the 2-norm of the 9 rigid-body rates (V, alpha, beta, mu, gamma, chi, p, q, r) in
    ft/s^2, rad/s and rad/s^2.
    """
    lo, hi = plant.act.lo, plant.act.hi
    gamma = gamma_deg * DEG
    z = np.concatenate([[3.0 * DEG, 5000.0], np.clip(np.zeros(lo.size), lo, hi)])
    held = np.zeros(lo.size, dtype=bool)
    for it in range(1, max_iter + 1):
        r = _residual(z, plant, V_fps, h_ft, gamma)
        if np.linalg.norm(r) < tol and it > 2:
            break
        z_new = _min_norm_step(z, r, _jacobian(z, plant, V_fps, h_ft, gamma), held)
        d = z_new[2:]
        crossing = (d < lo - 1e-12) | (d > hi + 1e-12)
        if crossing.any():
            held |= crossing
            z_new[2:] = np.clip(d, lo, hi)
        z = z_new
    x = make_state(V_fps, z[0], 0.0, 0.0, gamma, 0.0, np.zeros(3), h_ft, z[2:])
    residual = float(np.linalg.norm(plant_derivative(x, z[2:], z[1], np.zeros(3), plant)[:9]))
    a_lo, a_hi = plant.aero.alpha_range_deg
    if not a_lo <= z[0] / DEG <= a_hi:  # a "trim" outside the tables is an extrapolation artefact
        raise RuntimeError(
            f"no trim at V={V_fps} ft/s, h={h_ft} ft: alpha {z[0] / DEG:.1f} deg is outside the aero tables "
            f"[{a_lo:g}, {a_hi:g}] deg"
        )
    if not np.isfinite(residual) or residual > 1e-6 or z[1] < 0:
        raise RuntimeError(f"no trim at V={V_fps} ft/s, h={h_ft} ft (residual {residual:.3g}, thrust {z[1]:.1f} lbf)")
    return TrimPoint(
        alpha_deg=float(z[0] / DEG),
        beta_deg=0.0,
        mu_deg=0.0,
        V_fps=float(V_fps),
        h_ft=float(h_ft),
        gamma_deg=float(gamma_deg),
        thrust_lbf=float(z[1]),
        delta_deg={e: float(v) for e, v in zip(plant.effectors, z[2:], strict=True)},
        residual_norm=residual,
        iterations=it,
    )
