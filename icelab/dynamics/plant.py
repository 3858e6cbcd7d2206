"""The plant: aircraft forces and moments feeding the pure EOM, plus actuators (a pure derivative).

One law: the per-step functions (dynamic_pressure_psf, aero_inputs, forces_moments_into, plant_rates and
thrust_lbf, over the layouts of icelab.layout) are compiled and called by both engines (icelab.fast flies them
inside its fused loop, after its own aero lookup; the readable functions below call them after the aero
model's). moment_rates is the controllers' moment model after their lookup (the readable controllers call it
through moment_model). `.py_func` steps through a law in a debugger. Their numpy formulation is kept as an
independent oracle in tests/oracles.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.aircraft.actuators import ActuatorArrays, actuator_rates
from icelab.aircraft.atmosphere import density_slugft3
from icelab.aircraft.kinematics import angle_trig
from icelab.aircraft.params import G0_FPS2, Aircraft
from icelab.dynamics.eom import rigid_body_rates
from icelab.layout import X
from icelab.units import RAD2DEG

PL = layout.PLANT.at
HOLD = layout.THRUST_MODES.index("hold")


@dataclass(frozen=True, eq=False)  # identity hash: plants are cached per config
class Plant:
    """Frozen plant parameters: aircraft, its aero model (the plant's interpolation) and derived arrays."""

    ac: Aircraft
    aero: Any  # icelab.aero.AeroModel
    J: np.ndarray
    J_inv: np.ndarray
    mass_slug: float
    act: ActuatorArrays
    ref_len_ft: np.ndarray  # (b, c, b) for (Cl, Cm, Cn)

    @property
    def effectors(self) -> tuple[str, ...]:
        """The effector names, in the order of the actuator states and of every deflection vector."""
        return self.ac.act.names

    @property
    def act_slices(self) -> tuple[slice, slice]:
        """(positions, rates) of the actuators in this plant's state (schema.ACT_POS, ACT_RATE for the ICE)."""
        return schema.act_slices(len(self.ac.act.names))

    @classmethod
    def build(cls, ac: Aircraft, aero: Any) -> Plant:
        J = ac.mg.inertia
        return cls(
            ac=ac,
            aero=aero,
            J=J,
            J_inv=np.linalg.inv(J),
            mass_slug=ac.mg.mass_slug,
            act=ActuatorArrays.from_params(ac.act),
            ref_len_ft=np.array([ac.mg.span_ft, ac.mg.mac_ft, ac.mg.span_ft]),
        )

    @cached_property
    def prm(self) -> np.ndarray:
        """The parameter vector the compiled laws read (icelab.layout.PLANT), packed once per plant."""
        return pack_plant(self)


def pack_plant(plant: Plant) -> np.ndarray:
    """plant's parameters as icelab.layout.PLANT (a new vector)."""
    mg, a = plant.ac.mg, plant.act
    return layout.PLANT.pack(
        mass_slug=plant.mass_slug,
        g_fps2=G0_FPS2,
        S_ft2=mg.S_ft2,
        span_ft=mg.span_ft,
        mac_ft=mg.mac_ft,
        J_slugft2=plant.J,
        J_inv=plant.J_inv,
        act_a=a.a,
        act_b=a.b,
        act_gain=a.gain,
        act_lo_deg=a.lo,
        act_hi_deg=a.hi,
        act_rate_dps=a.rate,
    )


@njit(cache=True)
def dynamic_pressure_psf(x):
    """q_bar = rho(h) V^2 / 2 (lbf/ft^2) of a plant state."""
    return 0.5 * density_slugft3(x[X.h_ft]) * x[X.V_fps] * x[X.V_fps]


@njit(cache=True, inline="always")
def aero_inputs(x, prm):
    """(alpha, beta deg, deflections deg (a view of x), p_hat, q_hat, r_hat) of the aero model at the state x:
    the arguments of an aero model's coefficients (deflections = actuator positions)."""
    V = x[X.V_fps]
    b, c = prm[PL.span_ft], prm[PL.mac_ft]
    n = (x.shape[0] - X.act_pos_deg) // 2  # the effectors: NE for the ICE (icelab.layout.STATE)
    al, be, dl = x[X.alpha_rad] * RAD2DEG, x[X.beta_rad] * RAD2DEG, x[X.act_pos_deg : X.act_pos_deg + n]
    return al, be, dl, x[X.p_rps] * b / (2 * V), x[X.q_rps] * c / (2 * V), x[X.r_rps] * b / (2 * V)


@njit(cache=True)
def forces_moments_into(x, thrust, prm, C, qbar, Fv, Mb, trig):
    """Velocity-frame force (aero + thrust) into Fv and body moment into Mb from the coefficients C at x.

    Aero forces act in wind axes as (-D, Y, -L); thrust acts along the body x axis through the c.g.
    qbar: dynamic_pressure_psf(x); trig: angle_trig(x)."""
    qS = qbar * prm[PL.S_ft2]
    ca, sa, cb, sb, cm, sm = trig
    Fw0, Fw1, Fw2 = -qS * C[1], qS * C[2], -qS * C[0]
    # body = T_wb^T F_w, rows of T_wb: x_w, y_w, z_w in body axes
    Fb0 = ca * cb * Fw0 - ca * sb * Fw1 - sa * Fw2 + thrust
    Fb1 = sb * Fw0 + cb * Fw1
    Fb2 = sa * cb * Fw0 - sa * sb * Fw1 + ca * Fw2
    # velocity = T_vb F_b
    Fv[0] = ca * cb * Fb0 + sb * Fb1 + sa * cb * Fb2
    Fv[1] = (-ca * sb * cm + sa * sm) * Fb0 + cb * cm * Fb1 + (-sa * sb * cm - ca * sm) * Fb2
    Fv[2] = (-ca * sb * sm - sa * cm) * Fb0 + cb * sm * Fb1 + (-sa * sb * sm + ca * cm) * Fb2
    Mb[0] = qS * prm[PL.span_ft] * C[3]
    Mb[1] = qS * prm[PL.mac_ft] * C[4]
    Mb[2] = qS * prm[PL.span_ft] * C[5]


@njit(cache=True, inline="always")
def plant_rates(x, u, thrust, d, prm, C, qbar, Fv, Mb, out):
    """d/dt of the full plant state x into out (icelab.layout.STATE) from the coefficients C at x (and
    qbar = dynamic_pressure_psf(x)): forces and moments (into Fv, Mb), the EOM and the actuators under u.
    Inlined into a compiled caller (a call cost the fast engine about 0.3 us per step)."""
    trig = angle_trig(x)  # once for the forces and the EOM (the same values)
    forces_moments_into(x, thrust, prm, C, qbar, Fv, Mb, trig)
    rigid_body_rates(x, Fv, Mb, d, prm, out, trig)
    actuator_rates(x, u, prm, out)


@njit(cache=True)
def moment_rates(C, Jc, qbar, prm, g2, G):
    """A moment model's angular acceleration g2 = J^-1 M_a (rad/s^2) from the coefficients C and its deflection
    Jacobian G = d g2 / d delta (3 x effectors, rad/s^2 per deg) from dC/ddelta Jc (rows 3-5: Cl, Cm, Cn), at the
    dynamic pressure qbar, on the airframe prm (icelab.layout.PLANT: S, b, c, J^-1)."""
    qS = qbar * prm[PL.S_ft2]
    s0, s1, s2 = qS * prm[PL.span_ft], qS * prm[PL.mac_ft], qS * prm[PL.span_ft]
    Ji = prm[PL.J_inv : PL.J_inv + 9]
    m0, m1, m2 = s0 * C[3], s1 * C[4], s2 * C[5]
    for i in range(3):
        g2[i] = Ji[3 * i] * m0 + Ji[3 * i + 1] * m1 + Ji[3 * i + 2] * m2
    for j in range(G.shape[1]):
        a0, a1, a2 = s0 * Jc[3, j], s1 * Jc[4, j], s2 * Jc[5, j]
        for i in range(3):
            G[i, j] = Ji[3 * i] * a0 + Ji[3 * i + 1] * a1 + Ji[3 * i + 2] * a2


@njit(cache=True, inline="always")
def thrust_lbf(mode, trim_lbf, gain_lbf_per_fps, V_trim_fps, V_fps):
    """The thrust (lbf): the trim thrust (mode layout.THRUST_MODES 'hold'), or the autothrottle law on the
    airspeed error, never negative."""
    if mode == HOLD:
        return trim_lbf
    return max(0.0, trim_lbf + gain_lbf_per_fps * (V_trim_fps - V_fps))


def _vec(v) -> np.ndarray:
    return np.ascontiguousarray(v, dtype=float)


def _condition(x: np.ndarray, aero: Any) -> dict[str, float]:
    """The flight condition for an aero model that declares it reads one (``reads_flight_condition``: an
    imported aircraft's function trees read Mach and altitude, icelab.dynamics.jsbsim_aero); {} for the ICE's."""
    if getattr(aero, "reads_flight_condition", False):
        return {"V_fps": float(x[X.V_fps]), "h_ft": float(x[X.h_ft])}
    return {}


def _coefficients(x: np.ndarray, plant: Plant, aero: Any) -> np.ndarray:
    return _vec(aero.coefficients(*aero_inputs(x, plant.prm), **_condition(x, aero)))


def _thrust_arm(plant: Plant) -> np.ndarray | None:
    """An imported aircraft's thrust line off the c.g. (``ac.thrust_arm_ft``; the ICE's passes through it: None).
    Only the reference engine flies such an aircraft (icelab.fast.options refuses it)."""
    arm = plant.ac.thrust_arm_ft
    return np.asarray(arm, dtype=float) if any(arm) else None


def forces_moments(x: np.ndarray, thrust_lbf: float, plant: Plant, aero: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """(F_v, M_b): aero + thrust force in the velocity frame (lbf) and aero moment in body axes (ft lbf),
    by forces_moments_into; the coefficients from ``aero`` (default the plant's model); plus the thrust line's
    moment about the c.g. where it does not pass through it."""
    x = _vec(x)
    C = _coefficients(x, plant, plant.aero if aero is None else aero)
    F_v, M_b = np.empty(3), np.empty(3)
    forces_moments_into(x, float(thrust_lbf), plant.prm, C, dynamic_pressure_psf(x), F_v, M_b, angle_trig(x))
    arm = _thrust_arm(plant)
    return F_v, (M_b if arm is None else M_b + np.cross(arm, (float(thrust_lbf), 0.0, 0.0)))


def plant_derivative(
    x: np.ndarray, delta_cmd_deg: np.ndarray, thrust_lbf: float, d_rps2: np.ndarray, plant: Plant
) -> np.ndarray:
    """d/dt of the full plant state (schema layout): rigid body + actuators, by plant_rates."""
    x = _vec(x)
    if _thrust_arm(plant) is not None:  # a thrust line off the c.g.: forces_moments adds its moment
        F_v, M_b = forces_moments(x, thrust_lbf, plant)
        return derivative_from_forces(x, F_v, M_b, delta_cmd_deg, d_rps2, plant)
    out, F_v, M_b = np.empty(x.shape[0]), np.empty(3), np.empty(3)
    C = _coefficients(x, plant, plant.aero)
    plant_rates(x, _vec(delta_cmd_deg), float(thrust_lbf), _vec(d_rps2), plant.prm, C, dynamic_pressure_psf(x),
                F_v, M_b, out)  # fmt: skip
    return out


def derivative_from_forces(
    x: np.ndarray, F_v: np.ndarray, M_b: np.ndarray, delta_cmd_deg: np.ndarray, d_rps2: np.ndarray, plant: Plant
) -> np.ndarray:
    """plant_derivative given forces_moments(x, ...): for a caller that needs the moments too."""
    x = _vec(x)
    out = np.empty(x.shape[0])
    rigid_body_rates(x, _vec(F_v), _vec(M_b), _vec(d_rps2), plant.prm, out, angle_trig(x))
    actuator_rates(x, _vec(delta_cmd_deg), plant.prm, out)
    return out


def moment_model(x: np.ndarray, delta_deg: np.ndarray, aero: Any, plant: Plant) -> tuple[np.ndarray, np.ndarray]:
    """A controller's model of the aero angular acceleration and its deflection Jacobian.

    Returns g2 = J^-1 M_a (rad/s^2) at deflections ``delta_deg`` and G_delta = d g2 / d delta
    (3 x effectors, rad/s^2 per deg), from the given aero model (the controller's interpolation), by
    moment_rates.
    """
    x = _vec(x)
    alpha_deg, beta_deg, _, p_hat, q_hat, r_hat = aero_inputs(x, plant.prm)
    cond = _condition(x, aero)
    C, dC = aero.coefficients_and_jacobian(alpha_deg, beta_deg, delta_deg, p_hat, q_hat, r_hat, **cond)
    g2, G = np.empty(3), np.empty((3, np.shape(dC)[1]))
    moment_rates(_vec(C), np.ascontiguousarray(dC, dtype=float), dynamic_pressure_psf(x), plant.prm, g2, G)
    return g2, G
