"""Compiled controllers on flat arrays: the NDI outer loop, the ADP / proportional rate loop with the critic
update, and INDIPI with the pseudo-inverse allocator (rpi and wls: icelab.fast.allocation_nb).

The critic's per-step law (basis, regressor, cost, filter and weight step, lambda_min) is icelab.control.critic's
compiled functions, called here. The readable definitions of the rest are icelab.control.{ndi, adp, indipi,
allocation}; these kernels do the same arithmetic (closed forms replace a few 3x3 inverses and solves, so results
agree to rounding, not bitwise).
`pack_controller` reads the frozen parameters of a controller built by `make_controller`, so both engines fly
exactly the same parameters. Every vector is laid out as icelab.layout declares it:

- ``cp``: the controller parameters, icelab.layout.ADP (ADP and proportional) or INDIPI, offsets CPA.* / CPI.*;
- ``cs``: the controller state, icelab.layout.CTRL_STATE, offsets CS.*. nw = 7 (the paper's basis) or 8 (the
  bias-neuron ablation), the rows of the exponent matrix E;
- ``sig``: the step's signals, icelab.layout.SIGNALS, offsets SIG.* (the critic's columns are written there).
"""

from __future__ import annotations

import math

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.choices import K_SCALINGS, REGRESSOR_INPUTS, W0_CONVENTIONS
from icelab.control import allocation, critic
from icelab.fast.allocation_nb import rpi_nb, wls_nb
from icelab.fast.plant_nb import FW, PL, X, aero_nb, qbar_nb
from icelab.units import RAD2DEG

NE, NW = schema.N_EFF, layout.NW
KIND_ADP, KIND_PROPORTIONAL, KIND_INDIPI = 0, 1, 2
KINDS = {"adp": KIND_ADP, "proportional": KIND_PROPORTIONAL, "indipi": KIND_INDIPI}
CPN, CPA, CPI, CS, SIG = layout.NDI.at, layout.ADP.at, layout.INDIPI.at, layout.CTRL_STATE.at, layout.SIG
assert CPA.K1_per_s == CPI.K1_per_s == CPN.K1_per_s  # rate_command_nb reads either kind's cp
ALLOC_PINV, ALLOC_RPI, ALLOC_WLS = (layout.ALLOCATORS.index(a) for a in ("pinv", "rpi", "wls"))
SIG_X2C = layout.SIGNALS.block(["p_c_dps", "q_c_dps", "r_c_dps"])
SIG_W = layout.SIGNALS.block(schema.TS_CRITIC[:7])
SIG_E = layout.SIGNALS.block([f"e_{a}_rps" for a in layout.X2_AXES])
SIG_EDM = layout.SIGNALS.block([f"edot_model_{a}_rps2" for a in layout.X2_AXES])
XP = X.p_rps  # the body rates p, q, r are consecutive in the state
XD = X.act_pos_deg
assert (X.q_rps, X.r_rps) == (XP + 1, XP + 2)
K_NONE, K_ROLL, K_PER_WEIGHT = (K_SCALINGS.index(k) for k in ("none", "roll", "per_weight"))
REG_POLICY, REG_APPLIED = REGRESSOR_INPUTS.index("policy"), REGRESSOR_INPUTS.index("applied")
W0_DIMENSIONAL, W0_COEF_RAD = W0_CONVENTIONS.index("dimensional_per_deg"), W0_CONVENTIONS.index("coefficient_per_rad")


