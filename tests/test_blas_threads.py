"""One BLAS thread in icelab's processes unless the user set one (icelab/__init__.py): OpenBLAS's idle worker
threads otherwise spin on another core through a whole run with sensors (measured: 161 ms of CPU for an 81-ms
sim1 run with sensors=imu), taking it from a sweep's other worker."""

import os
import subprocess
import sys

CODE = (
    "import os, icelab.sim.loop, numpy\n"  # icelab first, numpy loads under its setting
    "print(os.environ.get('OPENBLAS_NUM_THREADS'), os.environ.get('OMP_NUM_THREADS'))\n"
)


def _run(env):
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True, env=env)
    return out.stdout.split()


def test_icelab_asks_numpy_for_one_blas_thread():
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    assert _run(env) == ["1", "1"]


def test_a_users_own_thread_count_is_kept():
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "3"}
    assert _run(env) == ["2", "3"]
