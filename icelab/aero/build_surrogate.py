"""Generate the ICE-like SURROGATE aerodynamic database (not the real ICE data of Niestroy et al. 2017).

    python -m icelab.aero.build_surrogate [--out PATH]

Writes icelab/data/ice_surrogate_aero.npz by default. The formulas below are the surrogate's
definition; docs/aero_surrogate.md explains them and lists the calibration targets they meet.
Units: alpha, beta, delta in deg; damping derivatives per rad of p_hat = p b/2V, q_hat = q c/2V,
r_hat = r b/2V.
Signs: positive deflection is trailing edge down (elevons, pitch flap, AMT) or leading edge down (LEFs),
SSD 0 = stowed; body axes x fwd, y right, z down; Cl > 0 right wing down, Cn > 0 nose right.
Only the left member of each pair is written as a formula; the right member is its exact mirror.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
from pathlib import Path

import numpy as np

from icelab import schema
from icelab.aero.tables import AeroTables, save_tables, surrogate_path, validate

ALPHA_DEG = np.arange(-10.0, 30.0 + 1e-9, 2.5)
BETA_DEG = np.arange(-10.0, 10.0 + 1e-9, 2.5)
DELTA_STEP_DEG = {"lef_in": 5.0, "lef_out": 10.0, "ssd": 10.0, "amt": 10.0, "elevon": 5.0, "pitch_flap": 5.0}

A0_DEG = 3.28  # zero-lift angle (wing reflex), deg
CL_ALPHA = 2.6  # per rad, clean wing
CD0 = 0.014
K_IND = 0.23  # induced drag factor, ~1/(pi e AR), AR = b^2/S = 1.74
X_CG, X_AC = 0.3884, 0.3800  # fraction of MAC (paper Table 1)
CM_AC = 0.0056  # pitching moment about the aerodynamic centre at low alpha
MIRROR_SIGN = np.array([1.0, 1.0, -1.0, -1.0, 1.0, -1.0])  # (CL, CD, CY, Cl, Cm, Cn) under left<->right


def _r(x):
    return np.deg2rad(x)


def base(a, b):
    """Clean-aircraft coefficients (6, ...) about the c.g. at alpha a, beta b (deg)."""
    x, ar, br = _r(a - A0_DEG), _r(a), _r(b)
    cl = (CL_ALPHA * x + 0.9 * x**3) * (1.0 - 0.4 * np.sin(br) ** 2)
    cd = CD0 + K_IND * cl**2 + 0.12 * np.sin(br) ** 2
    cm_ac = CM_AC + 0.025 / (1.0 + np.exp(-(a - 20.0) / 3.0))  # vortex-lift pitch-up past ~15 deg
    cm = cm_ac + (X_CG - X_AC) * (cl * np.cos(ar) + cd * np.sin(ar))
    cy = -0.18 * np.sin(br) * np.cos(ar)
    cl_roll = -(0.05 + 0.25 * np.sin(ar)) * np.sin(br)
    cn = -(0.012 + 0.06 * np.sin(ar)) * np.sin(br)
    return np.stack([cl, cd, cy, cl_roll, cm, cn])


def _te_alpha(a):
    """Trailing-edge effectiveness vs alpha (deg): 1 near 5 deg, 0.65 at 30 deg."""
    return 1.0 - 0.35 * ((a - 5.0) / 25.0) ** 2


def _side(b):
    """Effectiveness of a LEFT surface vs beta (deg): leeward (beta > 0) loses a little."""
    return 1.0 - 0.012 * b


def _le_alpha(a):
    """Leading-edge device authority vs alpha (deg): grows past ~10 deg."""
    return 1.0 / (1.0 + np.exp(-(a - 10.0) / 4.0))


def elevon_l(a, b, d):
    """Left elevon, +-30 deg: saturating, slightly stronger trailing-edge down."""
    u = 40.0 * np.tanh(d / 40.0) * (1.0 + 0.06 * np.tanh(d / 20.0))
    g = _te_alpha(a) * _side(b)
    s = np.sin(_r(a))
    return np.stack(
        [
            0.0025 * u * g,
            1.8e-5 * u**2 * g + 0.0025 * u * g * s,
            2.0e-5 * u * g,
            0.0008 * u * g,
            -0.0015 * u * g,
            -(1.0e-4 * u + 3.0e-6 * u**2) * g,
        ]
    )


def pitch_flap(a, b, d):
    """Ganged pitch flap, +-30 deg: mainly Cm; even in beta, no lateral terms."""
    u = 40.0 * np.tanh(d / 40.0) * (1.0 + 0.06 * np.tanh(d / 20.0))
    g = _te_alpha(a) * (1.0 - 0.3 * np.sin(_r(b)) ** 2)
    z = np.zeros(np.broadcast(a, b, d).shape)
    cd = 2.5e-5 * u**2 * g + 0.003 * u * g * np.sin(_r(a))
    return np.stack([0.003 * u * g, cd, z, z, -0.003 * u * g, z])


def lef_in_l(a, b, d):
    """Left inboard LEF, 0..40 deg (one-sided): small, alpha-dependent, nose-down."""
    w, ga, sb = 30.0 * np.tanh(d / 30.0), _le_alpha(a), _side(b)
    return np.stack(
        [
            4.0e-4 * w * (ga - 0.4) * sb,
            (6.0e-6 * w**2 * (1.0 - 0.9 * ga) - 2.0e-4 * w * ga) * sb,
            2.0e-5 * w * sb,
            1.2e-4 * w * (ga - 0.4) * sb,
            -3.0e-4 * w * (0.3 + ga) * sb,
            -(5.0e-5 * w + 1.5e-6 * w**2) * (1.0 + ga) * sb,
        ]
    )


def lef_out_l(a, b, d):
    """Left outboard LEF, +-40 deg."""
    w, ga, sb = 35.0 * np.tanh(d / 35.0), _le_alpha(a), _side(b)
    return np.stack(
        [
            5.0e-4 * w * (ga - 0.3) * sb,
            (8.0e-6 * w**2 * (1.0 - 0.8 * ga) - 2.0e-4 * w * ga) * sb,
            3.0e-5 * w * sb,
            6.0e-4 * w * (ga - 0.3) * sb,
            -4.0e-4 * w * (0.3 + ga) * sb,
            -(8.0e-5 * w + 2.0e-6 * w**2) * (1.0 + ga) * sb,
        ]
    )


def ssd_l(a, b, d):
    """Left spoiler-slot deflector, 0..60 deg (one-sided): kills left lift, adds left drag."""
    h = np.tanh(d / 30.0) / np.tanh(2.0)
    fs, sb = 1.0 - 0.3 * ((a - 4.0) / 26.0) ** 2, _side(b)
    s = np.sin(_r(a))
    return np.stack(
        [
            -0.018 * h * fs * sb,
            0.007 * h * (1.0 + 0.5 * s) * sb,
            -0.001 * h * sb,
            -0.012 * h * fs * sb,
            0.004 * h * fs * sb,
            -0.0055 * h * (1.0 + 0.5 * s) * sb,
        ]
    )


def amt_l(a, b, d):
    """Left all-moving tip, +-60 deg: yaw mostly from drag, weak near 0, strong past ~20 deg."""
    e = d / 60.0
    g = e**2 * (1.6 - 0.6 * e**2)  # even: drag
    lift = np.tanh(d / 35.0)  # odd: tip lift
    fa, sb = 1.0 + 0.25 * a / 30.0, _side(b)
    return np.stack(
        [
            0.005 * lift * fa * sb,
            0.012 * g * sb,
            (-0.002 * lift + 0.001 * g) * sb,
            0.004 * lift * fa * sb,
            (-0.002 * lift + 0.0005 * g) * fa * sb,
            -(0.0145 * g + 0.0015 * lift) * fa * sb,
        ]
    )


def ssd_elevon_l(a, ds, de):
    """SSD with the elevon behind it (left): a deployed SSD removes up to 40% of the elevon increment."""
    h = np.tanh(ds / 30.0) / np.tanh(2.0)
    return -0.4 * h * elevon_l(a, 0.0, de)


def lef_out_amt_l(a, dl, dm):
    """Outboard LEF with the AMT (left): the LEF scales the tip's increment by up to +-25%."""
    return 0.25 * np.tanh(dl / 35.0) / np.tanh(40.0 / 35.0) * amt_l(a, 0.0, dm)


