"""Benchmarks of issue 6: real-time factor per controller and engine, per-step cost split, sweep throughput,
bytes per stored run, report render time, memory of a long run, and JSBSim's F-16 for comparison.

    python scripts/bench.py --out reports/bench.json [--quick]

The machine is shared: every timing is the median of several repeats, with the JIT warm (numba's cache,
plus one untimed run). Real-time factor = simulated seconds / wall seconds of `simulate(cfg)` (setup,
commands, metrics included); `kernel_rtf` times the compiled loop alone (the fast engine's inner loop).
"""

from __future__ import annotations

import argparse
import dataclasses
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

from icelab import schema  # noqa: E402
from icelab.config import Config  # noqa: E402
from icelab.sim.loop import setup_run, simulate  # noqa: E402

CONTROLLERS = ("adp", "indipi", "proportional")
ENGINES = ("fast", "reference")


def sim1_config(controller: str, engine: str = "fast", duration_s: float = 50.0, seed: int = 0) -> Config:
    """Simulation 1 of the paper (section 5.1): cubic plant, linear-table controller, no disturbance."""
    cfg = Config()
    cfg.experiment = "sim1"
    cfg.controller.name = controller
    cfg.sim.engine = engine
    cfg.sim.duration_s = duration_s
    cfg.sim.seed = seed
    return cfg


def median_time(fn, repeats: int) -> tuple[float, list[float]]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def bench_rtf(repeats: dict[str, int], duration_s: float) -> dict:
    """simulate() wall time per controller and engine; for the fast engine also the kernel alone."""
    from icelab.fast.loop_nb import fast_loop

    out: dict = {}
    for name in CONTROLLERS:
        out[name] = {}
        for engine in ENGINES:
            cfg = sim1_config(name, engine, duration_s)
            r = simulate(cfg)  # warm: JIT cache, trim and aero caches
            med, times = median_time(lambda cfg=cfg: simulate(cfg), repeats[engine])
            row = {
                "status": r.status,
                "sim_s": float(len(r.t) * cfg.sim.dt_s),
                "median_wall_s": med,
                "repeats": len(times),
                "rtf": len(r.t) * cfg.sim.dt_s / med,
                "ctrl_time_us_mean": float(np.mean(r["ctrl_time_us"])),
            }
            if engine == "fast":
                s = setup_run(cfg)
                k_med, _ = median_time(lambda s=s: fast_loop(s), repeats[engine])
                setup_med, _ = median_time(lambda cfg=cfg: setup_run(cfg), repeats[engine])
                row.update(
                    kernel_median_s=k_med,
                    kernel_rtf=row["sim_s"] / k_med,
                    kernel_us_per_step=k_med / len(r.t) * 1e6,
                    setup_median_s=setup_med,
                )
            out[name][engine] = row
    return out


def bench_step_split() -> dict:
    """Per-step cost split (us): plant derivative, aero lookup, controller, for both engines."""
    from bench_kernels import fast_split, reference_split

    return {"fast": fast_split(sim1_config("adp")), "reference": reference_split(sim1_config("adp"))}


def bench_sweep(n_runs: int) -> dict:
    """Runs per minute of n_runs sim1 ADP runs (different seeds) through the batch runner, 1 and 2 workers.

    icelab.batch.runner.run_batch on its default spawned process pool, storing every run (each worker
    writes its own run directories); worker start-up (imports, numba cache load) is included, as in a real
    sweep, and the steady_* figures leave it out.
    """
    from icelab.batch.runner import make_spec, run_batch

    out: dict = {"n_runs": n_runs, "runner": "icelab.batch.runner.run_batch (process pool, runs stored)"}
    for workers in (1, 2):
        specs = [
            make_spec("sim1", [f"sim.seed={i}"], dataclasses.asdict(sim1_config("adp", seed=i))) for i in range(n_runs)
        ]
        done: list[float] = []
        with tempfile.TemporaryDirectory(prefix="icelab-bench-") as root:
            t0 = time.perf_counter()
            rep = run_batch(
                specs,
                Path(root),
                jobs=workers,
                force=True,
                on_record=lambda _r, done=done: done.append(time.perf_counter()),
            )
            wall = time.perf_counter() - t0
        steady = (n_runs - workers) / (done[-1] - done[workers - 1]) if n_runs > workers else float("nan")
        out[f"workers_{workers}"] = {
            "wall_s": wall,
            "runs_per_min": 60.0 * n_runs / wall,
            "steady_runs_per_min": 60.0 * steady,
            "statuses": sorted({r.status for r in rep.records}),
        }
    w1, w2 = out["workers_1"], out["workers_2"]
    out["ratio_2_over_1"] = w2["runs_per_min"] / w1["runs_per_min"]
    out["steady_ratio_2_over_1"] = w2["steady_runs_per_min"] / w1["steady_runs_per_min"]
    out["note"] = (
        "runs_per_min includes spawning the workers (~1.5 s each: imports, numba cache); steady_* "
        "counts completions after each worker's first. The 2 cores are shared with other work."
    )
    return out


def _store_one(root: Path):
    """Store one 50 s sim1 ADP run with the run store; -> its run directory."""
    from icelab.batch.runner import make_spec, store_outcome
    from icelab.batch.worker import execute

    cfg = dataclasses.asdict(sim1_config("adp"))
    spec = make_spec("sim1", [], cfg)
    return store_outcome(root, spec, execute(simulate, cfg))


