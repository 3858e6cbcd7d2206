"""The paper's two method figures that need no flight: Fig. 4 (the filter of eq. 34 on the toy system of
eq. 40) and Fig. 5 (moment coefficients against the left all-moving tip, linear vs cubic interpolation).

The data functions are pure and tested (tests/test_method_figs.py); the plot functions draw them. The paper
gives neither Fig. 4's disturbance nor its initial state: FILTER_DEMO holds ours (docs/interpretation.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from icelab import schema
from icelab.report.figures import COMMAND_STYLE, fit, new_figure, styled, title_and_legend

# Eq. (40) from x0 = (0, 1, 0), a disturbance d = a sin(w t) well above the state's 1 rad/s, filter 1/(0.8 s + 1)
FILTER_DEMO = {"x0": (0.0, 1.0, 0.0), "d_amp": 0.5, "d_omega_rps": 20.0, "tau_s": 0.8, "t_end_s": 20.0}


def filter_demo(
    x0=FILTER_DEMO["x0"], d_amp=FILTER_DEMO["d_amp"], d_omega_rps=FILTER_DEMO["d_omega_rps"],
    tau_s=FILTER_DEMO["tau_s"], t_end_s=FILTER_DEMO["t_end_s"], dt_s: float = 1e-3,
) -> dict[str, np.ndarray]:  # fmt: skip
    """x1^2 of eq. (40) with and without d, raw and through 1/(tau s + 1): RK4 on [x, filter states]."""

    def f(t: float, z: np.ndarray) -> np.ndarray:
        x, xn = z[0:3], z[3:6]  # real (disturbed) and nominal systems
        d = d_amp * np.sin(d_omega_rps * t)
        dx = np.array([-x[0] + x[1] + d, x[2], -x[1]])
        dxn = np.array([-xn[0] + xn[1], xn[2], -xn[1]])
        dfilt = (np.array([x[0] ** 2, xn[0] ** 2]) - z[6:8]) / tau_s
        return np.concatenate([dx, dxn, dfilt])

    n = int(round(t_end_s / dt_s)) + 1
    t = np.arange(n) * dt_s
    z = np.zeros((n, 8))
    z[0, 0:3] = z[0, 3:6] = x0
    z[0, 6:8] = x0[0] ** 2
    for k in range(n - 1):
        h, tk, zk = dt_s, t[k], z[k]
        k1 = f(tk, zk)
        k2 = f(tk + h / 2, zk + h / 2 * k1)
        k3 = f(tk + h / 2, zk + h / 2 * k2)
        k4 = f(tk + h, zk + h * k3)
        z[k + 1] = zk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return {"t_s": t, "real": z[:, 0] ** 2, "nominal": z[:, 3] ** 2, "real_f": z[:, 6], "nominal_f": z[:, 7]}


@styled
def plot_filter_demo() -> Figure:
    d = filter_demo()
    fig = new_figure(9.0, 3.4)
    axes = fig.subplots(1, 2)
    for ax, (real, nom, title) in zip(
        axes,
        (("real", "nominal", "(a) unfiltered"), ("real_f", "nominal_f", "(b) filtered by 1/(0.8s+1)")),
        strict=True,
    ):
        ax.plot(d["t_s"], d[real], label="real system (with d)", color="#1f77b4")
        ax.plot(d["t_s"], d[nom], label="nominal system", **COMMAND_STYLE)
        ax.set_title(title)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(r"$x_1^2$")
    title_and_legend(fig, "Eq. (40): the filter of eq. (34) on a disturbed and a nominal system", axes)
    fit(fig, top_in=0.75, bottom_in=0.5, wspace=0.3)
    return fig


def amt_sweep(tables: Any, alpha_deg: float, effector: str = "amt_l", step_deg: float = 0.25) -> dict[str, Any]:
    """Cl, Cm, Cn against one effector's deflection (others 0, beta 0), from both interpolations."""
    from icelab.aero import make_aero_model

    j = schema.EFFECTORS.index(effector)
    grid = np.arange(schema.EFFECTOR_MIN_DEG[j], schema.EFFECTOR_MAX_DEG[j] + 1e-9, step_deg)
    nodes = np.asarray(tables.delta_deg[j], dtype=float)
    out: dict[str, Any] = {"delta_deg": grid, "nodes_deg": nodes, "effector": effector, "alpha_deg": alpha_deg}
    for kind in ("linear", "cubic"):
        model = make_aero_model(tables, kind)
        d = np.zeros(schema.N_EFF)
        rows = []
        for x in np.concatenate([grid, nodes]):
            d[j] = x
            rows.append(model.coefficients(alpha_deg, 0.0, d)[list(schema.MOMENT_COEFFS)])
        rows = np.array(rows)
        out[kind], out[f"{kind}_at_nodes"] = rows[: grid.size], rows[grid.size :]
    return out


@styled
def plot_amt_sweep(tables: Any, alpha_deg: float) -> Figure:
    s = amt_sweep(tables, alpha_deg)
    fig = new_figure(10.0, 3.4)
    axes = fig.subplots(1, 3)
    for i, (ax, name) in enumerate(zip(axes, ("C_l", "C_m", "C_n"), strict=True)):
        ax.plot(s["delta_deg"], s["cubic"][:, i], label="cubic spline (plant)", color="#1f77b4")
        ax.plot(s["delta_deg"], s["linear"][:, i], label="linear (controller)", color="#d62728", linestyle="--")
        ax.plot(s["nodes_deg"], s["linear_at_nodes"][:, i], "o", color="black", markersize=3, label="table nodes")
        ax.set_title(f"${name}$")
        ax.set_xlabel(f"{s['effector']} (deg)")
    title_and_legend(
        fig, f"Moment coefficients vs. left all-moving tip, alpha {alpha_deg:.2f} deg, beta 0 (surrogate)", axes
    )
    fit(fig, top_in=0.75, bottom_in=0.5, wspace=0.35)
    return fig