def pack_controller(ctrl) -> tuple[int, np.ndarray, np.ndarray]:
    """(kind code, cp, exponents (nw, 3) int64) from a controller made by icelab.control.factory."""
    if getattr(ctrl, "name", None) not in KINDS:  # a controller added as the README's "Extending" describes
        raise NotImplementedError(f"the fast engine flies {', '.join(KINDS)}, not {getattr(ctrl, 'name', ctrl)!r}")
    prm = ctrl.prm
    kind = KINDS[ctrl.name]
    if kind == KIND_INDIPI:
        cp = layout.INDIPI.pack(
            K1_per_s=prm.ndi.K1_per_s,
            K_rate_per_s=prm.K_rate_per_s,
            feedforward=float(prm.feedforward),
            lo_deg=prm.limits.lo_deg,
            hi_deg=prm.limits.hi_deg,
            rate_dps=prm.limits.rate_dps,
            dt_s=prm.dt_s,
            **_allocator_fields(prm.allocate),
        )
        return kind, cp, np.zeros((7, 3), dtype=np.int64)
    E = np.ascontiguousarray(prm.basis.exponents, dtype=np.int64)
    nw = E.shape[0]
    if E.shape[1] != 3 or not 1 <= nw <= NW:
        raise NotImplementedError(f"the fast engine needs a basis of at most {NW} terms in e (3), not {E.shape}")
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
        K_diag=pad(prm.critic.K_diag),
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
    return kind, cp, E


def _allocator_fields(alloc) -> dict:
    """The allocator's code and frozen cost (icelab.control.allocation), INDIPI's allocator fields."""
    if alloc is allocation.pinv_allocate:  # no cost: the fields are unused
        z = np.zeros(NE)
        return dict(allocator=ALLOC_PINV, alloc_R_deg=z, alloc_delta_p_deg=z, wls_gamma=0.0, wls_axis_weight=0.0)
    if not isinstance(alloc, (allocation.RPIAllocator, allocation.WLSAllocator)):
        raise NotImplementedError(f"the fast engine has the pinv, rpi and wls allocators, not {alloc!r}")
    return dict(
        allocator=ALLOC_RPI if isinstance(alloc, allocation.RPIAllocator) else ALLOC_WLS,
        alloc_R_deg=alloc.cost.R_deg,
        alloc_delta_p_deg=alloc.cost.delta_p_deg,
        wls_gamma=alloc.cost.gamma,
        wls_axis_weight=float(allocation.AXIS_WEIGHTS.index(alloc.cost.axis_weight)),
    )


@njit(cache=True)
def rate_command_nb(x, xdot, x1c, x1cd, cp, out):
    """NDI eq. (14): x2_c = g1^-1 (x1d_dot - f1) = M x1d_dot + T_vb^T w_v, with M the matrix of eq. (2)."""
    al, be, mu, ga = x[X.alpha_rad], x[X.beta_rad], x[X.mu_rad], x[X.gamma_rad]
    chi_dot, ga_dot = xdot[X.chi_rad], xdot[X.gamma_rad]
    ca, sa, cb, sb = math.cos(al), math.sin(al), math.cos(be), math.sin(be)
    cm, sm = math.cos(mu), math.sin(mu)
    wv0, wv1, wv2 = -chi_dot * math.sin(ga), ga_dot, chi_dot * math.cos(ga)
    t0 = ca * cb * wv0 + (-ca * sb * cm + sa * sm) * wv1 + (-ca * sb * sm - sa * cm) * wv2
    t1 = sb * wv0 + cb * cm * wv1 + cb * sm * wv2
    t2 = sa * cb * wv0 + (-sa * sb * cm - ca * sm) * wv1 + (-sa * sb * sm + ca * cm) * wv2
    d0 = cp[CPN.K1_per_s] * (x1c[0] - mu) + x1cd[0]  # x1 = (mu, alpha, beta), layout.X1_AXES
    d1 = cp[CPN.K1_per_s + 1] * (x1c[1] - al) + x1cd[1]
    d2 = cp[CPN.K1_per_s + 2] * (x1c[2] - be) + x1cd[2]
    out[0] = ca * cb * d0 + sa * d2 + t0
    out[1] = sb * d0 + d1 + t1
    out[2] = sa * cb * d0 - ca * d2 + t2


