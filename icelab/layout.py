"""One declaration of every packed vector both engines share: the state, the plant's and each controller's
parameters, the controller's state, the simulation scalars, the per-step signals and the recorded columns.

A `Layout` is an ordered list of named fields (name, size) in one float64 vector. Its offsets `at` are a
named tuple of ints, so a compiled kernel reads ``cp[ADP.lam_per_s]`` and numba folds the offset to a
constant; `pack(**values)` builds a vector from every field by name (a missing or unknown field is an error,
so a renamed field cannot fall back to a default). Names carry their units (``lo_deg``, ``K1_per_s``).

How to extend (one line each; docs/architecture.md, "Engines"):
- a controller parameter: add ``("name_unit", size)`` to its field list below, give it to `pack` in
  icelab/control/adp.py or indipi.py (pack_params) and declare its config option in icelab/fast/options.py;
- a plant parameter: add it to PLANT_FIELDS and to `pack_plant` (icelab/dynamics/plant.py);
- a recorded column: add its name to a TS_* tuple in icelab/schema.py. It becomes a signal of the same name
  (NaN until an engine writes ``sig[SIG.<name>]``), unless it is derived from the state (``alpha_deg`` from
  ``alpha_rad``, ``delta_<e>_deg`` from the actuator positions) or from the attitude command
  (``mu_c_deg`` from ``mu_c_rad``), see `_source`.
"""

from __future__ import annotations

import functools
from collections import namedtuple
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from icelab import schema
from icelab.units import RAD2DEG

NE = schema.N_EFF
NW = 8  # room for the critic weights: 7 (the paper's basis) or 8 (the bias-neuron ablation)


class EffectorSlots(int):
    """The size of a per-effector field: NE slots, of which an aircraft with n <= NE effectors fills the first n
    (`Layout.pack` pads the rest with NaN; the compiled laws take n from their arrays' shapes)."""


class Layout:
    """Named fields of one float64 vector: ``at.<name>`` is the offset, ``n.<name>`` the size."""

    def __init__(self, name: str, fields: Sequence[tuple[str, int]]):
        names = [f for f, _ in fields]
        if len(set(names)) != len(names):
            raise ValueError(f"{name}: duplicate field names")
        sizes = [int(s) for _, s in fields]
        offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int).tolist() if sizes else []
        self.name = name
        self.names: tuple[str, ...] = tuple(names)
        self.at = namedtuple(f"{name}Offsets", names)(*offsets)
        self.n = namedtuple(f"{name}Sizes", names)(*sizes)
        self.size = int(sum(sizes))
        self.slots = frozenset(f for f, s in fields if isinstance(s, EffectorSlots))  # per-effector fields

    def slice(self, name: str) -> slice:
        o = getattr(self.at, name)
        return slice(o, o + getattr(self.n, name))

    def block(self, names: Sequence[str]) -> int:
        """The offset of the first of ``names``, which must be consecutive fields of size 1."""
        first = getattr(self.at, names[0])
        if [getattr(self.at, f) for f in names] != list(range(first, first + len(names))):
            raise ValueError(f"{self.name}: {names} are not consecutive")
        return first

    def pack(self, **values) -> np.ndarray:
        """The vector with every field given by name (scalars or arrays of the field's size)."""
        missing, extra = set(self.names) - set(values), set(values) - set(self.names)
        if missing or extra:
            raise ValueError(f"{self.name}.pack: missing {sorted(missing)}, unknown {sorted(extra)}")
        out = np.empty(self.size)
        for f in self.names:
            v = np.asarray(values[f], dtype=float).ravel()
            if f in self.slots and 0 < v.size < getattr(self.n, f):  # an aircraft with fewer effectors
                v = np.concatenate([v, np.full(getattr(self.n, f) - v.size, np.nan)])
            if v.size != getattr(self.n, f):
                raise ValueError(f"{self.name}.{f}: size {v.size}, declared {getattr(self.n, f)}")
            out[self.slice(f)] = v
        return out

    def view(self, vec: np.ndarray) -> dict[str, np.ndarray]:
        """name -> the field's values in vec (for reading results and for tests)."""
        return {f: vec[self.slice(f)] for f in self.names}


def _scalars(names: Sequence[str]) -> list[tuple[str, int]]:
    return [(n, 1) for n in names]


