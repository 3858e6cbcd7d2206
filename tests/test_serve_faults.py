"""Issue 12, item 5: reports are written without following symlinks; the server serves only regular
files inside its directory, no listings, loopback Host values only, with CSP, nosniff and no-referrer.

A real server on 127.0.0.1 (an ephemeral port); every request has a timeout."""

import http.client
import threading

import pytest
from report_synth import synth_run, write_run_dir
from typer.testing import CliRunner

from icelab.cli.main import app
from icelab.report import report_runs
from icelab.report.index import build_index
from icelab.report.serve import ReportHandler, make_server

pytestmark = pytest.mark.reliability


def test_report_does_not_write_through_a_symlinked_manifest(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    reports = tmp_path / "reports"
    reports.mkdir()
    (reports / "manifest.json").symlink_to(victim)
    (reports / "index.html").symlink_to(victim)
    run = write_run_dir(tmp_path / "runs", synth_run("adp", n=50), "a1")
    (reports / "run-a1.html").symlink_to(victim)
    report_runs([run], reports)
    assert victim.read_text() == "precious"
    assert not (reports / "manifest.json").is_symlink() and not (reports / "run-a1.html").is_symlink()


@pytest.fixture
def server(tmp_path):
    secret = tmp_path / "secret"
    secret.mkdir()
    (secret / "passwd").write_text("root:x:0:0")
    reports = tmp_path / "reports"
    build_index(reports)
    (reports / "sub").mkdir()
    (reports / "sub" / "page.html").write_text("<p>inside</p>")
    (reports / "etclink").symlink_to(secret)
    (reports / "filelink.html").symlink_to(secret / "passwd")
    (reports / "inner.html").symlink_to(reports / "sub" / "page.html")
    for name in ("etclink%2fpasswd", "etclink%2Fpasswd"):  # files whose names decode to the symlinked path
        (reports / name).write_bytes(b"")
    srv = make_server(reports, port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv.server_address[1]
    srv.shutdown()
    srv.server_close()


def _get(port, path, host=None):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    try:
        conn.request("GET", path, headers={"Host": host or f"127.0.0.1:{port}"})
        resp = conn.getresponse()
        return resp.status, dict(resp.getheaders()), resp.read(100_000)
    finally:
        conn.close()


@pytest.mark.parametrize(
    "path", ["/etclink/passwd", "/etclink/", "/filelink.html", "/sub/", "/sub", "/../secret/passwd", "/%2e%2e/x"]
)
def test_nothing_outside_no_listings(server, path):
    status, _, body = _get(server, path)
    assert status == 404 and b"root:x" not in body and b"page.html" not in body


def test_files_inside_are_served_with_security_headers(server):
    for path in ("/", "/index.html", "/sub/page.html", "/inner.html"):
        status, headers, _ = _get(server, path)
        assert status == 200, path
        assert "default-src 'none'" in headers["Content-Security-Policy"]
        assert headers["X-Content-Type-Options"] == "nosniff" and headers["Referrer-Policy"] == "no-referrer"


@pytest.mark.parametrize(
    ("path", "want"),
    [
        ("/etclink%252fpasswd", b""),  # decoded once: the empty file named etclink%2fpasswd, and nothing else
        ("/etclink%252Fpasswd", b""),
        ("/etclink%2Fpasswd", None),  # decoded: etclink/passwd, through the symlink out
        ("/etclink%2fpasswd", None),
        ("/%252e%252e/secret/passwd", None),
        ("/%2E%2E/secret/passwd", None),
        ("/inner%2Ehtml", b"<p>inside</p>"),  # a symlink inside, its name spelled in mixed-case escapes
        ("/sub%2Fpage%2ehtml", b"<p>inside</p>"),
    ],
)
def test_the_file_served_is_the_file_checked(server, path, want):
    status, _, body = _get(server, path)
    assert b"root:x" not in body
    assert (status, body) == ((200, want) if want is not None else (404, body))


def test_a_file_swapped_for_a_symlink_after_the_check_is_not_served(server, tmp_path, monkeypatch):
    race = tmp_path / "reports" / "race.html"
    race.write_text("<p>checked</p>")
    checked = ReportHandler._regular_file

    def check_then_swap(self):
        found = checked(self)
        if found is not None and found[0].name == "race.html":
            race.unlink()
            race.symlink_to(tmp_path / "secret" / "passwd")
        return found

    monkeypatch.setattr(ReportHandler, "_regular_file", check_then_swap)
    status, _, body = _get(server, "/race.html")
    assert status == 404 and b"root:x" not in body


@pytest.mark.parametrize("host", ["evil.example", "evil.example:8000", "127.0.0.1.evil.example"])
def test_only_loopback_host_values(server, host):
    status, headers, _ = _get(server, "/index.html", host=host)
    assert status == 403 and "Content-Security-Policy" in headers
    for ok in ("localhost", f"localhost:{server}", "[::1]:80"):
        assert _get(server, "/index.html", host=ok)[0] == 200


def test_a_fifo_named_like_a_page_is_skipped_not_read(tmp_path):
    import os

    from faults import bounded

    from icelab.report.index import scan_reports

    reports = tmp_path / "reports"
    build_index(reports)
    run = write_run_dir(tmp_path / "runs", synth_run("adp", n=50), "a1")
    report_runs([run], reports)
    os.mkfifo(reports / "trap.html")  # opening it for reading blocks until a writer comes
    (reports / "sub").mkdir()
    os.mkfifo(reports / "sub" / "deep.html")
    entries = bounded(lambda: scan_reports(reports))
    assert [e["path"] for e in entries] == ["run-a1.html"]
    assert bounded(lambda: build_index(reports)).is_file()


def test_serve_does_not_write_into_a_strangers_directory(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    res = CliRunner().invoke(app, ["serve", "--dir", str(tmp_path), "--port", "8765"])
    assert res.exit_code == 2 and "holds no icelab reports" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
