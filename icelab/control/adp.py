"""NDI + critic-only ADP rate loop, He et al. eqs. (15)-(39); with learning off it is the proportional law.

Per step (h = dt, inputs held over the step):
1. x2_c from the NDI loop, eq. (14) (icelab.control.ndi).
2. e = x2 - x2_d; delta = -1/2 R^-1 G_delta^T nabla Psi(e) W, eq. (29), G_delta (rad/s^2 per deg, in
   cost units) from the controller's aero model at the current actuator positions. delta is the deviation
   from the trim deflections (`delta_origin="trim"`) or the absolute deflection (`"zero"`).
3. Y, eq. (32): from the model e_dot = f2(x2) + g2(x, delta) - lambda (x2_c - x2) (disturbance-free); g2 is
   linearised about the current positions with G_delta. Lambda, eq. (31): delta_bar^T R delta_bar + e^T Q e +
   delta^T R delta. The delta of both is `regressor_input`: the policy's own unclipped delta (`policy`, Remark 5),
   the command sent (`applied`, clipped to the position limits) or the measured positions (`position`).
4. Critic: exact filter/update step (icelab.control.critic, the compiled law both engines call), skipped when
   learn = False.
5. x2_d <- x2_d + h lambda (x2_c - x2): eq. (16) integrated exactly for x2_c, x2 held over the step.
The command sent is clip(delta_origin + delta) to the position limits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from icelab import schema
from icelab.choices import K_SCALINGS, W0_CONVENTIONS
from icelab.control import critic as C
from icelab.control.base import EffortWeights, Measurement, Reference
from icelab.control.ndi import NDIParams, rate_command
from icelab.dynamics.plant import dynamic_pressure_psf, moment_model
from icelab.layout import PQR
from icelab.units import RAD2DEG


@dataclass(frozen=True)
class ADPParams:
    ndi: NDIParams
    basis: C.PolynomialBasis
    lam_per_s: float
    R_diag: np.ndarray  # (11,) in cost units^-2
    Q_diag: np.ndarray  # (3,) on e in rad/s
    v_per_s: float
    W0: np.ndarray  # (7,), already multiplied by W0_scale
    delta_bar: np.ndarray  # (11,) in cost units
    unit_per_deg: float  # 1 (cost in deg) or pi/180 (cost in rad)
    delta_origin_deg: np.ndarray  # (11,) trim deflections or zeros
    critic: C.CriticParams
    learn: bool
    W0_bandwidth_rps: float  # > 0: W0[0:3] set at the first step by bandwidth_weights (Remark 8)
    W0_convention: str  # else the unit of W0[0:3] (convention_scale)
    K_scaling: str  # roll | per_weight | none: how K follows the bandwidth rule's W0 (gain_scale)
    regressor_input: str  # policy | applied | position: the delta of Y and Lambda
    lambda_min_every_steps: int  # the diagnostic lambda_min(P) at steps 0, N, 2N, ..., held in between
    lo_deg: np.ndarray
    hi_deg: np.ndarray
    aero: Any  # the controller's aero model
    plant: Any  # for reference lengths, inertia and the aero-input conversion


class ADPState(NamedTuple):
    x2_d: np.ndarray | None  # None until the first step (then x2_d = x2 - e0)
    critic: C.CriticState
    K_diag: np.ndarray  # the learning gain in use (eq. 39), set with W0 at the first step
    step: int = 0  # steps taken
    lambda_min_P: float = float("nan")  # the diagnostic, held between evaluations (lambda_min_every_steps)


def _f2(x2: np.ndarray, plant) -> np.ndarray:
    """f2(x2) = -J^-1 (x2 x J x2), the gyroscopic term with the sign of eq. (5)."""
    return -plant.J_inv @ np.cross(x2, plant.J @ x2)


def bandwidth_weights(bw_rps: float, G_u: np.ndarray, R_diag: np.ndarray) -> np.ndarray:
    """(W1, W2, W3) giving the proportional law of eq. (29) the loop gain bw on each rate axis.

    With V = sum W_i e_i^2, delta = -R^-1 G^T diag(W) e and e_dot = G delta, the loop matrix is
    G R^-1 G^T diag(W); its diagonal is set to bw (cross-coupling ignored). G_u: rad/s^2 per cost unit.
    """
    return bw_rps / np.sum(G_u * G_u / R_diag[None, :], axis=1)


def initial_error(prm: ADPParams, W0: np.ndarray, G_u: np.ndarray, target_u: np.ndarray) -> np.ndarray:
    """e0 whose (quadratic-part) policy gives the moment of target_u: G (-R^-1 G^T D e0) = G target.

    Used with delta_origin = "zero", so the absolute-deflection policy starts at the trim moment.
    """
    D = np.diag(W0[:3])  # nabla(W1 e1^2 + W2 e2^2 + W3 e3^2) = 2 D e; delta = -R^-1 G^T D e
    A = -G_u @ (G_u.T / prm.R_diag[:, None]) @ D
    return np.linalg.lstsq(A, G_u @ target_u, rcond=None)[0]


def convention_scale(convention: str, x: np.ndarray, plant: Any) -> np.ndarray:
    """Multipliers taking a printed W0[0:3] in `convention` to ours (G_delta in rad/s^2 per deg, delta in deg).

    With G_delta read as the coefficient derivative dC/d delta per unit u (rad or deg) and delta in u, the
    quadratic law delta_u = -R^-1 G_C^T diag(W) e is ours with W_i c^2 / s_i: c = deg per u, and
    s_i = q_bar S l_i (J^-1)_ii the angular acceleration per unit coefficient on axis i (cross-inertia dropped).
    """
    if convention == "dimensional_per_deg":
        return np.ones(3)
    if convention not in W0_CONVENTIONS:
        raise ValueError(f"controller.adp.W0_convention must be one of {W0_CONVENTIONS}, not {convention!r}")
    c = RAD2DEG if convention == "coefficient_per_rad" else 1.0
    return c * c / (dynamic_pressure_psf(x) * plant.ac.mg.S_ft2 * plant.ref_len_ft * np.diag(plant.J_inv))


def gain_scale(mode: str, W0_eff: np.ndarray, W0: np.ndarray, exponents: np.ndarray) -> np.ndarray:
    """Multiplier of each weight's learning gain K when the bandwidth rule replaces W0 by W0_eff.

    roll: every weight by W0_eff[0] / W0[0]. none: 1. per_weight: the axis ratios r_i = W0_eff[i] / W0[i]
    (1 where W0[i] = 0) combined over the weight's monomial, prod_i r_i^(E_i / sum E): a quadratic e_i^2 gets
    r_i, the cross-terms (W0 = 0) the exponent-weighted geometric mean of their axes' ratios, e.g. e1^2 e2 gets
    r1^(2/3) r2^(1/3); a constant activation (sum E = 0) the geometric mean of all three.
    """
    n = len(W0)
    if mode == "none":
        return np.ones(n)
    if mode == "roll":
        return np.full(n, W0_eff[0] / W0[0] if W0[0] else 1.0)
    if mode != "per_weight":
        raise ValueError(f"controller.adp.K_scaling must be one of {K_SCALINGS}, not {mode!r}")
    r = np.array([W0_eff[i] / W0[i] if W0[i] else 1.0 for i in range(3)])
    E = np.asarray(exponents, dtype=float)
    deg = E.sum(axis=1)
    frac = np.where(deg[:, None] > 0, E / np.where(deg > 0, deg, 1.0)[:, None], 1.0 / 3.0)
    return np.prod(r[None, :] ** frac, axis=1)


class ADPController:
    """Controller interface (icelab.control.base) for ADP (learn=True) and proportional (learn=False)."""

    compiled = True  # icelab.fast.control_nb flies this law

    def __init__(self, prm: ADPParams, name: str = "adp"):
        self.prm = prm
        self.name = name

    @property
    def n_features(self) -> int:
        return self.prm.basis.n_features

    @property
    def effort(self) -> EffortWeights:
        """The ADP's own R (per deg^2) and deflection origin."""
        return EffortWeights(float(self.prm.R_diag[0]) * self.prm.unit_per_deg**2, self.prm.delta_origin_deg)

    def learned_gain(self, state: ADPState) -> np.ndarray:
        return state.K_diag

    def reset(self) -> ADPState:
        return ADPState(x2_d=None, critic=C.critic_init(self.prm.W0), K_diag=self.prm.critic.K_diag)

    def step(self, state: ADPState, t: float, meas: Measurement, ref: Reference):
        prm, x = self.prm, meas.x
        x2 = x[PQR]
        x2_c = rate_command(prm.ndi, meas, ref)
        pos = x[schema.N_RIGID : schema.N_RIGID + schema.n_effectors_of(x)]
        g2_pos, G_deg = moment_model(x, pos, prm.aero, prm.plant)
        G_u = G_deg / prm.unit_per_deg
        if state.x2_d is None:  # first step (the trimmed start): W0 by the bandwidth rule, x2_d at the trim moment
            if prm.W0_bandwidth_rps > 0:
                W0 = state.critic.W.copy()
                W0[:3] = bandwidth_weights(prm.W0_bandwidth_rps, G_u, prm.R_diag)
                K = prm.critic.K_diag * gain_scale(prm.K_scaling, W0, prm.W0, prm.basis.exponents)
                state = state._replace(critic=C.critic_init(W0), K_diag=K)
            elif prm.W0_convention != "dimensional_per_deg":
                W0 = state.critic.W.copy()
                W0[:3] = W0[:3] * convention_scale(prm.W0_convention, x, prm.plant)
                state = state._replace(critic=C.critic_init(W0))
            target = (pos - prm.delta_origin_deg) * prm.unit_per_deg
            e0 = initial_error(prm, state.critic.W, G_u, target) if np.any(target != 0) else np.zeros(3)
            state = state._replace(x2_d=x2 - e0)
        e = x2 - state.x2_d
        W = state.critic.W
        psi, grad = prm.basis.psi_grad(e)
        delta_u = -0.5 * (1.0 / prm.R_diag) * (G_u.T @ (grad @ W))  # eq. (29)
        delta_total_deg = prm.delta_origin_deg + delta_u / prm.unit_per_deg
        cmd = np.minimum(np.maximum(delta_total_deg, prm.lo_deg), prm.hi_deg)
        crit = state.critic
        if prm.regressor_input == "policy":  # eq. (32) under the unclipped delta (Remark 5)
            delta_in_deg, delta_in_u = delta_total_deg, delta_u
        else:
            delta_in_deg = cmd if prm.regressor_input == "applied" else pos
            delta_in_u = (delta_in_deg - prm.delta_origin_deg) * prm.unit_per_deg
        g2 = g2_pos + G_deg @ (delta_in_deg - pos)
        x2_d_dot = prm.lam_per_s * (x2_c - x2)
        e_dot = _f2(x2, prm.plant) + g2 - x2_d_dot
        Lam = C.running_cost_diag(e, prm.Q_diag, np.ascontiguousarray(delta_in_u), prm.R_diag, prm.delta_bar)
        if prm.learn:
            Y = np.empty(prm.basis.n_features)
            C.regressor_into(psi, grad, e_dot, prm.v_per_s, Y)  # eq. (32)
            cprm = C.CriticParams(k_per_s=prm.critic.k_per_s, K_diag=state.K_diag, h_s=prm.critic.h_s)
            crit, _ = C.critic_step(crit, Y, Lam, cprm)
        x2_d = state.x2_d + prm.critic.h_s * prm.lam_per_s * (x2_c - x2)  # eq. (16), as h lam (x2_c - x2)
        info = {"p_c_dps": x2_c[0] * RAD2DEG, "q_c_dps": x2_c[1] * RAD2DEG, "r_c_dps": x2_c[2] * RAD2DEG}
        info.update({f"W{i + 1}": float(w) for i, w in enumerate(crit.W)})
        lam_min = C.lambda_min(crit.P) if state.step % prm.lambda_min_every_steps == 0 else state.lambda_min_P
        info["lambda_min_P"] = lam_min
        info.update(_diagnostics(e, e_dot, Lam))
        return cmd, ADPState(x2_d, crit, state.K_diag, state.step + 1, lam_min), info


def _diagnostics(e: np.ndarray, e_dot_model: np.ndarray, Lam: float) -> dict[str, float]:
    """Critic diagnostics columns (icelab.schema.TS_CRITIC_DIAG): e, the model e_dot, Lambda."""
    out = {"Lambda_cost": float(Lam)}
    for i, ax in enumerate("pqr"):
        out[f"e_{ax}_rps"] = float(e[i])
        out[f"edot_model_{ax}_rps2"] = float(e_dot_model[i])
    return out