@njit(cache=True)
def moment_model_nb(x, prm, ak, C, Jc, g2, G, have, fw=None):
    """icelab.dynamics.plant.moment_model: g2 = J^-1 M_a (rad/s^2), G = d g2 / d delta (3 x 11, per deg).

    have: C and Jc already hold this model's evaluation at x (the plant's, when the controller uses it; its
    fault's scaled increment included, not a dropped column). fw: the controller model's fault (aero_nb)."""
    if have:
        qbar = qbar_nb(x)
        if fw is not None and fw[0][FW.drop] != 0.0:
            Jc[:, int(fw[0][FW.index])] = 0.0
    else:
        qbar = aero_nb(x, prm, ak, C, Jc, True, fw)
    qS = qbar * prm[PL.S_ft2]
    s0, s1, s2 = qS * prm[PL.span_ft], qS * prm[PL.mac_ft], qS * prm[PL.span_ft]
    Ji = prm[PL.J_inv : PL.J_inv + 9]
    m0, m1, m2 = s0 * C[3], s1 * C[4], s2 * C[5]
    for i in range(3):
        g2[i] = Ji[3 * i] * m0 + Ji[3 * i + 1] * m1 + Ji[3 * i + 2] * m2
    for j in range(NE):
        a0, a1, a2 = s0 * Jc[3, j], s1 * Jc[4, j], s2 * Jc[5, j]
        for i in range(3):
            G[i, j] = Ji[3 * i] * a0 + Ji[3 * i + 1] * a1 + Ji[3 * i + 2] * a2


@njit(cache=True)
def gain_scale_nb(mode, W, cp, E, out):
    """icelab.control.adp.gain_scale: the multiplier of each weight's K (mode: a K_SCALINGS index)."""
    nw = E.shape[0]
    w00 = cp[CPA.W0]
    for j in range(nw):
        out[j] = 1.0
    if mode == K_ROLL and w00 != 0.0:
        for j in range(nw):
            out[j] = W[0] / w00
    elif mode == K_PER_WEIGHT:
        r = np.ones(3)
        for i in range(3):
            if cp[CPA.W0 + i] != 0.0:
                r[i] = W[i] / cp[CPA.W0 + i]
        for j in range(nw):
            deg = 0.0
            for i in range(3):
                deg += E[j, i]
            acc = 1.0
            for i in range(3):
                acc *= r[i] ** (E[j, i] / deg if deg > 0.0 else 1.0 / 3.0)
            out[j] = acc


@njit(cache=True)
def adp_first_step_nb(cs, x, G_u, cp, E, prm):
    """First step: W0[0:3] by the bandwidth rule (if bw > 0, with K scaled by gain_scale_nb) or converted from
    the printed convention (icelab.control.adp.convention_scale), x2_d = x2 - e0."""
    R, unit, nw = cp[CPA.R_diag : CPA.R_diag + NE], cp[CPA.unit_per_deg], E.shape[0]
    W = cs[CS.W : CS.W + nw]
    W[:] = cp[CPA.W0 : CPA.W0 + nw]
    cs[CS.K : CS.K + nw] = cp[CPA.K_diag : CPA.K_diag + nw]
    if cp[CPA.W0_bandwidth_rps] > 0.0:
        for i in range(3):
            acc = 0.0
            for j in range(NE):
                acc += G_u[i, j] * G_u[i, j] / R[j]
            W[i] = cp[CPA.W0_bandwidth_rps] / acc
        scale = np.empty(nw)
        gain_scale_nb(cp[CPA.K_scaling], W, cp, E, scale)
        cs[CS.K : CS.K + nw] = cp[CPA.K_diag : CPA.K_diag + nw] * scale
    elif cp[CPA.W0_convention] != W0_DIMENSIONAL:
        c = RAD2DEG if cp[CPA.W0_convention] == W0_COEF_RAD else 1.0
        qS, Ji = qbar_nb(x) * prm[PL.S_ft2], prm[PL.J_inv : PL.J_inv + 9]
        ref = (prm[PL.span_ft], prm[PL.mac_ft], prm[PL.span_ft])
        for i in range(3):
            W[i] = W[i] * (c * c / (qS * ref[i] * Ji[4 * i]))
    cs[CS.P : CS.P + NW * NW] = 0.0
    cs[CS.Q : CS.Q + NW] = 0.0
    target = (x[XD : XD + NE] - cp[CPA.delta_origin_deg : CPA.delta_origin_deg + NE]) * unit
    e0 = np.zeros(3)
    if np.any(target != 0.0):
        D = np.diag(W[:3].copy())
        L = -G_u @ (G_u.T / R.reshape((NE, 1))) @ D
        e0 = np.linalg.lstsq(L, G_u @ target, rcond=3 * 2.220446049250313e-16)[0]
    for i in range(3):
        cs[CS.x2_d_rps + i] = x[XP + i] - e0[i]
    cs[CS.started] = 1.0


