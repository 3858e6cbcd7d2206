"""Bit-for-bit determinism of the compiled aero kernel across numba specialisations.

A process that first calls the kernel with a non-contiguous array compiles (and then reuses) the 'A'-layout
specialisation; a fresh worker compiles the 'C' one. Both must give the same bits, or the same run differs
between a long-lived process and a pool worker (this happened with fastmath on).
"""

import numpy as np

from icelab.aero import kernels, load_tables, make_aero_model


def test_layout_specialisations_agree_bitwise():
    model = make_aero_model(load_tables("surrogate"), "cubic")
    rng = np.random.default_rng(3)
    wide = rng.uniform(-20, 20, (11, 2))
    for _ in range(20):
        a, b = rng.uniform(-5, 20), rng.uniform(-8, 8)
        wide[:, 0] = rng.uniform(-20, 20, 11)
        strided = wide[:, 0]  # non-contiguous view
        assert not strided.flags.c_contiguous
        C1, J1, C2, J2 = np.empty(6), np.empty((6, 11)), np.empty(6), np.empty((6, 11))
        kernels.evaluate(a, b, strided, 0.01, -0.02, 0.005, *model.kernel_args, C1, J1)
        kernels.evaluate(a, b, np.ascontiguousarray(strided), 0.01, -0.02, 0.005, *model.kernel_args, C2, J2)
        np.testing.assert_array_equal(C1, C2)
        np.testing.assert_array_equal(J1, J2)
