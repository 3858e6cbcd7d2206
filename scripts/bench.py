"""Benchmarks (issues 6 and 13): real-time factor per controller and engine on the user's path, interleaved with
JSBSim's F-16 in the same process, the kernel's per-step split, sweep costs, whole-process CLI timings, the
first run after an install, `make demo` warm, bytes per stored run, report render time, memory of a long run.

    python scripts/bench.py --out reports/bench.json [--quick]
    python scripts/perf_doc.py reports/bench.json     # docs/performance.md's generated blocks (make bench runs both)

The machine is shared: every timing is the median of several repeats, with the JIT warm (numba's cache, plus
one untimed run). Real-time factor = simulated seconds / wall seconds of `simulate(config)` where config is a
plain dict (what `icelab run` and a sweep pass) with a new seed each repeat, so nothing is reused from the
previous repeat but what a user's process keeps too (the numba kernels, aero models, trim).
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from icelab import schema  # noqa: E402
from icelab.composition import compose  # noqa: E402
from icelab.sim.loop import simulate  # noqa: E402

CONTROLLERS = ("adp", "indipi", "proportional")
ENGINES = ("fast", "reference")
ICELAB = str(Path(sys.executable).with_name("icelab"))
JSBSIM_STEPS, JSBSIM_DT_S = 5000, 0.01  # the issue's comparison: 50 s of JSBSim's F-16 at 100 Hz


def user_config(experiment: str = "sim1", overrides: list[str] | tuple[str, ...] = ()) -> dict:
    """A resolved config as a plain dict, as `icelab run` and sweeps hand it to simulate()."""
    return compose.to_plain(compose.compose_config(experiment, list(overrides)))


def sim1_config(controller: str, engine: str = "fast", duration_s: float = 50.0, seed: int = 0) -> dict:
    """Simulation 1 of the paper (section 5.1): cubic plant, linear-table controller, no disturbance."""
    return user_config(
        "sim1", [f"controller={controller}", f"sim.engine={engine}", f"sim.duration_s={duration_s}", f"seed={seed}"]
    )


def with_seed(cfg: dict, seed: int) -> dict:
    out = copy.deepcopy(cfg)
    out["sim"]["seed"] = seed
    return out


def median_time(fn, repeats: int) -> tuple[float, list[float]]:
    times = []
    for i in range(repeats):
        t0 = time.perf_counter()
        fn(i)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


class JSBSimF16:
    """JSBSim's F-16 trimmed at 10000 ft and 400 kt, flown JSBSIM_STEPS steps of JSBSIM_DT_S per call."""

    def __init__(self):
        import jsbsim

        self.version = jsbsim.__version__
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.load_model("f16")
        fdm.set_dt(JSBSIM_DT_S)
        fdm["ic/h-sl-ft"], fdm["ic/vc-kts"], fdm["ic/gamma-deg"] = 10000.0, 400.0, 0.0
        fdm.run_ic()
        fdm["propulsion/engine/set-running"] = 1
        fdm["simulation/do_simple_trim"] = 1
        self.fdm = fdm

    def fly(self) -> float:
        t0 = time.perf_counter()
        for _ in range(JSBSIM_STEPS):
            self.fdm.run()
        return time.perf_counter() - t0


def make_jsbsim():
    try:
        return JSBSimF16()
    except ImportError:
        return None


