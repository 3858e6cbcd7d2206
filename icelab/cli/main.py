"""The icelab command line: each command parses, composes the config, and makes one library call.

Exit codes: 0 ok, 1 a run failed or diverged (or no trim was found), 2 bad input, 130 interrupted.
Heavy modules (numpy, the simulator) are imported inside the commands, so `--help` stays fast.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TypeVar

import typer

from icelab.batch.executors import EXECUTORS
from icelab.cli.single import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK, EXIT_RUNS_FAILED, RUNS_DIR, fly_one
from icelab.cli.usage import OneLineUsage

REPORTS_DIR = Path("reports")  # default report directory (icelab.report), relative to the current directory


def folder(text: str | Path) -> Path:
    """A directory option's value: an empty one is refused (Path('') is the current directory, so `--out ''` wrote
    the runs there)."""
    if not str(text).strip():
        raise typer.BadParameter("is empty: give a folder (. for the current one)")
    return Path(text)


def _examples(*lines: str) -> str:
    return "\b\nExamples:\n" + "\n".join(f"  {line}" for line in lines)


app = typer.Typer(
    cls=OneLineUsage,
    name="icelab",
    help="icelab: the ICE tailless aircraft, NDI + critic-only ADP (He et al., Drones 2023), sweeps, runs.",
    no_args_is_help=True,
    add_completion=True,  # --install-completion / --show-completion (bash, zsh, fish, PowerShell)
    context_settings={"help_option_names": ["-h", "--help"]},
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    epilog=_examples(
        "icelab run sim1",
        "icelab run sim2 -m delta_bar=5.6,17.8,56.4 seed=1,2,3",
        "icelab list",
        "icelab trim --json",
    ),
)


def _version(value: bool) -> None:
    if value:
        from icelab._version import __version__

        typer.echo(f"icelab {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def _main(
    version: bool = typer.Option(
        False, "--version", "-V", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """icelab: the ICE tailless aircraft, NDI + critic-only ADP (He et al., Drones 2023), sweeps, runs."""


def _need_experiment(experiment: str | None, command: str) -> str:
    """The experiment argument, or a one-line error that lists the experiments."""
    if experiment:
        return experiment
    from icelab.composition.compose import experiments

    names = experiments()
    _err(f"missing EXPERIMENT: one of {', '.join(names)} (e.g. icelab {command} {names[0] if names else 'sim1'})")
    raise typer.Exit(EXIT_BAD_INPUT)


OVERRIDES_HELP = (
    "Hydra overrides: key=value (controller.adp.K=200), group=option (controller=indipi), "
    "and the short names delta_bar=... and seed=..."
)


def _err(msg: str) -> None:
    typer.echo(f"error: {msg}", err=True)


def _say(msg: str) -> None:
    """Progress on stderr (stdout keeps the command's result)."""
    typer.echo(msg, err=True)


@contextmanager
def _bad_input() -> Iterator[None]:
    """Turn user errors into one line on stderr and exit code 2."""
    from icelab.composition.compose import ConfigError
    from icelab.store import StoreError

    try:
        yield
    except (ConfigError, StoreError) as exc:
        _err(str(exc))
        raise typer.Exit(EXIT_BAD_INPUT) from None


@app.command(
    epilog=_examples(
        "icelab run sim1                         # paper Simulation 1, ADP",
        "icelab run sim2 delta_bar=17.8          # Simulation 2; delta_bar = controller.adp.delta_bar",
        "icelab run sim1 controller=indipi sim.duration_s=10",
        "icelab run sim1 -m controller=adp,indipi,proportional   # the paper's comparison",
        "icelab run sim2 -m delta_bar=5.6,17.8,56.4 seed=1,2,3 --jobs 2",
        "icelab run sim2 -m 'seed=range(0,10)' --resume   # continue an interrupted sweep",
        "icelab run sim1 -m seed=0,1 --executor dask --address tcp://HOST:8786",
    )
)
def run(
    experiment: str | None = typer.Argument(
        None, metavar="EXPERIMENT", help="Experiment preset in conf/experiment/: sim1, sim2.", show_default=False
    ),
    overrides: list[str] | None = typer.Argument(None, metavar="OVERRIDES", help=OVERRIDES_HELP),
    multirun: bool = typer.Option(False, "--multirun", "-m", help="Sweep: comma lists, range(), choice(), glob()."),
    jobs: int = typer.Option(2, "--jobs", "-j", min=1, help="Runs in parallel (process pool workers)."),
    out: Path = typer.Option(RUNS_DIR, "--out", "-o", help="Run store directory.", parser=folder),
    resume: bool = typer.Option(False, "--resume", help="Continue the newest sweep with this definition."),
    force: bool = typer.Option(False, "--force", help="Rerun even if an identical run is stored."),
    executor: str = typer.Option("process", "--executor", help=" | ".join(EXECUTORS) + "."),
    address: str | None = typer.Option(None, "--address", help="Dask scheduler, tcp://HOST:PORT."),
    shared_store: str = typer.Option(
        "auto", "--shared-store", help="dask: auto | yes | no - workers write runs into --out (they must see it)."
    ),
    max_jobs: int = typer.Option(5000, "--max-jobs", min=1, help="Refuse sweeps with more jobs than this."),
) -> None:
    """Fly one run of an experiment, or a sweep of them with -m. Runs are stored under --out."""
    from icelab.composition import compose
    from icelab.store import ensure_writable

    experiment = _need_experiment(experiment, "run")
    overrides = list(overrides or [])
    if resume and not multirun:
        _err("--resume continues a sweep: add -m")
        raise typer.Exit(EXIT_BAD_INPUT)
    if (executor != "process" or address or shared_store != "auto") and not multirun:
        _err("--executor and --address apply to sweeps: add -m")
        raise typer.Exit(EXIT_BAD_INPUT)
    if not multirun:
        raise typer.Exit(fly_one(experiment, overrides, out, force, typer.echo))  # the quick path's too
    with _bad_input():
        from icelab.composition import sweep  # Hydra's override parser: a single run from the cache needs none

        sweep.check_sweep_size(overrides, max_jobs)
        composed = sweep.compose_sweep(experiment, overrides)
        for _, cfg in composed:
            compose.check_aero(cfg)
        plain = [(job, compose.to_plain(cfg)) for job, cfg in composed]
        for _, cfg in plain:
            compose.check_memory(cfg)
        ensure_writable(out)
    from icelab.composition.unread import unread_warning

    if warning := unread_warning([cfg for _, cfg in plain]):
        _say(warning)
    _notice_compile([cfg for _, cfg in plain])
    notice = compose.memory_notice([cfg for _, cfg in plain], jobs)
    if notice:
        _say(notice)
    raise typer.Exit(_sweep(experiment, overrides, plain, out, jobs, executor, (address, shared_store), resume, force))


def _notice_compile(configs: list[dict]) -> None:
    from icelab.batch.experiment import compile_notice

    notice = compile_notice(configs)
    if notice:
        _say(notice)


def _sweep(experiment, overrides, plain, out, jobs, executor, dask, resume, force) -> int:
    from icelab.batch.executors import make_executor
    from icelab.batch.experiment import run_sweep, sweep_summary

    address, shared_store = dask
    try:
        factory, close, window = make_executor(executor, jobs, address, out, shared_store)
    except ValueError as exc:
        _err(str(exc))
        return EXIT_BAD_INPUT
    from icelab.store import StoreWriteError

    typer.echo(f"sweep: {len(plain)} jobs", err=True)
    if getattr(factory, "mode_line", ""):
        typer.echo(factory.mode_line, err=True)

    try:
        report, sweep = run_sweep(
            experiment, overrides, plain, out, jobs=window, executor=factory, resume=resume, force=force
        )
    except StoreWriteError as exc:
        _err(str(exc))
        return EXIT_RUNS_FAILED
    finally:
        if close is not None:
            close()
    typer.echo(sweep_summary(report, sweep))
    if report.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_RUNS_FAILED if report.problems or sweep.summary_error else EXIT_OK


@app.command(
    "show-config",
    epilog=_examples(
        "icelab show-config sim2",
        "icelab show-config sim1 controller=indipi delta_bar=10",
        "icelab show-config sim1 --json",
    ),
)
def show_config(
    experiment: str | None = typer.Argument(
        None, metavar="EXPERIMENT", help="Experiment preset: sim1, sim2.", show_default=False
    ),
    overrides: list[str] | None = typer.Argument(None, metavar="OVERRIDES", help=OVERRIDES_HELP),
    as_json: bool = typer.Option(False, "--json", help="JSON instead of YAML."),
) -> None:
    """Print the resolved config of an experiment with overrides (YAML)."""
    from omegaconf import OmegaConf

    from icelab.composition import compose

    experiment = _need_experiment(experiment, "show-config")

    with _bad_input():
        cfg = compose.compose_config(experiment, list(overrides or []))
    if as_json:
        typer.echo(json.dumps(compose.to_plain(cfg), indent=2))
    else:
        typer.echo(OmegaConf.to_yaml(cfg, resolve=True), nl=False)


@app.command(
    "list",
    epilog=_examples(
        "icelab list",
        "icelab list --where controller.name=adp --status completed --sort rms_alpha_err_deg",
        "icelab list --where delta_bar=17.8 --sort -effector_cost_integral   # '-': largest first",
        "icelab list --where 'delta_bar>10' --where 'rms_alpha_err_deg<=0.5' --last 20 --sort date",
        "icelab list runs --csv > runs.csv",
    ),
)
def list_(
    directory: Path = typer.Argument(RUNS_DIR, metavar="DIR", help="Run store directory.", parser=folder),
    all_metrics: bool = typer.Option(False, "--all", help="Show all scalar metrics as extra columns."),
    where: list[str] | None = typer.Option(
        None, "--where", "-w", help="KEY=VALUE (or != < <= > >=) on a config key, metric or header; repeat."
    ),
    status: list[str] | None = typer.Option(
        None, "--status", "-s", help="completed | diverged | failed | damaged; repeat."
    ),
    sort: str | None = typer.Option(None, "--sort", help="Sort by a header, metric or config key; -KEY descending."),
    limit: int | None = typer.Option(None, "--limit", help="Show the first N runs (after --sort)."),
    last: int | None = typer.Option(None, "--last", help="Show the last N runs (the newest, unless --sort)."),
    as_json: bool = typer.Option(False, "--json", help="JSON records: config values that vary, all metrics."),
    as_csv: bool = typer.Option(False, "--csv", help="CSV: the same columns as --json."),
) -> None:
    """A table of the stored runs: id, experiment, overrides, status, headline metrics, date (oldest first).
    A number in --where matches as the table shows it; a shortened id (start…end) works in show and report."""
    from icelab.cli.format import runs_table, select_runs, unreadable_note
    from icelab.safe_text import escape_controls, json_output
    from icelab.store.runs import not_a_store
    from icelab.text_table import terminal_width

    error = not_a_store(directory)
    if error and not (isinstance(error, FileNotFoundError) and directory == RUNS_DIR):  # no runs yet: an empty list
        _err(str(error))
        raise typer.Exit(EXIT_BAD_INPUT)
    with _bad_input():
        if as_json or as_csv:
            frame = select_runs(directory, where or [], status or [], sort, limit, last)
            text = frame.to_csv(index=False) if as_csv else frame.to_json(orient="records", indent=1)
            text = escape_controls(text, keep="\n\r") if as_csv else json_output(text)  # see icelab.safe_text
            typer.echo(text.rstrip("\n"))
            if note := unreadable_note(directory):
                _say(note.strip())
            return
        table = runs_table(directory, all_metrics, where or [], status or [], sort, terminal_width(), limit, last)
        typer.echo(table)


@app.command(
    epilog=_examples(
        "icelab show sim1-adp            # a name: the run id without its hash",
        "icelab show sim2-adp-db56 --json  # a unique prefix of a run id",
    )
)
def show(
    run_ref: str = typer.Argument(..., metavar="RUN", help="Run id, unique id prefix, or run directory."),
    directory: Path = typer.Option(RUNS_DIR, "--dir", "-d", help="Run store directory.", parser=folder),
    as_json: bool = typer.Option(False, "--json", help="One JSON object: status, metrics, meta, overrides."),
) -> None:
    """One run's status, metrics and provenance."""
    from icelab.cli.format import describe_run, json_ready
    from icelab.safe_text import json_output
    from icelab.store import read_run, resolve_run

    with _bad_input():
        run = read_run(resolve_run(run_ref, directory), hashes=True)
    if run.damaged:
        _err(f"run {run.run_id} is damaged: {run.status['reason']} (icelab check --repair moves it aside)")
        raise typer.Exit(EXIT_RUNS_FAILED)
    if as_json:
        body = {
            "run_id": run.run_id,
            "path": str(run.path),
            "status": run.status,
            "overrides": run.overrides,
            "metrics": run.metrics,
            "meta": run.meta,
        }
        typer.echo(json_output(json.dumps(json_ready(body), indent=2, default=str, allow_nan=False)))
    else:
        typer.echo(describe_run(run))


@app.command(
    epilog=_examples(
        "icelab trim",
        "icelab trim trim.V_fps=1100 trim.h_ft=15000",
        "icelab trim --json",
        "icelab trim interpolation=matched   # no model mismatch (aircraft.aero_db=FILE.npz: other tables)",
    )
)
def trim(
    overrides: list[str] | None = typer.Argument(None, metavar="OVERRIDES", help=OVERRIDES_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Trim for steady straight flight at trim.V_fps, trim.h_ft, trim.gamma_deg: state, deflections, thrust."""
    from icelab.composition import compose

    with _bad_input():
        cfg = compose.compose_config(None, list(overrides or []))
        compose.check_aero(cfg)
    from icelab.sim.setup import trim_from_config

    try:
        tp = trim_from_config(compose.to_plain(cfg))
    except RuntimeError as exc:
        _err(str(exc).splitlines()[0])
        raise typer.Exit(EXIT_RUNS_FAILED) from None
    keys = ("alpha_deg", "beta_deg", "mu_deg", "V_fps", "h_ft", "thrust_lbf", "delta_deg", "residual_norm")
    body = {k: getattr(tp, k) for k in keys}
    if as_json:
        typer.echo(json.dumps(body))
        return
    from icelab.cli.format import describe_trim

    typer.echo(describe_trim(body))


# --- Reports (icelab.report) -------------------------------------------------------------------------------


@app.command(
    epilog=_examples(
        "icelab scenarios              # sensors, elevon faults, manoeuvres + reports/scenarios.html",
        "icelab scenarios --seeds 1 sim.duration_s=20   # a quick look",
    )
)
def scenarios(
    overrides: list[str] | None = typer.Argument(None, metavar="OVERRIDES", help="Applied to every run."),
    out: Path = typer.Option(RUNS_DIR, "--out", "-o", help="Run store directory.", parser=folder),
    reports_dir: Path = typer.Option(REPORTS_DIR, "--reports", help="Report directory.", parser=folder),
    jobs: int = typer.Option(2, "--jobs", "-j", min=1, help="Runs in parallel."),
    force: bool = typer.Option(False, "--force", help="Rerun even if identical runs are stored."),
    seeds: int = typer.Option(3, "--seeds", min=1, help="Sensor runs over seeds 0..N-1."),
) -> None:
    """Scenarios beyond the paper: realistic sensors (chatter), a stuck elevon, manoeuvres; stored runs + report."""
    from icelab.scenarios import run_scenarios

    res = _stored_batch(
        out, reports_dir, "icelab scenarios",
        lambda: run_scenarios(
            out, reports_dir, jobs=jobs, force=force, extra=list(overrides or []), seeds=range(seeds), say=_say
        ),
    )  # fmt: skip
    from icelab.report.scenarios import answers

    typer.echo("\n".join(answers(res.data)))
    typer.echo(f"Report: {res.page}  (manoeuvre sweep: {res.sweep_page})")
    for key in res.failed:
        _err(f"run {key} failed")
    raise typer.Exit(EXIT_RUNS_FAILED if res.failed else EXIT_OK)


T = TypeVar("T")


def _stored_batch(out: Path, reports_dir: Path, again: str, call: Callable[[], T]) -> T:
    """call() with both directories checked writable first; an interrupt says how to continue (runs are kept)."""
    from icelab.store import ensure_writable

    with _bad_input():
        ensure_writable(out)
        ensure_writable(reports_dir, "--reports")
        try:
            return call()
        except KeyboardInterrupt:
            _err(f"interrupted: finished runs are stored; run `{again}` again to continue")
            raise typer.Exit(EXIT_INTERRUPTED) from None


@app.command(
    epilog=_examples(
        "icelab paper                  # the paper's runs (reused when stored) + reports/paper.html",
        "icelab paper --force          # rerun them all",
        "icelab paper --study          # and the robustness study, the frontier, horizons, commands, sensors",
        "icelab paper --study --scenario-seeds 10   # commands, sensors and attribution over 10 seeds too",
        "icelab paper --study --plant-seeds 30      # the plant-uncertainty axis over 30 airframes (default 10)",
        "icelab paper --study --learning-s 300      # what learning adds over the 300-s window too (18 long runs)",
        "icelab paper sim.duration_s=10   # a quick look (claims judged on 10 s runs)",
    )
)
def paper(
    overrides: list[str] | None = typer.Argument(None, metavar="OVERRIDES", help="Applied to every run."),
    out: Path = typer.Option(RUNS_DIR, "--out", "-o", help="Run store directory.", parser=folder),
    reports_dir: Path = typer.Option(REPORTS_DIR, "--reports", help="Report directory.", parser=folder),
    jobs: int = typer.Option(2, "--jobs", "-j", min=1, help="Runs in parallel."),
    force: bool = typer.Option(False, "--force", help="Rerun even if identical runs are stored."),
    study: bool = typer.Option(
        False, "--study", help="Also run the robustness study (claims over seeds and readings) and the frontier."
    ),
    seeds: int = typer.Option(10, "--seeds", min=1, help="With --study: seeds 0..N-1."),
    scenario_seeds: int = typer.Option(
        3, "--scenario-seeds", min=1, help="With --study: seeds 0..N-1 of the command, sensor and attribution runs."
    ),
    plant_seeds: int = typer.Option(
        10, "--plant-seeds", min=0, help="With --study: airframes 0..N-1 of the plant-uncertainty axis (0: none)."
    ),
    learning_s: float = typer.Option(
        150.0,
        "--learning-s",
        min=50.0,
        max=300.0,
        help="With --study: how long the what-learning-adds laws fly (windows of 50, 150, 300 s up to it).",
    ),
) -> None:
    """Reproduce the paper: sim1 (ADP, INDIPI, proportional), sim2 (delta_bar 5.6, 17.8, 56.4), claims, report."""
    from icelab.claims import format_claims, headline
    from icelab.paper import run_paper

    res = _stored_batch(
        out, reports_dir, "icelab paper --study" if study else "icelab paper",
        lambda: run_paper(
            out, reports_dir, jobs=jobs, force=force, extra=list(overrides or []), study=study,
            seeds=range(seeds), scenario_seeds=range(min(scenario_seeds, seeds)), plant_seeds=range(plant_seeds),
            learning_s=learning_s, say=_say,
        ),
    )  # fmt: skip
    typer.echo(format_claims(res.claims))
    typer.echo(f"\nClaims on the surrogate: {headline(res.claims)}. Report: {res.pages[-1]}")
    if res.study is not None:
        from icelab.report.study import frontier_verdict, seed_rows

        typer.echo(f"\nOver seeds {res.study.data['seeds'][0]}..{res.study.data['seeds'][-1]} (default readings):")
        for r in seed_rows(res.study.data):
            typer.echo(f"  [{r['id']}] reproduced {r['fraction']} (pre-registered: {r['preregistered']})")
        typer.echo("Frontier:\n" + "\n".join(f"  {line}" for line in frontier_verdict(res.study.data)))
        typer.echo(f"Study tables: {res.study.path.parent}")
    for key in res.failed:
        _err(f"run {key} failed: {res.records[key].reason}")
    raise typer.Exit(EXIT_RUNS_FAILED if res.failed else EXIT_OK)


@app.command(
    epilog=_examples(
        "icelab report sim1-adp                 # one run page (a name: the run id without its hash)",
        "icelab report sim1-adp sim1-indipi sim1-proportional   # a comparison (unique id prefixes work too)",
        "icelab report --last-sweep             # the newest sweep's page (or: icelab report runs/sweeps/ID)",
    )
)
def report(
    refs: list[str] | None = typer.Argument(
        None, metavar="RUN|SWEEP_DIR", help="Run ids, run dirs, or sweep dirs (several: overlaid)."
    ),
    directory: Path = typer.Option(RUNS_DIR, "--dir", "-d", help="Run store directory.", parser=folder),
    out: Path = typer.Option(REPORTS_DIR, "--out", "-o", help="Report directory.", parser=folder),
    last_sweep: bool = typer.Option(False, "--last-sweep", help="Report the newest sweep in the store."),
) -> None:
    """Write an HTML page: one run, runs overlaid for comparison, a sweep, or sweeps overlaid; update the index."""
    from icelab.report import report as write_report
    from icelab.report import write_runs_page
    from icelab.store import StoreError, ensure_writable, load_run

    if not refs and not last_sweep:
        _err("missing argument 'RUN|SWEEP_DIR' (or --last-sweep)")
        raise typer.Exit(EXIT_BAD_INPUT)
    with _bad_input(), _unreadable("cannot report"):
        paths = [_report_target(r, directory) for r in refs or []] + ([_last_sweep(directory)] if last_sweep else [])
        paths = list(dict.fromkeys(paths))  # a run named twice is one run
        sweeps = [p for p in paths if Path(p, "sweep.yaml").exists()]
        if sweeps and len(sweeps) < len(paths):
            raise StoreError("sweeps and runs are not reported together: icelab report SWEEP_DIR [SWEEP_DIR2 ...]")
        ensure_writable(out)
        if not sweeps:  # a damaged run is one error line, before any progress line
            for p in paths:
                load_run(p)
        what = f"a page of {len(paths)} run(s)" if not sweeps else "a sweep page" if len(sweeps) == 1 else ""
        _say(f"writing {what or f'a page of {len(sweeps)} sweeps overlaid'} into {out}/ ...")
        pages = write_report(paths, out)
        pages.append(write_runs_page(directory, out))  # every stored run, linked from the index
    for page in pages:
        typer.echo(str(page))


def _last_sweep(directory: Path) -> Path:
    from icelab.store import StoreError
    from icelab.store.sweep import list_sweeps

    sweeps = list_sweeps(directory)
    if not sweeps:
        raise StoreError(f"no sweep in {directory}/ (icelab run EXP -m KEY=A,B makes one)")
    return sweeps[-1]


def _report_target(ref: str, directory: Path) -> Path:
    """A sweep directory, or a run (resolve_run). A path (it has a slash) is taken as it is: one that is neither
    a sweep nor a run directory is an error that says so, not a search of the store for a run by that name."""
    from icelab.store import StoreError, resolve_run
    from icelab.store.runs import is_run_dir

    path = Path(ref)
    if (path / "sweep.yaml").exists():
        return path
    if "/" in ref or (os.sep != "/" and os.sep in ref):
        if not path.exists():
            raise StoreError(f"no such sweep folder or run: {ref}")
        if not is_run_dir(path):
            raise StoreError(f"{ref} is neither a sweep folder (no sweep.yaml) nor a run directory")
    return resolve_run(ref, directory)


@contextmanager
def _unreadable(what: str) -> Iterator[None]:
    """Files that do not parse (a damaged run or sweep directory): one line, exit 2."""
    import yaml

    try:
        yield
    except (OSError, ValueError, yaml.YAMLError) as exc:
        from icelab.composition.compose import one_line

        _err(f"{what}: {one_line(exc) or type(exc).__name__}")
        raise typer.Exit(EXIT_BAD_INPUT) from None


@app.command(epilog=_examples("icelab check", "icelab check runs --repair"))
def check(
    directory: Path = typer.Argument(RUNS_DIR, metavar="DIR", help="Run store directory.", parser=folder),
    repair: bool = typer.Option(False, "--repair", help="Move damaged runs aside, restore and remove leftovers."),
) -> None:
    """Verify every run against its manifest; list damaged runs, interrupted swaps and leftovers."""
    from icelab.store.check import check_store, format_check
    from icelab.store.runs import not_a_store

    if error := not_a_store(directory):
        _err(str(error))
        raise typer.Exit(EXIT_BAD_INPUT)
    n_runs, findings = check_store(directory, repair=repair)
    typer.echo(format_check(directory, n_runs, findings))
    unresolved = [f for f in findings if f.kind != "unverified" and not f.repaired]
    raise typer.Exit(EXIT_RUNS_FAILED if unresolved else EXIT_OK)


@app.command(epilog=_examples("icelab reports", "icelab reports --dir reports"))
def reports(
    directory: Path = typer.Option(REPORTS_DIR, "--dir", "-d", help="Report directory.", parser=folder),
) -> None:
    """List the reports in reports/: date, kind, experiment, status summary, file."""
    from icelab.report import format_reports_table, list_reports
    from icelab.text_table import terminal_width

    typer.echo(format_reports_table(list_reports(directory), terminal_width()))


@app.command(epilog=_examples("icelab serve", "icelab serve --port 8080"))
def serve(
    port: int = typer.Option(8000, "--port", "-p", min=1, max=65535, help="Port on 127.0.0.1."),
    directory: Path = typer.Option(REPORTS_DIR, "--dir", "-d", help="Report directory.", parser=folder),
) -> None:
    """Serve the reports on http://127.0.0.1:PORT/ (Ctrl-C stops)."""
    from icelab.report import serve as serve_reports

    if not directory.is_dir():
        _err(f"no report directory {directory}: run `icelab paper` or `icelab report` first")
        raise typer.Exit(EXIT_BAD_INPUT)
    try:
        serve_reports(directory, port)
    except ValueError as exc:  # a directory that holds no reports: nothing is written into it
        _err(str(exc))
        raise typer.Exit(EXIT_BAD_INPUT) from None
    except OSError as exc:  # e.g. the port is taken
        _err(f"cannot serve on 127.0.0.1:{port}: {exc.strerror or exc}")
        raise typer.Exit(EXIT_BAD_INPUT) from None


@app.command(epilog=_examples("icelab warmup"))
def warmup() -> None:
    """Compile the fast engine (numba) into its on-disk cache now, so the first run does not wait for it.

    `make install` runs this once; later it only loads the cache (about a second)."""
    from icelab.cli.warmup import warmup as compile_kernels

    timing = compile_kernels(say=_say)
    done = "compiled" if timing["compile_s"] > 0 else "already compiled: loaded"
    typer.echo(f"fast engine {done} in {timing['wall_s']:.1f} s (numba compiling {timing['compile_s']:.1f} s)")


def main() -> None:  # pragma: no cover - console entry for `python -m icelab.cli.main`
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
