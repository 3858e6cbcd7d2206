"""The one place that lists names, layouts and units.

Internal plant state (SI-like angles in rad, the paper's imperial units otherwise):

====  ===========  ==========  =================================================
idx   name         unit        meaning
====  ===========  ==========  =================================================
0     V_fps        ft/s        airspeed
1     alpha_rad    rad         angle of attack
2     beta_rad     rad         sideslip angle
3     mu_rad       rad         bank angle about the velocity vector
4     gamma_rad    rad         flight-path angle
5     chi_rad      rad         ground-track (heading) angle
6     p_rps        rad/s       body roll rate
7     q_rps        rad/s       body pitch rate
8     r_rps        rad/s       body yaw rate
9     north_ft     ft          position north
10    east_ft      ft          position east
11    h_ft         ft          altitude
12+i  act_pos      deg         actuator i position (= effector deflection)
23+i  act_rate     deg/s       actuator i internal rate state
====  ===========  ==========  =================================================

Inputs, outputs and stored time series use degrees (``alpha_deg``, ``p_dps``), feet, slugs and lbf.
"""

from __future__ import annotations

EFFECTORS: tuple[str, ...] = (
    "lef_in_l",  # inboard leading-edge flap, left   (0..40 deg)
    "lef_in_r",  # inboard leading-edge flap, right  (0..40 deg)
    "lef_out_l",  # outboard leading-edge flap, left  (+-40 deg)
    "lef_out_r",  # outboard leading-edge flap, right (+-40 deg)
    "ssd_l",  # spoiler-slot deflector, left  (0..60 deg)
    "ssd_r",  # spoiler-slot deflector, right (0..60 deg)
    "amt_l",  # all-moving tip, left  (+-60 deg)
    "amt_r",  # all-moving tip, right (+-60 deg)
    "elevon_l",  # elevon, left  (+-30 deg)
    "elevon_r",  # elevon, right (+-30 deg)
    "pitch_flap",  # ganged pitch flap (+-30 deg)
)
N_EFF = len(EFFECTORS)

# Position limits (deg) and rate limits (deg/s), paper section 2.
EFFECTOR_MIN_DEG = (0.0, 0.0, -40.0, -40.0, 0.0, 0.0, -60.0, -60.0, -30.0, -30.0, -30.0)
EFFECTOR_MAX_DEG = (40.0, 40.0, 40.0, 40.0, 60.0, 60.0, 60.0, 60.0, 30.0, 30.0, 30.0)
LEADING_EDGE = (True, True, True, True, False, False, False, False, False, False, False)
EFFECTOR_RATE_DPS = tuple(40.0 if le else 150.0 for le in LEADING_EDGE)

# Left/right mirror partner of each effector (the pitch flap is its own mirror).
MIRROR = (1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 10)

RIGID_STATES: tuple[str, ...] = (
    "V_fps",
    "alpha_rad",
    "beta_rad",
    "mu_rad",
    "gamma_rad",
    "chi_rad",
    "p_rps",
    "q_rps",
    "r_rps",
    "north_ft",
    "east_ft",
    "h_ft",
)
N_RIGID = len(RIGID_STATES)
IDX = {name: i for i, name in enumerate(RIGID_STATES)}
ACT_POS = slice(N_RIGID, N_RIGID + N_EFF)
ACT_RATE = slice(N_RIGID + N_EFF, N_RIGID + 2 * N_EFF)
N_STATE = N_RIGID + 2 * N_EFF

# Aerodynamic coefficient order used by every aero model and table file.
COEFFS: tuple[str, ...] = ("CL", "CD", "CY", "Cl", "Cm", "Cn")
MOMENT_COEFFS = (3, 4, 5)  # rows of COEFFS that are moments (Cl, Cm, Cn)