@njit(cache=True)
def adp_work_nb(nw):
    """The scratch arrays of adp_step_nb, allocated once per run (see adp_step_nb for their use)."""
    v3, vw, ve = np.empty(3), np.empty(nw), np.empty(NE)
    return (
        (v3, np.empty((3, NE)), np.empty((3, NE)), np.empty(3), vw, np.empty((3, nw)), np.empty(3)),
        (ve, np.empty(NE), np.empty(NE), np.empty(3), np.empty(nw)),
        critic.critic_work(nw),
    )


@njit(cache=True)
def adp_step_nb(cs, x, x2c, cp, E, prm, ak, C, Jc, have, learn, u, sig, wk, fw=None):
    """icelab.control.adp.ADPController.step: command u (deg); W, lambda_min and diagnostics into sig.

    have: C, Jc hold the model at x already (matched interpolation: the plant's evaluation). wk: adp_work_nb.
    fw: the controller model's fault (moment_model_nb)."""
    nw = E.shape[0]
    (g2_pos, G_deg, G_u, e, psi, grad, gW), (delta_u, step, delta_in, e_dot, Y), crit_wk = wk
    moment_model_nb(x, prm, ak, C, Jc, g2_pos, G_deg, have, fw)
    unit = cp[CPA.unit_per_deg]
    for i in range(3):
        for j in range(NE):
            G_u[i, j] = G_deg[i, j] / unit
    first = cs[CS.started] == 0.0
    if first:
        adp_first_step_nb(cs, x, G_u, cp, E, prm)
    for i in range(3):
        e[i] = x[XP + i] - cs[CS.x2_d_rps + i]
    critic.psi_grad(E, e, psi, grad)
    W = cs[CS.W : CS.W + nw]
    gW[:] = 0.0
    for i in range(3):
        for j in range(nw):
            gW[i] += grad[i, j] * W[j]
    regin = cp[CPA.regressor_input]
    for j in range(NE):  # eq. (29); u is clipped to the position limits, delta_u is not
        delta_u[j] = -0.5 * (1.0 / cp[CPA.R_diag + j]) * (G_u[0, j] * gW[0] + G_u[1, j] * gW[1] + G_u[2, j] * gW[2])
        total = cp[CPA.delta_origin_deg + j] + delta_u[j] / unit
        u[j] = min(max(total, cp[CPA.lo_deg + j]), cp[CPA.hi_deg + j])
        if regin == REG_POLICY:  # policy: Y and Lambda under the unclipped delta (Remark 5)
            step[j], delta_in[j] = total - x[XD + j], delta_u[j]
        else:  # applied: the command sent; position: the measured positions
            d_deg = u[j] if regin == REG_APPLIED else x[XD + j]
            step[j], delta_in[j] = d_deg - x[XD + j], (d_deg - cp[CPA.delta_origin_deg + j]) * unit
    e_dot_model_nb(x, x2c, g2_pos, G_deg, step, prm, cp, e_dot)
    Lam = critic.running_cost_diag(
        e,
        cp[CPA.Q_diag : CPA.Q_diag + 3],
        delta_in,
        cp[CPA.R_diag : CPA.R_diag + NE],
        cp[CPA.delta_bar : CPA.delta_bar + NE],
    )
    if learn:
        critic.regressor_into(psi, grad, e_dot, cp[CPA.v_per_s], Y)  # eq. (32)
        P = cs[CS.P : CS.P + nw * nw].reshape((nw, nw))
        Q, W, K = cs[CS.Q : CS.Q + nw], cs[CS.W : CS.W + nw], cs[CS.K : CS.K + nw]
        critic.critic_update(P, Q, W, K, Y, Lam, cp[CPA.k_filter_per_s], cp[CPA.h_s], *crit_wk)
    for i in range(3):
        sig[SIG_E + i] = e[i]
        sig[SIG_EDM + i] = e_dot[i]
        cs[CS.x2_d_rps + i] += cp[CPA.h_s] * cp[CPA.lam_per_s] * (x2c[i] - x[XP + i])
    if (learn or first) and cs[CS.step] % cp[CPA.lambda_min_every_steps] == 0.0:
        cs[CS.lambda_min_P] = critic.lambda_min_sym(cs[CS.P : CS.P + nw * nw].reshape((nw, nw)))
    cs[CS.step] += 1.0
    for i in range(7):
        sig[SIG_W + i] = cs[CS.W + i]
    sig[SIG.lambda_min_P] = cs[CS.lambda_min_P]
    sig[SIG.W8] = cs[CS.W + 7] if nw == 8 else np.nan
    sig[SIG.Lambda_cost] = Lam


