"""Issue 12, item 4: hostile .npz files are refused from the archive's headers, before decompressing."""

import io
import time
import zipfile

import numpy as np
import pytest
from typer.testing import CliRunner

from icelab.aero import tables
from icelab.aero.tables import AeroFileError, load_tables, surrogate_path
from icelab.cli.main import app

pytestmark = pytest.mark.reliability


def _archive(path, extra: dict[str, bytes]):
    """The shipped tables plus extra raw members (name -> bytes)."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for k, v in np.load(surrogate_path()).items():
            buf = io.BytesIO()
            np.save(buf, v)
            zf.writestr(f"{k}.npy", buf.getvalue())
        for name, data in extra.items():
            zf.writestr(name, data)
    return path


def _npy_header(shape, descr="<f8"):
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": descr, "fortran_order": False, "shape": shape})
    return buf.getvalue()


def test_a_zip_bomb_is_refused_from_the_zip_directory(tmp_path, monkeypatch):
    """Scaled down: the limit at 2 MiB and 8 MiB of zeros (the issue's was 3 GiB in 3.7 MB)."""
    monkeypatch.setattr(tables, "MAX_TOTAL_BYTES", 2 * 2**20)
    zeros = _npy_header((2**20,)) + b"\0" * 2**23
    path = _archive(tmp_path / "bomb.npz", {"CX_big.npy": zeros})
    assert path.stat().st_size < 700_000  # the shipped tables (0.6 MB) and 8 MiB of zeros
    inflated = []
    real_open = zipfile.ZipFile.open
    monkeypatch.setattr(zipfile.ZipFile, "open", lambda *a, **k: inflated.append(a[1]) or real_open(*a, **k))
    with pytest.raises(AeroFileError, match="bytes uncompressed"):
        load_tables(path)
    assert inflated == []  # refused before any member was opened


def test_an_npy_header_larger_than_its_member_is_refused(tmp_path):
    """A header claiming 3 GiB over a few bytes of data: refused from the header, nothing allocated."""
    path = _archive(tmp_path / "liar.npz", {"CX_big.npy": _npy_header((3 * 2**27,)) + b"\0" * 64})
    t0 = time.perf_counter()
    with pytest.raises(AeroFileError, match=r"is 3,221,225,472 bytes"):
        load_tables(path)
    assert time.perf_counter() - t0 < 2


@pytest.mark.parametrize(
    "member, data, match",
    [
        ("x.npy", _npy_header((3,), descr="|O") + b"\0" * 24, "numbers or text only"),
        ("evil.txt", b"hello", "is not an .npy array"),
        ("x.npy", b"\x93NUMPY\x01\x00" + b"\xff\x7f" + b"{" * 64, "not a readable .npz"),
    ],
    ids=["object dtype", "not npy", "broken header"],
)
def test_hostile_members_are_refused(tmp_path, member, data, match):
    with pytest.raises(AeroFileError, match=match):
        load_tables(_archive(tmp_path / "h.npz", {member: data}))


def test_the_cli_refuses_a_bomb_in_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = _archive(tmp_path / "liar.npz", {"CX_big.npy": _npy_header((3 * 2**27,)) + b"\0" * 64})
    res = CliRunner().invoke(app, ["run", "sim1", f"aircraft.aero_db={path}", "sim.duration_s=0.2"])
    assert res.exit_code == 2
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith("error: aircraft.aero_db: aero file") and not (tmp_path / "runs").exists()


def test_the_shipped_tables_pass_the_header_check():
    tables.check_archive(surrogate_path())