def damping(a):
    """(Clp, Cmq, Cnr, Clr, Cnp)(alpha deg), per rad of non-dimensional rate."""
    s = np.sin(_r(a))
    cl = base(a, 0.0)[0]
    return np.stack(
        [-0.20 * (1.0 - 0.4 * s**2), -1.1 - 0.6 * s, -0.05 - 0.08 * s**2, 0.02 + 0.25 * cl, -0.01 - 0.12 * cl]
    )


LEFT_FORMULAS = {"lef_in": lef_in_l, "lef_out": lef_out_l, "ssd": ssd_l, "amt": amt_l, "elevon": elevon_l}
INTERACTIONS = (("ssd", "elevon", ssd_elevon_l), ("lef_out", "amt", lef_out_amt_l))


def delta_axis(i: int) -> np.ndarray:
    """Deflection grid of effector i over its full schema range (deg)."""
    name = schema.EFFECTORS[i]
    step = DELTA_STEP_DEG[name.rsplit("_", 1)[0] if name != "pitch_flap" else name]
    lo, hi = schema.EFFECTOR_MIN_DEG[i], schema.EFFECTOR_MAX_DEG[i]
    return np.linspace(lo, hi, int(round((hi - lo) / step)) + 1)


def _mirror_beta(tab: np.ndarray) -> np.ndarray:
    """Right-side table from a left-side (6, na, nb, ...) table: flip beta, apply MIRROR_SIGN."""
    return MIRROR_SIGN.reshape((6,) + (1,) * (tab.ndim - 1)) * tab[:, :, ::-1]