@njit(cache=True)
def e_dot_model_nb(x, x2c, g2_pos, G_deg, step, prm, cp, e_dot):
    """The e_dot of eq. (32): f2 + g2 - lam (x2_c - x2), g2 linearised at x: g2(pos) + G step (step = delta - pos)."""
    Ji, Jm = prm[PL.J_inv : PL.J_inv + 9], prm[PL.J_slugft2 : PL.J_slugft2 + 9]
    p, q, r = x[X.p_rps], x[X.q_rps], x[X.r_rps]
    h0 = Jm[0] * p + Jm[1] * q + Jm[2] * r
    h1 = Jm[3] * p + Jm[4] * q + Jm[5] * r
    h2 = Jm[6] * p + Jm[7] * q + Jm[8] * r
    w0, w1, w2 = q * h2 - r * h1, r * h0 - p * h2, p * h1 - q * h0
    for i in range(3):
        g2 = g2_pos[i]
        for j in range(NE):
            g2 += G_deg[i, j] * step[j]
        f2 = -(Ji[3 * i] * w0 + Ji[3 * i + 1] * w1 + Ji[3 * i + 2] * w2)
        e_dot[i] = f2 + g2 - cp[CPA.lam_per_s] * (x2c[i] - x[XP + i])


GRAM_COND_MIN = 1e-6  # det(G) / trace(G)^3 <= lambda_min / lambda_max of G = B B^T: below, use the SVD


@njit(cache=True)
def min_norm_step_nb(B, r, out):
    """out = B^+ r for a 3 x m B of full row rank, in closed form: B^T y with (B B^T) y = r (Cramer's rule).

    The same as the pseudo-inverse up to rounding of order eps * cond(B B^T); returns False (out untouched)
    when B B^T is too ill-conditioned for that (cond > 1 / GRAM_COND_MIN), for the caller's SVD."""
    g00 = g01 = g02 = g11 = g12 = g22 = 0.0
    for j in range(B.shape[1]):
        b0, b1, b2 = B[0, j], B[1, j], B[2, j]
        g00 += b0 * b0
        g01 += b0 * b1
        g02 += b0 * b2
        g11 += b1 * b1
        g12 += b1 * b2
        g22 += b2 * b2
    c00, c01, c02 = g11 * g22 - g12 * g12, g02 * g12 - g01 * g22, g01 * g12 - g02 * g11
    det = g00 * c00 + g01 * c01 + g02 * c02
    tr = g00 + g11 + g22
    if not (tr > 0.0 and det > GRAM_COND_MIN * tr * tr * tr):
        return False
    c11, c12, c22 = g00 * g22 - g02 * g02, g01 * g02 - g00 * g12, g00 * g11 - g01 * g01
    y0 = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det
    y1 = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det
    y2 = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det
    for j in range(B.shape[1]):
        out[j] = B[0, j] * y0 + B[1, j] * y1 + B[2, j] * y2
    return True


