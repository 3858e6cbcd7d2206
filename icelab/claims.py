"""The paper's eight claims, checked on our runs with criteria fixed before looking at the results.

Each check takes the metrics of the paper's six runs (keys below) and returns a dict with the keys
``id, claim, paper_shows, measured, reproduced, note``. ``reproduced`` is None when a run it needs is missing.
The thresholds are stated here, once, with their reading of the paper's words; they are never tuned.
"""

from __future__ import annotations

from typing import Any

RUNS = {
    "sim1_adp": "sim1, ADP, delta_bar 5.6",
    "sim1_indipi": "sim1, INDIPI",
    "sim1_proportional": "sim1, proportional (W frozen at W0)",
    "sim2_db5.6": "sim2, ADP, delta_bar 5.6",
    "sim2_db17.8": "sim2, ADP, delta_bar 17.8",
    "sim2_db56.4": "sim2, ADP, delta_bar 56.4",
}

# "about as well as": RMS error no worse than twice INDIPI's, or within 0.1 deg of it.
TRACK_RATIO, TRACK_SLACK_DEG = 2.0, 0.1
# "much smaller": at most half.
COST_RATIO = 0.5
# "a large adjustment early in the run": the largest |dW/dt| happens in the first 20 % of the run.
EARLY_FRACTION = 0.2
# "collapses within about 3 s": diverged no later than 5 s.
COLLAPSE_S = 5.0
ATTITUDE = ("alpha", "beta", "mu")


def _rms(m: dict, axis: str) -> float:
    return m[f"rms_{axis}_err_deg"]


def _tracks_like(m: dict, ref: dict) -> tuple[bool, str]:
    ok, parts = True, []
    for a in ATTITUDE:
        x, y = _rms(m, a), _rms(ref, a)
        good = x <= max(TRACK_RATIO * y, y + TRACK_SLACK_DEG)
        ok &= good
        parts.append(f"{a} {x:.3f} vs {y:.3f}")
    return ok, "RMS error (deg): " + ", ".join(parts)


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else float("inf")


def _t(v) -> str:
    return "never" if v is None else f"{v:.2f} s"


def _completed(m: dict) -> bool:
    return m.get("status") == "completed"


def _status(m: dict) -> str:
    return m["status"] if m.get("t_fail_s") is None else f"{m['status']} at {m['t_fail_s']:.2f} s"


