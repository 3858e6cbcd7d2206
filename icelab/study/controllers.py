"""The measured numbers of docs/interpretation.md's Controllers section (Remark 8, K_scaling, delta_origin).

Two parts, both in study.json under ``controllers``:

- ``model``: the ADP's model at the trimmed start of sim1 (no run needed): G_delta's row sums, the loop gains
  of the printed W0 (deg and rad cost units, and at each of SCALES), the bandwidth rule's W0, K_eff, the
  constant delta_bar^T R delta_bar, the trim's share of effector_cost_abs and the airframe's lateral divergence.
- ``runs``: the few runs behind the section's statements (RUNS), planned with the study (stored, deduplicated
  against the readings' runs, resumable) on its first seed.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from icelab.study.readings import CRITIC_ROLES, PAPER_RUNS, PRINTED_W0

# Single scales of the printed W0 tried against the bandwidth rule: 0.005 brings roll and pitch near its
# 10 rad/s, 0.3 brings yaw there (Remark 8: no one scale serves both).
SCALES = (0.005, 0.3)
K_NONE = "controller.adp.K_scaling=none"
K_FILTER_SLOW = 0.1  # the filter constant k (1/s) tried against the default 1 with K unscaled

# run key -> (experiment, overrides); the seed and the study's extra overrides are appended.
RUNS: dict[str, tuple[str, tuple[str, ...]]] = {
    "default/sim1_adp": ("sim1", ()),
    **{
        f"printed/{key}": (exp, (*over, *PRINTED_W0))
        for key, (exp, over, role) in PAPER_RUNS.items()
        if role in CRITIC_ROLES
    },
    **{
        f"printed_x{s:g}/sim1_proportional": (
            "sim1",
            ("controller=proportional", *PRINTED_W0, f"controller.adp.W0_scale={s:g}"),
        )
        for s in SCALES
    },
    "K_none/sim1_adp": ("sim1", (K_NONE,)),
    "K_none/sim2_db17.8": ("sim2", ("delta_bar=17.8", K_NONE)),
    f"K_none_k{K_FILTER_SLOW:g}/sim1_adp": ("sim1", (K_NONE, f"controller.adp.k_filter_per_s={K_FILTER_SLOW:g}")),
}
MODEL_RUN = "default/sim1_adp"  # whose config the model part reads
MODEL_CACHE_DIR = Path(__file__).resolve().parents[1] / "__pycache__" / "study_model"  # cached_model
MODEL_CACHE_BOUND = (200, 150)  # entries (~2 KB each) kept past / down to: icelab.diskcache.bound


def loop_gains(W_axes: Sequence[float], G_u: np.ndarray, R_diag: np.ndarray) -> np.ndarray:
    """Diagonal of the initial rate loop G R^-1 G^T diag(W) (1/s): W_i sum_j G_ij^2 / R_j, i = p, q, r."""
    return np.asarray(W_axes, dtype=float)[:3] * np.sum(G_u * G_u / R_diag[None, :], axis=1)


def at_start(config: Mapping[str, Any]) -> tuple[np.ndarray, Any, Any]:
    """(G_delta in rad/s^2 per cost unit, the ADP's parameters, the RunSetup) at the first measurement."""
    from icelab import schema
    from icelab.dynamics.plant import moment_model
    from icelab.sim.loop import setup_run

    s = setup_run(dict(config))
    prm = s.ctrl.prm
    _, G_deg = moment_model(s.x0, s.x0[schema.ACT_POS], prm.aero, prm.plant)
    return G_deg / prm.unit_per_deg, prm, s


def _lateral_divergence(s: Any) -> float:
    """The largest real part of the lateral block's eigenvalues at trim (1/s; > 0: divergent)."""
    from icelab.dynamics.linearize import LAT, linearize

    A = linearize(s.plant, s.tp)
    return float(np.max(np.linalg.eigvals(A[np.ix_(LAT, LAT)]).real))


def model(config: Mapping[str, Any]) -> dict[str, Any]:
    """The ADP's initial loop at sim1's trimmed start (``config``: a resolved ADP run config)."""
    from icelab.control.adp import bandwidth_weights, gain_scale

    G, prm, s = at_start(config)
    a = s.cfg.controller.adp
    R = prm.R_diag
    printed = np.asarray(a.W0, dtype=float)[:3]  # as printed, before W0_scale
    rad = copy.deepcopy(dict(config))
    rad["controller"]["adp"]["delta_units"] = "rad"
    G_rad, prm_rad, _ = at_start(rad)
    W0_eff = prm.W0.copy()
    W0_eff[:3] = bandwidth_weights(float(a.W0_bandwidth_rps), G, R)
    exps = prm.basis.exponents
    return {
        "R_diag": R.tolist(),
        "sum_G2": np.sum(G * G, axis=1).tolist(),  # (rad/s^2 per deg)^2
        "norm_G": np.linalg.norm(G, axis=1).tolist(),
        "W0_printed": printed.tolist(),
        "loop_gain_printed_rps": loop_gains(printed, G, R).tolist(),
        "loop_gain_printed_rad_rps": loop_gains(printed, G_rad, prm_rad.R_diag).tolist(),
        "loop_gain_scaled_rps": {f"{sc:g}": loop_gains(sc * printed, G, R).tolist() for sc in SCALES},
        "bandwidth_rps": float(a.W0_bandwidth_rps),
        "W0_eff": W0_eff.tolist(),
        "loop_gain_eff_rps": loop_gains(W0_eff, G, R).tolist(),
        "K": float(a.K),
        "K_scaling": str(a.K_scaling),
        "K_eff": (prm.critic.K_diag * gain_scale(str(a.K_scaling), W0_eff, prm.W0, exps)).tolist(),
        "K_eff_per_weight": (prm.critic.K_diag * gain_scale("per_weight", W0_eff, prm.W0, exps)).tolist(),
        "delta_bar": float(a.delta_bar),
        "delta_bar_cost": float(np.sum(R * prm.delta_bar**2)),
        "trim_cost_abs_per_s": float(s.R_units * np.sum(s.tp.delta**2)),
        "duration_s": float(s.cfg.sim.duration_s),
        "lateral_divergence_per_s": _lateral_divergence(s),
    }


def cached_model(spec: Any) -> dict[str, Any]:
    """model(spec.config), kept on disk under the run's config hash and reuse key (the code and aero-file
    fingerprints), so that a study whose runs are all stored neither trims nor imports the simulator (nor
    numba). A JSON round trip, as study.json is: the same numbers."""
    from icelab.composition.cache import write_cache_json
    from icelab.diskcache import mark_used

    if not spec.reuse_key:
        return model(spec.config)
    key = hashlib.sha256(f"{spec.config_hash}-{spec.reuse_key}".encode()).hexdigest()[:32]
    path = MODEL_CACHE_DIR / f"{key}.json"
    try:
        hit = json.loads(path.read_text())
    except (OSError, ValueError):
        hit = None
    if isinstance(hit, dict):
        mark_used(path)
        return hit
    data = json.loads(json.dumps(model(spec.config)))
    write_cache_json(path, data, *MODEL_CACHE_BOUND)
    return data


RUN_FIELDS = (
    "status",
    "t_fail_s",
    "rms_alpha_err_deg",
    "rms_mu_err_deg",
    "effector_cost_integral",
    "effector_cost_abs_integral",
    "W_final",
)


def run_summary(record: Any) -> dict[str, Any] | None:
    """A run's status, why it ended and the few metrics the section quotes (None: missing or failed)."""
    if record is None or record.status == "failed":
        return None
    m = record.metrics
    return {**{k: m.get(k) for k in RUN_FIELDS}, "reason": record.reason}


def evaluate(specs: Mapping[str, Any], records: Mapping[str, Any]) -> dict[str, Any]:
    """The section's data from the controllers' run specs (key -> RunSpec) and the run records."""
    return {
        "model": cached_model(specs[MODEL_RUN]),
        "runs": {k: run_summary(records.get(s.run_id)) for k, s in specs.items()},
    }