SLOTS = EffectorSlots(NE)  # a per-effector field (the ICE has NE effectors, another aircraft at most as many)

# The plant state x (icelab/schema.py lists the rigid states with their units).
STATE = Layout("State", _scalars(schema.RIGID_STATES) + [("act_pos_deg", NE), ("act_rate_dps", NE)])
assert STATE.size == schema.N_STATE and STATE.slice("act_pos_deg") == schema.ACT_POS
X = STATE.at  # x[X.V_fps], x[X.h_ft]: the state's named offsets outside the compiled kernels too
PQR = slice(X.p_rps, X.r_rps + 1)  # the body rates (p, q, r), rad/s
X1_AXES = ("mu", "alpha", "beta")  # x1 = (mu, alpha, beta), the attitude command's order
X2_AXES = ("p", "q", "r")

# The plant's frozen parameters (icelab.dynamics.plant.Plant), packed by icelab.dynamics.plant.pack_plant.
PLANT_FIELDS = [
    ("mass_slug", 1),
    ("g_fps2", 1),
    ("S_ft2", 1),
    ("span_ft", 1),
    ("mac_ft", 1),
    ("J_slugft2", 9),  # row-major 3x3
    ("J_inv", 9),
    ("act_a", SLOTS),  # actuator i: rate_dot = gain u - a b pos - (a + b) rate (icelab.aircraft.actuators)
    ("act_b", SLOTS),
    ("act_gain", SLOTS),
    ("act_lo_deg", SLOTS),
    ("act_hi_deg", SLOTS),
    ("act_rate_dps", SLOTS),
]
PLANT = Layout("Plant", PLANT_FIELDS)

# Per-run scalars of the loop (icelab.fast.loop_nb.fast_run).
SIM_FIELDS = [
    ("dt_s", 1),
    ("thrust_mode", 1),  # THRUST_MODES index
    ("thrust_trim_lbf", 1),
    ("V_trim_fps", 1),
    ("autothrottle_gain_lbf_per_fps", 1),
    ("alpha_lo_deg", 1),  # the aero table's envelope: leaving it is loss of control
    ("alpha_hi_deg", 1),
    ("beta_lo_deg", 1),
    ("beta_hi_deg", 1),
    ("max_rate_rps", 1),
    ("R_units", 1),  # effector_cost = R_units |delta - cost_origin|^2
    ("cost_origin_deg", SLOTS),
    ("cycles_per_us", 1),  # the cycle counter's rate, for ctrl_time_us (0: no counter)
]
SIM = Layout("Sim", SIM_FIELDS)
THRUST_MODES = ("hold", "autothrottle")

# Controller parameters (icelab.control.adp.pack_params, icelab.control.indipi.pack_params), one layout per kind.
# Both start with the NDI outer loop's fields, which icelab.fast.control_nb.rate_command_nb reads.
NDI_FIELDS = [("K1_per_s", 3)]  # mu, alpha, beta
ADP_FIELDS = NDI_FIELDS + [
    ("lam_per_s", 1),
    ("R_diag", SLOTS),  # cost units^-2
    ("Q_diag", 3),
    ("v_per_s", 1),
    ("W0", NW),  # zero-padded to NW
    ("delta_bar", SLOTS),  # cost units
    ("unit_per_deg", 1),
    ("delta_origin_deg", SLOTS),
    ("k_filter_per_s", 1),
    ("K_diag", NW),
    ("h_s", 1),
    ("learn", 1),
    ("W0_bandwidth_rps", 1),
    ("K_scaling", 1),  # icelab.control.adp.K_SCALINGS index
    ("regressor_input", 1),  # REGRESSOR_INPUTS index
    ("W0_convention", 1),  # W0_CONVENTIONS index
    ("lambda_min_every_steps", 1),
    ("lo_deg", SLOTS),
    ("hi_deg", SLOTS),
]
INDIPI_FIELDS = NDI_FIELDS + [
    ("K_rate_per_s", 3),
    ("feedforward", 1),
    ("lo_deg", SLOTS),
    ("hi_deg", SLOTS),
    ("rate_dps", SLOTS),
    ("dt_s", 1),
    ("allocator", 1),  # ALLOCATORS index
    ("alloc_R_deg", SLOTS),  # rpi / wls: R per deg^2, the cost origin, gamma and the W_v mode
    ("alloc_delta_p_deg", SLOTS),
    ("wls_gamma", 1),
    ("wls_axis_weight", 1),  # icelab.control.allocation.AXIS_WEIGHTS index
]
NDI, ADP, INDIPI = Layout("NDI", NDI_FIELDS), Layout("ADP", ADP_FIELDS), Layout("INDIPI", INDIPI_FIELDS)
ALLOCATORS = ("pinv", "rpi", "wls")

