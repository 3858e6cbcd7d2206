"""Linearisation of the airframe at trim and identification of its classical modes."""

from __future__ import annotations

import numpy as np

from icelab import schema
from icelab.sim.plant import Plant, plant_derivative
from icelab.sim.trim import TrimPoint

# The states of the linear model: V, alpha, beta, mu, gamma, p, q, r (chi, position and h are neutral).
LIN_STATES = (0, 1, 2, 3, 4, 6, 7, 8)
LIN_NAMES = tuple(schema.RIGID_STATES[i] for i in LIN_STATES)


def linearize(plant: Plant, tp: TrimPoint, eps: float = 1e-6) -> np.ndarray:
    """A = d xdot / d x at trim over LIN_STATES, deflections and thrust fixed (central differences)."""
    x0 = tp.state()
    n = len(LIN_STATES)
    A = np.empty((n, n))
    for j, sj in enumerate(LIN_STATES):
        h = eps * max(1.0, abs(x0[sj]))
        xp, xm = x0.copy(), x0.copy()
        xp[sj] += h
        xm[sj] -= h
        fp = plant_derivative(xp, tp.delta, tp.thrust_lbf, np.zeros(3), plant)
        fm = plant_derivative(xm, tp.delta, tp.thrust_lbf, np.zeros(3), plant)
        A[:, j] = (fp[list(LIN_STATES)] - fm[list(LIN_STATES)]) / (2 * h)
    return A


def modes(A: np.ndarray) -> list[dict]:
    """Eigenvalues of A, each labelled by its dominant states and classified.

    Labels: short period (oscillatory, alpha/q), phugoid (oscillatory, V/gamma), Dutch roll
    (oscillatory, beta/r), roll subsidence (real, p-dominant), spiral (real, mu-dominant), else 'other'.
    """
    w, v = np.linalg.eig(A)
    scale = np.array([1.0 / 1240.0, 1, 1, 1, 1, 1, 1, 1])  # V relative to cruise speed
    out = []
    for lam, vec in zip(w, v.T):
        if lam.imag < -1e-9:
            continue
        mag = np.abs(vec * scale)
        mag /= mag.max()
        part = {LIN_NAMES[i]: float(mag[i]) for i in range(len(mag))}
        osc = abs(lam.imag) > 1e-6
        lon = part["alpha_rad"] + part["q_rps"]
        ph = part["V_fps"] + part["gamma_rad"]
        lat = part["beta_rad"] + part["r_rps"]
        if osc and lat > max(lon, ph):
            name = "Dutch roll"
        elif osc and lon >= ph:
            name = "short period"
        elif osc:
            name = "phugoid"
        elif part["p_rps"] >= max(part["mu_rad"], part["beta_rad"], 0.5) and abs(lam.real) > 0.2:
            name = "roll subsidence"
        elif part["mu_rad"] >= 0.5:
            name = "spiral"
        else:
            name = "other"
        wn = abs(lam)
        out.append(
            {
                "mode": name,
                "eigenvalue": complex(lam),
                "wn_rps": float(wn),
                "zeta": float(-lam.real / wn) if wn > 0 else float("nan"),
                "stable": bool(lam.real < 0),
            }
        )
    return sorted(out, key=lambda m: m["mode"])
