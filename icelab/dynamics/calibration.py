"""Calibration of an aero database against the ICE-like targets (docs/aero_surrogate.md).

    python -m icelab.dynamics.calibration [PATH]

Every value is computed from the tables through the cubic-spline model (the plant's truth) at the
paper's initial condition: V = 1240 ft/s, h = 10,000 ft, beta = 0. The trim rows use the simulation's own
trim (icelab.dynamics.trim) on a plant flying the model, which is why this build-time check of the aero data
sits above the dynamics and not in icelab.aero.
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.optimize import brentq

from icelab import schema
from icelab.aero.model import AeroModel, make_aero_model
from icelab.aero.tables import load_tables
from icelab.aircraft.atmosphere import density_slugft3
from icelab.aircraft.params import Aircraft, MassGeometry
from icelab.dynamics.plant import Plant
from icelab.dynamics.trim import trim
from icelab.units import RAD2DEG

V_FPS, H_FT, ALPHA_PAPER_DEG = 1240.0, 10_000.0, 3.759
E = {name: i for i, name in enumerate(schema.EFFECTORS)}
CL, CD, CY, CLL, CM, CN = range(6)


def qbar_psf(V_fps: float = V_FPS, h_ft: float = H_FT) -> float:
    return 0.5 * density_slugft3(h_ft) * V_fps**2


def cruise_trim(model: AeroModel, mg: MassGeometry = MassGeometry()):
    """The simulation's own trim (a TrimPoint) at the paper's V, h, on a plant flying this model."""
    return trim(Plant.build(Aircraft(mg=mg), model), V_FPS, H_FT)


def _slope(f, x, h=1e-3):
    return (f(x + h) - f(x - h)) / (2 * h)


Row = tuple[str, float, float, float, str]  # (quantity, target low, target high, achieved, unit)


def achieved(model: AeroModel) -> list[Row]:
    """Rows (quantity, target low, target high, achieved, unit), all computed from the model."""
    z = np.zeros(schema.N_EFF)
    c = lambda al=ALPHA_PAPER_DEG, be=0.0, d=z, p=0.0, q=0.0, r=0.0: model.coefficients(al, be, d, p, q, r)  # noqa: E731
    _, J0 = model.coefficients_and_jacobian(ALPHA_PAPER_DEG, 0.0, z)
    return [*_clean_rows(c), *_effector_rows(c, J0), *_trim_rows(model)]


def _clean_rows(c) -> list[Row]:
    """Lift, drag, static stability and rate damping of the clean aircraft (c: coefficients by keyword)."""
    a, per_rad = ALPHA_PAPER_DEG, RAD2DEG
    a0 = brentq(lambda al: c(al)[CL], -5.0, 10.0, xtol=1e-10)
    return [
        ("CL_alpha at alpha 3.76 deg", 2.5, 2.8, _slope(lambda x: c(al=x)[CL], a) * per_rad, "/rad"),
        ("zero-lift alpha (clean)", 2.5, 3.6, a0, "deg"),
        ("CD0 (CD at zero lift)", 0.010, 0.020, c(al=a0)[CD], "-"),
        ("Cm_alpha at 3.76 (about c.g.)", 0.0, 0.05, _slope(lambda x: c(al=x)[CM], a) * per_rad, "/rad"),
        ("Cm clean at 3.76", -0.02, 0.02, c()[CM], "-"),
        ("Cn_beta", -0.10, -0.001, _slope(lambda x: c(be=x)[CN], 0.0) * per_rad, "/rad"),
        ("Cl_beta", -0.30, -0.001, _slope(lambda x: c(be=x)[CLL], 0.0) * per_rad, "/rad"),
        ("Clp", -0.30, -0.15, _slope(lambda x: c(p=x)[CLL], 0.0), "/rad"),
        ("Cmq", -2.0, -0.5, _slope(lambda x: c(q=x)[CM], 0.0), "/rad"),
        ("Cnr", -0.10, -0.02, _slope(lambda x: c(r=x)[CN], 0.0), "/rad"),
    ]


def _effector_rows(c, J0: np.ndarray) -> list[Row]:
    """Elevon, AMT, SSD and pitch-flap effectiveness (J0: coefficient Jacobian at 3.76 deg, clean)."""

    def at(name, deg):
        d = np.zeros(schema.N_EFF)
        d[E[name]] = deg
        return c(d=d) - c()

    rows = []
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        el = E["elevon_" + side]
        rows.append((f"Cl_delta elevon_{side} (x sign {sgn:+.0f})", 5e-4, 1e-3, sgn * J0[CLL, el], "/deg"))
        rows.append((f"Cm_delta elevon_{side}", -2e-3, -1e-3, J0[CM, el], "/deg"))
    for side in "lr":
        for deg in (60.0, -60.0):
            rows.append((f"|dCn| amt_{side} at {deg:+.0f} deg", 0.01, 0.02, abs(at("amt_" + side, deg)[CN]), "-"))
        rows.append((f"|dCl| ssd_{side} at 60 deg", 0.005, 0.02, abs(at("ssd_" + side, 60.0)[CLL]), "-"))
        rows.append((f"|dCn| ssd_{side} at 60 deg", 0.003, 0.008, abs(at("ssd_" + side, 60.0)[CN]), "-"))
    pf = J0[:, E["pitch_flap"]]
    ratio = max(abs(pf[CLL]), abs(pf[CN])) / abs(pf[CM])
    rows += [
        ("Cm_delta pitch_flap", -0.01, -0.001, pf[CM], "/deg"),
        ("pitch flap max(|Cl_d|,|Cn_d|)/|Cm_d|", 0.0, 0.05, ratio, "-"),
    ]
    return rows


def _trim_rows(model: AeroModel) -> list[Row]:
    """The cruise trim and the rank and conditioning of the moment Jacobian there."""
    tp = cruise_trim(model)
    J = model.coefficients_and_jacobian(tp.alpha_deg, 0.0, tp.delta)[1]
    sv = np.linalg.svd(J[list(schema.MOMENT_COEFFS)], compute_uv=False)
    return [
        ("trim alpha (paper 3.759)", 3.71, 3.81, tp.alpha_deg, "deg"),
        ("trim pitch flap", 0.5, 5.0, tp.delta[E["pitch_flap"]], "deg"),
        ("trim elevon_l", 0.2, 5.0, tp.delta[E["elevon_l"]], "deg"),
        ("trim thrust", 5000.0, 30000.0, tp.thrust_lbf, "lbf"),
        ("moment Jacobian at trim: rank", 3, 3, float(np.sum(sv > 1e-9 * sv[0])), "-"),
        ("moment Jacobian at trim: s_min/s_max", 0.02, 1.0, sv[-1] / sv[0], "-"),
    ]


def markdown_table(rows) -> str:
    lines = ["| quantity | target | achieved | unit | ok |", "|---|---|---|---|---|"]
    for name, lo, hi, val, unit in rows:
        ok = "yes" if lo <= val <= hi else "**NO**"
        lines.append(f"| {name} | {lo:g} .. {hi:g} | {val:.5g} | {unit} | {ok} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    tables = load_tables(argv[0] if argv else "surrogate")
    print(f"q_bar at V={V_FPS} ft/s, h={H_FT} ft: {qbar_psf():.1f} psf")
    print(markdown_table(achieved(make_aero_model(tables, "cubic"))))


if __name__ == "__main__":
    main()