def check_claims(metrics: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Evaluate the eight claims on the metrics of the runs named in RUNS."""
    g = metrics.get
    out = []

    def claim(cid, text, paper, needs, fn):
        if any(g(n) is None for n in needs):
            out.append(dict(id=cid, claim=text, paper_shows=paper, measured="run missing", reproduced=None, note=""))
            return
        reproduced, measured, note = fn(*[metrics[n] for n in needs])
        out.append(
            dict(
                id=cid,
                claim=text,
                paper_shows=paper,
                measured=measured,
                reproduced=bool(reproduced),
                note=note,
            )
        )

    matched = g("sim1_indipi_K3")  # supplementary: INDIPI at the ADP's rate bandwidth (K_rate = lambda)

    def c1(adp, ind):
        ok, txt = _tracks_like(adp, ind)
        note = f"criterion: ADP RMS <= max({TRACK_RATIO:g} x INDIPI, INDIPI + {TRACK_SLACK_DEG:g} deg) on each axis"
        if matched is not None:
            ok_m, txt_m = _tracks_like(adp, matched)
            note += (
                f"; against INDIPI at the ADP's rate bandwidth (K_rate = lambda = 3/s, supplementary run): "
                f"{txt_m}, {'met' if ok_m else 'not met'}"
            )
        return ok and _completed(adp) and _completed(ind), f"ADP vs INDIPI {txt}; {_status(adp)} / {_status(ind)}", note

    claim(
        1,
        "ADP tracks alpha, beta and mu about as well as INDIPI",
        "Figs. 6-8, 12",
        ["sim1_adp", "sim1_indipi"],
        c1,
    )

    def c2(adp, ind):
        a, b = adp["effector_cost_integral"], ind["effector_cost_integral"]
        ratio = _ratio(a, b)
        aa, ba = adp["effector_cost_abs_integral"], ind["effector_cost_abs_integral"]
        note = f"criterion: ratio <= {COST_RATIO:g} on the cost the ADP minimises (controller.adp.delta_origin)"
        if matched is not None:
            r_m = _ratio(a, matched["effector_cost_integral"])
            note += f"; against INDIPI with K_rate = 3/s (supplementary run): ratio {r_m:.3f}"
        return (
            ratio <= COST_RATIO and _completed(adp) and _completed(ind),
            (
                f"integral of delta^T R delta, delta from the ADP's cost origin: ADP {a:.4g}, INDIPI {b:.4g} deg^2 s "
                f"(ratio {ratio:.3f}); on absolute deflections {aa:.4g} vs {ba:.4g} (ratio {_ratio(aa, ba):.3f})"
            ),
            note,
        )

    claim(
        2,
        "ADP's weighted quadratic sum of deflections is much smaller than INDIPI's",
        "Fig. 13",
        ["sim1_adp", "sim1_indipi"],
        c2,
    )

    def c3(adp, ind):
        na, ni = adp["n_effectors_active"], ind["n_effectors_active"]
        return (
            na > ni,
            (
                f"active effectors: ADP {na} {adp['effectors_active']}, INDIPI {ni} "
                f"{ind['effectors_active']} ({ind['n_effectors_saturated']} of them reach a limit); "
                f"sharing the work (RMS >= 10 % of the largest): ADP {adp['n_effectors_sharing']}, "
                f"INDIPI {ind['n_effectors_sharing']}; peak deviation ADP "
                f"{adp['peak_dev_deg']:.2f} deg, INDIPI {ind['peak_dev_deg']:.2f} deg"
            ),
            (
                "criterion: more active effectors under ADP; active = moves > 1 deg from its initial deflection "
                "for > 10 % of the run"
            ),
        )

    claim(
        3,
        "More effectors take part under ADP; INDIPI uses about three, some saturated",
        "Figs. 15-16",
        ["sim1_adp", "sim1_indipi"],
        c3,
    )

    def c4(adp):
        conv = adp.get("W_converged", False)
        t_peak = adp.get("W_peak_rate_time_s")
        early = t_peak is not None and t_peak <= EARLY_FRACTION * adp["t_end_s"]
        return (
            conv and early,
            (f"converged {conv} (settled: {_t(adp.get('W_settle_time_s'))}); largest |dW/dt| at {_t(t_peak)}"),
            (f"criterion: converged and the largest weight rate within the first {EARLY_FRACTION:.0%} of the run"),
        )

    claim(4, "The critic weights converge in sim1 after a large early adjustment", "Fig. 17", ["sim1_adp"], c4)

    def c5(prop):
        note = "criterion: the run loses control"
        lit_p, lit_a = g("sim1_proportional_printed_W0"), g("sim1_adp_printed_W0")
        if lit_p is not None and lit_a is not None:
            note += (
                f"; with the paper's printed W0 and K (not admissible on our plant, see docs/interpretation.md)"
                f" proportional is {_status(lit_p)} and ADP {_status(lit_a)}"
            )
        return prop["status"] == "diverged", f"proportional: {_status(prop)}", note

    claim(
        5,
        "Proportional control with W0 keeps oscillating and finally loses control",
        "Fig. 14",
        ["sim1_proportional"],
        c5,
    )

    def c6(s2, s1):
        ok, txt = _tracks_like(s2, s1)
        conv = s2.get("W_converged", False)
        return (
            ok and conv and _completed(s2),
            f"sim2 vs sim1 {txt}; converged {conv}; {_status(s2)}",
            ("criterion: tracking within the claim-1 tolerance of sim1's ADP, and the weights converge"),
        )

    claim(
        6,
        "In sim2 (delta_bar 17.8) the disturbance does not spoil tracking and the weights converge",
        "Figs. 18-25",
        ["sim2_db17.8", "sim1_adp"],
        c6,
    )

    def c7(s, s1):
        conv = s.get("W_converged", False)
        note = "criterion: the weights do not converge"
        if not s1.get("W_converged", False):
            note += "; sim1's ADP does not converge either, so this is no evidence of the disturbance's effect"
        return not conv, f"converged {conv} (settled: {_t(s.get('W_settle_time_s'))}); {_status(s)}", note

    claim(
        7,
        "With delta_bar 5.6 and the disturbance, the weights do not converge",
        "Fig. 26",
        ["sim2_db5.6", "sim1_adp"],
        c7,
    )

    def c8(s):
        t = s.get("t_fail_s")
        return (
            s["status"] == "diverged" and t is not None and t <= COLLAPSE_S,
            (f"{_status(s)}; max |W| {s.get('W_max_abs', float('nan')):.4g}"),
            (f"criterion: diverged within {COLLAPSE_S:g} s"),
        )

    claim(
        8,
        "With delta_bar 56.4 the weights shift strongly and the loop collapses within about 3 s",
        "Fig. 27",
        ["sim2_db56.4"],
        c8,
    )
    return out


def format_claims(claims: list[dict[str, Any]]) -> str:
    lines = []
    for c in claims:
        verdict = {True: "REPRODUCED", False: "NOT REPRODUCED", None: "NOT RUN"}[c["reproduced"]]
        lines.append(f"[{c['id']}] {verdict}: {c['claim']} ({c['paper_shows']})")
        lines.append(f"    measured: {c['measured']}")
        if c["note"]:
            lines.append(f"    {c['note']}")
    return "\n".join(lines)
