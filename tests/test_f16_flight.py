"""`icelab run sim1 aircraft=f16` (issue 29 item 2): JSBSim's F-16 trimmed and flown closed loop by NDI + ADP,
INDIPI and proportional on the reference engine, with the effectors, limits and rates of its definition.

The limits a test compares against are read from the XML here, independently of icelab.aircraft.jsbsim.fcs, so a
reader that loosened a limit fails (mutation: fcs._effector's range or kinematic rate x 1.5, seen to fail
test_the_effectors_carry_the_definitions_limits and test_a_saturating_command_stays_within_the_definitions_limits).
Also seen to fail: the thrust line's moment dropped (icelab.dynamics.plant.forces_moments; the trim test), and
the adapter's Jacobian negated (icelab.dynamics.jsbsim_aero; every controller's tracking test), and the effector
plot given the ICE's effectors (icelab.report.plots._effector_set; the plot test).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("jsbsim")

from icelab.aircraft.jsbsim import aircraft_path  # noqa: E402
from icelab.cli.main import app  # noqa: E402
from icelab.composition.compose import compose_config  # noqa: E402
from icelab.sim.loop import setup_run, simulate  # noqa: E402
from icelab.store import list_runs, load_run  # noqa: E402

F16 = ["aircraft=f16"]
CONTROLLERS = ("adp", "indipi", "proportional")
# the definition's components that set each commanded surface: aerosurface_scale (range, rad) and kinematic (s for
# the full travel -1 -> 1); the aileron's kinematic is its channel's (docs/interpretation.md, "F-16")
COMPONENTS = {
    "elevator": ("fcs/elevator-position", "fcs/elevator-position-normalized"),
    "aileron": ("fcs/aileron-control", "fcs/aileron-position"),
    "rudder": ("fcs/rudder-control", "fcs/rudder-position"),
}


def definition_limits() -> dict[str, tuple[float, float]]:
    """name -> (position limit deg, rate limit deg/s), read from f16.xml by ElementTree alone."""
    root = ET.parse(aircraft_path("f16")).getroot()
    comp = {c.get("name"): c for c in root.find("flight_control").iter() if c.get("name")}
    out = {}
    for name, (scale, kin) in COMPONENTS.items():
        hi = float(comp[scale].find("range/max").text)
        t_full = float(comp[kin].findall("traverse/setting")[-1].find("time").text)
        out[name] = (np.degrees(hi), np.degrees(2.0 / t_full * hi))
    return out


def run(controller: str, *extra: str, duration_s: float = 3.0):
    cfg = compose_config("sim1", [*F16, f"controller={controller}", f"sim.duration_s={duration_s}", *extra])
    return simulate(cfg)


def test_the_effectors_carry_the_definitions_limits():
    s = setup_run(compose_config("sim1", [*F16, "sim.duration_s=0.1"]))
    act = s.plant.act
    assert s.plant.effectors == tuple(COMPONENTS)
    for i, (name, (lim_deg, rate_dps)) in enumerate(definition_limits().items()):
        assert act.hi[i] == pytest.approx(lim_deg, rel=1e-12) and act.lo[i] == pytest.approx(-lim_deg, rel=1e-12)
        assert act.rate[i] == pytest.approx(rate_dps, rel=1e-12), name
    assert np.degrees(0.436) == pytest.approx(act.hi[0])  # the F-16 FCS's +-0.436 rad elevator


def test_the_trim_is_the_cross_checks_trim_of_the_function_trees():
    """icelab's trim of the adapted plant (coefficients over q_bar S, the thrust line's moment) = the open-loop
    plant's trim that JSBSim flies beside (icelab.dynamics.jsbsim_check.setup, forces straight from the trees)."""
    from icelab.dynamics.jsbsim_check import setup

    tp = setup_run(compose_config("sim1", [*F16, "sim.duration_s=0.1"])).tp
    ref = setup()
    assert np.radians(tp.alpha_deg) == pytest.approx(ref.x0[1], abs=1e-9)
    assert np.radians(tp.delta_deg["elevator"]) == pytest.approx(ref.trim_surfaces["fcs/elevator-pos-rad"], abs=1e-9)
    assert tp.thrust_lbf == pytest.approx(ref.thrust_lbf, rel=1e-8)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_sim1_on_the_f16_trims_and_tracks_the_bank_command(controller):
    r = run(controller)
    m, d = r.metrics, r.data
    assert r.status == "completed", r.reason
    assert m["engine_used"] == "reference" and "aircraft.jsbsim" in m["engine_handover"]
    s = setup_run(compose_config("sim1", [*F16, f"controller={controller}", "sim.duration_s=0.1"]))
    assert s.tp.residual_norm < 1e-9 and s.tp.V_fps == 700.0
    assert {"delta_elevator_deg", "delta_aileron_deg", "delta_rudder_deg"} <= set(d)
    # sim1's mu_c = 6 sin(0.5 t) deg: the bank follows it (its sign and most of its size), alpha and beta stay
    late = d["t_s"] > 1.5
    assert np.all(np.sign(d["mu_deg"][late]) == np.sign(d["mu_c_deg"][late]))
    assert m["rms_mu_err_deg"] < 0.25 * np.sqrt(np.mean(d["mu_c_deg"] ** 2))
    assert m["rms_alpha_err_deg"] < 0.05 and m["rms_beta_err_deg"] < 0.05


