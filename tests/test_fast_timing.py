"""ctrl_time_us of the fast engine: the kernel records the controller section in counter ticks and fast_run
converts them at the counter's rate, measured over the process's first flight (icelab.fast.timing)."""

import time

import numpy as np
from cfg_helpers import make_cfg

from icelab.fast import timing
from icelab.fast.loop_nb import CTRL_TIME, fast_run
from icelab.sim.loop import setup_run


def test_the_controllers_time_is_in_microseconds_and_within_the_flight():
    s = setup_run(make_cfg("adp", 2.0))
    fast_run(s)  # loaded from numba's cache (or compiled) outside the timed flight
    t0 = time.perf_counter()
    rows = fast_run(s)[0]
    wall_us = (time.perf_counter() - t0) * 1e6
    ctrl_us = rows[:, CTRL_TIME]
    assert np.all(np.isfinite(ctrl_us)) and np.all(ctrl_us >= 0.0)
    assert 0.0 < ctrl_us.sum() < wall_us  # the controller section is part of the flight
    assert timing.cycles_per_us() > 0.0


def test_ticks_become_microseconds_or_nan_without_a_counter():
    ticks = np.array([2500.0, 0.0, 7.0])
    timing.to_us(ticks, 2500.0)
    assert np.array_equal(ticks, np.array([2500.0, 0.0, 7.0]) / 2500.0)
    timing.to_us(ticks, 0.0)
    assert np.all(np.isnan(ticks))
