"""Per-call time of the aero models (best of several repeats; the machine may be shared).

    python scripts/aero_timing.py

Reports, for "linear" and "cubic": `coefficients_and_jacobian` from Python, `evaluate_into`
(no allocation) from Python, and `kernels.evaluate` called from a jitted loop (no dispatch overhead).
"""

from __future__ import annotations

import time

import numpy as np

from icelab import schema
from icelab.aero import kernels, load_tables, make_aero_model


@kernels.njit(cache=True)
def _loop(n, d, k, knots, koff, ncoef, coefs, tabs, doff, B, dB, st, tmp, C, J):
    s = 0.0
    for i in range(n):
        kernels.evaluate(
            3.76 + 1e-6 * i,
            1.0,
            d,
            0.01,
            0.0,
            0.0,
            k,
            knots,
            koff,
            ncoef,
            coefs,
            tabs,
            doff,
            B,
            dB,
            st,
            tmp,
            C,
            J,
        )
        s += C[0]
    return s


def best_us(f, n, repeats=7):
    f(10)
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(n)
        out.append((time.perf_counter() - t0) / n * 1e6)
    return min(out)


def main():
    tables = load_tables("surrogate")
    d = np.linspace(-5.0, 20.0, schema.N_EFF)
    C, J = np.empty(6), np.empty((6, schema.N_EFF))
    print(f"{'kind':<7} {'c_and_j (Python)':>17} {'evaluate_into':>14} {'in jitted loop':>15}   [us per call]")
    for kind in ("linear", "cubic"):
        m = make_aero_model(tables, kind)

        def cj(n, m=m):
            for _ in range(n):
                m.coefficients_and_jacobian(3.76, 1.0, d, 0.01, 0.0, 0.0)

        def ei(n, m=m):
            for _ in range(n):
                m.evaluate_into(3.76, 1.0, d, 0.01, 0.0, 0.0, C, J)

        def jl(n, m=m):
            _loop(n, d, *m.kernel_args, C, J)

        print(f"{kind:<7} {best_us(cj, 5000):17.2f} {best_us(ei, 5000):14.2f} {best_us(jl, 20000):15.2f}")


if __name__ == "__main__":
    main()
