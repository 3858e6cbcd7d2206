"""The plant: aircraft forces and moments feeding the pure EOM, plus actuators (a pure derivative)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from icelab import schema
from icelab.aircraft.actuators import ActuatorArrays, actuator_derivative
from icelab.aircraft.atmosphere import density_slugft3
from icelab.aircraft.kinematics import body_to_velocity, body_to_wind
from icelab.aircraft.params import Aircraft
from icelab.dynamics.eom import rigid_body_derivative
from icelab.layout import X
from icelab.units import RAD2DEG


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


def dynamic_pressure_psf(x: np.ndarray) -> float:
    """q_bar = rho(h) V^2 / 2 (lbf/ft^2) of a plant state."""
    return 0.5 * density_slugft3(x[X.h_ft]) * x[X.V_fps] * x[X.V_fps]


def _aero_inputs(x: np.ndarray, plant: Plant) -> tuple[float, float, float, float, float, float]:
    V = x[X.V_fps]
    b, c = plant.ac.mg.span_ft, plant.ac.mg.mac_ft
    p_hat, q_hat, r_hat = x[X.p_rps] * b / (2 * V), x[X.q_rps] * c / (2 * V), x[X.r_rps] * b / (2 * V)
    return x[X.alpha_rad] * RAD2DEG, x[X.beta_rad] * RAD2DEG, p_hat, q_hat, r_hat, dynamic_pressure_psf(x)


def _condition(x: np.ndarray, aero: Any) -> dict[str, float]:
    """The flight condition for an aero model that declares it reads one (``reads_flight_condition``: an
    imported aircraft's function trees read Mach and altitude, icelab.dynamics.jsbsim_aero); {} for the ICE's."""
    if getattr(aero, "reads_flight_condition", False):
        return {"V_fps": float(x[X.V_fps]), "h_ft": float(x[X.h_ft])}
    return {}


def forces_moments(x: np.ndarray, thrust_lbf: float, plant: Plant, aero: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """(F_v, M_b): aero + thrust force in the velocity frame (lbf) and aero moment in body axes (ft lbf).

    Deflections are the actuator positions in x. Aero forces act in wind axes as (-D, Y, -L);
    thrust acts along the body x axis, through the c.g. or at ``ac.thrust_arm_ft`` from it.
    """
    aero = plant.aero if aero is None else aero
    alpha_deg, beta_deg, p_hat, q_hat, r_hat, qbar = _aero_inputs(x, plant)
    pos = x[schema.N_RIGID : schema.N_RIGID + schema.n_effectors_of(x)]
    C = aero.coefficients(alpha_deg, beta_deg, pos, p_hat, q_hat, r_hat, **_condition(x, aero))
    qS = qbar * plant.ac.mg.S_ft2
    F_w = qS * np.array([-C[1], C[2], -C[0]])
    alpha, beta, mu = x[X.alpha_rad], x[X.beta_rad], x[X.mu_rad]
    F_b = body_to_wind(alpha, beta).T @ F_w
    F_b[0] += thrust_lbf
    M_b = qS * plant.ref_len_ft * C[3:6]
    if any(plant.ac.thrust_arm_ft):  # an imported aircraft's thrust line off the c.g. (the ICE's passes through it)
        M_b = M_b + np.cross(plant.ac.thrust_arm_ft, (thrust_lbf, 0.0, 0.0))
    return body_to_velocity(alpha, beta, mu) @ F_b, M_b


def plant_derivative(
    x: np.ndarray, delta_cmd_deg: np.ndarray, thrust_lbf: float, d_rps2: np.ndarray, plant: Plant
) -> np.ndarray:
    """d/dt of the full plant state (schema layout): rigid body + actuators."""
    F_v, M_b = forces_moments(x, thrust_lbf, plant)
    return derivative_from_forces(x, F_v, M_b, delta_cmd_deg, d_rps2, plant)


def derivative_from_forces(
    x: np.ndarray, F_v: np.ndarray, M_b: np.ndarray, delta_cmd_deg: np.ndarray, d_rps2: np.ndarray, plant: Plant
) -> np.ndarray:
    """plant_derivative given forces_moments(x, ...): for a caller that needs the moments too."""
    out = np.empty(x.shape[0])
    out[: schema.N_RIGID] = rigid_body_derivative(
        x[: schema.N_RIGID], F_v, M_b, d_rps2, plant.mass_slug, plant.J, plant.J_inv
    )
    pos, rate = schema.act_slices(schema.n_effectors_of(x))
    out[pos], out[rate] = actuator_derivative(x[pos], x[rate], delta_cmd_deg, plant.act)
    return out


def moment_model(x: np.ndarray, delta_deg: np.ndarray, aero: Any, plant: Plant) -> tuple[np.ndarray, np.ndarray]:
    """A controller's model of the aero angular acceleration and its deflection Jacobian.

    Returns g2 = J^-1 M_a (rad/s^2) at deflections ``delta_deg`` and G_delta = d g2 / d delta
    (3 x effectors, rad/s^2 per deg), from the given aero model (the controller's interpolation).
    """
    alpha_deg, beta_deg, p_hat, q_hat, r_hat, qbar = _aero_inputs(x, plant)
    C, dC = aero.coefficients_and_jacobian(alpha_deg, beta_deg, delta_deg, p_hat, q_hat, r_hat, **_condition(x, aero))
    scale = qbar * plant.ac.mg.S_ft2 * plant.ref_len_ft
    g2 = plant.J_inv @ (scale * C[3:6])
    G = plant.J_inv @ (scale[:, None] * dC[3:6, :])
    return g2, G
