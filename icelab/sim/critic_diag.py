"""Critic diagnostics of one ADP run, from the recorded columns (icelab.schema.TS_CRITIC_DIAG), either engine.

- The model's e_dot error per axis: e_dot_model (eq. 32, the one in Y) - e_dot (measured), its RMS beside the
  RMS of e_dot, and its correlation with e.
- The regressor Y = -v Psi(e) + nabla Psi^T e_dot_model rebuilt per step; its correlation matrix over the run.
- lambda_min of the normalised P (D^-1/2 P D^-1/2, D = diag P) at the end, over all weights (recorded column)
  and over the quadratic block W1..W3 (P rebuilt from Y).
- The W_dot decomposition. W_dot = -K (Q + P W) with Q = F[Y Lambda], P = F[Y Y^T] (F: the filter of eq. 34,
  the exact step of icelab.control.critic). Split Y = a + b, a = -v Psi + nabla Psi^T e_dot (the regressor of
  the trajectory that happened), b = nabla Psi^T (e_dot_model - e_dot) (the model's error; for a quadratic
  weight b_i = 2 e_i (e_dot_model_i - e_dot_i)), and the residual Lambda + Y^T W into delta_bar^T R delta_bar
  ("delta_bar"), e^T Q e ("tracking_cost"), delta^T R delta ("effort_cost"), a^T W ("bellman_measured") and
  b^T W ("model_error"). W_dot is then exactly the sum of the ten terms -K F[Y_side term] (side: a "measured",
  b "model_error"). Each is integrated over the run from row 1 (row 0 holds W after the first update), beside
  the recorded change of W; "split_residual" = change - sum of the terms (the time discretisation of the exact
  step).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.signal import lfilter

from icelab.control import critic as C

TERMS = ("delta_bar", "tracking_cost", "effort_cost", "bellman_measured", "model_error")
AXES = "pqr"


def _clean(a) -> Any:
    """Lists for metrics.json, NaN as None."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 0:
        return None if not np.isfinite(arr) else float(arr)
    return [_clean(v) for v in arr]


def _corr(x: np.ndarray, y: np.ndarray) -> float:
    sx, sy = np.std(x), np.std(y)
    return float(np.mean((x - x.mean()) * (y - y.mean())) / (sx * sy)) if sx > 0 and sy > 0 else float("nan")


def _basis(cfg) -> C.PolynomialBasis:
    E = C.PAPER_BASIS.exponents
    if cfg.controller.adp.bias_neuron:
        E = np.vstack([E, np.zeros((1, 3), dtype=int)])
    return C.PolynomialBasis(E)


