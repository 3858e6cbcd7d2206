"""Fault injection helpers for the reliability tests: a small tmpfs (as root), run writers in real processes.

No tests here.
"""

import contextlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

TESTS = Path(__file__).parent


@contextlib.contextmanager
def small_tmpfs(size: str = "2m"):
    """A fresh tmpfs of this size (a real full disk); skips the test where mounting is not allowed."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (the patched-writer tests cover this case)")
    mnt = Path(tempfile.mkdtemp(prefix="icelab-tmpfs-"))
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)], capture_output=True)
    if proc.returncode != 0:
        mnt.rmdir()
        pytest.skip(f"cannot mount a tmpfs: {proc.stderr.decode().strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)
        mnt.rmdir()


def make_unreadable(directory: Path, monkeypatch) -> None:
    """directory cannot be looked into: mode 000 for a user (real); as root, whom modes do not stop, every
    stat, listing and open below it (and a listing or open of it) fails with EACCES, as a user's would."""
    if os.geteuid() != 0:
        directory.chmod(0)  # pytest's tmp_path cleanup restores modes it needs
        return
    import builtins
    import errno
    import io

    victim = os.path.realpath(directory)

    def deny(fn, on_itself=False):
        def wrapper(*args, **kw):
            p = args[0] if args else None
            if isinstance(p, str | bytes | os.PathLike):
                path = os.path.abspath(os.fsdecode(p))
                if path.startswith(victim + os.sep) or (on_itself and path == victim):
                    raise PermissionError(errno.EACCES, "Permission denied", os.fsdecode(p))
            return fn(*args, **kw)

        return wrapper

    for name in ("stat", "lstat", "rename", "unlink", "rmdir", "mkdir"):
        monkeypatch.setattr(os, name, deny(getattr(os, name)))
    for name in ("scandir", "listdir", "open"):
        monkeypatch.setattr(os, name, deny(getattr(os, name), on_itself=True))
    monkeypatch.setattr(io, "open", deny(io.open, on_itself=True))
    monkeypatch.setattr(builtins, "open", deny(builtins.open, on_itself=True))


def bounded(fn, timeout_s: float = 20.0):
    """fn() in a daemon thread; its result, or AssertionError when it has not returned in timeout_s (a call that
    hangs, say on a FIFO, fails the test instead of hanging it)."""
    import threading

    out: dict = {}

    def target():
        try:
            out["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            out["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(timeout_s)
    assert not thread.is_alive(), f"still running after {timeout_s} s"
    if "error" in out:
        raise out["error"]
    return out["value"]


def fill(directory: Path, leave_bytes: int) -> None:
    """Fill the file system of directory until about leave_bytes are free."""
    st = os.statvfs(directory)
    free = st.f_bavail * st.f_frsize
    with open(directory / "filler", "wb") as fh:
        fh.write(b"\0" * max(0, free - leave_bytes))


def python(script: str, *args, env=None, **kw) -> subprocess.Popen:
    """Start `python -c script args...` with tests/ importable, stdin/stdout/stderr piped (text)."""
    env = {**os.environ, "PYTHONPATH": f"{TESTS}{os.pathsep}{os.environ.get('PYTHONPATH', '')}", **(env or {})}
    return subprocess.Popen(
        [sys.executable, "-c", script, *map(str, args)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        **kw,
    )


@pytest.fixture(name="cli")
def fake_cli(tmp_path, monkeypatch):
    """invoke(*args) -> Result: icelab in an empty working directory, runs done by the fake simulation."""
    import sweep_fakes
    from typer.testing import CliRunner

    import icelab.batch.runner as runner
    from icelab.cli.main import app

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runner, "default_task", lambda: sweep_fakes.fake_task)
    runner_ = CliRunner()
    return lambda *args: runner_.invoke(app, [str(a) for a in args])
