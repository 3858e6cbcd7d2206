"""File-system primitives of the run store: per-id locks, an atomic directory exchange, file manifests.

Nothing here keeps state in a process: any process on any host that sees the store (a local disk or a
network file system with working ``flock``) follows the same rules.

- ``id_lock(root, run_id)``: ``fcntl.flock`` on ``<root>/.locks/<run_id>.lock``. Lock files are never
  deleted (deleting one while another process waits on it would let two writers in).
- ``swap_in(tmp, final)``: put a finished temp directory at ``final``. An existing ``final`` is exchanged
  atomically with ``renameat2(RENAME_EXCHANGE)`` (Linux >= 3.15, glibc >= 2.28; ext4, xfs, btrfs, tmpfs),
  so ``final`` always names a complete run. Where the call is missing or refused, the fallback renames
  ``final`` to ``.trash-<id>-<token>`` and ``tmp`` to ``final``; a crash between the two leaves no run
  directory but a complete trash copy, which :func:`recover_swap` (called under the lock by the next
  write and by ``icelab check --repair``) renames back.
- ``manifest.json``: name, size and SHA-256 of every other file of a run, written last.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import errno
import fcntl
import hashlib
import json
import os
import shutil
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

LOCKS = ".locks"
MANIFEST = "manifest.json"
TMP_PREFIX, TRASH_PREFIX = ".tmp-", ".trash-"
RENAME_EXCHANGE = 2
AT_FDCWD = -100
_EXCHANGE: dict[str, Any] = {}  # the libc function, looked up once per process


@contextmanager
def id_lock(root: Path, run_id: str, shared: bool = False) -> Iterator[None]:
    """Hold the lock of one run id (exclusive for writers, shared for readers that must not see a swap)."""
    locks = Path(root) / LOCKS
    locks.mkdir(parents=True, exist_ok=True)
    fd = os.open(locks / f"{run_id}.lock", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH if shared else fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def being_written(root: Path, run_id: str) -> bool:
    """True while a writer holds the id's lock (a live write: its temp directory is no leftover). Never waits;
    a lock that cannot be opened counts as free."""
    try:
        fd = os.open(Path(root) / LOCKS / f"{run_id}.lock", os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)  # readers share it; only a writer's LOCK_EX refuses
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def token() -> str:
    """Unique across hosts and processes (temp and trash names)."""
    return uuid.uuid4().hex[:12]


def _renameat2() -> Any:
    if "fn" not in _EXCHANGE:
        fn = None
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
            fn = libc.renameat2
            fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
            fn.restype = ctypes.c_int
        except (OSError, AttributeError):
            fn = None
        _EXCHANGE["fn"] = fn
    return _EXCHANGE["fn"]


def exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically; False where the system cannot (then nothing changed)."""
    fn = _renameat2()
    if fn is None or os.environ.get("ICELAB_NO_RENAME_EXCHANGE"):
        return False
    if fn(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def swap_in(tmp: Path, final: Path, durable: bool = True) -> None:
    """Put the complete directory tmp at final (see the module docstring); the old one is deleted.
    durable: fsync the parent directory afterwards."""
    if not final.exists():
        os.rename(tmp, final)
    elif exchange(tmp, final):
        shutil.rmtree(tmp, ignore_errors=True)  # tmp now names the old run
    else:
        trash = final.with_name(f"{TRASH_PREFIX}{final.name}-{token()}")
        os.rename(final, trash)
        os.rename(tmp, final)
        shutil.rmtree(trash, ignore_errors=True)
    if durable:
        fsync_dir(final.parent)


def leftovers(root: Path, run_id: str | None = None) -> list[Path]:
    """Temp and trash directories (of one id, or all): what interrupted writes leave. One listing of root, by
    name prefix (a glob compiled a pattern for every id)."""
    heads = (TMP_PREFIX, TRASH_PREFIX) if not run_id else (f"{TMP_PREFIX}{run_id}-", f"{TRASH_PREFIX}{run_id}-")
    try:
        with os.scandir(root) as it:
            found = [Path(root) / e.name for e in it if e.name.startswith(heads)]
    except (FileNotFoundError, NotADirectoryError):
        return []
    return sorted(p for p in found if not run_id or leftover_id(p) == run_id)  # not those of id "<run_id>-x"


def leftover_id(path: Path) -> str:
    """The run id in a temp or trash directory name."""
    name = path.name.removeprefix(TMP_PREFIX).removeprefix(TRASH_PREFIX)
    return name.rsplit("-", 1)[0]


def recover_swap(root: Path, run_id: str, is_complete: Any) -> Path | None:
    """Call with the id's lock held. If the run directory is missing and a complete trash copy exists (a
    fallback swap cut short), rename it back; then delete every leftover of the id. Returns what was restored."""
    final = Path(root) / run_id
    restored = None
    for path in leftovers(root, run_id):
        if not final.exists() and path.name.startswith(TRASH_PREFIX) and is_complete(path):
            os.rename(path, final)
            restored = final
            continue
        shutil.rmtree(path, ignore_errors=True)
    return restored


def fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def sha256_file(path: Path) -> str:
    with open(path, "rb") as fh:
        return _sha256_fh(fh)


def _sha256_fh(fh: Any) -> str:
    h = hashlib.sha256()
    for block in iter(lambda: fh.read(1 << 20), b""):
        h.update(block)
    return h.hexdigest()


def write_manifest(
    run_dir: Path, durable: bool = True, written: dict[str, tuple[int, str]] | None = None
) -> dict[str, Any]:
    """Write manifest.json for every regular file in run_dir (durable: fsyncing each, and the directory); return it.
    written: {name: (size, sha256)} of files whose bytes the caller has just written and hashed; they are not
    read back unless durable (which opens every file to fsync it)."""
    files = {}
    with os.scandir(run_dir) as it:
        names = sorted(e.name for e in it if e.name != MANIFEST and e.is_file(follow_symlinks=False))
    for name in names:
        path = run_dir / name
        if not durable and written and name in written:
            files[name] = {"size": written[name][0], "sha256": written[name][1]}
            continue
        with open(path, "rb") as fh:
            if durable:
                os.fsync(fh.fileno())
            files[path.name] = {"size": os.fstat(fh.fileno()).st_size, "sha256": _sha256_fh(fh)}
    body = {"version": 1, "files": files}
    with open(run_dir / MANIFEST, "w") as fh:
        fh.write(json.dumps(body, indent=1) + "\n")
        fh.flush()
        if durable:
            os.fsync(fh.fileno())
    if durable:
        fsync_dir(run_dir)
    return body


def verify_manifest(run_dir: Path, hashes: bool = True) -> str:
    """'' if every file the manifest lists is there with its size (and hash); else the first problem."""
    try:
        body = json.loads((run_dir / MANIFEST).read_text())
        files = body["files"]
        assert isinstance(files, dict)
    except FileNotFoundError:
        return "no manifest.json"
    except (OSError, ValueError, KeyError, TypeError, AssertionError):
        return "manifest.json is unreadable"
    for name, entry in files.items():
        path = run_dir / name
        try:
            if path.is_symlink() or not path.is_file():
                return f"{name} is missing"
            size = path.stat().st_size
            if size != entry["size"]:
                return f"{name} has {size} bytes, the manifest says {entry['size']}"
            if hashes and sha256_file(path) != entry["sha256"]:
                return f"{name} does not match its SHA-256 in the manifest"
        except (OSError, KeyError, TypeError):
            return f"{name} is unreadable"
    return ""
