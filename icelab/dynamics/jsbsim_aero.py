"""An imported JSBSim aircraft as an icelab aero model and aircraft (issue 29 item 2: ``aircraft=f16``).

`JSBSimAero` gives the function trees in icelab's coefficient convention: the body force and moment of
icelab.aircraft.jsbsim.forces_moments_body, in wind axes over q_bar S (CL, CD, CY) and over q_bar S b, c, b
(Cl, Cm, Cn), at the deflections of the commanded effectors (deg, the definition's fcs/...-pos-rad in rad), the
other effector inputs held (0: flaps, leading-edge flap, speed brake, gear up). The trees read Mach and the
altitude, so the model declares ``reads_flight_condition`` and icelab.dynamics.plant passes V and h. The
controllers' Jacobian d C / d delta is a central difference of the trees (`JACOBIAN_STEP_DEG`), all points in
one broadcast evaluation.

`imported_aircraft` builds icelab's Aircraft from the definition: mass, inertia and geometry, the effectors'
position and rate limits (icelab.aircraft.jsbsim.fcs), the thrust line's arm about the c.g.; the actuator poles
are the config's (the definition's <kinematic> elements are pure rate limits; docs/interpretation.md, "F-16").
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from icelab.aircraft.jsbsim import JSBSimAircraft, aircraft_path, forces_moments_body, load_aircraft, state_properties
from icelab.aircraft.jsbsim.fcs import Effector, commanded_effectors, table_range_deg
from icelab.aircraft.kinematics import body_to_wind
from icelab.aircraft.params import G0_FPS2, Actuators, Aircraft, MassGeometry
from icelab.units import DEG

JACOBIAN_STEP_DEG = 1e-3  # central difference of the function trees (piecewise linear: the local slope)


@dataclass(frozen=True, eq=False)
class JSBSimAero:
    """icelab's aero-model interface (coefficients, coefficients_and_jacobian, the table envelope) over the trees."""

    ac: JSBSimAircraft
    effectors: tuple[Effector, ...]
    held: dict[str, float] = field(default_factory=dict)  # the other fcs/ and gear/ inputs
    alpha_range_deg: tuple[float, float] = (-10.0, 45.0)
    beta_range_deg: tuple[float, float] = (-30.0, 30.0)
    reads_flight_condition = True  # icelab.dynamics.plant passes V_fps and h_ft

    def _eval(self, alpha_deg, beta_deg, delta_deg, p_hat, q_hat, r_hat, V_fps, h_ft) -> np.ndarray:
        """(6,) coefficients at the deflections delta_deg (n,) (Python floats: the trees' scalar path), or (6, k)
        at k deflection vectors (n, k) in one broadcast evaluation."""
        ac = self.ac
        a, b = float(alpha_deg) * DEG, float(beta_deg) * DEG
        L = np.array([ac.span_ft, ac.chord_ft, ac.span_ft])
        pqr = 2.0 * float(V_fps) * np.array([p_hat, q_hat, r_hat], dtype=float) / L
        props = state_properties(ac, float(V_fps), a, b, pqr, float(h_ft))
        props.update(self.held)
        for i, e in enumerate(self.effectors):
            props[e.prop] = delta_deg[i] * DEG
        F_b, M_b, _ = forces_moments_body(ac, props)
        qS = props["aero/qbar-psf"] * ac.S_ft2
        F_w = body_to_wind(a, b) @ F_b
        M = M_b / (qS * L.reshape((3,) + (1,) * (M_b.ndim - 1)))
        return np.stack([-F_w[2] / qS, -F_w[0] / qS, F_w[1] / qS, M[0], M[1], M[2]])

    def coefficients(self, alpha_deg, beta_deg, delta_deg, p_hat=0.0, q_hat=0.0, r_hat=0.0, *, V_fps, h_ft):
        d = [float(v) for v in np.asarray(delta_deg, dtype=float).ravel()]
        return self._eval(alpha_deg, beta_deg, d, p_hat, q_hat, r_hat, V_fps, h_ft)

    def coefficients_and_jacobian(
        self, alpha_deg, beta_deg, delta_deg, p_hat=0.0, q_hat=0.0, r_hat=0.0, *, V_fps, h_ft
    ):
        d = np.asarray(delta_deg, dtype=float)
        n, h = d.size, JACOBIAN_STEP_DEG
        pts = np.hstack([d[:, None], d[:, None] + h * np.eye(n), d[:, None] - h * np.eye(n)])
        C = self._eval(alpha_deg, beta_deg, pts, p_hat, q_hat, r_hat, V_fps, h_ft)
        return C[:, 0], (C[:, 1 : n + 1] - C[:, n + 1 :]) / (2 * h)


@functools.lru_cache(maxsize=8)
def imported(name: str, effectors: tuple[str, ...], poles_per_s: tuple[float, float]) -> tuple[Aircraft, JSBSimAero]:
    """(icelab Aircraft, aero model) of the JSBSim aircraft ``name`` commanding ``effectors`` (fcs/ properties)."""
    ac = load_aircraft(name)
    path = aircraft_path(name)
    eff = commanded_effectors(name, effectors)
    J = np.asarray(ac.J_slugft2, dtype=float)
    if J[0, 1] or J[1, 2]:
        raise ValueError(f"{name}: Ixy, Iyz non-zero: icelab's inertia (eq. 6) holds Ixz only")
    mg = MassGeometry(
        weight_lbf=ac.mass_slug * G0_FPS2,  # icelab's mass = weight / G0: the definition's mass exactly
        Ixx_slugft2=J[0, 0],
        Iyy_slugft2=J[1, 1],
        Izz_slugft2=J[2, 2],
        Ixz_slugft2=J[0, 2],
        span_ft=ac.span_ft,
        mac_ft=ac.chord_ft,
        S_ft2=ac.S_ft2,
    )
    a, b = (float(p) for p in poles_per_s)
    n = len(eff)
    act = Actuators(
        pole_a=(a,) * n,
        pole_b=(b,) * n,
        gain=(a * b,) * n,  # unit DC gain
        min_deg=tuple(e.min_deg for e in eff),
        max_deg=tuple(e.max_deg for e in eff),
        rate_dps=tuple(e.rate_dps for e in eff),
        names=tuple(e.name for e in eff),
    )
    arms = [ac.to_body_ft(r) for r in ac.thrusters_in]
    arm = tuple(float(v) for v in (np.mean(arms, axis=0) if arms else np.zeros(3)))
    aircraft = Aircraft(mg=mg, act=act, name=f"{ac.name} (JSBSim)", thrust_arm_ft=arm)
    held = {p: 0.0 for p in ac.effector_inputs if p not in effectors}
    aero = JSBSimAero(ac, eff, held, table_range_deg(path, "aero/alpha-rad"), table_range_deg(path, "aero/beta-rad"))
    return aircraft, aero
