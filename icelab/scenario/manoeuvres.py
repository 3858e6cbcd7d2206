"""Manoeuvres beyond the paper's commands (`command.kind`): steps, doublets and a coordinated turn.

Each raw command r(t) (a step of `amp_deg` at `t0_s`, or a doublet: +amp over [t0, t0 + width), -amp over
[t0 + width, t0 + 2 width)) is shaped by w^2/(s^2 + 2 zeta w s + w^2) (`shape_omega_rps`, `shape_zeta`),
integrated exactly (the same zero-order hold as the paper's alpha filter), so x1_c is smooth and x1_c_dot is
its exact derivative (the NDI outer loop feeds it forward, eq. (14)).

- step / doublet in `axis` mu (from 0) or alpha (on top of the trim alpha); the other axes hold trim.
- turn: mu_c = the shaped step to `amp_deg`; alpha_c = a0 + (alpha_trim - a0) / cos(mu_c), the alpha of a
  level turn at load factor 1/cos(mu) with linear lift (zero-lift alpha a0); beta_c = 0.
"""

from __future__ import annotations

import numpy as np

from icelab import choices
from icelab.scenario.shaping import filter_response
from icelab.units import DEG

KINDS = choices.COMMAND_KINDS
AXES = choices.COMMAND_AXES


def raw_command_deg(kind: str, t_s: np.ndarray, amp_deg: float, t0_s: float, width_s: float) -> np.ndarray:
    """The unshaped command (deg): a step, or a doublet (+amp then -amp, `width_s` each)."""
    t = np.asarray(t_s, dtype=float)
    if kind in ("step", "turn"):
        return np.where(t >= t0_s, amp_deg, 0.0)
    if kind == "doublet":
        up = (t >= t0_s) & (t < t0_s + width_s)
        down = (t >= t0_s + width_s) & (t < t0_s + 2.0 * width_s)
        return amp_deg * (up.astype(float) - down.astype(float))
    raise ValueError(f"command.kind must be one of {KINDS}, not {kind!r}")


def shaped(raw_deg: np.ndarray, omega_rps: float, zeta: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(y, y_dot), rad and rad/s, of w^2/(s^2 + 2 zeta w s + w^2) driven by raw_deg (held over each step)."""
    if not (omega_rps > 0 and zeta > 0):
        raise ValueError(f"command.shape_omega_rps and shape_zeta must be > 0 (got {omega_rps}, {zeta})")
    w2 = omega_rps * omega_rps
    y, yd = filter_response([w2], [1.0, 2.0 * zeta * omega_rps, w2], raw_deg, dt_s)
    return y * DEG, yd * DEG


def manoeuvre(cfg, t_s: np.ndarray, alpha_trim_rad: float, alpha_zero_lift_rad: float):
    """(x1_c, x1_c_dot), (N, 3) rad and rad/s, of a `step`, `doublet` or `turn` command config."""
    if cfg.axis not in AXES:
        raise ValueError(f"command.axis must be one of {AXES}, not {cfg.axis!r}")
    t = np.asarray(t_s, dtype=float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.01
    y, yd = shaped(raw_command_deg(cfg.kind, t, cfg.amp_deg, cfg.t0_s, cfg.width_s), cfg.shape_omega_rps,
                   cfg.shape_zeta, dt)  # fmt: skip
    x1c, x1cd = np.zeros((len(t), 3)), np.zeros((len(t), 3))
    x1c[:, 1] = alpha_trim_rad
    if cfg.kind == "turn":
        if abs(cfg.amp_deg) >= 80.0:
            raise ValueError(f"command.amp_deg of a turn must be below 80 deg (got {cfg.amp_deg})")
        excess = alpha_trim_rad - alpha_zero_lift_rad
        x1c[:, 0], x1cd[:, 0] = y, yd
        x1c[:, 1] = alpha_zero_lift_rad + excess / np.cos(y)
        x1cd[:, 1] = excess * np.sin(y) / np.cos(y) ** 2 * yd
    else:
        col = 0 if cfg.axis == "mu" else 1
        x1c[:, col] += y
        x1cd[:, col] = yd
    return x1c, x1cd


def zero_lift_alpha_rad(plant, tp, step_deg: float = 0.5) -> float:
    """The plant's zero-lift alpha (rad) on its CL slope at the trim point (central difference, trim deflections)."""
    a = tp.alpha_deg
    cl = [plant.aero.coefficients(a + h, tp.beta_deg, tp.delta)[0] for h in (-step_deg, 0.0, step_deg)]
    slope = (cl[2] - cl[0]) / (2.0 * step_deg)
    return float(np.radians(a - cl[1] / slope))
