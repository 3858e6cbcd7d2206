"""The study past the paper's setup (icelab.study.beyond) on synthetic metrics: windows, tallies, the causality
check and the attribution rule, each read back from what evaluate() returns."""

from types import SimpleNamespace

import pytest

from icelab.study import beyond as B
from icelab.study.readings import PAPER_RUNS


def _m(stability="stable", onset=None, cost=1.0, **extra):
    return {"status": "completed", "stability": stability, "stability_onset_s": onset,
            "effector_cost_integral": cost, **extra}  # fmt: skip


def test_a_window_is_the_horizon_entry_and_the_whole_run_at_its_own_length():
    m = _m(cost=9.0, horizons={"50": _m(cost=1.0), "150": _m(cost=3.0)})
    assert B.window(m, 50.0)["effector_cost_integral"] == 1.0
    assert B.window(m, 150.0)["effector_cost_integral"] == 3.0
    assert B.window(m, 300.0) is m and B.window(None, 50.0) is None


def test_stability_tally_counts_verdicts_and_onsets():
    t = B._stability([_m(), _m("limit_cycle", 120.0), _m("diverged", 40.0), None])
    assert (t["n"], t["stable"], t["limit_cycle"], t["diverged"]) == (3, 1, 1, 1)
    assert (t["onset_min_s"], t["onset_median_s"]) == (40.0, 80.0)


def _spec(name):
    return SimpleNamespace(run_id=name)


def test_causality_flags_a_window_that_is_not_the_short_run():
    horizon = {("sim1_adp", 0): _spec("long0"), ("sim1_adp", 1): _spec("long1")}
    base = {0: {"sim1_adp": _spec("short0")}, 1: {"sim1_adp": _spec("short1")}}
    store = {
        "long0": _m(horizons={"50": _m(cost=2.0)}), "short0": _m(cost=2.0),
        "long1": _m(horizons={"50": _m(cost=2.0)}), "short1": _m(cost=2.5),
    }  # fmt: skip
    c = B.causality(horizon, base, lambda s: store.get(s.run_id), ["effector_cost_integral"])
    assert c["runs_checked"] == 2
    assert c["runs_differing"] == [{"run": "sim1_adp", "seed": 1, "metrics": ["effector_cost_integral"]}]


@pytest.mark.parametrize("still", [0, 1])
def test_attribution_names_a_mechanism_only_when_its_variant_is_stable_on_every_seed(still):
    seeds = (0, 1)
    plan = {"command": {}, "sensors": {}, "attribution": {}}
    store = {}
    for s in seeds:
        plan["command"][("turn", "sim1_adp", s)] = _spec(f"d{s}")
        store[f"d{s}"] = _m("limit_cycle", 10.0, cost=500.0)
        for mech in B.ATTRIBUTION:
            if mech in B.SENSOR_ONLY:
                continue
            plan["attribution"][("command", "turn", mech, s)] = _spec(f"{mech}{s}")
            unstable = mech == "learning at all (fixed W0)" and s < still
            store[f"{mech}{s}"] = _m("limit_cycle" if unstable else "stable", 30.0 if unstable else None, cost=2.0)
    (row,) = B.attribution(plan, lambda sp: store.get(sp.run_id))
    assert (row["value"], row["n"], row["default_unstable"], row["default_onset_median_s"]) == ("turn", 2, 2, 10.0)
    by = {v["mechanism"]: v for v in row["variants"]}
    assert set(by) == {m for m in B.ATTRIBUTION if m not in B.SENSOR_ONLY}
    assert by["learning at all (fixed W0)"]["removes"] is (still == 0)
    assert by["learning at all (fixed W0)"]["unstable"] == still
    assert (
        by["delta_bar drives the critic's gain ramp"]["removes"]
        and by["delta_bar drives the critic's gain ramp"]["cost"] == 2.0
    )


def test_the_plan_flies_every_paper_run_long_and_each_scenario_on_its_seeds():
    made = []

    def spec(exp, over):
        made.append((exp, tuple(over)))
        return _spec(f"{exp}{over}")

    p = B.plan(spec, seeds=(0, 1), scenario_seeds=(0,))
    assert set(p["horizon"]) == {(k, s) for k in PAPER_RUNS for s in (0, 1)}
    long = [o for e, o in made if "sim.duration_s=300" in o]
    assert long and all("sim.horizons_s=[50,150]" in o for o in long)
    assert {c for c, _k, _s in p["command"]} == set(B.COMMANDS) and {s for *_, s in p["command"]} == {0}
    assert not any(m in B.SENSOR_ONLY for a, _v, m, _s in p["attribution"] if a == "command")
