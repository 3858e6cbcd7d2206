"""Paper Figs. 4 and 5 (icelab.report.method_figs): the data behind them against analytic and table truths."""

import numpy as np
import pytest

from icelab.aero import load_tables
from icelab.report.method_figs import amt_sweep, filter_demo, plot_amt_sweep, plot_filter_demo


def test_the_nominal_system_of_eq_40_has_its_analytic_solution():
    d = filter_demo()
    t = d["t_s"]
    x1 = (np.cos(t) + np.sin(t)) / 2 - np.exp(-t) / 2  # x1' = -x1 + cos t, x1(0) = 0 (x2 = cos t, x3 = -sin t)
    np.testing.assert_allclose(d["nominal"], x1**2, atol=1e-9)


def test_the_filter_brings_the_disturbed_x1_squared_towards_the_nominal_one():
    d = filter_demo()
    raw = np.sqrt(np.mean((d["real"] - d["nominal"]) ** 2))
    filtered = np.sqrt(np.mean((d["real_f"] - d["nominal_f"]) ** 2))
    assert filtered < 0.25 * raw  # the paper's Fig. 4 point: a high-frequency d is filtered out
    without = filter_demo(d_amp=0.0)
    np.testing.assert_array_equal(without["real"], without["nominal"])


@pytest.fixture(scope="module")
def tables():
    return load_tables("surrogate")


def test_both_interpolations_pass_through_the_table_at_a_tabulated_alpha(tables):
    alpha = float(np.asarray(tables.alpha_deg)[np.argmin(np.abs(np.asarray(tables.alpha_deg) - 4.0))])
    s = amt_sweep(tables, alpha)
    np.testing.assert_allclose(s["linear_at_nodes"], s["cubic_at_nodes"], atol=1e-12)
    between = s["linear"] - s["cubic"]
    assert np.max(np.abs(between)) > 1e-6  # and differ between the nodes (Remark 9)


def test_the_figures_draw(tables):
    assert len(plot_filter_demo().axes) == 2
    assert len(plot_amt_sweep(tables, 3.76).axes) == 3


def test_the_filtered_signal_obeys_the_papers_first_order_filter():
    d = filter_demo()
    t, y, yf = d["t_s"], d["real"], d["real_f"]
    dyf = np.gradient(yf, t)
    np.testing.assert_allclose(0.8 * dyf[1:-1], (y - yf)[1:-1], atol=2e-4)  # 0.8 y_f' = y - y_f: 1/(0.8 s + 1)
