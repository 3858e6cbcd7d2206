"""Slow reference evaluation with SciPy, independent of the numba kernel (for tests and scripts).

Values: `scipy.interpolate.RegularGridInterpolator` (method "linear", or "cubic", which builds its own
not-a-knot tensor spline with `make_ndbspl`; we pass the direct sparse solver, as its default iterative
solver is only accurate to ~1e-6). Cubic Jacobian: `scipy.interpolate.NdBSpline` with derivative
orders ``nu``.
Points must lie inside the envelope (no clipping here).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import NdBSpline, RegularGridInterpolator
from scipy.sparse.linalg import spsolve

from icelab import schema
from icelab.aero.model import knots_for, spline_coefficients
from icelab.aero.tables import AeroTables


def _grids(tables: AeroTables):
    """(axis ids, values channels-first) of every table except damping; axes 0 alpha, 1 beta, 2+i delta."""
    out = [((0, 1), tables.base)]
    out += [((0, 1, 2 + e), inc) for e, inc in enumerate(tables.increments)]
    out += [((0, 2 + a, 2 + b), tab) for a, b, tab in tables.interactions]
    return out


class Reference:
    """Reference evaluator of one interpolation kind over `tables`."""

    def __init__(self, tables: AeroTables, kind: str):
        self.kind = kind
        self.axes = [tables.alpha_deg, tables.beta_deg, *tables.delta_deg]
        opts = {"method": "linear"} if kind == "linear" else {"method": "cubic", "solver": spsolve}
        self.parts = []
        for ids, vals in _grids(tables):
            rgi = RegularGridInterpolator([self.axes[i] for i in ids], np.moveaxis(vals, 0, -1), **opts)
            self.parts.append((ids, rgi, vals))
        self.damping = RegularGridInterpolator([tables.alpha_deg], tables.damping.T, **opts)

    def _x(self, alpha, beta, delta):
        return np.concatenate(([alpha, beta], np.asarray(delta, dtype=float)))

    def coefficients(self, alpha, beta, delta, p_hat=0.0, q_hat=0.0, r_hat=0.0) -> np.ndarray:
        x = self._x(alpha, beta, delta)
        C = np.zeros(6)
        for ids, rgi, _ in self.parts:
            C += rgi(x[list(ids)][None, :])[0]
        clp, cmq, cnr, clr, cnp = self.damping([[alpha]])[0]
        C[3] += clp * p_hat + clr * r_hat
        C[4] += cmq * q_hat
        C[5] += cnr * r_hat + cnp * p_hat
        return C

    def cubic_jacobian(self, alpha, beta, delta) -> np.ndarray:
        """dC/ddelta (6, 11) per deg of the not-a-knot tensor spline, via NdBSpline derivatives."""
        assert self.kind == "cubic"
        x = self._x(alpha, beta, delta)
        J = np.zeros((6, schema.N_EFF))
        for ids, _, vals in self.parts:
            axes = [self.axes[i] for i in ids]
            c = np.moveaxis(spline_coefficients(vals, axes, 3), 0, -1)
            spl = NdBSpline(tuple(knots_for(ax, 3) for ax in axes), c, 3)
            for pos, ax_id in enumerate(ids):
                if ax_id >= 2:
                    nu = [0] * len(ids)
                    nu[pos] = 1
                    J[:, ax_id - 2] += spl(x[list(ids)], nu=nu)
        return J
