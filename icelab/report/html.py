"""jinja2 environment (autoescape on for every template) and page writing."""

from __future__ import annotations

import json
import logging
import os
import re
import time
from collections.abc import Callable
from datetime import datetime
from functools import cache
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup
from matplotlib.figure import Figure

from icelab._version import __version__
from icelab.report import figcache
from icelab.report.figures import figure_html
from icelab.safe_text import escape_controls

log = logging.getLogger(__name__)
TEMPLATES = Path(__file__).parent / "templates"
META_NAME = "icelab-report"  # <meta name="icelab-report" content="{json}"> in every page


_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$|^-?inf$|^-$")


def _is_number_text(value: object) -> bool:
    """Table cells that read as numbers are right-aligned."""
    return bool(_NUMBER.match(str(value)))


def _visible(value: object) -> object:
    """Every value a template prints, control characters escaped (icelab.safe_text) but newlines and tabs;
    markup made by icelab (figures, the sorting script) is left as it is."""
    if isinstance(value, str) and not isinstance(value, Markup):
        return escape_controls(value, keep="\n\t")
    return value


@cache
def environment() -> jinja2.Environment:
    """The template environment. Autoescaping is on for every template, whatever its name."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        finalize=_visible,
    )
    env.tests["number_text"] = _is_number_text
    return env


def now_iso() -> str:
    return datetime.now().astimezone().isoformat(timespec="seconds")


def figure_item(
    fig_id: str,
    title: str,
    make: Callable[[], Figure | None],
    caption: str = "",
    paper: str = "",
    note: str = "Not available for these runs.",
    key: str | None = None,
) -> dict[str, Any]:
    """Build one figure (timed), encode it inline and free it. ``make`` may return None (skipped).

    ``key`` (icelab.report.figcache.figure_key of what ``make`` draws): the figure is taken from the figure
    cache when it holds that key, and stored there when drawn."""
    t0 = time.perf_counter()
    hit, html = figcache.load(key) if key else (False, None)
    if hit:
        html = Markup(html) if html is not None else None
    else:
        fig = make()
        html = figure_html(fig, alt=title) if fig is not None else None
        if key:
            figcache.store(key, html)
    return {
        "id": fig_id,
        "title": title,
        "caption": caption,
        "paper": paper,
        "html": html,
        "note": note,
        "render_s": time.perf_counter() - t0,
    }


def write_nofollow(path: Path, text: str) -> None:
    """Write text to path without following a symlink there: a fresh temp file (O_EXCL|O_NOFOLLOW) is
    renamed over it, which replaces a symlink instead of writing through it."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_page(template: str, out_path: str | Path, page_meta: dict[str, Any], **context: Any) -> Path:
    """Render ``template`` to ``out_path``. ``page_meta`` (kind, title, experiment, status, date) is
    embedded in the page so the index can be rebuilt from the files alone."""
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    figures = context.get("figures") or [f for s in context.get("sections", []) for f in s["figures"]]
    meta = {"generated": now_iso(), **page_meta}
    meta["figures_s"] = round(sum(f.get("render_s", 0.0) for f in figures), 3)
    html = (
        environment()
        .get_template(template)
        .render(
            page_meta_json=json.dumps(meta, default=str),
            generated=meta["generated"],
            kind=meta.get("kind", ""),
            title=meta.get("title", ""),
            experiment=meta.get("experiment", ""),
            index_href=context.pop("index_href", "index.html"),
            csp_script=context.pop("csp_script", ""),
            n_figures=sum(1 for f in figures if f.get("html")),
            version=__version__,
            **context,
        )
    )
    write_nofollow(out_path, html)
    log.info("wrote %s (figures %.2f s, page %.2f s)", out_path, meta["figures_s"], time.perf_counter() - t0)
    return out_path