# The controller's state in the kernel (all kinds; INDIPI uses started, prev_cmd_deg and prev_x2_c_rps).
CTRL_STATE = Layout(
    "ControllerState",
    [
        ("x2_d_rps", 3),
        ("P", NW * NW),  # the critic's filter matrix, nw x nw row-major in an NW x NW slot
        ("Q", NW),
        ("W", NW),
        ("started", 1),
        ("prev_cmd_deg", SLOTS),
        ("prev_x2_c_rps", 3),
        ("K", NW),  # the learning gain in use (eq. 39)
        ("lambda_min_P", 1),  # held between evaluations (every ADP.lambda_min_every_steps; once without learning)
        ("step", 1),  # steps taken by the controller
    ],
)

# Per-step signals: what both engines write in a step, from which the row of recorded columns follows.
BASE_SIGNALS = list(STATE.n._asdict().items()) + _scalars([f"{a}_c_rad" for a in X1_AXES])


def _source(col: str, base: Layout, deltas: Sequence[str] = schema.TS_DELTA) -> tuple[str, int, float] | None:
    """(signal, index in it, scale) of a derived column, or None for a column recorded as its own signal."""
    if col in base.names:
        return col, 0, 1.0
    if col in deltas:
        return "act_pos_deg", list(deltas).index(col), 1.0
    for deg, rad in (("_deg", "_rad"), ("_dps", "_rps")):
        if col.endswith(deg) and col[: -len(deg)] + rad in base.names:
            return col[: -len(deg)] + rad, 0, RAD2DEG
    return None


class Recording(NamedTuple):
    """The signals and recorded columns of one effector set (the ICE's below; another aircraft's: `recording`)."""

    columns: tuple[str, ...]
    signals: Layout
    direct: tuple[str, ...]  # the columns recorded as their own signal
    src: np.ndarray
    scale: np.ndarray


@functools.lru_cache(maxsize=8)
def recording(effectors: tuple[str, ...]) -> Recording:
    """Signals and columns with ``effectors`` as the actuators (schema.timeseries_columns)."""
    ne = len(effectors)
    base_fields = _scalars(schema.RIGID_STATES) + [("act_pos_deg", ne), ("act_rate_dps", ne)]
    base_fields += _scalars([f"{a}_c_rad" for a in X1_AXES])
    columns = schema.timeseries_columns(effectors)
    deltas = tuple(f"delta_{e}_deg" for e in effectors)
    base = Layout("Base", base_fields)
    direct = tuple(c for c in columns if _source(c, base, deltas) is None)
    signals = Layout("Signals", base_fields + _scalars(direct))
    srcs = [_source(c, base, deltas) or (c, 0, 1.0) for c in columns]
    src = np.array([getattr(signals.at, n) + i for n, i, _ in srcs], dtype=np.int64)
    return Recording(columns, signals, direct, src, np.array([k for _, _, k in srcs], dtype=np.float64))


_ICE = recording(schema.EFFECTORS)
DIRECT_COLUMNS = _ICE.direct
SIGNALS = _ICE.signals
SIG = SIGNALS.at
SIG_STATE = SIGNALS.at[0]  # x is the first block of the signals
SIG_X1C = SIGNALS.block([f"{a}_c_rad" for a in X1_AXES])
# column i of a row = signals[RECORD_SRC[i]] * RECORD_SCALE[i] (both engines; icelab.sim.loop.record_row)
RECORD_SRC = _ICE.src
RECORD_SCALE = _ICE.scale
N_COLUMNS = len(schema.TIMESERIES_COLUMNS)


def record_row(sig: np.ndarray, row: np.ndarray, rec: Recording = _ICE) -> None:
    """row = the recorded columns of one step's signals."""
    row[:] = sig[rec.src] * rec.scale
