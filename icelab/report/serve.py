"""``icelab serve``: the reports directory over HTTP on 127.0.0.1 (local only).

What it answers: GET/HEAD of regular files whose real path (symlinks resolved) lies inside the reports
directory; ``/`` is ``index.html``. Everything else is 404: directories (no listings), symlinks leading
out, special files. The path is percent-decoded once, and the file opened is the one checked (its
inode, opened without following a link). Requests whose ``Host`` is not a loopback name get 403 (a
DNS-rebinding page cannot read the reports). Every answer carries a Content-Security-Policy (no scripts,
no outside resources), ``X-Content-Type-Options: nosniff`` and ``Referrer-Policy: no-referrer``.
"""

from __future__ import annotations

import functools
import os
import stat
from http import HTTPStatus
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

from icelab.report.index import INDEX, MANIFEST, build_index

LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "[::1]", "::1")
SECURITY_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'none'; style-src 'unsafe-inline'; img-src 'self' data:; "
        "base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    ),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
}


def _host_name(header: str | None) -> str:
    host = (header or "").strip().lower()
    if host.startswith("["):
        return host.split("]", 1)[0] + "]"
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


class ReportHandler(SimpleHTTPRequestHandler):
    """SimpleHTTPRequestHandler restricted to regular files inside ``directory``."""

    def end_headers(self) -> None:
        for key, value in SECURITY_HEADERS.items():
            self.send_header(key, value)
        super().end_headers()

    def send_head(self):  # noqa: ANN201 - the base class's contract: a file object or None
        if _host_name(self.headers.get("Host")) not in LOOPBACK_HOSTS:
            self.send_error(HTTPStatus.FORBIDDEN, "Host not allowed")
            return None
        opened = self._open_checked()
        if opened is None:
            self.send_error(HTTPStatus.NOT_FOUND, "File not found")
            return None
        fh, real = opened
        st = os.fstat(fh.fileno())
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-type", self.guess_type(str(real)))
        self.send_header("Content-Length", str(st.st_size))
        self.send_header("Last-Modified", self.date_time_string(int(st.st_mtime)))
        self.end_headers()
        return fh

    def _open_checked(self):  # noqa: ANN202 - (binary file object, its path) or None
        """The file the request names, decoded once, opened as the very file that was checked: a regular
        file inside the directory, not swapped for a symlink or a FIFO since (O_NOFOLLOW, O_NONBLOCK)."""
        checked = self._regular_file()
        if checked is None:
            return None
        real, st = checked
        try:
            fd = os.open(real, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:
            return None
        now = os.fstat(fd)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (st.st_dev, st.st_ino):
            os.close(fd)
            return None
        return os.fdopen(fd, "rb"), real

    def _regular_file(self) -> tuple[Path, os.stat_result] | None:
        root = Path(self.directory)
        rel = unquote(urlsplit(self.path).path).lstrip("/") or INDEX  # the only decoding of the path
        if "\0" in rel:
            return None
        try:
            real = Path(os.path.realpath(root / rel))
            st = os.stat(real)
        except (OSError, ValueError):
            return None
        if not real.is_relative_to(root) or not stat.S_ISREG(st.st_mode):
            return None
        return real, st

    def translate_path(self, path: str) -> str:
        raise NotImplementedError("send_head opens the checked file itself")  # a second decoding would differ

    def list_directory(self, path):  # noqa: ANN001, ANN201 - never reached; no listings
        self.send_error(HTTPStatus.NOT_FOUND, "File not found")
        return None


def make_server(reports_dir: str | Path = "reports", port: int = 8000) -> ThreadingHTTPServer:
    """An HTTP server for ``reports_dir`` bound to 127.0.0.1 (port 0: any free port). The index is built
    only in a new or empty directory or a reports directory (one with manifest.json); raises ValueError
    for any other directory without an index, so that serve never writes into a stranger's directory."""
    root = Path(os.path.realpath(reports_dir))
    if not (root / INDEX).is_file():
        if root.is_dir() and any(root.iterdir()) and not (root / MANIFEST).is_file():
            raise ValueError(f"{reports_dir} holds no icelab reports (no {INDEX}): run `icelab report` first")
        build_index(root)
    handler = functools.partial(ReportHandler, directory=str(root))
    return ThreadingHTTPServer(("127.0.0.1", port), handler)


def url_of(server: ThreadingHTTPServer) -> str:
    host, port = server.server_address[:2]
    return f"http://{host}:{port}/{INDEX}"


def serve(reports_dir: str | Path = "reports", port: int = 8000) -> None:
    """Serve ``reports_dir`` until Ctrl-C; prints the index URL first."""
    server = make_server(reports_dir, port)
    print(f"Serving {Path(reports_dir).resolve()} at {url_of(server)} (Ctrl-C to stop)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
