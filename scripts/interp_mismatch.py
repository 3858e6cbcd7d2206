"""Where and by how much linear and cubic-spline interpolation of the aero tables differ (paper Remark 9).

    python scripts/interp_mismatch.py [--aero PATH] [--all-coeffs]

For each effector (left member of each pair and the pitch flap; the right members mirror them) and each
coefficient, the deflection is swept over its full range in 0.25 deg steps with the other effectors at 0,
at every alpha in ALPHAS and beta in BETAS. Columns:
  dC_max        max |dC_linear - dC_cubic| of the increment dC = C(delta) - C(0), and the (alpha, delta)
                where it occurs
  dS/S_max      max |slope_linear - slope_cubic| / max |slope_cubic| over the sweep (same alpha, beta)
  dS/S_point    max pointwise |slope_linear - slope_cubic| / |slope_cubic| where |slope_cubic| >= 25%
                of its max over the sweep (where the surface has real authority)
A last table compares the clean aircraft (all deflections 0) along alpha: values and dC/dalpha.
Slopes are dC/ddelta from each model's Jacobian (the linear one uses the interval above a node).
"""

from __future__ import annotations

import argparse

import numpy as np

from icelab import schema
from icelab.aero import load_tables, make_aero_model

ALPHAS = np.arange(-10.0, 30.0 + 1e-9, 1.0)
BETAS = (0.0, 5.0)
CRUISE = (3.76, 0.0)
EFFS = [i for i, n in enumerate(schema.EFFECTORS) if not n.endswith("_r")]


def sweep(models, e, alpha, beta):
    """(delta grid, C (2, n, 6), slope (2, n, 6)) for linear [0] and cubic [1]."""
    grid = np.arange(schema.EFFECTOR_MIN_DEG[e], schema.EFFECTOR_MAX_DEG[e] + 1e-9, 0.25)
    C = np.empty((2, grid.size, 6))
    S = np.empty((2, grid.size, 6))
    d = np.zeros(schema.N_EFF)
    for k, m in enumerate(models):
        for j, x in enumerate(grid):
            d[e] = x
            C[k, j], J = m.coefficients_and_jacobian(alpha, beta, d)
            S[k, j] = J[:, e]
        d[e] = 0.0
        C[k] -= m.coefficients(alpha, beta, d)  # the increment: base mismatch is reported apart
    return grid, C, S


def metrics(grid, C, S, c):
    """(dC_max, delta at it, dS/S_max, dS/S_point, delta at it) for coefficient c of one sweep."""
    dC = np.abs(C[0, :, c] - C[1, :, c])
    ref = np.abs(S[1, :, c])
    smax = max(ref.max(), 1e-12)
    dS = np.abs(S[0, :, c] - S[1, :, c])
    mask = ref >= 0.25 * smax
    point = np.where(mask, dS / np.maximum(ref, 1e-300), 0.0)
    return dC.max(), grid[dC.argmax()], dS.max() / smax, point.max(), grid[point.argmax()]


def table(models, coeffs, alphas, betas):
    rows = []
    for e in EFFS:
        runs = [(a, b, *sweep(models, e, a, b)) for a in alphas for b in betas]
        for c in coeffs:
            ms = [(a, b, *metrics(g, C, S, c)) for a, b, g, C, S in runs]
            best = max(ms, key=lambda r: r[2])
            worst = max(ms, key=lambda r: r[5])
            rows.append((schema.EFFECTORS[e], schema.COEFFS[c], best, max(r[4] for r in ms), worst))
    return rows


def print_table(title, rows):
    print(f"\n{title}")
    head = ("effector", "C", "dC_max", "at (alpha, delta)", "dS/S_max", "dS/S_point", "at (alpha, delta)")
    print(f"{head[0]:<11} {head[1]:<3} {head[2]:>9} {head[3]:>18} {head[4]:>9} {head[5]:>10} {head[6]:>18}")
    for eff, cname, b, smax, w in rows:
        print(
            f"{eff:<11} {cname:<3} {b[2]:9.2e} {f'({b[0]:.1f}, {b[3]:.2f})':>18} "
            f"{smax:9.1%} {w[5]:10.1%} {f'({w[0]:.1f}, {w[6]:.2f})':>18}"
        )


def base_table(models, betas):
    """Clean aircraft along alpha (0.05 deg steps): max value and dC/dalpha mismatch per coefficient."""
    al = np.arange(ALPHAS[0], ALPHAS[-1] + 1e-9, 0.05)
    z = np.zeros(schema.N_EFF)
    print(f"\nClean aircraft along alpha (beta {betas}); slope by central difference, h = 1e-4 deg")
    print(f"{'C':<3} {'dC_max':>9} {'at alpha':>9} {'dS/S_max':>9}")
    for c in range(6):
        worst = (0.0, 0.0, 0.0)
        for b in betas:
            v = np.array([[m.coefficients(a, b, z)[c] for a in al] for m in models])
            s = np.array(
                [
                    [(m.coefficients(a + 1e-4, b, z)[c] - m.coefficients(a - 1e-4, b, z)[c]) / 2e-4 for a in al[1:-1]]
                    for m in models
                ]
            )
            dv, ds = np.abs(v[0] - v[1]), np.abs(s[0] - s[1]).max() / max(np.abs(s[1]).max(), 1e-12)
            worst = max(worst, (dv.max(), al[dv.argmax()], ds))
        print(f"{schema.COEFFS[c]:<3} {worst[0]:9.2e} {worst[1]:9.2f} {worst[2]:9.1%}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aero", default="surrogate", help="aero file (default: shipped surrogate)")
    parser.add_argument("--all-coeffs", action="store_true", help="also CL, CD, CY (default: moments only)")
    args = parser.parse_args(argv)
    tables = load_tables(args.aero)
    models = [make_aero_model(tables, k) for k in ("linear", "cubic")]
    coeffs = range(6) if args.all_coeffs else schema.MOMENT_COEFFS
    print(f"aero: {tables.source}")
    print_table(
        f"At cruise (alpha {CRUISE[0]} deg, beta {CRUISE[1]} deg)",
        table(models, coeffs, [CRUISE[0]], [CRUISE[1]]),
    )
    print_table(
        f"Over the envelope (alpha {ALPHAS[0]:g}..{ALPHAS[-1]:g} deg step 1, beta {BETAS})",
        table(models, coeffs, ALPHAS, BETAS),
    )
    base_table(models, BETAS)


if __name__ == "__main__":
    main()