def bench_bytes() -> dict:
    """Bytes of one stored 50 s ADP run in the run store (timeseries.parquet and the whole directory)."""
    with tempfile.TemporaryDirectory(prefix="icelab-bench-") as root:
        run_dir = _store_one(Path(root))
        files = {p.name: p.stat().st_size for p in run_dir.iterdir()}
    return {
        "method": "icelab.store run directory (zstd Parquet time series)",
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
        med, _ = median_time(lambda: report_runs([run_dir], Path(root) / "reports"), repeats)
    return {"seconds": med, "what": "report_runs on one stored run (run page + index)", "repeats": repeats}


def bench_memory(duration_s: float) -> dict:
    """Memory of one long ADP run in a child process: tracemalloc's peak during simulate, and peak RSS."""
    code = (
        "import resource, sys, tracemalloc; sys.path.insert(0, {root!r}); "
        "from scripts.bench import sim1_config; "
        "from icelab.sim.loop import simulate; simulate(sim1_config('adp', duration_s=1.0)); "
        "tracemalloc.start(); simulate(sim1_config('adp', duration_s={d})); "
        "print(tracemalloc.get_traced_memory()[1], resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    )
    res = subprocess.run(
        [sys.executable, "-c", code.format(root=str(ROOT), d=duration_s)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    peak, rss_kb = (int(v) for v in res.stdout.strip().splitlines()[-1].split())
    n = int(round(duration_s / 0.01))
    return {
        "duration_s": duration_s,
        "steps": n,
        "traced_peak_bytes": peak,
        "peak_rss_bytes": rss_kb * 1024,
        "time_series_bytes": n * len(schema.TIMESERIES_COLUMNS) * 8,
        "note": "traced peak: Python/numpy allocations during simulate (rows, the data dict, metrics)",
    }


def bench_jsbsim(steps: int, repeats: int) -> dict:
    """JSBSim's F-16, trimmed at 10000 ft and 400 kt, for `steps` steps of its default dt."""
    try:
        import jsbsim
    except ImportError:
        return {"installed": False}
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.load_model("f16")
    fdm["ic/h-sl-ft"], fdm["ic/vc-kts"], fdm["ic/gamma-deg"] = 10000.0, 400.0, 0.0
    fdm.run_ic()
    fdm["propulsion/engine/set-running"] = 1
    fdm["simulation/do_simple_trim"] = 1

    def fly():
        for _ in range(steps):
            fdm.run()

    med, _ = median_time(fly, repeats)
    dt = fdm.get_delta_t()
    return {
        "installed": True,
        "version": jsbsim.__version__,
        "model": "f16",
        "steps": steps,
        "dt_s": dt,
        "median_wall_s": med,
        "us_per_step": med / steps * 1e6,
        "rtf": steps * dt / med,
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


def print_table(res: dict) -> None:
    print(f"\n{'controller':14s}{'engine':11s}{'status':11s}{'RTF':>8s}{'kernel RTF':>12s}{'us/step':>9s}")
    for name, by_engine in res["rtf"].items():
        for engine, r in by_engine.items():
            k = r.get("kernel_rtf")
            us = r.get("kernel_us_per_step", r["median_wall_s"] / r["sim_s"] * 1e4)
            print(f"{name:14s}{engine:11s}{r['status']:11s}{r['rtf']:8.0f}{(f'{k:.0f}' if k else '-'):>12s}{us:9.1f}")
    for engine, split in res["step_split_us"].items():
        print(f"per step ({engine}): " + ", ".join(f"{k} {v:.1f}" for k, v in split.items() if k != "note"))
    sw = res["sweep"]
    print(
        f"sweep ({sw['n_runs']} runs): {sw['workers_1']['runs_per_min']:.0f} runs/min (1 worker), "
        f"{sw['workers_2']['runs_per_min']:.0f} (2), ratio {sw['ratio_2_over_1']:.2f}; steady state "
        f"{sw['workers_1']['steady_runs_per_min']:.0f} vs {sw['workers_2']['steady_runs_per_min']:.0f}, "
        f"ratio {sw['steady_ratio_2_over_1']:.2f}"
    )
    print(f"bytes per stored 50 s run: {res['bytes_per_run']['bytes']:,}")
    m = res["memory"]
    print(
        f"memory: one {m['duration_s']:.0f} s run: {m['traced_peak_bytes'] / 1e6:.0f} MB traced peak "
        f"({m['time_series_bytes'] / 1e6:.0f} MB of time series), {m['peak_rss_bytes'] / 1e6:.0f} MB RSS"
    )
    js = res["jsbsim"]
    if js.get("installed"):
        ours = res["rtf"]["adp"]["fast"]
        print(
            f"JSBSim f16: {js['us_per_step']:.1f} us/step, RTF {js['rtf']:.0f}x; icelab ADP fast / JSBSim: "
            f"{ours['rtf'] / js['rtf']:.2f} (simulate), {ours['kernel_rtf'] / js['rtf']:.2f} (kernel)"
        )
    rr = res["report_render"]
    print(f"report render: {rr['seconds']:.2f} s" if rr["seconds"] is not None else f"report render: {rr}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="reports/bench.json")
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a shorter sweep (smoke test)")
    a = ap.parse_args(argv)
    reps = {"fast": 3, "reference": 1} if a.quick else {"fast": 7, "reference": 3}
    res = {
        "machine": machine(),
        "rtf": bench_rtf(reps, 50.0),
        "step_split_us": bench_step_split(),
        "sweep": bench_sweep(4 if a.quick else 40),
        "bytes_per_run": bench_bytes(),
        "report_render": bench_report(1 if a.quick else 3),
        "memory": bench_memory(200.0 if a.quick else 1000.0),
        "jsbsim": bench_jsbsim(5000, 3 if a.quick else 7),
    }
    if res["jsbsim"].get("installed"):
        res["jsbsim"]["icelab_adp_fast_rtf_over_jsbsim"] = res["rtf"]["adp"]["fast"]["rtf"] / res["jsbsim"]["rtf"]
    res["max_rss_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print_table(res)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=2))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