@njit(cache=True)
def indipi_step_nb(cs, x, xdot, x2c, cp, prm, ak, C, Jc, have, u, fw=None, delta_0=None):
    """icelab.control.indipi.INDIPIController.step with the allocator coded in cp (icelab.control.allocation).

    have: C, Jc hold the model at x already (sim1: INDIPI uses the plant's model, evaluated for the plant).
    fw: the controller model's fault (moment_model_nb). delta_0: the increment's base (the synchronised
    filtered positions, Measurement.delta_sync_deg), None for the measured positions."""
    nu = np.empty(3)
    for i in range(3):
        nu[i] = cp[CPI.K_rate_per_s + i] * (x2c[i] - x[XP + i])
    started = cs[CS.started] != 0.0
    if cp[CPI.feedforward] != 0.0 and started:
        for i in range(3):
            nu[i] = nu[i] + (x2c[i] - cs[CS.prev_x2_c_rps + i]) / cp[CPI.dt_s]
    g2, B = np.empty(3), np.empty((3, NE))
    moment_model_nb(x, prm, ak, C, Jc, g2, B, have, fw)
    pos = x[XD : XD + NE]
    base = pos if delta_0 is None else delta_0
    d_nu = np.empty(3)
    for i in range(3):
        d_nu[i] = nu[i] - xdot[XP + i]
    dt = cp[CPI.dt_s]
    lo, hi = np.empty(NE), np.empty(NE)
    for j in range(NE):
        prev = cs[CS.prev_cmd_deg + j] if started else pos[j]
        lo[j] = max(cp[CPI.lo_deg + j], prev - cp[CPI.rate_dps + j] * dt)
        hi[j] = max(min(cp[CPI.hi_deg + j], prev + cp[CPI.rate_dps + j] * dt), lo[j])
    code = cp[CPI.allocator]
    aR = cp[CPI.alloc_R_deg : CPI.alloc_R_deg + NE]
    if code == ALLOC_RPI:
        rpi_nb(B, d_nu, base, lo, hi, aR, u)
    elif code == ALLOC_WLS:
        dp = cp[CPI.alloc_delta_p_deg : CPI.alloc_delta_p_deg + NE]
        wls_nb(B, d_nu, base, lo, hi, aR, dp, cp[CPI.wls_gamma], cp[CPI.wls_axis_weight], u)
    elif not min_norm_step_nb(B, d_nu, u):  # u = B^T (B B^T)^-1 d_nu, the pseudo-inverse's step
        Bp = np.linalg.pinv(B, rcond=1e-10)  # a near rank-deficient B: the SVD with the reference's rcond
        for j in range(NE):
            u[j] = Bp[j, 0] * d_nu[0] + Bp[j, 1] * d_nu[1] + Bp[j, 2] * d_nu[2]
    if code == ALLOC_PINV:
        for j in range(NE):
            u[j] = min(max(base[j] + u[j], lo[j]), hi[j])
    cs[CS.prev_cmd_deg : CS.prev_cmd_deg + NE] = u
    cs[CS.prev_x2_c_rps : CS.prev_x2_c_rps + 3] = x2c
    cs[CS.started] = 1.0
