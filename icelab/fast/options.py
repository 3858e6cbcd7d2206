"""Which config option reaches the fast engine's kernel: one table over every leaf of icelab.config.Config.

Each option is declared once, as one of
- ``packed``: its value reaches run_loop_nb's inputs (icelab.fast.loop_nb.kernel_inputs; the layouts of
  icelab.layout): the plant or controller parameters, the run scalars, x0, the command or disturbance tables;
- ``refused``: the fast engine does not fly it; `refuse` raises NotImplementedError with a one-line message
  and simulate() flies the run on the reference engine (with that warning);
- ``setup``: used outside the kernel only (labels, the engine choice, metrics).

tests/test_fast_options.py walks the config dataclasses: an option missing here fails, and so does a
``packed`` option whose change does not change the kernel's inputs, a ``setup`` option whose change does, and
a ``refused`` option that is not refused. ``when`` gives the other options under which the option matters (the
probe's context); ``alt`` the probe's other value where the default change (x 1.1, flip, +1) does not apply.
A new option: add one line here, and pack it (icelab.layout) or refuse it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

PERTURBED_AERO = "<a copy of the surrogate tables with one coefficient changed>"  # the probe makes it


@dataclass(frozen=True)
class Route:
    kind: str  # packed | refused | setup
    note: str  # where it goes, or the refusal message
    when: dict[str, Any] = field(default_factory=dict)
    alt: Any = None
    accepts: tuple = ()  # refused: the values the fast engine does fly


def packed(note: str, alt: Any = None, **when: Any) -> Route:
    return Route("packed", note, _dotted(when), alt)


def setup(note: str, alt: Any = None) -> Route:
    return Route("setup", note, {}, alt)


def refused(message: str, accepts: tuple, alt: Any = None, **when: Any) -> Route:
    return Route("refused", message, _dotted(when), alt, accepts)


def _dotted(when: dict[str, Any]) -> dict[str, Any]:
    return {k.replace("__", "."): v for k, v in when.items()}


_ADP = {"controller__name": "adp"}
_INDIPI = {"controller__name": "indipi"}
_WLS = {**_INDIPI, "controller__indipi__allocator": "wls"}
_PRINTED = {**_ADP, "controller__adp__W0_bandwidth_rps": 0.0}
_EXPLICIT = {"initial__mode": "explicit"}
_SINE = {"disturbance__kind": "sinusoidal"}
_STEP = {"command__kind": "step", "command__t0_s": 0.0}
_STUCK = {"faults__kind": "stuck", "faults__t_s": 0.05}
_LOE = {"faults__kind": "loe", "faults__t_s": 0.05}
_IMU = {"sensors__kind": "imu"}
_IMU_INDIPI = {**_IMU, "controller__name": "indipi"}  # the filtered angular acceleration: INDIPI reads it

ROUTES: dict[str, Route] = {
    "experiment": setup("the run's label"),
    "aircraft.name": setup("a label"),
    "aircraft.aero_db": packed("plant and controller aero kernel arguments", alt=PERTURBED_AERO),
    "aircraft.jsbsim": refused(
        "the compiled plant and controllers hold the ICE's 11 effectors and tables", accepts=("",), alt="f16"
    ),
    "aircraft.effectors": setup(
        "with aircraft.jsbsim only (refused above): the imported aircraft's effectors", alt=["fcs/elevator-pos-rad"]
    ),
    "aircraft.actuator_poles_per_s": setup("with aircraft.jsbsim only (refused above): its actuator poles"),
    **{
        f"aircraft.{k}": packed("PLANT mass / inertia / geometry (and the trim)")
        for k in ("weight_lbf", "Ixx_slugft2", "Iyy_slugft2", "Izz_slugft2", "Ixz_slugft2", "span_ft", "mac_ft")
    },
    "aircraft.S_ft2": packed("PLANT.S_ft2"),
    "aircraft.actuator_le_gain": packed("PLANT.act_gain"),
    "aircraft.actuator_fast_gain": packed("PLANT.act_gain"),
    "aircraft.thrust_mode": packed("SIM.thrust_mode", alt="autothrottle"),
    "aircraft.autothrottle_gain_lbf_per_fps": packed(
        "SIM.autothrottle_gain_lbf_per_fps", aircraft__thrust_mode="autothrottle"
    ),
    **{f"trim.{k}": packed("x0 and SIM.thrust_trim_lbf (the trim)") for k in ("V_fps", "h_ft", "gamma_deg")},
    "initial.mode": packed("x0", alt="explicit"),
    **{
        f"initial.{k}": packed("x0", **_EXPLICIT)
        for k in ("V_fps", "alpha_deg", "beta_deg", "mu_deg", "gamma_deg", "chi_deg", "p_dps", "q_dps", "r_dps", "h_ft")
    },
    "controller.name": packed("ControllerInputs.kind", alt="indipi"),
    "controller.ndi.K1_per_s": packed("ADP / INDIPI .K1_per_s"),
    "controller.adp.lam_per_s": packed("ADP.lam_per_s", **_ADP),
    "controller.adp.R": packed("ADP.R_diag, SIM.R_units", **_ADP),
    "controller.adp.Q": packed("ADP.Q_diag", **_ADP),
    "controller.adp.K": packed("ADP.K_diag", **_ADP),
    "controller.adp.K_scaling": packed("ADP.K_scaling", alt="per_weight", **_ADP),
    "controller.adp.regressor_input": packed("ADP.regressor_input", alt="applied", **_ADP),
    "controller.adp.v_per_s": packed("ADP.v_per_s", **_ADP),
    "controller.adp.W0": packed("ADP.W0", **_ADP),
    "controller.adp.W0_scale": packed("ADP.W0", **_ADP),
    "controller.adp.W0_bandwidth_rps": packed("ADP.W0_bandwidth_rps", **_ADP),
    "controller.adp.W0_convention": packed("ADP.W0_convention", alt="coefficient_per_deg", **_PRINTED),
    "controller.adp.delta_bar": packed("ADP.delta_bar", **_ADP),
    "controller.adp.k_filter_per_s": packed("ADP.k_filter_per_s", **_ADP),
    "controller.adp.delta_units": packed("ADP.unit_per_deg, R_diag, SIM.R_units", alt="rad", **_ADP),
    "controller.adp.delta_origin": packed("ADP.delta_origin_deg, SIM.cost_origin_deg", alt="zero", **_ADP),
    "controller.adp.learn": packed("ADP.learn", **_ADP),
    "controller.adp.converge_band": setup("metrics only (icelab.sim.metrics)"),
    "controller.adp.lambda_min_every_steps": packed("ADP.lambda_min_every_steps", alt=1, **_ADP),
    "controller.adp.bias_neuron": packed("ControllerInputs.E (8 basis terms), ADP.W0 / K_diag", **_ADP),
    "controller.indipi.K_rate_per_s": packed("INDIPI.K_rate_per_s", **_INDIPI),
    "controller.indipi.allocator": packed("INDIPI.allocator", alt="rpi", **_INDIPI),
    "controller.indipi.wls_gamma": packed("INDIPI.wls_gamma", **_WLS),
    "controller.indipi.wls_axis_weight": packed("INDIPI.wls_axis_weight", alt="equal", **_WLS),
    "controller.indipi.feedforward": packed("INDIPI.feedforward", **_INDIPI),
    "disturbance.kind": packed("RunInputs.D", alt="sinusoidal"),
    "disturbance.amplitude_rps2": packed("RunInputs.D", **_SINE),
    "disturbance.omega_rps": packed("RunInputs.D", **_SINE),
    "disturbance.phase": packed("RunInputs.D", alt=["cos", "cos", "sin"], **_SINE),
    "interpolation.plant": packed("PlantInputs.ak", alt="linear"),
    "interpolation.controller": packed("ControllerInputs.ak", alt="cubic"),
    "interpolation.indipi_uses_plant_model": packed(
        "ControllerInputs.ak / shared", **_INDIPI, interpolation__controller="linear"
    ),
    **{
        f"command.{k}": packed("RunInputs.x1_c, x1_c_dot")
        for k in (
            "alpha_noise_power_deg2s",
            "alpha_noise_sample_s",
            "alpha_filter_num",
            "alpha_filter_den",
            "mu_amp_deg",
            "mu_omega_rps",
            "beta_deg",
            "zero",
        )
    },
    # Manoeuvres (icelab.scenario.manoeuvres): precomputed command arrays, so the fast engine flies them.
    "command.kind": packed("RunInputs.x1_c, x1_c_dot (manoeuvres)", alt="step"),
    "command.axis": packed("RunInputs.x1_c, x1_c_dot", alt="alpha", **_STEP),
    "command.amp_deg": packed("RunInputs.x1_c, x1_c_dot", **_STEP),
    "command.t0_s": packed("RunInputs.x1_c, x1_c_dot", alt=0.0, command__kind="step"),
    "command.width_s": packed("RunInputs.x1_c, x1_c_dot", alt=0.05, command__kind="doublet", command__t0_s=0.0),
    "command.shape_omega_rps": packed("RunInputs.x1_c, x1_c_dot", **_STEP),
    "command.shape_zeta": packed("RunInputs.x1_c, x1_c_dot", **_STEP),
    "command.turn_alpha_zero_lift_deg": packed("RunInputs.x1_c", alt=1.0, command__kind="turn", command__t0_s=0.0),
    # Faults and sensors (icelab.scenario): ScenarioInputs of the kernel (icelab.fast.loop_nb.scenario_inputs).
    "faults.kind": packed("ScenarioInputs.fault_kind", alt="stuck", faults__t_s=0.05),
    "faults.effector": packed("ScenarioInputs.fault_index", alt="elevon_r", **_STUCK),
    "faults.t_s": packed("ScenarioInputs.fault_k_start", alt=0.1, faults__kind="stuck"),
    "faults.factor": packed("ScenarioInputs.fault_factor", alt=0.3, **_LOE),
    "faults.controller_knows": packed("ScenarioInputs.fault_known", **_STUCK),
    "faults.position_deg": packed("ScenarioInputs.fault_position_deg", alt=5.0, **_STUCK),
    "sensors.kind": packed("ScenarioInputs.sensed, noise", alt="imu", **_INDIPI),
    **{
        f"sensors.{k}": packed("ScenarioInputs.noise", **_IMU)
        for k in (
            "gyro_noise_dps_rthz",
            "gyro_bias_dps",
            "attitude_noise_deg",
            "airdata_noise_deg",
            "airspeed_noise_fps",
        )
    },  # fmt: skip
    "sensors.delay_steps": packed("ScenarioInputs.delay_steps", **_IMU),
    "sensors.accel_filter_omega_rps": packed("ScenarioInputs.Phi, gam", **_IMU_INDIPI),
    "sensors.accel_filter_zeta": packed("ScenarioInputs.Phi, gam", **_IMU_INDIPI),
    "sensors.sync_actuators": packed("ScenarioInputs.sync", **_IMU_INDIPI),
    # Plant uncertainty (icelab.aircraft.uncertainty): the flown airframe's PLANT and aero kernel arguments; the
    # controllers' airframe (ControllerInputs.prm, .ak) stays nominal.
    "plant_uncertainty.seed": packed("PlantInputs.prm, ak (the flown airframe) and x0 (its trim)", alt=0),
    **{
        f"plant_uncertainty.{k}": packed("PlantInputs.prm, ak (the flown airframe)", plant_uncertainty__seed=0)
        for k in ("mass_frac", "inertia_frac", "increment_frac", "damping_frac", "actuator_bandwidth_frac")
    },
    "sim.dt_s": packed("SIM.dt_s, the time grid"),
    "sim.duration_s": packed("the time grid's length"),
    "sim.seed": packed("RunInputs.x1_c (the alpha command noise)"),
    "sim.max_rate_dps": packed("SIM.max_rate_rps", alt=0.5),
    "sim.engine": setup("picks the engine", alt="reference"),
    "sim.horizons_s": setup("metrics of windows [0, H) of the run (icelab.sim.metrics.horizon_metrics)", alt=[0.1]),
    "sim.store_every_steps": setup("the recorded rows kept after the metrics (icelab.sim.loop.fly)", alt=2),
}


def refusal(cfg: Any) -> str:
    """'' if the fast engine flies every option cfg sets, else the one-line reason it does not."""
    for path, route in ROUTES.items():
        if route.kind != "refused":
            continue
        value = _get(cfg, path)
        if value not in route.accepts and all(_get(cfg, k) == v for k, v in route.when.items()):
            return f"the fast engine does not fly {path}={value!r}: {route.note}"
    return ""


def refuse(cfg: Any) -> None:
    """Raise NotImplementedError (the refusal's line) if cfg sets an option the fast engine does not fly."""
    why = refusal(cfg)
    if why:
        raise NotImplementedError(why)


def _get(cfg: Any, path: str) -> Any:
    """cfg's value at a dotted path: a Config, a DictConfig or a plain dict (AttributeError where it is missing)."""
    for part in path.split("."):
        if isinstance(cfg, dict):
            if part not in cfg:
                raise AttributeError(part)
            cfg = cfg[part]
        else:
            cfg = getattr(cfg, part)
    return cfg
