"""What `icelab run` calls: one run in process, or a sweep on an executor, with progress and a summary."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from icelab.batch.executors import Prestarted, prestarted, process_pool
from icelab.batch.runner import BatchReport, RunRecord, RunSpec, Task, make_spec, run_batch, run_one, stored_ids
from icelab.store import SweepDir
from icelab.store.runs import StoreWriteError

HEADLINE = ("rms_alpha_err_deg", "rms_mu_err_deg", "rms_beta_err_deg", "effector_cost_integral")


def headline(metrics: dict[str, Any], n: int = 3) -> str:
    """The first few headline metrics, 'name=value' (fall back to the first numeric ones)."""
    keys = [k for k in HEADLINE if isinstance(metrics.get(k), int | float)]
    if not keys:
        keys = [k for k, v in metrics.items() if isinstance(v, int | float) and not isinstance(v, bool)]
    return " ".join(f"{k}={metrics[k]:.4g}" for k in keys[:n])


COMPILE_NOTICE = (
    "compiling the fast engine (numba, about a minute of CPU): this happens once, later runs load it from the cache"
)


def run_keyed(
    specs: dict[Any, RunSpec], runs_dir: Path, say: Callable[[str], None], what: str = "runs", **batch: Any
) -> dict[Any, RunRecord]:
    """Run (or reuse) keyed specs through run_batch with one progress line each; key -> its record.
    ``batch``: run_batch's jobs, force, executor. Raises KeyboardInterrupt when the batch was interrupted."""
    todo = list({s.run_id: s for s in specs.values()}.values())
    say(f"{len(todo)} {what} (stored ones are reused) into {runs_dir}/")
    stored = set() if batch.get("force") else stored_ids(Path(runs_dir), todo)
    to_fly = [s for s in todo if s.run_id not in stored]
    notice = compile_notice([s.config for s in to_fly])  # none when every run is stored: numba not imported
    if notice:
        say(notice)
    done: list[RunRecord] = []

    def on_record(rec: RunRecord) -> None:
        done.append(rec)
        how = "reused" if rec.reused else f"{rec.wall_s:.1f} s"
        say(f"  [{len(done)}/{len(todo)}] {rec.spec.run_id}: {rec.status} ({how})")

    report = run_batch(todo, Path(runs_dir), on_record=on_record, **batch)
    if report.interrupted:
        raise KeyboardInterrupt
    by_id = {r.spec.run_id: r for r in report.records}
    return {key: by_id[spec.run_id] for key, spec in specs.items()}


def compile_notice(configs: list[dict[str, Any]]) -> str:
    """COMPILE_NOTICE when a run of these configs will compile the fast engine first, else ''."""
    if not any((c.get("sim") or {}).get("engine") == "fast" and not _refused(c) for c in configs):
        return ""
    from icelab.kernel_cache import loop_kernel_cached

    if loop_kernel_cached():  # a file check: a sweep client does not import numba to ask
        return ""
    from icelab.fast.loop_nb import compile_pending

    return COMPILE_NOTICE if compile_pending() else ""


def _refused(config: dict[str, Any]) -> str:
    """The fast engine's declared refusal of a config (icelab.fast.options), '' when it flies it: read from the
    plain dict (OmegaConf is not imported on a run's path)."""
    from icelab.fast.options import refusal

    try:
        return refusal(config)
    except AttributeError:  # a partial config (a test's): no refusal is declared on what it does not set
        return ""


def _step_bar(label: str) -> Callable[[int, int], None]:
    """A tqdm bar for a long single run; it only appears after 1 s. A run whose first call is its last (the fast
    engine calls once, at the end) makes no bar: one made then would close before it showed (nor import tqdm)."""
    state: dict[str, Any] = {}

    def progress(k: int, n: int) -> None:
        if "bar" not in state:
            if k >= n - 500:
                return
            from tqdm import tqdm

            state["bar"] = tqdm(total=n, desc=label, unit="step", delay=1.0, leave=False, file=sys.stderr)
        bar = state["bar"]
        bar.update(k - bar.n)
        if k >= n - 500:
            bar.close()

    return progress


def run_single(
    experiment: str | None,
    overrides: list[str],
    config: dict[str, Any],
    out: Path,
    *,
    force: bool = False,
    task: Task | None = None,
) -> RunRecord:
    spec = make_spec(experiment, overrides, config)
    return run_one(spec, out, task=task, force=force, progress=_step_bar(spec.run_id))