def bench_rtf(repeats: dict[str, int], duration_s: float, jsb) -> tuple[dict, dict]:
    """simulate() wall per controller and engine on the user's path (a plain dict, a new seed each repeat); each
    fast repeat is followed by one JSBSim flight (interleaved: both see the same machine load). For the fast
    engine also the kernel alone and the setup. -> (rtf, jsbsim)."""
    from icelab.fast.loop_nb import fast_loop
    from icelab.sim.loop import setup_run

    out: dict = {}
    jsb_times: list[float] = []
    paired: dict[str, list[float]] = {}  # per fast repeat: its RTF over the RTF of the JSBSim flight right after
    seed = 1000
    for name in CONTROLLERS:
        out[name] = {}
        for engine in ENGINES:
            cfg = sim1_config(name, engine, duration_s)
            r = simulate(cfg)  # warm: JIT cache, trim and aero caches
            walls = []
            for _ in range(repeats[engine]):
                seed += 1
                c = with_seed(cfg, seed)
                t0 = time.perf_counter()
                simulate(c)
                walls.append(time.perf_counter() - t0)
                if jsb is not None and engine == "fast":
                    jsb_times.append(jsb.fly())
                    paired.setdefault(name, []).append(jsb_times[-1] / walls[-1])  # x sim_s / JSBSim's, below
            med = statistics.median(walls)
            sim_s = float(len(r.t) * cfg["sim"]["dt_s"])
            row = {
                "status": r.status,
                "sim_s": sim_s,
                "steps": len(r.t),
                "dt_s": float(cfg["sim"]["dt_s"]),
                "median_wall_s": med,
                "repeats": len(walls),
                "rtf": sim_s / med,
                "ctrl_time_us_mean": float(np.nanmean(r["ctrl_time_us"])),
            }
            if engine == "fast":
                s = setup_run(cfg)
                k_med, _ = median_time(lambda _i, s=s: fast_loop(s), repeats[engine])
                setup_med, _ = median_time(lambda i, cfg=cfg: setup_run(with_seed(cfg, 5000 + i)), repeats[engine])
                row.update(
                    kernel_median_s=k_med,
                    kernel_rtf=sim_s / k_med,
                    kernel_us_per_step=k_med / len(r.t) * 1e6,
                    setup_median_s=setup_med,
                )
            out[name][engine] = row
    if jsb is None:
        return out, {"installed": False, "note": 'pip install -e ".[bench]" (make bench does)'}
    med = statistics.median(jsb_times)
    js = {
        "installed": True,
        "version": jsb.version,
        "model": "f16",
        "steps": JSBSIM_STEPS,
        "dt_s": JSBSIM_DT_S,
        "repeats": len(jsb_times),
        "median_wall_s": med,
        "us_per_step": med / JSBSIM_STEPS * 1e6,
        "rtf": JSBSIM_STEPS * JSBSIM_DT_S / med,
        "interleaved": "one JSBSim flight after every fast simulate() repeat",
    }
    jsb_sim_s = JSBSIM_STEPS * JSBSIM_DT_S
    for name in CONTROLLERS:
        js[f"icelab_{name}_over_jsbsim"] = out[name]["fast"]["rtf"] / js["rtf"]
        ratios = [q * out[name]["fast"]["sim_s"] / jsb_sim_s for q in paired.get(name, [])]
        js[f"icelab_{name}_over_jsbsim_paired"] = statistics.median(ratios) if ratios else None
        js[f"icelab_{name}_kernel_over_jsbsim"] = out[name]["fast"]["kernel_rtf"] / js["rtf"]
    return out, js


def bench_step_split() -> dict:
    """The fast ADP kernel's per-step split (us), from scripts/bench_kernels.py's kernel_split when it has one."""
    try:
        from bench_kernels import kernel_split
    except ImportError as exc:
        return {"measured": False, "note": f"not measured (scripts/bench_kernels.py has no kernel_split: {exc})"}
    res = kernel_split()
    return {"measured": True, **res} if isinstance(res, dict) else {"measured": False, "note": "not measured"}


def bench_sweep(quick: bool) -> dict:
    """Sweep costs from scripts/bench_scale.py (per-run overhead, 1 vs 2 workers, dask roles and projection), in a
    fresh process as a user's sweep runs: in this one, after the JSBSim flights, the serial sweep measured slower."""
    script = ROOT / "scripts" / "bench_scale.py"
    if not script.is_file():
        return {"measured": False, "note": "not measured (no scripts/bench_scale.py)"}
    with tempfile.TemporaryDirectory(prefix="icelab-bench-") as tmp:
        out = Path(tmp) / "scale.json"
        cmd = [sys.executable, str(script), "--out", str(out), *(["--quick"] if quick else [])]
        res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if res.returncode != 0 or not out.is_file():
            tail = (res.stderr or res.stdout).strip().splitlines()[-1:] or ["no output"]
            return {"measured": False, "note": f"not measured (bench_scale.py failed: {tail[0]})"}
        return {"measured": True, **json.loads(out.read_text())}


