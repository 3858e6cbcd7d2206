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

One law: `adp_law` (compiled, numba) is the step both engines fly, on the packed parameters cp
(icelab.layout.ADP, `pack_params`), the controller state cs (icelab.layout.CTRL_STATE), the airframe's
parameters (icelab.layout.PLANT, `icelab.dynamics.plant.pack_plant`) and the step's signals
(icelab.layout.SIGNALS); the moment model g2, G_delta comes from the caller (each engine's own evaluation
of the controller's aero model).
ADPController is its readable adapter; `.py_func` steps through the compiled functions in a debugger.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.choices import K_SCALINGS, REGRESSOR_INPUTS, W0_CONVENTIONS
from icelab.control import critic as C
from icelab.control.base import EffortWeights, Measurement, Reference
from icelab.control.ndi import NDIParams, rate_command
from icelab.dynamics.plant import dynamic_pressure_psf, moment_model, pack_plant
from icelab.units import RAD2DEG

CPA, CS, X, PL, SIG = layout.ADP.at, layout.CTRL_STATE.at, layout.STATE.at, layout.PLANT.at, layout.SIG
NW = layout.NW
SIG_W = layout.SIGNALS.block(schema.TS_CRITIC[:7])
SIG_E = layout.SIGNALS.block([f"e_{a}_rps" for a in layout.X2_AXES])
SIG_EDM = layout.SIGNALS.block([f"edot_model_{a}_rps2" for a in layout.X2_AXES])
XP, XD = X.p_rps, X.act_pos_deg  # the body rates p, q, r are consecutive in the state
assert (X.q_rps, X.r_rps) == (XP + 1, XP + 2)
K_NONE, K_ROLL, K_PER_WEIGHT = (K_SCALINGS.index(k) for k in ("none", "roll", "per_weight"))
REG_POLICY, REG_APPLIED = REGRESSOR_INPUTS.index("policy"), REGRESSOR_INPUTS.index("applied")
W0_DIMENSIONAL, W0_COEF_RAD = W0_CONVENTIONS.index("dimensional_per_deg"), W0_CONVENTIONS.index("coefficient_per_rad")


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
    W0_convention: str  # else the unit of W0[0:3] (convention_scale_into)
    K_scaling: str  # roll | per_weight | none: how K follows the bandwidth rule's W0 (gain_scale)
    regressor_input: str  # policy | applied | position: the delta of Y and Lambda
    lambda_min_every_steps: int  # the diagnostic lambda_min(P) at steps 0, N, 2N, ..., held in between
    lo_deg: np.ndarray
    hi_deg: np.ndarray
    aero: Any  # the controller's aero model
    plant: Any  # for reference lengths, inertia and the aero-input conversion


def pack_params(prm: ADPParams) -> tuple[np.ndarray, np.ndarray]:
    """(cp (icelab.layout.ADP), exponents E (nw, 3) int64) of the frozen parameters, what adp_law reads."""
    E = np.ascontiguousarray(prm.basis.exponents, dtype=np.int64)
    nw = E.shape[0]
    if E.shape[1] != 3 or not 1 <= nw <= NW:
        raise NotImplementedError(f"the compiled ADP law needs a basis of at most {NW} terms in e (3), not {E.shape}")
    pad = lambda v: np.concatenate([np.asarray(v, dtype=float), np.zeros(NW - nw)])  # noqa: E731
    cp = layout.ADP.pack(
        K1_per_s=prm.ndi.K1_per_s,
        lam_per_s=prm.lam_per_s,
        R_diag=prm.R_diag,
        Q_diag=prm.Q_diag,
        v_per_s=prm.v_per_s,
        W0=pad(prm.W0),
        delta_bar=prm.delta_bar,
        unit_per_deg=prm.unit_per_deg,
        delta_origin_deg=prm.delta_origin_deg,
        k_filter_per_s=prm.critic.k_per_s,
        K_diag=pad(np.broadcast_to(prm.critic.K_diag, (nw,))),
        h_s=prm.critic.h_s,
        learn=float(prm.learn),
        W0_bandwidth_rps=prm.W0_bandwidth_rps,
        K_scaling=K_SCALINGS.index(prm.K_scaling),
        regressor_input=REGRESSOR_INPUTS.index(prm.regressor_input),
        W0_convention=W0_CONVENTIONS.index(prm.W0_convention),
        lambda_min_every_steps=prm.lambda_min_every_steps,
        lo_deg=prm.lo_deg,
        hi_deg=prm.hi_deg,
    )
    return cp, E


def _f(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def bandwidth_weights(bw_rps: float, G_u: np.ndarray, R_diag: np.ndarray) -> np.ndarray:
    """(W1, W2, W3) giving the proportional law of eq. (29) the loop gain bw on each rate axis (bandwidth_into)."""
    out = np.empty(3)
    bandwidth_into(float(bw_rps), _f(G_u), _f(R_diag), out)
    return out


def gain_scale(mode: str, W0_eff: np.ndarray, W0: np.ndarray, exponents: np.ndarray) -> np.ndarray:
    """Multiplier of each weight's learning gain K when the bandwidth rule replaces W0 by W0_eff (gain_scale_into)."""
    if mode not in K_SCALINGS:
        raise ValueError(f"controller.adp.K_scaling must be one of {K_SCALINGS}, not {mode!r}")
    E = np.ascontiguousarray(exponents, dtype=np.int64)
    out = np.empty(E.shape[0])
    gain_scale_into(K_SCALINGS.index(mode), _f(W0_eff), _f(W0), E, out)
    return out


@njit(cache=True)
def bandwidth_into(bw, G_u, R, out):
    """(W1, W2, W3) into out giving the proportional law of eq. (29) the loop gain bw on each rate axis.

    With V = sum W_i e_i^2, delta = -R^-1 G^T diag(W) e and e_dot = G delta, the loop matrix is
    G R^-1 G^T diag(W); its diagonal is set to bw (cross-coupling ignored). G_u: rad/s^2 per cost unit."""
    for i in range(3):
        acc = 0.0
        for j in range(G_u.shape[1]):
            acc += G_u[i, j] * G_u[i, j] / R[j]
        out[i] = bw / acc


@njit(cache=True)
def gain_scale_into(mode, W0_eff, W0, E, out):
    """Multiplier of each weight's learning gain K (nw = E.shape[0]) when the bandwidth rule replaces W0 by W0_eff,
    mode a K_SCALINGS index.

    roll: every weight by W0_eff[0] / W0[0]. none: 1. per_weight: the axis ratios r_i = W0_eff[i] / W0[i]
    (1 where W0[i] = 0) combined over the weight's monomial, prod_i r_i^(E_i / sum E): a quadratic e_i^2 gets
    r_i, the cross-terms (W0 = 0) the exponent-weighted geometric mean of their axes' ratios, e.g. e1^2 e2 gets
    r1^(2/3) r2^(1/3); a constant activation (sum E = 0) the geometric mean of all three."""
    nw = E.shape[0]
    for j in range(nw):
        out[j] = 1.0
    if mode == K_ROLL and W0[0] != 0.0:
        for j in range(nw):
            out[j] = W0_eff[0] / W0[0]
    elif mode == K_PER_WEIGHT:
        r = np.ones(3)
        for i in range(3):
            if W0[i] != 0.0:
                r[i] = W0_eff[i] / W0[i]
        for j in range(nw):
            deg = 0.0
            for i in range(3):
                deg += E[j, i]
            acc = 1.0
            for i in range(3):
                acc *= r[i] ** (E[j, i] / deg if deg > 0.0 else 1.0 / 3.0)
            out[j] = acc


@njit(cache=True)
def convention_scale_into(code, qbar, prm, W):
    """W[0:3] of a printed W0 in the convention `code` (a W0_CONVENTIONS index) taken to ours (G_delta in rad/s^2
    per deg, delta in deg), in place; prm: icelab.layout.PLANT.

    With G_delta read as the coefficient derivative dC/d delta per unit u (rad or deg) and delta in u, the
    quadratic law delta_u = -R^-1 G_C^T diag(W) e is ours with W_i c^2 / s_i: c = deg per u, and
    s_i = q_bar S l_i (J^-1)_ii the angular acceleration per unit coefficient on axis i (cross-inertia dropped)."""
    if code == W0_DIMENSIONAL:
        return
    c = RAD2DEG if code == W0_COEF_RAD else 1.0
    qS, Ji = qbar * prm[PL.S_ft2], prm[PL.J_inv : PL.J_inv + 9]
    ref = (prm[PL.span_ft], prm[PL.mac_ft], prm[PL.span_ft])
    for i in range(3):
        W[i] = W[i] * (c * c / (qS * ref[i] * Ji[4 * i]))


@njit(cache=True)
def adp_first_step(cs, x, G_u, qbar, cp, E, prm):
    """First step: W0[0:3] by the bandwidth rule (if bw > 0, with K scaled by gain_scale_into) or converted from
    the printed convention (convention_scale_into); x2_d = x2 - e0, e0 the error whose quadratic-part policy
    gives the moment of the positions (G (-R^-1 G^T diag(W) e0) = G target; zero with delta_origin = trim)."""
    m, unit, nw = G_u.shape[1], cp[CPA.unit_per_deg], E.shape[0]
    R = cp[CPA.R_diag : CPA.R_diag + m]
    W = cs[CS.W : CS.W + nw]
    W[:] = cp[CPA.W0 : CPA.W0 + nw]
    cs[CS.K : CS.K + nw] = cp[CPA.K_diag : CPA.K_diag + nw]
    if cp[CPA.W0_bandwidth_rps] > 0.0:
        bandwidth_into(cp[CPA.W0_bandwidth_rps], G_u, R, W)
        scale = np.empty(nw)
        gain_scale_into(cp[CPA.K_scaling], W, cp[CPA.W0 : CPA.W0 + nw], E, scale)
        cs[CS.K : CS.K + nw] = cp[CPA.K_diag : CPA.K_diag + nw] * scale
    else:
        convention_scale_into(cp[CPA.W0_convention], qbar, prm, W)
    cs[CS.P : CS.P + NW * NW] = 0.0
    cs[CS.Q : CS.Q + NW] = 0.0
    target = (x[XD : XD + m] - cp[CPA.delta_origin_deg : CPA.delta_origin_deg + m]) * unit
    e0 = np.zeros(3)
    if np.any(target != 0.0):
        D = np.diag(W[:3].copy())
        L = -G_u @ (G_u.T / R.reshape((m, 1))) @ D
        e0 = np.linalg.lstsq(L, G_u @ target, rcond=3 * 2.220446049250313e-16)[0]
    for i in range(3):
        cs[CS.x2_d_rps + i] = x[XP + i] - e0[i]
    cs[CS.started] = 1.0


@njit(cache=True)
def e_dot_model(x, x2c, g2_pos, G_deg, step, prm, lam, e_dot):
    """The e_dot of eq. (32) into e_dot: f2 + g2 - lam (x2_c - x2), f2(x2) = -J^-1 (x2 x J x2) the gyroscopic
    term of eq. (5), g2 linearised at x: g2(pos) + G step (step = delta - pos, deg); prm: icelab.layout.PLANT."""
    Ji, Jm = prm[PL.J_inv : PL.J_inv + 9], prm[PL.J_slugft2 : PL.J_slugft2 + 9]
    p, q, r = x[X.p_rps], x[X.q_rps], x[X.r_rps]
    h0 = Jm[0] * p + Jm[1] * q + Jm[2] * r
    h1 = Jm[3] * p + Jm[4] * q + Jm[5] * r
    h2 = Jm[6] * p + Jm[7] * q + Jm[8] * r
    w0, w1, w2 = q * h2 - r * h1, r * h0 - p * h2, p * h1 - q * h0
    for i in range(3):
        g2 = g2_pos[i]
        for j in range(G_deg.shape[1]):
            g2 += G_deg[i, j] * step[j]
        f2 = -(Ji[3 * i] * w0 + Ji[3 * i + 1] * w1 + Ji[3 * i + 2] * w2)
        e_dot[i] = f2 + g2 - lam * (x2c[i] - x[XP + i])


@njit(cache=True)
def adp_work(nw, m):
    """The scratch arrays of adp_law for nw weights and m effectors, allocated once per run."""
    return (
        (np.empty((3, m)), np.empty(3), np.empty(nw), np.empty((3, nw)), np.empty(3)),
        (np.empty(m), np.empty(m), np.empty(m), np.empty(3), np.empty(nw)),
        C.critic_work(nw),
    )


@njit(cache=True, inline="always")  # inlined into the fused loop: a call passing its arrays costs ~0.3 us
def adp_law(cs, x, x2c, g2_pos, G_deg, qbar, cp, E, prm, learn, u, sig, wk):
    """One ADP / proportional step: the command u (deg) and cs; W, lambda_min and the diagnostics into sig.

    x2c: the NDI rate command; g2_pos (3,), G_deg (3, m): the controller's moment model at the positions
    (rad/s^2, per deg); qbar: dynamic pressure (the printed-W0 conversion); prm: icelab.layout.PLANT of the
    controller's airframe; learn: the critic learns (adp.learn); wk: adp_work."""
    nw, m = E.shape[0], G_deg.shape[1]
    (G_u, e, psi, grad, gW), (delta_u, step, delta_in, e_dot, Y), crit_wk = wk
    unit = cp[CPA.unit_per_deg]
    for i in range(3):
        for j in range(m):
            G_u[i, j] = G_deg[i, j] / unit
    first = cs[CS.started] == 0.0
    if first:
        adp_first_step(cs, x, G_u, qbar, cp, E, prm)
    for i in range(3):
        e[i] = x[XP + i] - cs[CS.x2_d_rps + i]
    C.psi_grad(E, e, psi, grad)
    W = cs[CS.W : CS.W + nw]
    gW[:] = 0.0
    for i in range(3):
        for j in range(nw):
            gW[i] += grad[i, j] * W[j]
    regin = cp[CPA.regressor_input]
    for j in range(m):  # eq. (29); u is clipped to the position limits, delta_u is not
        delta_u[j] = -0.5 * (1.0 / cp[CPA.R_diag + j]) * (G_u[0, j] * gW[0] + G_u[1, j] * gW[1] + G_u[2, j] * gW[2])
        total = cp[CPA.delta_origin_deg + j] + delta_u[j] / unit
        u[j] = min(max(total, cp[CPA.lo_deg + j]), cp[CPA.hi_deg + j])
        if regin == REG_POLICY:  # policy: Y and Lambda under the unclipped delta (Remark 5)
            step[j], delta_in[j] = total - x[XD + j], delta_u[j]
        else:  # applied: the command sent; position: the measured positions
            d_deg = u[j] if regin == REG_APPLIED else x[XD + j]
            step[j], delta_in[j] = d_deg - x[XD + j], (d_deg - cp[CPA.delta_origin_deg + j]) * unit
    e_dot_model(x, x2c, g2_pos, G_deg, step, prm, cp[CPA.lam_per_s], e_dot)
    Lam = C.running_cost_diag(
        e, cp[CPA.Q_diag : CPA.Q_diag + 3], delta_in, cp[CPA.R_diag : CPA.R_diag + m],
        cp[CPA.delta_bar : CPA.delta_bar + m],
    )  # fmt: skip
    if learn:
        C.regressor_into(psi, grad, e_dot, cp[CPA.v_per_s], Y)  # eq. (32)
        P = cs[CS.P : CS.P + nw * nw].reshape((nw, nw))
        Q, W, K = cs[CS.Q : CS.Q + nw], cs[CS.W : CS.W + nw], cs[CS.K : CS.K + nw]
        C.critic_update(P, Q, W, K, Y, Lam, cp[CPA.k_filter_per_s], cp[CPA.h_s], *crit_wk)
    for i in range(3):
        sig[SIG_E + i] = e[i]
        sig[SIG_EDM + i] = e_dot[i]
        cs[CS.x2_d_rps + i] += cp[CPA.h_s] * cp[CPA.lam_per_s] * (x2c[i] - x[XP + i])  # eq. (16)
    if (learn or first) and cs[CS.step] % cp[CPA.lambda_min_every_steps] == 0.0:
        cs[CS.lambda_min_P] = C.lambda_min_sym(cs[CS.P : CS.P + nw * nw].reshape((nw, nw)))
    cs[CS.step] += 1.0
    for i in range(7):  # zeros past nw
        sig[SIG_W + i] = cs[CS.W + i]
    sig[SIG.lambda_min_P] = cs[CS.lambda_min_P]
    sig[SIG.W8] = cs[CS.W + 7] if nw == 8 else np.nan
    sig[SIG.Lambda_cost] = Lam


class ADPState(NamedTuple):
    """The controller state cs (icelab.layout.CTRL_STATE) of nw critic weights, read by name."""

    cs: np.ndarray
    nw: int

    @property
    def x2_d(self) -> np.ndarray | None:
        """None until the first step (then x2_d = x2 - e0)."""
        return self.cs[layout.CTRL_STATE.slice("x2_d_rps")] if self.cs[CS.started] else None

    def with_x2_d(self, x2_d: np.ndarray) -> ADPState:
        """The state with x2_d set (started)."""
        cs = self.cs.copy()
        cs[layout.CTRL_STATE.slice("x2_d_rps")] = x2_d
        cs[CS.started] = 1.0
        return ADPState(cs, self.nw)

    @property
    def critic(self) -> C.CriticState:
        n = self.nw
        return C.CriticState(P=self.cs[CS.P : CS.P + n * n].reshape(n, n), Q=self.cs[CS.Q : CS.Q + n],
                             W=self.cs[CS.W : CS.W + n])  # fmt: skip

    @property
    def K_diag(self) -> np.ndarray:
        """The learning gain in use (eq. 39), set with W0 at the first step."""
        return self.cs[CS.K : CS.K + self.nw]

    @property
    def step(self) -> int:
        return int(self.cs[CS.step])

    @property
    def lambda_min_P(self) -> float:
        """The diagnostic, held between evaluations (lambda_min_every_steps)."""
        return float(self.cs[CS.lambda_min_P])


class ADPController:
    """Controller interface (icelab.control.base) for ADP (learn=True) and proportional (learn=False): the
    readable adapter of adp_law."""

    compiled = True  # adp_law is compiled: the fast engine flies it

    def __init__(self, prm: ADPParams, name: str = "adp"):
        self.prm = prm
        self.name = name
        self.cp, self.E = pack_params(prm)
        self.plant_prm = pack_plant(prm.plant)
        self._wk = None  # adp_law's scratch, made at the first step (a fast-engine run never steps here)

    @property
    def n_features(self) -> int:
        return self.prm.basis.n_features

    def _work(self):
        if self._wk is None:
            self._wk = adp_work(self.E.shape[0], len(self.prm.lo_deg))
        return self._wk

    @property
    def effort(self) -> EffortWeights:
        """The ADP's own R (per deg^2) and deflection origin."""
        return EffortWeights(float(self.prm.R_diag[0]) * self.prm.unit_per_deg**2, self.prm.delta_origin_deg)

    def learned_gain(self, state: ADPState) -> np.ndarray:
        return state.K_diag

    def reset(self) -> ADPState:
        cs, nw = np.zeros(layout.CTRL_STATE.size), self.E.shape[0]
        cs[CS.W : CS.W + nw] = self.prm.W0
        cs[CS.K : CS.K + nw] = self.prm.critic.K_diag
        cs[CS.lambda_min_P] = np.nan
        return ADPState(cs, nw)

    def step(self, state: ADPState, t: float, meas: Measurement, ref: Reference):
        prm, x = self.prm, _f(meas.x)
        x2_c = rate_command(prm.ndi, meas, ref)
        g2_pos, G_deg = moment_model(x, x[schema.act_slices(schema.n_effectors_of(x))[0]], prm.aero, prm.plant)
        cs, u, sig = state.cs.copy(), np.empty(G_deg.shape[1]), np.full(layout.SIGNALS.size, np.nan)
        adp_law(cs, x, x2_c, _f(g2_pos), _f(G_deg), dynamic_pressure_psf(x), self.cp, self.E, self.plant_prm,
                prm.learn, u, sig, self._work())  # fmt: skip
        nw = self.E.shape[0]
        info = {f"{a}_c_dps": x2_c[i] * RAD2DEG for i, a in enumerate(layout.X2_AXES)}
        info.update({f"W{i + 1}": float(cs[CS.W + i]) for i in range(nw)})
        info["lambda_min_P"] = float(sig[SIG.lambda_min_P])
        info["Lambda_cost"] = float(sig[SIG.Lambda_cost])
        for i, a in enumerate(layout.X2_AXES):
            info[f"e_{a}_rps"] = float(sig[SIG_E + i])
            info[f"edot_model_{a}_rps2"] = float(sig[SIG_EDM + i])
        return u, ADPState(cs, nw), info