def single_summary(rec: RunRecord) -> str:
    t_fail = rec.metrics.get("t_fail_s")
    at = f" at {t_fail:.2f} s" if rec.status == "diverged" and isinstance(t_fail, int | float) else ""
    why = f" ({rec.reason})" if rec.reason else ""
    head = headline(rec.metrics)
    reused = " [reused: identical config already stored; --force reruns]" if rec.reused else ""
    handover = rec.metrics.get("engine_handover")  # the fast engine's refusal: the reference engine flew it
    note = f"\n  note: {handover}" if handover else ""
    return f"{rec.status}{at}{why}{': ' + head if head else ''}{note}\n  -> {rec.path}{reused}"


def run_sweep(
    experiment: str | None,
    overrides: list[str],
    composed: list[tuple[list[str], dict[str, Any]]],
    out: Path,
    *,
    jobs: int = 2,
    executor: Any = None,
    resume: bool = False,
    force: bool = False,
    task: Task | None = None,
) -> tuple[BatchReport, SweepDir]:
    """Run a sweep into out/sweeps/<id>/ (a new one, or with resume the newest with this definition)."""
    from tqdm import tqdm

    if executor is None:
        executor = process_pool(jobs)
    if _real_task(task) and not resume and composed and getattr(executor, "warmable", False):
        executor = prestarted(executor, jobs, composed[0][1])  # workers start while the specs are made
    try:
        return _run_sweep(experiment, overrides, composed, out, jobs, executor, resume, force, task, tqdm)
    finally:
        if isinstance(executor, Prestarted):
            executor.discard()


def _real_task(task: Task | None) -> bool:
    """The simulation itself (not a test's stand-in): worth warming workers up for."""
    from icelab.batch import runner

    return task is None and getattr(runner.default_task, "__module__", "") == runner.__name__


def _run_sweep(experiment, overrides, composed, out, jobs, executor, resume, force, task, tqdm):
    specs: list[RunSpec] = [make_spec(experiment, job, cfg) for job, cfg in composed]
    job_list = [{"overrides": list(s.overrides), "run_id": s.run_id} for s in specs]
    sweep = SweepDir.find_latest(out, experiment, overrides) if resume else None
    if sweep is None:
        sweep = SweepDir.create(out, experiment, overrides, job_list)
    n_unique = len({s.run_id for s in specs})
    bar = tqdm(total=n_unique, desc=f"sweep {sweep.path.name}", unit="run", file=sys.stderr, dynamic_ncols=True)
    counts = {"failed": 0, "diverged": 0}

    def on_record(rec: RunRecord) -> None:
        if rec.status in counts:
            counts[rec.status] += 1
        bar.set_postfix(counts, refresh=False)
        bar.update(1)

    try:
        report = run_batch(
            specs, out, task=task, executor=executor, jobs=jobs, force=force, sweep=sweep, on_record=on_record
        )
    finally:
        bar.close()
    for spec in specs:  # jobs that did not run (interrupted) still get a row
        if spec.run_id not in sweep.rows:
            sweep.record(spec.run_id, list(spec.overrides), None, "not run")
    try:
        sweep.write_summary()
    except StoreWriteError as exc:
        sweep.summary_error = str(exc)
    return report, sweep


def sweep_summary(report: BatchReport, sweep: SweepDir) -> str:
    done = sum(r.status == "completed" for r in report.records)
    reused = sum(r.reused for r in report.records)
    lines = [
        f"{len(report.records)}/{report.total} runs: {done} completed, "
        f"{sum(r.status == 'diverged' for r in report.records)} diverged, "
        f"{sum(r.status == 'failed' for r in report.records)} failed ({reused} reused)"
    ]
    for r in report.problems:
        lines.append(f"  {r.status:8s} {' '.join(r.spec.overrides) or '(no overrides)'}: {r.reason}  [{r.path}]")
    if report.interrupted:
        lines.append(f"interrupted: {report.n_missing} runs not run; continue with the same command and --resume")
    if sweep.summary_error:
        lines.append(f"error: {sweep.summary_error}")
    else:
        lines.append(f"sweep -> {sweep.path} (summary.csv, summary.parquet)")
    return "\n".join(lines)
