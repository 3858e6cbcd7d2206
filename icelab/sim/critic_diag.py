"""Critic diagnostics of one ADP run, from the recorded columns (icelab.schema.TS_CRITIC_DIAG), either engine.

- The model's e_dot error per axis: e_dot_model (eq. 32, the one in Y) - e_dot (measured), its RMS beside the
  RMS of e_dot, and its correlation with e.
- The regressor Y = -v Psi(e) + nabla Psi^T e_dot_model rebuilt per step; its correlation matrix over the run.
- lambda_min of the normalised P (D^-1/2 P D^-1/2, D = diag P) at the end, over all weights and over the
  quadratic block W1..W3 (P rebuilt from Y; learning runs only).
- The measured e_dot is rebuilt from the recorded moments, rates, disturbance and rate command (measured_edot).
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

import math
from typing import Any

import numpy as np

from icelab import schema
from icelab.aero.kernels import njit
from icelab.control import critic as C
from icelab.units import DEG

AXES = "pqr"


def _clean(a) -> Any:
    """Lists for metrics.json, NaN as None."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 0:
        return None if not np.isfinite(arr) else float(arr)
    return _finite_or_none(arr.tolist())


def _finite_or_none(v: Any) -> Any:
    return [_finite_or_none(x) for x in v] if isinstance(v, list) else (v if math.isfinite(v) else None)