def test_a_saturating_command_stays_within_the_definitions_limits():
    """A fast 60 deg bank step drives INDIPI's aileron onto its stop and the rudder onto its rate limit."""
    r = run("indipi", "command=mu_step", "command.amp_deg=60", "command.t0_s=0.2", "command.shape_omega_rps=8",
            duration_s=2.0)  # fmt: skip
    assert r.status == "completed", r.reason
    dt = float(r.config["sim"]["dt_s"])
    for name, (lim_deg, rate_dps) in definition_limits().items():
        pos = r.data[f"delta_{name}_deg"]
        assert np.max(np.abs(pos)) <= lim_deg + 1e-9, name
        assert np.max(np.abs(np.diff(pos))) / dt <= rate_dps * (1 + 1e-6), name
    ail_lim, _ = definition_limits()["aileron"]
    _, rud_rate = definition_limits()["rudder"]
    assert np.max(np.abs(r.data["delta_aileron_deg"])) > ail_lim - 1e-6  # the stop was reached
    assert np.max(np.abs(np.diff(r.data["delta_rudder_deg"]))) / dt > 0.99 * rud_rate  # so was the rate limit


def test_icelab_run_sim1_aircraft_f16_completes_and_says_which_engine_flew_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["run", "sim1", "aircraft=f16", "controller=indipi", "sim.duration_s=0.5"])
    assert res.exit_code == 0, res.output
    assert res.stdout.startswith("completed")
    assert "note: the fast engine does not fly aircraft.jsbsim='f16'" in res.stdout
    (stored,) = list_runs(tmp_path / "runs")
    result = load_run(stored.path)
    assert result.metrics["engine_used"] == "reference"
    assert {"delta_c_aileron_deg", "delta_aileron_deg"} <= set(result.data)


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("aircraft.effectors=[fcs/canard-pos-rad]", "fcs/canard-pos-rad"),  # the aero does not read it
        ("aircraft.weight_lbf=20000", "aircraft.weight_lbf"),  # the definition gives it
        ("sensors=imu", "sensors.kind"),  # the IMU model indexes the ICE's effectors
    ],
)
def test_what_an_imported_aircraft_cannot_take_is_refused_in_one_line(tmp_path, monkeypatch, override, named):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["run", "sim1", "aircraft=f16", override, "sim.duration_s=0.1"])
    assert res.exit_code == 2, res.output
    assert named in res.output and "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists()


def test_a_store_policy_keeps_the_aircrafts_effector_groups():
    from icelab.store.holdings import kept_columns

    data = run("indipi", duration_s=0.1).data
    kept = kept_columns(data, ["state", "delta"])
    assert {f"delta_{e}_deg" for e in COMPONENTS} <= set(kept)
    assert not any(c.startswith("delta_c_") for c in kept)
    assert {f"delta_c_{e}_deg" for e in COMPONENTS} <= set(kept_columns(data, ["delta_cmd"]))


def test_the_effector_plot_draws_the_aircrafts_effectors_and_limits():
    from icelab.report.plots import plot_effectors

    titles = [ax.get_title() for ax in plot_effectors(run("indipi", duration_s=0.3)).axes if ax.get_title()]
    assert [t.split()[0] for t in titles] == list(COMPONENTS)
    for title, (lim_deg, _) in zip(titles, definition_limits().values(), strict=True):
        assert f"[{-lim_deg:g}, {lim_deg:g}] deg" in title


@pytest.mark.slow
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_full_50_s_sim1_completes_on_the_f16(controller):
    r = run(controller, duration_s=50.0)
    assert r.status == "completed", r.reason
    assert r.metrics["rms_mu_err_deg"] < 0.25 * 6.0 / np.sqrt(2)
