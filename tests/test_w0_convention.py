"""controller.adp.W0_convention: the printed W0 read in another unit, converted at the first step.

Source of truth: the hand derivation in icelab.control.adp.convention_scale_into, evaluated here from the trim
state with the atmosphere and geometry computed independently of the controller's code path.
"""

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab.aircraft.atmosphere import density_slugft3
from icelab.sim.loop import setup_run, simulate

PRINTED = {"controller.adp.W0_bandwidth_rps": 0.0, "controller.adp.K_scaling": "none"}


def _s_per_coefficient(s) -> np.ndarray:
    """q_bar S l_i (J^-1)_ii at the trimmed start: rad/s^2 per unit of Cl, Cm, Cn."""
    x, ac = s.x0, s.plant.ac
    qbar = 0.5 * density_slugft3(x[11]) * x[0] ** 2
    J = np.array([[ac.mg.inertia[0, 0], 0, ac.mg.inertia[0, 2]], [0, ac.mg.inertia[1, 1], 0],
                  [ac.mg.inertia[2, 0], 0, ac.mg.inertia[2, 2]]])  # fmt: skip
    Ji = np.linalg.inv(J)
    return qbar * ac.mg.S_ft2 * np.array([ac.mg.span_ft, ac.mg.mac_ft, ac.mg.span_ft]) * np.diag(Ji)


@pytest.mark.parametrize("engine", ["reference", "fast"])
@pytest.mark.parametrize(
    "convention,deg_per_unit",
    [("dimensional_per_deg", None), ("coefficient_per_rad", 180.0 / np.pi), ("coefficient_per_deg", 1.0)],
)
def test_first_step_weights_are_the_printed_ones_converted(convention, deg_per_unit, engine):
    over = {**PRINTED, "controller.adp.W0_convention": convention, "sim.engine": engine}
    cfg = make_cfg("proportional", 0.05, **over)
    run = simulate(cfg)
    W_printed = np.array(cfg.controller.adp.W0[:3])
    if deg_per_unit is None:
        expected = W_printed
    else:
        expected = W_printed * deg_per_unit**2 / _s_per_coefficient(setup_run(cfg))
    got = np.array([run["W1"][0], run["W2"][0], run["W3"][0]])
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    assert np.all(run["W4"] == 0.0)  # the cubic weights stay as printed (0)


def test_the_convention_is_ignored_under_the_bandwidth_rule():
    a = simulate(make_cfg("proportional", 0.05))
    b = simulate(make_cfg("proportional", 0.05, **{"controller.adp.W0_convention": "coefficient_per_rad"}))
    assert a["W1"][0] == b["W1"][0] and a["W3"][0] == b["W3"][0]


def test_a_bad_convention_is_one_line():
    from icelab.composition.compose import ConfigError, compose_config

    with pytest.raises(ConfigError, match="W0_convention"):
        compose_config("sim1", ["controller.adp.W0_convention=furlongs"])