def _generator_hash() -> str:
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]


def build() -> AeroTables:
    """Tabulate the formulas on the grids and return validated AeroTables."""
    A2, B2 = np.meshgrid(ALPHA_DEG, BETA_DEG, indexing="ij")
    deltas = [delta_axis(i) for i in range(schema.N_EFF)]
    incs: list[np.ndarray | None] = [None] * schema.N_EFF
    for i, name in enumerate(schema.EFFECTORS):
        a3, b3, d3 = np.meshgrid(ALPHA_DEG, BETA_DEG, deltas[i], indexing="ij")
        if name == "pitch_flap":
            incs[i] = pitch_flap(a3, b3, d3)
        elif name.endswith("_l"):
            incs[i] = LEFT_FORMULAS[name[:-2]](a3, b3, d3)
            incs[schema.MIRROR[i]] = _mirror_beta(incs[i])
    data = {}
    for fa, fb, fn in INTERACTIONS:
        ia, ib = schema.EFFECTORS.index(fa + "_l"), schema.EFFECTORS.index(fb + "_l")
        a3, x3, y3 = np.meshgrid(ALPHA_DEG, deltas[ia], deltas[ib], indexing="ij")
        left = fn(a3, x3, y3)
        data[f"inter__{fa}_l__{fb}_l"] = left
        data[f"inter__{fa}_r__{fb}_r"] = MIRROR_SIGN[:, None, None, None] * left
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d")
    provenance = (
        "SURROGATE, not the real ICE data (Niestroy et al. 2017): an ICE-like 65-deg-sweep tailless fighter "
        f"from documented formulas; generator icelab.aero.build_surrogate sha256:{_generator_hash()}; "
        f"built {stamp}; see docs/aero_surrogate.md"
    )
    tabs = AeroTables(
        alpha_deg=ALPHA_DEG.copy(),
        beta_deg=BETA_DEG.copy(),
        delta_deg=tuple(deltas),
        base=base(A2, B2),
        increments=tuple(incs),
        interactions=(),
        damping=damping(ALPHA_DEG),
        provenance=provenance,
        source="<generated>",
    )
    return validate({**tabs.arrays, **data}, "<generated>")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=surrogate_path(), help="output .npz path")
    args = parser.parse_args(argv)
    tables = build()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save_tables(tables, args.out)
    print(f"wrote {args.out} ({args.out.stat().st_size / 1024:.0f} KiB): {tables.provenance}")


if __name__ == "__main__":
    main()
