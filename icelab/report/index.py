"""reports/index.html and its manifest, rebuilt from the pages themselves.

Every page embeds ``<meta name="icelab-report" content="{json}">`` (kind, title, experiment,
status, generated). ``build_index`` scans the directory for pages, writes ``manifest.json`` (the
list, newest first) and ``index.html`` next to it. Deleting a page and rebuilding drops its entry.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path
from typing import Any

from icelab.report.html import META_NAME, write_nofollow, write_page

MANIFEST = "manifest.json"
INDEX = "index.html"
_META = re.compile(rf'<meta name="{META_NAME}" content="([^"]*)">')


def read_page_meta(path: str | Path) -> dict[str, Any] | None:
    """The embedded metadata of one report page, or None when it is not an icelab page."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        head = fh.read(16384)
    match = _META.search(head)
    if not match:
        return None
    try:
        return json.loads(html.unescape(match.group(1)))
    except json.JSONDecodeError:
        return None


def scan_reports(reports_dir: str | Path) -> list[dict[str, Any]]:
    """Every report page under ``reports_dir`` (not the index), newest first."""
    root = Path(reports_dir)
    entries = []
    for path in sorted(root.rglob("*.html")):
        if path == root / INDEX or path.is_symlink() or not path.is_file():  # a FIFO would block the read
            continue
        try:
            meta = read_page_meta(path)
        except OSError:  # unreadable: not listed
            continue
        if meta is None or meta.get("kind") == "index":
            continue
        entries.append({**meta, "path": path.relative_to(root).as_posix()})
    entries.sort(key=lambda e: (str(e.get("generated", "")), e["path"]), reverse=True)
    return entries


def build_index(reports_dir: str | Path = "reports") -> Path:
    """Write ``reports_dir/manifest.json`` and ``reports_dir/index.html``; return the index path."""
    root = Path(reports_dir)
    root.mkdir(parents=True, exist_ok=True)
    entries = scan_reports(root)
    write_nofollow(root / MANIFEST, json.dumps({"reports": entries}, indent=1, default=str))
    rows = [
        {
            "date": str(e.get("generated", ""))[:19].replace("T", " "),
            "kind": e.get("kind", ""),
            "experiment": e.get("experiment", ""),
            "title": e.get("title") or e["path"],
            "href": e["path"],
            "status": e.get("status", ""),
            "bad": bool(e.get("bad")),
        }
        for e in entries
    ]
    page_meta = {
        "kind": "index",
        "title": "icelab reports",
        "experiment": "",
        "status": f"{len(rows)} reports",
    }
    return write_page("index.html", root / INDEX, page_meta, entries=rows, index_href="")


def list_reports(reports_dir: str | Path = "reports") -> list[dict[str, Any]]:
    """Every report under ``reports_dir``, newest first: dicts with ``path`` (relative), ``kind``,
    ``title``, ``experiment``, ``status``, ``generated``. Read from the pages; writes nothing."""
    root = Path(reports_dir)
    return scan_reports(root) if root.is_dir() else []


def format_reports_table(entries: list[dict[str, Any]], width: int | None = None) -> str:
    """Plain-text table for ``icelab reports``; with ``width`` it wraps the title and status at spaces."""
    from icelab.text_table import table

    if not entries:
        return "no reports"
    header = ["date", "kind", "experiment", "status", "path"]
    rows = [
        [str(e.get("generated", ""))[:19].replace("T", " "), *(str(e.get(c, "") or "") for c in header[1:])]
        for e in entries
    ]
    return table(header, rows, width, wrap=("status",), optional=("experiment", "date"))
