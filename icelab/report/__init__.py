"""Reports: pure plotting and table functions, self-contained HTML pages, the index.

Plotting (RunResult(s) in, matplotlib Figure out; usable from a notebook)::

    from icelab.report import plot_attitude
    fig = plot_attitude([adp_run, indipi_run])

Pages and the CLI-facing calls: see docs/reports.md.
"""

from icelab.report.api import load_run_dir, report, report_paper, report_runs, report_sweep
from icelab.report.index import build_index, format_reports_table, list_reports
from icelab.report.pages import render_comparison_page, render_run_page, render_sweep_page
from icelab.report.paper import render_paper_report
from icelab.report.plots import (
    has_critic,
    plot_attitude,
    plot_critic_weights,
    plot_effector_cost,
    plot_effectors,
    plot_rate_error,
    plot_rates,
    plot_signal,
)
from icelab.report.runs_page import write_runs_page
from icelab.report.serve import serve
from icelab.report.sweep import plot_metrics_vs_param
from icelab.report.tables import config_diff, metrics_table, status_info, status_summary

__all__ = [
    "write_runs_page",
    "build_index",
    "config_diff",
    "format_reports_table",
    "has_critic",
    "list_reports",
    "load_run_dir",
    "metrics_table",
    "plot_attitude",
    "plot_critic_weights",
    "plot_effector_cost",
    "plot_effectors",
    "plot_metrics_vs_param",
    "plot_rate_error",
    "plot_rates",
    "plot_signal",
    "render_comparison_page",
    "render_paper_report",
    "render_run_page",
    "render_sweep_page",
    "report",
    "report_paper",
    "report_runs",
    "report_sweep",
    "serve",
    "status_info",
    "status_summary",
]