def user_env() -> dict:
    """This environment as a user's shell has it: Python writes bytecode. A session that sets
    PYTHONDONTWRITEBYTECODE compiles every icelab module from source again in each timed process (about 0.1 s
    of `icelab run`); an installed package, or a checkout after its first run, reads them from __pycache__."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _wall(cmd: list[str], env: dict | None = None, cwd: Path | None = None) -> tuple[float, str]:
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd)
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {res.returncode}: {res.stderr.strip().splitlines()[-1:]}")
    return wall, res.stderr


FLOOR_CODE = "from icelab.aircraft.atmosphere import density_slugft3; density_slugft3(0.0)"
FLOOR_NOTE = "a fresh Python that imports numba and calls one cached icelab kernel (numba's target initialisation)"


CLI_ABOVE_FLOOR_TARGET_S = 0.3  # issue 26: what `icelab run sim1` adds above the numba floor


def bench_cli(repeats: int) -> dict:
    """Whole-process `icelab run sim1 --force` (fresh process each repeat: imports, compose, setup, cache loads,
    the flight, storing) against simulate() of the same config in this warm process; `icelab --help` too. Each
    repeat runs the command and the numba floor (a fresh Python that calls one cached kernel) back to back, so
    `above_floor_s`, the median of the repeats' differences, compares the two at the same moment's load."""
    cfg = user_config("sim1")
    simulate(cfg)
    in_proc, _ = median_time(lambda _i: simulate(cfg), repeats)
    walls, floors, env = [], [], user_env()
    with tempfile.TemporaryDirectory(prefix="icelab-bench-") as root:
        cmd = [ICELAB, "run", "sim1", "--force", "-o", str(Path(root) / "runs")]
        _wall(cmd, env)  # fills the compose and aero caches and __pycache__, like any earlier run on this install
        for _ in range(repeats):
            walls.append(_wall(cmd, env)[0])
            floors.append(_wall([sys.executable, "-c", FLOOR_CODE], env)[0])
        helps = [_wall([ICELAB, "--help"], env)[0] for _ in range(repeats)]
    whole = statistics.median(walls)
    return {
        "numba_floor_s": statistics.median(floors),  # any process that runs one cached kernel
        "numba_floor_walls_s": floors,
        "numba_floor_note": FLOOR_NOTE,
        "command": "icelab run sim1 --force",
        "repeats": repeats,
        "whole_process_s": whole,
        "whole_process_walls_s": walls,
        "above_floor_s": statistics.median(w - f for w, f in zip(walls, floors)),
        "target_above_floor_s": CLI_ABOVE_FLOOR_TARGET_S,
        "simulate_in_process_s": in_proc,
        "ratio_whole_over_simulate": whole / in_proc,
        "target_ratio": 5.0,
        "help_s": statistics.median(helps),
    }


def bench_first_run() -> dict:
    """A fresh install's first use: `icelab warmup` (what make install runs) into an empty numba cache, then the
    first `icelab run sim1` on it; and a first run on an empty cache without the warm-up (what it would cost)."""
    out: dict = {}
    with tempfile.TemporaryDirectory(prefix="icelab-bench-") as root:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(root) / "numba")}
        out["warmup_s"], _ = _wall([ICELAB, "warmup"], env=env)
        cmd = [ICELAB, "run", "sim1", "--force", "-o", str(Path(root) / "runs")]
        out["first_run_after_warmup_s"], err = _wall(cmd, env=env)
        out["first_run_notice"] = "compiling" in err
    out["note"] = "numba's cache in an empty NUMBA_CACHE_DIR stands for a fresh install"
    return out


def bench_demo() -> dict:
    """`make demo` warm: `icelab paper --study` on this checkout's runs/ once everything is stored (load,
    evaluate, render). Not measured when runs/ does not hold a finished study (a cold demo flies every run)."""
    runs, reports = ROOT / "runs", ROOT / "reports"
    if not (reports / "study" / "study.json").is_file() or not runs.is_dir():
        return {"measured": False, "note": "not measured: runs/ holds no study yet (run make demo once)"}
    from icelab.store.provenance import code_fingerprint

    metas = sorted(runs.glob("*/meta.json"), key=lambda p: p.stat().st_mtime)
    key = json.loads(metas[-1].read_text()).get("reuse_key", "") if metas else ""
    if not key.startswith(code_fingerprint()):  # stored by other code: the demo would fly every run again
        return {"measured": False, "note": "not measured: runs/ was stored by other code (run make demo once)"}
    before = {p.name for p in runs.iterdir()}
    wall, _ = _wall([ICELAB, "paper", "--study", "--out", str(runs), "--reports", str(reports)], cwd=ROOT)
    flown = len({p.name for p in runs.iterdir()} - before)
    return {"measured": flown == 0, "wall_s": wall, "runs_flown": flown, "target_s": 8.0}


def _store_one(root: Path):
    """Store one 50 s sim1 ADP run with the run store; -> its run directory."""
    from icelab.batch.runner import make_spec, store_outcome
    from icelab.batch.worker import execute

    cfg = sim1_config("adp")
    out = store_outcome(root, make_spec("sim1", [], cfg), execute(simulate, cfg))
    return out[0] if isinstance(out, tuple) else out


def bench_bytes() -> dict:
    """Bytes of one stored 50 s ADP run in the run store (timeseries.parquet and the whole directory)."""
    with tempfile.TemporaryDirectory(prefix="icelab-bench-") as root:
        run_dir = _store_one(Path(root))
        files = {p.name: p.stat().st_size for p in run_dir.iterdir()}
    return {
        "method": "icelab.store run directory (lz4 Parquet time series)",
        "files": files,
        "bytes": sum(files.values()),
        "timeseries_bytes": files.get("timeseries.parquet"),
        "target_bytes": 2_000_000,
    }


def bench_report(repeats: int) -> dict:
    """Seconds to render the HTML page of one stored 50 s run (icelab.report.api.report_runs)."""
    try:
        from icelab.report.api import report_runs
    except ImportError as exc:
        return {"seconds": None, "reason": f"icelab.report is not available: {exc}"}
    with tempfile.TemporaryDirectory(prefix="icelab-bench-") as root:
        run_dir = _store_one(Path(root) / "runs")
        report_runs([run_dir], Path(root) / "reports")  # warm: matplotlib, templates
        med, _ = median_time(lambda _i: report_runs([run_dir], Path(root) / "reports"), repeats)
    return {"seconds": med, "what": "report_runs on one stored run (run page + index)", "repeats": repeats}


MEMORY_OVERRIDES = ("command.zero=true",)  # hold trim: ADP flies the whole 1000 s (the paper's commands diverge)


def bench_memory(duration_s: float) -> dict:
    """Memory of one long ADP run (sim1, holding trim) in a child process: tracemalloc's peak during simulate, and
    peak RSS. The run must complete: a diverged run would stop early and measure less."""
    code = (
        "import json, resource, sys, tracemalloc; sys.path.insert(0, {root!r}); sys.path.insert(0, {scripts!r}); "
        "from bench import user_config; "
        "from icelab.sim.loop import simulate; "
        "ov = {ov!r}; simulate(user_config('sim1', [*ov, 'sim.duration_s=1'])); "
        "cfg = user_config('sim1', [*ov, 'sim.duration_s={d}']); "
        "tracemalloc.start(); r = simulate(cfg); "
        "print(json.dumps([tracemalloc.get_traced_memory()[1], "
        "resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, r.status, len(r.t)]))"
    )
    src = code.format(root=str(ROOT), scripts=str(ROOT / "scripts"), d=duration_s, ov=list(MEMORY_OVERRIDES))
    res = subprocess.run([sys.executable, "-c", src], capture_output=True, text=True, check=True, cwd=ROOT)
    peak, rss_kb, status, n = json.loads(res.stdout.strip().splitlines()[-1])
    expected = int(round(duration_s / 0.01))
    assert status == "completed" and n == expected, f"the {duration_s:.0f} s memory run {status} after {n} steps"
    return {
        "duration_s": duration_s,
        "overrides": ["sim1", *MEMORY_OVERRIDES],
        "status": status,
        "steps": n,
        "traced_peak_bytes": peak,
        "peak_rss_bytes": rss_kb * 1024,
        "time_series_bytes": n * len(schema.TIMESERIES_COLUMNS) * 8,
        "note": "traced peak: Python/numpy allocations during simulate (rows, the data dict, metrics)",
    }


def machine() -> dict:
    import numba

    return {
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": np.__version__,
        "cpu": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "load_avg_1min": os.getloadavg()[0],
    }


def _fmt(v, spec=".2f") -> str:
    return format(v, spec) if isinstance(v, int | float) else "-"


def print_table(res: dict) -> None:
    print(f"\n{'controller':14s}{'engine':11s}{'status':11s}{'RTF':>8s}{'kernel RTF':>12s}{'us/step':>9s}")
    for name, by_engine in res["rtf"].items():
        for engine, r in by_engine.items():
            k = r.get("kernel_rtf")
            us = r.get("kernel_us_per_step", r["median_wall_s"] / r["sim_s"] * 1e4)
            print(f"{name:14s}{engine:11s}{r['status']:11s}{r['rtf']:8.0f}{(f'{k:.0f}' if k else '-'):>12s}{us:9.1f}")
    js = res["jsbsim"]
    if js.get("installed"):
        print(
            f"JSBSim f16: {js['us_per_step']:.1f} us/step, RTF {js['rtf']:.0f}x; icelab ADP / JSBSim: "
            f"{js['icelab_adp_over_jsbsim']:.2f} (simulate), {js['icelab_adp_kernel_over_jsbsim']:.2f} (kernel)"
        )
    split = res["step_split_us"]
    shown = ", ".join(f"{k} {v}" for k, v in split.items()) if split["measured"] else split["note"]
    print(f"per step (fast ADP): {shown}")
    sw = res["sweep"]
    print("sweep: " + ("see sweep in the JSON" if sw["measured"] else sw["note"]))
    cli = res["cli"]
    print(
        f"icelab run sim1 --force: {cli['whole_process_s']:.2f} s whole process, simulate() "
        f"{cli['simulate_in_process_s']:.3f} s: ratio {cli['ratio_whole_over_simulate']:.1f} "
        f"(target {cli['target_ratio']:g}); --help {cli['help_s']:.2f} s"
    )
    fr = res["first_run"]
    warm, first = _fmt(fr.get("warmup_s"), ".1f"), _fmt(fr.get("first_run_after_warmup_s"))
    print(f"fresh install: warmup {warm} s, then first run {first} s")
    dm = res["demo"]
    why = "" if dm.get("measured") else f" ({dm.get('note', 'runs were flown')})"
    print(f"make demo warm: {_fmt(dm.get('wall_s'))} s{why}")
    print(f"bytes per stored 50 s run: {res['bytes_per_run']['bytes']:,}")
    m = res["memory"]
    print(
        f"memory: one {m['duration_s']:.0f} s run ({m['status']}): {m['traced_peak_bytes'] / 1e6:.0f} MB traced peak "
        f"({m['time_series_bytes'] / 1e6:.0f} MB of time series), {m['peak_rss_bytes'] / 1e6:.0f} MB RSS"
    )
    rr = res["report_render"]
    print(f"report render: {rr['seconds']:.2f} s" if rr["seconds"] is not None else f"report render: {rr}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="reports/bench.json")
    ap.add_argument("--quick", action="store_true", help="fewer repeats, shorter runs (smoke test)")
    ap.add_argument("--no-first-run", action="store_true", help="skip the fresh-install compile (about 30 s of CPU)")
    ap.add_argument("--cli-only", type=int, metavar="REPEATS", help="only the CLI rows (bench_cli), as JSON on stdout")
    a = ap.parse_args(argv)
    if a.cli_only:
        print(json.dumps({"machine": machine(), "cli": bench_cli(a.cli_only), "load_avg_1min_end": os.getloadavg()[0]}))
        return 0
    reps = {"fast": 3, "reference": 1} if a.quick else {"fast": 15, "reference": 3}  # the VM is noisy: 15 samples
    jsb = make_jsbsim()
    res: dict = {"machine": machine()}
    res["rtf"], res["jsbsim"] = bench_rtf(reps, 50.0, jsb)
    res["step_split_us"] = bench_step_split()
    res["sweep"] = bench_sweep(a.quick)
    res["cli"] = bench_cli(3 if a.quick else 5)
    res["first_run"] = {"measured": False, "note": "skipped (--no-first-run)"} if a.no_first_run else bench_first_run()
    res["demo"] = bench_demo()
    res["bytes_per_run"] = bench_bytes()
    res["report_render"] = bench_report(1 if a.quick else 3)
    res["memory"] = bench_memory(200.0 if a.quick else 1000.0)
    res["max_rss_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    res["machine"]["load_avg_1min_end"] = os.getloadavg()[0]
    print_table(res)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