# Stored time-series columns, one row per step (t = k*dt), with units in their names.
TS_STATE = (
    "V_fps",
    "alpha_deg",
    "beta_deg",
    "mu_deg",
    "chi_deg",
    "gamma_deg",
    "p_dps",
    "q_dps",
    "r_dps",
    "h_ft",
)
TS_COMMAND = ("alpha_c_deg", "beta_c_deg", "mu_c_deg", "p_c_dps", "q_c_dps", "r_c_dps")
TS_MOMENT = ("l_ftlbf", "m_ftlbf", "n_ftlbf")
TS_DISTURBANCE = ("d_p_rps2", "d_q_rps2", "d_r_rps2")
TS_DELTA_CMD = tuple(f"delta_c_{e}_deg" for e in EFFECTORS)
TS_DELTA = tuple(f"delta_{e}_deg" for e in EFFECTORS)
TS_CRITIC = tuple(f"W{i}" for i in range(1, 8)) + ("lambda_min_P",)
# Critic diagnostics (ADP / proportional): the 8th weight of the bias-neuron ablation, the critic's error
# e = x2 - x2_d (rad/s), its model derivative (eq. 32, the one in Y), rad/s^2, and the running cost Lambda of
# eq. (31) (cost units, deg^2 by default). The measured e_dot and the normalised lambda_min(P) follow from the
# recorded columns (icelab.sim.critic_diag) and are not stored.
TS_CRITIC_DIAG = (
    ("W8",) + tuple(f"e_{a}_rps" for a in "pqr") + tuple(f"edot_model_{a}_rps2" for a in "pqr") + ("Lambda_cost",)
)
TS_OTHER = ("thrust_lbf", "effector_cost", "effector_cost_abs", "ctrl_time_us")
TIMESERIES_COLUMNS = (
    ("t_s",)
    + TS_STATE
    + TS_COMMAND
    + TS_MOMENT
    + TS_DISTURBANCE
    + TS_DELTA_CMD
    + TS_DELTA
    + TS_CRITIC
    + TS_OTHER
    + TS_CRITIC_DIAG
)
# The column groups the store can keep or leave out (store.columns, icelab.store.holdings); t_s is always kept.
TS_GROUPS: dict[str, tuple[str, ...]] = {
    "state": TS_STATE,
    "command": TS_COMMAND,
    "moment": TS_MOMENT,
    "disturbance": TS_DISTURBANCE,
    "delta_cmd": TS_DELTA_CMD,
    "delta": TS_DELTA,
    "critic": TS_CRITIC,
    "other": TS_OTHER,
    "critic_diag": TS_CRITIC_DIAG,
}
# effector_cost is delta^T R delta with delta in the ADP's cost units (deg by default) measured from the ADP's
# cost origin (controller.adp.delta_origin: the trim deflections by default), for every controller;
# effector_cost_abs is the same sum on the absolute deflections.
# W1..W7 and lambda_min_P are NaN for controllers without a critic; at row k they hold the weights after the
# update over [t_k, t_k + dt] (so row 0 shows W0 only while the first update is zero, as from a trimmed start).
# lambda_min_P, a diagnostic that feeds nothing back, is computed at rows 0, N, 2N, ... and held in between
# (N = controller.adp.lambda_min_every_steps, 10 by default; 1 computes it every step).


# Another aircraft's effector set (icelab.aircraft.params.Actuators.names): the same layout with n effectors.
def act_slices(n_eff: int) -> tuple[slice, slice]:
    """(actuator positions, actuator rates) of a state with n_eff effectors (ACT_POS, ACT_RATE for the ICE)."""
    return slice(N_RIGID, N_RIGID + n_eff), slice(N_RIGID + n_eff, N_RIGID + 2 * n_eff)


def n_effectors_of(x) -> int:
    """The effector count of a plant state vector (N_RIGID rigid states, then positions and rates)."""
    return (len(x) - N_RIGID) // 2


def timeseries_columns(effectors: tuple[str, ...]) -> tuple[str, ...]:
    """TIMESERIES_COLUMNS with the effector columns of ``effectors`` (the same tuple for EFFECTORS)."""
    if tuple(effectors) == EFFECTORS:
        return TIMESERIES_COLUMNS
    cmd, pos = tuple(f"delta_c_{e}_deg" for e in effectors), tuple(f"delta_{e}_deg" for e in effectors)
    i = TIMESERIES_COLUMNS.index(TS_DELTA_CMD[0])  # the two effector groups are consecutive
    return TIMESERIES_COLUMNS[:i] + cmd + pos + TIMESERIES_COLUMNS[i + 2 * N_EFF :]


def effectors_in(data) -> tuple[str, ...]:
    """The effector names of a run's recorded columns (delta_<name>_deg), in their order."""
    return tuple(c[6:-4] for c in data if c.startswith("delta_") and not c.startswith("delta_c_") and c[-4:] == "_deg")
