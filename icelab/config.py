"""Config schemas: one dataclass per Hydra config group (registered in icelab.composition.compose).

These are *data*: plain values with units in their names. Library code turns them into
frozen parameter objects (icelab.aircraft.params, controller params) before simulating.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from icelab.table1 import TABLE1

MISSING = "???"  # omegaconf.MISSING (a required value), without importing omegaconf on a run's path

# Short top-level names of overrides, rewritten to their full keys before composing (icelab.composition). They
# stay as typed in overrides.yaml and sweep tables.
ALIASES: dict[str, str] = {
    "delta_bar": "controller.adp.delta_bar",
    "seed": "sim.seed",
}


@dataclass
class AircraftConfig:
    name: str = "ice"
    aero_db: str = "surrogate"  # "surrogate" (shipped) or a path to a .npz, docs/aero_format.md
    weight_lbf: float = TABLE1["weight_lbf"]
    Ixx_slugft2: float = TABLE1["Ixx_slugft2"]
    Iyy_slugft2: float = TABLE1["Iyy_slugft2"]
    Izz_slugft2: float = TABLE1["Izz_slugft2"]
    Ixz_slugft2: float = TABLE1["Ixz_slugft2"]
    span_ft: float = TABLE1["span_ft"]
    mac_ft: float = TABLE1["mac_ft"]
    S_ft2: float = TABLE1["S_ft2"]
    # Actuator numerators a*b: unit DC gain by default; the paper prints 1000 for the fast ones.
    actuator_le_gain: float = 1800.0
    actuator_fast_gain: float = 4000.0
    thrust_mode: str = "hold"  # hold (trim thrust) | autothrottle
    autothrottle_gain_lbf_per_fps: float = 200.0
    # Another aircraft from JSBSim's own data (conf/aircraft/f16.yaml, docs/aero_format.md): "" flies the ICE tables
    # of aero_db; a name shipped with jsbsim (f16) or a JSBSim XML path flies that definition's aero, mass, inertia
    # and geometry (aero_db, weight_lbf .. S_ft2 and the ICE actuator gains then come from it: changing one is refused).
    jsbsim: str = ""
    # jsbsim: the fcs/ properties the controllers command (default: JSBSim's conventional primary surfaces; the
    # definition's other surfaces are held at 0)
    effectors: list[str] = field(
        default_factory=lambda: ["fcs/elevator-pos-rad", "fcs/aileron-pos-rad", "fcs/rudder-pos-rad"]
    )
    # jsbsim: a, b of ab/((s+a)(s+b)); the definition's <kinematic> is a pure rate limit (interpretation.md, F-16)
    actuator_poles_per_s: list[float] = field(default_factory=lambda: [40.0, 100.0])


@dataclass
class TrimConfig:
    V_fps: float = 1240.0
    h_ft: float = 10000.0
    gamma_deg: float = 0.0


@dataclass
class InitialConfig:
    mode: str = "trim"  # trim: the trimmed state | explicit: the values below (paper section 5)
    V_fps: float = 1240.0
    alpha_deg: float = 3.759
    beta_deg: float = -0.0196
    mu_deg: float = 0.304
    gamma_deg: float = 0.0
    chi_deg: float = 0.0
    p_dps: float = 0.0
    q_dps: float = 0.0
    r_dps: float = 0.0
    h_ft: float = 10000.0


@dataclass
class NDIConfig:
    K1_per_s: list[float] = field(default_factory=lambda: [2.0, 2.0, 2.0])  # mu, alpha, beta


@dataclass
class ADPConfig:
    lam_per_s: float = 3.0  # lambda = lam * I3, eq. (16)
    R: float = 1.0  # R = R * I11
    Q: float = 5.0  # Q = Q * I3
    K: float = 500.0  # K = K * I7, eq. (39)
    # How K follows W0 when the bandwidth rule rescales it (docs/interpretation.md): roll (every K by
    # W0_eff[0] / W0[0]) | per_weight (each weight by its axes' own W0 ratios) | none (K as given)
    K_scaling: str = "roll"
    # What Y (eq. 32) and Lambda (eq. 31) are built from: policy (the unclipped eq. 29 output) | applied (the
    # command sent, clipped to the position limits) | position (the measured actuator positions)
    regressor_input: str = "policy"
    v_per_s: float = 1.0  # discount, eq. (18)
    W0: list[float] = field(default_factory=lambda: [1000.0, 1000.0, 1500.0, 0.0, 0.0, 0.0, 0.0])
    W0_scale: float = 1.0  # multiplies W0 (see docs/interpretation.md)
    # > 0: replace W0[0:3] by the weights that give each rate axis this initial bandwidth at trim,
    # W0_i = bw / (G R^-1 G^T)_ii (Remark 8, docs/interpretation.md); <= 0: W0 * W0_scale as printed.
    W0_bandwidth_rps: float = 10.0
    # With W0_bandwidth_rps <= 0, the unit of the printed W0[0:3]: dimensional_per_deg (G_delta in rad/s^2 per
    # deg, as given) | coefficient_per_rad | coefficient_per_deg (G_delta as dC/d delta; converted at the first
    # step by c^2 / s_i, s_i = q_bar S l_i (J^-1)_ii, c = 180/pi per rad, 1 per deg; docs/interpretation.md)
    W0_convention: str = "dimensional_per_deg"
    delta_bar: float = 5.6  # one value for all 11 effectors, in delta_units
    k_filter_per_s: float = 1.0  # filter constant k, eq. (34)
    delta_units: str = "deg"  # units of delta in the cost: deg | rad
    delta_origin: str = "trim"  # delta in the cost and eq. (29) is the deviation from: trim | zero (absolute)
    learn: bool = True  # False: proportional control (frozen W0)
    converge_band: float = 0.05  # "converged": every weight settles within this fraction of its final value
    bias_neuron: bool = False  # ablation: add a constant activation Psi_8 = 1 (the paper's basis has none)
    # lambda_min(P), a recorded diagnostic only, is computed every this many steps and held in between
    lambda_min_every_steps: int = 10


@dataclass
class INDIPIConfig:
    K_rate_per_s: list[float] = field(default_factory=lambda: [10.0, 10.0, 10.0])  # p, q, r
    allocator: str = "pinv"  # pinv | rpi | wls (icelab.control.allocation, docs/interpretation.md)
    wls_gamma: float = 1e6  # wls: moment-error weight relative to mean(R)
    wls_axis_weight: str = "control_power"  # wls W_v: control_power (1/||B_i||) | equal (1/mean ||B_i||)
    feedforward: bool = False  # add x2_c_dot (backward difference) to nu


@dataclass
class ControllerConfig:
    name: str = "adp"  # adp | indipi | proportional
    ndi: NDIConfig = field(default_factory=NDIConfig)
    adp: ADPConfig = field(default_factory=ADPConfig)
    indipi: INDIPIConfig = field(default_factory=INDIPIConfig)


@dataclass
class DisturbanceConfig:
    kind: str = "none"  # none | sinusoidal
    amplitude_rps2: list[float] = field(default_factory=lambda: [0.06, 0.04, 0.03])
    omega_rps: float = 20.0
    phase: list[str] = field(default_factory=lambda: ["sin", "cos", "sin"])


@dataclass
class InterpolationConfig:
    plant: str = "cubic"  # cubic | linear
    controller: str = "linear"  # cubic | linear
    indipi_uses_plant_model: bool = True  # sim1: INDIPI gets the accurate model


@dataclass
class CommandConfig:
    alpha_noise_power_deg2s: float = 0.1  # band-limited white noise power (Simulink sense), see interpretation.md
    alpha_noise_sample_s: float = 0.1
    alpha_filter_num: list[float] = field(default_factory=lambda: [0.5])
    alpha_filter_den: list[float] = field(default_factory=lambda: [5.0, 2.0, 0.5])
    mu_amp_deg: float = 6.0
    mu_omega_rps: float = 0.5
    beta_deg: float = 0.0
    zero: bool = False  # True: hold trim (alpha_c = trim alpha, mu_c = beta_c = 0)
    # Manoeuvres beyond the paper (icelab.scenario.manoeuvres): paper (the section 5 commands above) | step |
    # doublet (in `axis`) | turn (a coordinated turn: bank amp_deg, alpha raised for the load factor)
    kind: str = "paper"
    axis: str = "mu"  # step, doublet: mu | alpha (added to the trim alpha)
    amp_deg: float = 10.0  # step/doublet amplitude; turn: the bank angle
    t0_s: float = 5.0  # when the manoeuvre starts
    width_s: float = 3.0  # doublet: the length of each half (+amp, then -amp)
    shape_omega_rps: float = 2.0  # the raw command goes through w^2/(s^2 + 2 zeta w s + w^2) (smooth x1_c_dot)
    shape_zeta: float = 1.0
    # turn: alpha_c = a0 + (alpha_trim - a0) / cos(mu_c) (linear lift, level turn); None: a0 from the plant's CL
    # slope at trim
    turn_alpha_zero_lift_deg: float | None = None


@dataclass
class FaultConfig:
    """One actuator fault from t_s on (icelab.scenario.faults, docs/interpretation.md)."""

    kind: str = "none"  # none | stuck | loe (loss of effectiveness) | floating (trails at zero deflection)
    effector: str = "elevon_l"  # a name of icelab.schema.EFFECTORS
    t_s: float = 10.0
    position_deg: float | None = None  # stuck: None = jams where it is at t_s; a number = jumps there (hard-over)
    factor: float = 0.5  # loe: the fraction of the surface's aero increment that remains, [0, 1]
    controller_knows: bool = False  # True: from t_s the controllers' model carries the fault (drops the effector)


@dataclass
class SensorConfig:
    """What the controllers measure (icelab.scenario.sensors, docs/interpretation.md); ideal: the true state."""

    kind: str = "ideal"  # ideal (the paper's: true state, exact derivative) | imu (the models below)
    gyro_noise_dps_rthz: float = 0.0  # rate-gyro white noise density, deg/s/sqrt(Hz); sigma = density / sqrt(dt)
    gyro_bias_dps: float = 0.0  # a constant bias per axis drawn once per run from N(0, this), deg/s
    delay_steps: int = 0  # every measurement is this many samples old (dt each)
    accel_filter_omega_rps: float = 50.0  # second-order filter w^2/(s^2 + 2 zeta w s + w^2) on the measured rates;
    accel_filter_zeta: float = 0.55  # its state's derivative is the angular acceleration INDIPI uses
    sync_actuators: bool = True  # INDIPI's delta_0 = the actuator positions through the same filter
    attitude_noise_deg: float = 0.0  # white noise on mu, sigma deg
    airdata_noise_deg: float = 0.0  # white noise on alpha and beta, sigma deg
    airspeed_noise_fps: float = 0.0  # white noise on V, sigma ft/s


@dataclass
class PlantUncertaintyConfig:
    """A seeded perturbation of the flown airframe (icelab.aircraft.uncertainty, docs/interpretation.md, "Plant
    uncertainty"); the controllers keep the nominal model. Each factor is drawn uniformly from 1 +- its frac."""

    seed: int | None = None  # None: the nominal plant; an integer: one draw (independent of sim.seed's noise)
    mass_frac: float = 0.05  # the weight
    inertia_frac: float = 0.10  # Ixx, Iyy, Izz and Ixz, each its own factor
    increment_frac: float = 0.20  # each effector's aero increment (its interactions by the geometric mean)
    damping_frac: float = 0.20  # each rate-damping derivative (Clp, Cmq, Cnr, Clr, Cnp)
    actuator_bandwidth_frac: float = 0.20  # both poles of each actuator (its DC gain kept)


@dataclass
class SimConfig:
    dt_s: float = 0.01
    duration_s: float = 50.0
    seed: int = 0
    max_rate_dps: float = 400.0  # |p|,|q|,|r| beyond this: diverged
    engine: str = "fast"  # fast: the compiled loop (icelab.fast) | reference: the readable Python loop
    horizons_s: list[float] = field(default_factory=list)  # metrics also over [0, H) per H, in metrics["horizons"]
    store_every_steps: int = 1  # simulate() returns every N-th step (metrics see every step); store.* for the store


@dataclass
class StoreConfig:
    """What the run store keeps of a run's time series (icelab.store.holdings; docs/performance.md). Not physics:
    left out of the config hash and the run's name. The metrics always see every step, before storing."""

    every_steps: int = 1  # every N-th row of the record (t_s gives each row's time)
    precision: str = "float64"  # float64 | float32 (t_s stays float64; the critic diagnostics are float32 anyway)
    columns: list[str] = field(default_factory=lambda: ["all"])  # groups of icelab.schema.TS_GROUPS, or all


# Config groups the simulation never reads (the store writer's): tests/test_fast_options.py leaves them out.
NOT_SIMULATED = ("store",)


@dataclass
class Config:
    experiment: str = "custom"
    aircraft: AircraftConfig = field(default_factory=AircraftConfig)
    trim: TrimConfig = field(default_factory=TrimConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    disturbance: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    interpolation: InterpolationConfig = field(default_factory=InterpolationConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    faults: FaultConfig = field(default_factory=FaultConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    plant_uncertainty: PlantUncertaintyConfig = field(default_factory=PlantUncertaintyConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    store: StoreConfig = field(default_factory=StoreConfig)


__all__ = ["Config", "MISSING"]
