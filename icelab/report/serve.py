"""``icelab serve``: the reports directory over HTTP on 127.0.0.1 (local only)."""

from __future__ import annotations

import functools
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from icelab.report.index import INDEX, build_index


def make_server(reports_dir: str | Path = "reports", port: int = 8000) -> ThreadingHTTPServer:
    """An HTTP server for ``reports_dir`` bound to 127.0.0.1 (port 0: any free port)."""
    root = Path(reports_dir).resolve()
    if not (root / INDEX).is_file():
        build_index(root)
    handler = functools.partial(SimpleHTTPRequestHandler, directory=str(root))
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
