"""The table of issue 10's evidence (scripts/critic_study.py): sim1 and sim2 (50 s, fast engine) for every
controller.adp.regressor_input and K_scaling, from the runs' metrics. A generated block of
docs/interpretation.md (icelab.study.findings, "critic-table")."""

from __future__ import annotations

CASES = [
    ("sim1", ri, ks, []) for ri in ("policy", "applied", "position") for ks in ("roll", "per_weight", "none")
] + [
    ("sim2", ri, ks, []) for ri in ("policy", "applied", "position") for ks in ("roll", "per_weight", "none")
] + [
    ("sim2", ri, "roll", ["delta_bar=5.6"]) for ri in ("policy", "applied", "position")
] + [
    ("sim2", ri, "roll", ["controller.adp.bias_neuron=true"]) for ri in ("policy", "applied")
]  # fmt: skip


def key(exp: str, ri: str, ks: str, extra: list[str]) -> str:
    return "|".join([exp, ri, ks, *extra])


def _f(v, fmt=".3g") -> str:
    return "-" if v is None else format(float(v), fmt)


def table(res: dict) -> str:
    head = (
        "| run | regressor_input | K_scaling | status | alpha / mu RMS (deg) | effector cost (deg^2 s) | W1: first -> "
        "final | W3 final | settles (s) | e_dot model error RMS p / r (rad/s^2) | measured e_dot RMS p | "
        "corr(err, e) p / r | W1 change from the model-error Y |"
    )
    lines = [head, "|" + "---|" * 13]
    for exp, ri, ks, extra in CASES:
        m = res.get(key(exp, ri, ks, extra))
        if m is None:
            continue
        name = exp + "".join(" " + e.split("=")[0].split(".")[-1] + "=" + e.split("=")[1] for e in extra)
        if exp == "sim2" and "delta_bar=5.6" not in extra:
            name += " (delta_bar 17.8)"
        status = m["status"] if m["status"] == "completed" else f"diverged {m['t_fail_s']:.2f} s"
        sp = m.get("W_dot_split") or {}
        ok = m["status"] == "completed"  # a diverged run's split is dominated by its last, stiff steps
        me = sum(v[0] or 0.0 for v in sp.get("model_error", {}).values()) if sp and ok else None
        settle = m["W_settle_time_s"] if m["status"] == "completed" else None
        lines.append(
            f"| {name} | {ri} | {ks} | {status} | {_f(m['rms_alpha_err_deg'])} / {_f(m['rms_mu_err_deg'])} | "
            f"{_f(m['effector_cost_integral'])} | {_f(m['W_first'][0])} -> {_f(m['W_final'][0])} | "
            f"{_f(m['W_final'][2], '.4g')} | {_f(settle)} | {_f(m['edot_model_err_rms_p_rps2'])} / "
            f"{_f(m['edot_model_err_rms_r_rps2'])} | {_f(m['edot_rms_p_rps2'])} | "
            f"{_f(m['edot_model_err_corr_e_p'], '.2f')} / {_f(m['edot_model_err_corr_e_r'], '.2f')} | "
            f"{_f(me)} of {_f(sp.get('W_change', [None])[0]) if ok else '-'} |"
        )
    return "\n".join(lines)
