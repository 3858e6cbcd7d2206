"""Bit-for-bit determinism of the compiled aero kernel: freshly compiled or loaded from numba's disk cache.

With fastmath on, code compiled in a process and the same code loaded from the cache by another process
gave different last bits, so a run in a pool worker (cache hit) differed from the same run in the parent
(fresh compile) in a fresh clone. Two interpreters, the first compiling, the second loading, must agree.
"""

import os
import subprocess
import sys

import numpy as np

SCRIPT = r"""
import sys, numpy as np
from icelab.aero import load_tables, make_aero_model
model = make_aero_model(load_tables("surrogate"), "cubic")
rng = np.random.default_rng(3)
out = []
for _ in range(20):
    C, J = model.coefficients_and_jacobian(rng.uniform(-5, 20), rng.uniform(-8, 8), rng.uniform(-20, 20, 11),
                                           0.01, -0.02, 0.005)
    out.append(np.concatenate([C, J.ravel()]))
np.save(sys.argv[2], np.array(out))
"""


def _run(tmp_path, mode):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    out = tmp_path / f"{mode}.npy"
    subprocess.run([sys.executable, "-c", SCRIPT, mode, str(out)], check=True, env=env, timeout=300)
    return np.load(out)


def test_fresh_compile_and_cache_load_give_the_same_bits(tmp_path):
    fresh = _run(tmp_path, "compile")
    assert any((tmp_path / "numba-cache").rglob("*.nbi")), "the first interpreter wrote no cache"
    np.testing.assert_array_equal(fresh, _run(tmp_path, "load"))