def regressors(basis: C.PolynomialBasis, e: np.ndarray, e_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Psi (n, l), nabla Psi^T e_dot (n, l)) per row, as icelab.control.critic.regressor builds Y."""
    E = basis.exponents
    psi = np.prod(e[:, None, :] ** E[None], axis=2)
    grad_e = np.zeros_like(psi)
    for i in range(3):
        Ei = E.copy()
        has = Ei[:, i] > 0
        Ei[has, i] -= 1
        g = np.where(has[None], E[None, :, i] * np.prod(e[:, None, :] ** Ei[None], axis=2), 0.0)
        grad_e += g * e_dot[:, i : i + 1]
    return psi, grad_e


CHUNK = 20_000  # rows per block of the filtered (rows, l, l) products


def _filtered(make, n: int, decay: float, gain: float):
    """Yield (rows slice, F[x] on those rows) with x = make(rows): y_k = decay y_{k-1} + gain x_k, y_-1 = 0,
    the exact filter step of eq. (34), in blocks so that long runs stay small in memory."""
    zi = None
    for start in range(0, n, CHUNK):
        rows = slice(start, min(n, start + CHUNK))
        x = make(rows)
        if zi is None:
            zi = np.zeros((1,) + x.shape[1:])
        y, zi = lfilter([gain], [1.0, -decay], x, axis=0, zi=zi)
        yield rows, y


def _lmin_norm(P: np.ndarray) -> float:
    return C.lambda_min(C.normalised(P))


def critic_diagnostics(data: dict[str, np.ndarray], cfg, critic_gain) -> dict[str, Any]:
    """Metrics keys of the module docstring; {} for runs without a critic or without the diagnostic columns."""
    if "e_p_rps" not in data or not len(data["t_s"]) or not np.isfinite(data["W1"]).all():
        return {}
    a = cfg.controller.adp
    basis = _basis(cfg)
    cols = lambda fmt: np.column_stack([data[fmt.format(ax)] for ax in AXES])  # noqa: E731
    e, edm, ed = cols("e_{}_rps"), cols("edot_model_{}_rps2"), cols("edot_{}_rps2")
    if not (np.isfinite(e).all() and np.isfinite(edm).all() and np.isfinite(ed).all()):
        return {}
    out: dict[str, Any] = {}
    for i, ax in enumerate(AXES):
        err = edm[:, i] - ed[:, i]
        out[f"edot_model_err_rms_{ax}_rps2"] = float(np.sqrt(np.mean(err**2)))
        out[f"edot_rms_{ax}_rps2"] = float(np.sqrt(np.mean(ed[:, i] ** 2)))
        out[f"edot_model_err_corr_e_{ax}"] = _clean(_corr(err, e[:, i]))
    v = float(a.v_per_s)
    psi, gm = regressors(basis, e, edm)
    _, gd = regressors(basis, e, ed)
    Y = -v * psi + gm
    with np.errstate(invalid="ignore", divide="ignore"):
        out["regressor_corr"] = _clean(np.corrcoef(Y.T))
    h, k = float(cfg.sim.dt_s), float(a.k_filter_per_s)
    decay, gain = float(np.exp(-k * h)), h * float(C._phi(np.array(k * h)))
    weights = gain * decay ** np.arange(len(Y) - 1, -1, -1.0)  # P at the end = sum_k weight_k Y_k Y_k^T
    P_end = (Y * weights[:, None]).T @ Y
    out["lambda_min_P_norm_final"] = _clean(data["lambda_min_P_norm"][-1])
    out["lambda_min_P_norm_quad_final"] = _lmin_norm(P_end[:3, :3])
    if critic_gain is not None:
        out["K_eff"] = _clean(critic_gain)
    learning = cfg.controller.name == "adp" and a.learn and critic_gain is not None and len(Y) > 1
    if learning:
        out["W_dot_split"] = _split(data, -v * psi + gd, gm - gd, e, cfg, np.asarray(critic_gain), decay, gain)
    return out


SIDES = ("measured", "model_error")  # Y = a + b: a on the measured e_dot, b = nabla Psi^T (e_dot_model - e_dot)


def _split(data, a_meas, b_err, e, cfg, K, decay, gain) -> dict[str, Any]:
    """The integrated W_dot terms, each split by the part of Y it comes through (module docstring)."""
    adp, h, (n, nw) = cfg.controller.adp, float(cfg.sim.dt_s), a_meas.shape
    W = np.column_stack([data[f"W{i}"] for i in range(1, nw + 1)])
    c0 = 11 * float(adp.R) * float(adp.delta_bar) ** 2
    eQe = float(adp.Q) * np.sum(e**2, axis=1)
    scalars = {"delta_bar": np.full(n, c0), "tracking_cost": eQe, "effort_cost": data["Lambda_cost"] - c0 - eQe}
    rows_of = {"bellman_measured": a_meas, "model_error": b_err}
    skip = lambda r: 1 if r.start == 0 else 0  # noqa: E731  (row 0 holds W after the first update: start there)
    out: dict[str, Any] = {}
    total = np.zeros(nw)
    for side, Ys in zip(SIDES, (a_meas, b_err)):
        part = {}
        for name, lam in scalars.items():  # -K F[Y_side Lambda_part]
            blocks = _filtered(lambda r, lam=lam, Ys=Ys: Ys[r] * lam[r, None], n, decay, gain)
            part[name] = sum(y[skip(r) :].sum(axis=0) for r, y in blocks)
        for name, z in rows_of.items():  # -K F[Y_side z^T] W
            blocks = _filtered(lambda r, z=z, Ys=Ys: Ys[r][:, :, None] * z[r][:, None, :], n, decay, gain)
            part[name] = sum(np.einsum("kij,kj->i", y[skip(r) :], W[r][skip(r) :]) for r, y in blocks)
        out[side] = {name: _clean(-K * h * v) for name, v in part.items()}
        total += sum(-K * h * v for v in part.values())
    change = W[-1] - W[0]
    out["W_change"] = _clean(change)
    out["split_residual"] = _clean(change - total)
    return out
