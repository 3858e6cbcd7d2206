"""The attitude commands of the paper's simulations (section 5), built once per run as arrays.

- alpha_c = trim alpha + band-limited white noise filtered by 0.5/(5 s^2 + 2 s + 0.5) (config
  `command.alpha_filter_num/den`). The noise follows Simulink's Band-Limited White Noise block: a sample every
  Ts = `command.alpha_noise_sample_s` s, held for Ts, drawn from N(0, power/Ts) with power =
  `command.alpha_noise_power_deg2s` (deg^2 s), numpy Generator seeded with the run's seed.
  The filter is integrated exactly (zero-order-hold discretisation, the input is piecewise constant), and its
  output derivative C A x is exact too, so x1_c_dot is consistent with x1_c.
- mu_c = `mu_amp_deg` sin(`mu_omega_rps` t) (6 sin 0.5 t deg), beta_c = `beta_deg` (0).
- `zero=True`: alpha_c = trim alpha, mu_c = beta_c = 0 (hold trim).
- `kind` step | doublet | turn: the manoeuvres of icelab.scenario.manoeuvres instead (kind paper: the above).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from icelab.cfgutil import coerce
from icelab.config import CommandConfig
from icelab.scenario.manoeuvres import manoeuvre
from icelab.scenario.shaping import filter_response
from icelab.units import DEG

__all__ = ["DEG", "CommandHistory", "band_limited_noise", "build_commands", "filter_response"]


class CommandHistory(NamedTuple):
    """x1_c (N, 3) rad and x1_c_dot (N, 3) rad/s, x1 = (mu, alpha, beta), at t_s (N,)."""

    t_s: np.ndarray
    x1_c: np.ndarray
    x1_c_dot: np.ndarray


def band_limited_noise(t_s: np.ndarray, power: float, sample_s: float, seed: int) -> np.ndarray:
    """Simulink band-limited white noise at the times t_s: N(0, power/sample_s) samples held for sample_s."""
    idx = np.floor(np.asarray(t_s) / sample_s + 1e-9).astype(int)
    rng = np.random.default_rng(seed)
    samples = rng.normal(0.0, np.sqrt(power / sample_s), size=int(idx.max()) + 1)
    return samples[idx]


def build_commands(
    cmd_cfg: Any, t_s: np.ndarray, alpha_trim_rad: float, seed: int, alpha_zero_lift_rad: float = 0.0
) -> CommandHistory:
    """The whole command history of a run on the uniform grid t_s (s); a pure function of its arguments.

    `command.kind` other than paper: icelab.scenario.manoeuvres (alpha_zero_lift_rad: the turn's a0 when the
    config leaves it None)."""
    cfg = coerce(CommandConfig, cmd_cfg)
    t = np.asarray(t_s, dtype=float)
    x1c, x1cd = np.zeros((len(t), 3)), np.zeros((len(t), 3))
    x1c[:, 1] = alpha_trim_rad
    if cfg.zero:
        return CommandHistory(t, x1c, x1cd)
    if cfg.kind != "paper":
        a0 = alpha_zero_lift_rad if cfg.turn_alpha_zero_lift_deg is None else cfg.turn_alpha_zero_lift_deg * DEG
        return CommandHistory(t, *manoeuvre(cfg, t, alpha_trim_rad, a0))
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.01
    w = band_limited_noise(t, cfg.alpha_noise_power_deg2s, cfg.alpha_noise_sample_s, seed)
    y, yd = filter_response(cfg.alpha_filter_num, cfg.alpha_filter_den, w, dt)
    x1c[:, 1] += y * DEG
    x1cd[:, 1] = yd * DEG
    x1c[:, 0] = cfg.mu_amp_deg * DEG * np.sin(cfg.mu_omega_rps * t)
    x1cd[:, 0] = cfg.mu_amp_deg * DEG * cfg.mu_omega_rps * np.cos(cfg.mu_omega_rps * t)
    x1c[:, 2] = cfg.beta_deg * DEG
    return CommandHistory(t, x1c, x1cd)