def _corr_rows(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The correlation of each row pair of x, y: mean((x - mean x)(y - mean y)) / (std x std y), NaN when either
    is constant (rows contiguous: numpy sums a row as it sums a 1-D array; tests/test_critic_diag.py)."""
    sx, sy = np.std(x, axis=1), np.std(y, axis=1)
    cov = np.mean((x - x.mean(axis=1, keepdims=True)) * (y - y.mean(axis=1, keepdims=True)), axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((sx > 0) & (sy > 0), cov / (sx * sy), np.nan)


def _basis(cfg) -> C.PolynomialBasis:
    return C.paper_basis(cfg.controller.adp.bias_neuron)


@njit(cache=True)
def _law_rows(E, e, z_dots, vs, Ys, P_end, decay, gain):
    """The critic's own law per row of e (n, 3), in one compiled pass (one cached entry point to load):
    Ys[s] = -vs[s] Psi + nabla Psi^T z_dots[s] (psi_grad, regressor_into), and P_end the filter of eq. (34)
    (filter_step) fed Ys[0] from P = 0 (gain 0: left at 0)."""
    nw, nv = E.shape[0], E.shape[1]
    psi, grad, Q = np.empty(nw), np.empty((nv, nw)), np.zeros(nw)
    P_end[:, :] = 0.0
    for t in range(e.shape[0]):
        C.psi_grad(E, e[t], psi, grad)
        for s in range(z_dots.shape[0]):
            C.regressor_into(psi, grad, z_dots[s, t], vs[s], Ys[s, t])
        if gain != 0.0:
            C.filter_step(P_end, Q, Ys[0, t], 0.0, decay, gain)


def law_regressors(basis: C.PolynomialBasis, e: np.ndarray, z_dots, vs, decay: float = 1.0, gain: float = 0.0):
    """(Y per z_dot of z_dots (each (n, l)), P at the end of filtering the first): -v Psi + nabla Psi^T z_dot per
    row of e by the critic's own law (v = 0: the gradient term alone)."""
    n, l = len(e), basis.n_features
    Ys, P_end = np.empty((len(z_dots), n, l)), np.empty((l, l))
    zd = np.ascontiguousarray(np.stack([np.asarray(z, dtype=float) for z in z_dots]))
    E = np.ascontiguousarray(basis.exponents, dtype=np.int64)
    _law_rows(E, _rows(e), zd, np.asarray(vs, dtype=float), Ys, P_end, float(decay), float(gain))
    return list(Ys), P_end


def _rows(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


@njit(cache=True)
def _first_order(x, gain, decay, z):
    """scipy.signal.lfilter([gain], [1, -decay], x, axis=0, zi=z) on x (rows, m), the same operations in the same
    order (y = z + b0 x, z = x b1 - y a1 with b1 = 0, a1 = -decay), so the same bits, without importing
    scipy.signal (about 1 s in a fresh process). z (m,) is updated in place."""
    y = np.empty_like(x)
    for k in range(x.shape[0]):
        for j in range(x.shape[1]):
            yk = z[j] + x[k, j] * gain
            y[k, j] = yk
            z[j] = x[k, j] * 0.0 - yk * -decay
    return y


def _sum_filtered_against(U: np.ndarray, decay: float) -> np.ndarray:
    """A (n, m) with sum_{k>=1} F[x]_k U_k = gain sum_j x_j A_j for any x (F: y_k = decay y_{k-1} + gain x_k,
    y_-1 = 0, the exact filter step of eq. (34)): A_j = sum_{k>=max(j,1)} decay^(k-j) U_k, the filter run
    backwards (its adjoint). Row 0 of U does not count (row 0 holds W after the first update)."""
    rev = np.ascontiguousarray(U[::-1], dtype=np.float64)
    rev[-1] = 0.0
    return _first_order(rev, 1.0, decay, np.zeros(U.shape[1]))[::-1]


def _lmin_norm(P: np.ndarray) -> float:
    return C.lambda_min(C.normalised(P))


def measured_edot(data: dict[str, np.ndarray], cfg) -> np.ndarray:
    """e_dot = x2_dot - lambda (x2_c - x2) per row (rad/s^2), x2_dot = J^-1 (M_b - x2 x J x2) + d (eq. 5) from
    the recorded moments, rates and disturbance: what the plant did at the measurement."""
    from icelab.sim.setup import aircraft_from_config

    J = aircraft_from_config(cfg.aircraft).mg.inertia
    rad = DEG
    cols = lambda names: np.column_stack([data[c] for c in names])  # noqa: E731
    w = cols(("p_dps", "q_dps", "r_dps")) * rad
    x2_dot = np.linalg.solve(J, (cols(schema.TS_MOMENT) - np.cross(w, w @ J.T)).T).T + cols(schema.TS_DISTURBANCE)
    x2_c = cols(("p_c_dps", "q_c_dps", "r_c_dps")) * rad
    return x2_dot - float(cfg.controller.adp.lam_per_s) * (x2_c - w)


def lambda_min_norm_series(data: dict[str, np.ndarray], cfg) -> np.ndarray:
    """lambda_min of D^-1/2 P D^-1/2 (D = diag P) per row, P rebuilt from the recorded e and model e_dot."""
    a = cfg.controller.adp
    e = np.column_stack([data[f"e_{ax}_rps"] for ax in AXES])
    edm = np.column_stack([data[f"edot_model_{ax}_rps2"] for ax in AXES])
    (Y,), _ = law_regressors(_basis(cfg), e, [edm], [float(a.v_per_s)])
    decay, gain = C.filter_coefficients(float(a.k_filter_per_s), float(cfg.sim.dt_s))
    P, Q, out = np.zeros((Y.shape[1],) * 2), np.zeros(Y.shape[1]), np.empty(len(Y))
    for i, y in enumerate(Y):
        C.filter_step(P, Q, y, 0.0, decay, gain)
        out[i] = _lmin_norm(P)
    return out


def critic_diagnostics(data: dict[str, np.ndarray], cfg, critic_gain) -> dict[str, Any]:
    """Metrics keys of the module docstring; {} for runs without a critic or without the diagnostic columns."""
    if "e_p_rps" not in data or not len(data["t_s"]) or not np.isfinite(data["W1"]).all():
        return {}
    a = cfg.controller.adp
    basis = _basis(cfg)
    cols = lambda fmt: np.column_stack([data[fmt.format(ax)] for ax in AXES])  # noqa: E731
    e, edm = cols("e_{}_rps"), cols("edot_model_{}_rps2")
    if not (np.isfinite(e).all() and np.isfinite(edm).all()):
        return {}
    ed = measured_edot(data, cfg)
    out: dict[str, Any] = {}
    err, ed_rows = (edm - ed).T.copy(), ed.T.copy()  # a contiguous row per axis
    err_rms, ed_rms = np.sqrt(np.mean(err**2, axis=1)), np.sqrt(np.mean(ed_rows**2, axis=1))
    corr = _corr_rows(err, e.T.copy())
    for i, ax in enumerate(AXES):
        out[f"edot_model_err_rms_{ax}_rps2"] = float(err_rms[i])
        out[f"edot_rms_{ax}_rps2"] = float(ed_rms[i])
        out[f"edot_model_err_corr_e_{ax}"] = _clean(corr[i])
    v = float(a.v_per_s)
    decay, gain = C.filter_coefficients(float(a.k_filter_per_s), float(cfg.sim.dt_s))
    learns = cfg.controller.name == "adp" and a.learn  # P stays 0 without learning
    # the law's Y under the model's e_dot (and P filtered from it), a under the measured e_dot, b = nabla Psi^T
    # (e_dot_model - e_dot)
    (Y, Y_meas, Y_err), P_end = law_regressors(basis, e, [edm, ed, edm - ed], [v, v, 0.0], decay, gain * learns)
    with np.errstate(invalid="ignore", divide="ignore"):
        out["regressor_corr"] = _clean(np.corrcoef(Y.T))
    if critic_gain is not None:
        out["K_eff"] = _clean(critic_gain)
    if not learns:
        return out
    out["lambda_min_P_norm_final"] = _lmin_norm(P_end)
    out["lambda_min_P_norm_quad_final"] = _lmin_norm(P_end[:3, :3])
    if critic_gain is not None and len(Y) > 1:
        out["W_dot_split"] = _split(data, Y_meas, Y_err, cfg, np.asarray(critic_gain), decay, gain)
    return out


def lambda_parts(data: dict[str, np.ndarray], cfg) -> dict[str, np.ndarray]:
    """Lambda_cost per row split into delta_bar^T R delta_bar, e^T Q e and (the rest) delta^T R delta."""
    adp = cfg.controller.adp
    n = len(data["t_s"])
    c0 = np.full(n, len(schema.EFFECTORS) * float(adp.R) * float(adp.delta_bar) ** 2)
    eQe = float(adp.Q) * sum(data[f"e_{ax}_rps"] ** 2 for ax in AXES)
    return {"delta_bar": c0, "tracking_cost": eQe, "effort_cost": data["Lambda_cost"] - c0 - eQe}


SIDES = ("measured", "model_error")  # Y = a + b: a on the measured e_dot, b = nabla Psi^T (e_dot_model - e_dot)


def _split(data, a_meas, b_err, cfg, K, decay, gain) -> dict[str, Any]:
    """The integrated W_dot terms, each split by the part of Y it comes through (module docstring): term
    -K h sum_{k>=1} F[Y_side c]_k with c a Lambda part, or c = z^T W_k, by _sum_filtered_against."""
    h, (n, nw) = float(cfg.sim.dt_s), a_meas.shape
    W = np.column_stack([data[f"W{i}"] for i in range(1, nw + 1)])
    A = _sum_filtered_against(np.column_stack([W, np.ones(n)]), decay)
    scalars = lambda_parts(data, cfg)
    rows_of = {"bellman_measured": a_meas, "model_error": b_err}
    names = [*scalars, *rows_of]
    weights = np.column_stack(
        [lam * A[:, nw] for lam in scalars.values()] + [np.sum(z * A[:, :nw], axis=1) for z in rows_of.values()]
    )  # per row j: the factor of Y_side,j in each term
    out: dict[str, Any] = {}
    total = np.zeros(nw)
    for side, Ys in zip(SIDES, (a_meas, b_err)):
        terms = -np.broadcast_to(K, (nw,))[:, None] * h * gain * (Ys.T @ weights)  # (nw, term)
        out[side] = {name: _clean(terms[:, t]) for t, name in enumerate(names)}
        total += terms.sum(axis=1)
    change = W[-1] - W[0]
    out["W_change"] = _clean(change)
    out["split_residual"] = _clean(change - total)
    return out
