"""Aero file format: loader, validator messages, and the shipped surrogate's reproducibility."""

from __future__ import annotations

import numpy as np
import pytest

from icelab.aero import AeroFileError, load_tables
from icelab.aero.build_surrogate import build
from icelab.aero.tables import save_tables, surrogate_path


@pytest.fixture(scope="module")
def arrays():
    return load_tables("surrogate").arrays


def _write(tmp_path, arrays, **changes):
    data = {**arrays, **changes}
    for k in [k for k, v in changes.items() if v is None]:
        del data[k]
    path = tmp_path / "bad.npz"
    np.savez(path, **data)
    return path


def _one_line_error(path, fragment):
    with pytest.raises(AeroFileError) as exc:
        load_tables(path)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(f"aero file {path}: ")
    assert fragment in msg, msg
    assert isinstance(exc.value, ValueError)


def test_surrogate_loads_and_is_labelled():
    t = load_tables("surrogate")
    assert "SURROGATE, not the real ICE data" in t.provenance
    assert t.source == str(surrogate_path())
    assert surrogate_path().stat().st_size < 2 * 1024**2


def test_missing_file(tmp_path):
    _one_line_error(tmp_path / "nope.npz", "no such file")


def test_not_an_npz(tmp_path):
    path = tmp_path / "text.npz"
    path.write_text("alpha,beta\n1,2\n")
    _one_line_error(path, "not an .npz archive (no zip header)")
    npy = tmp_path / "single.npy"
    np.save(npy, np.zeros(3))
    _one_line_error(npy, "not an .npz archive")


@pytest.mark.parametrize(
    "changes, fragment",
    [
        ({"inc__amt_l": None}, "missing array 'inc__amt_l'"),
        ({"base": np.zeros((6, 3, 3))}, "array 'base' must be float with shape"),
        ({"format_version": np.array(99)}, "format_version must be the integer 1"),
        ({"angle_unit": np.array("rad")}, "angle_unit must be 'deg'"),
        ({"alpha_deg": np.arange(17.0)[::-1].copy()}, "strictly increasing"),
        ({"beta_deg": np.linspace(-8.0, 10.0, 9)}, "symmetric about 0"),
        ({"delta_deg__ssd_l": np.linspace(0.0, 50.0, 7)}, "must cover the limits"),
        ({"effector_names": np.array(["a", "b"])}, "'effector_names' must be"),
        ({"inter__ssd_l__bogus": np.zeros((6, 17, 7, 13))}, "inter__<effector>__<effector>"),
    ],
)
def test_malformed_arrays(tmp_path, arrays, changes, fragment):
    _one_line_error(_write(tmp_path, arrays, **changes), fragment)


def test_non_finite(tmp_path, arrays):
    bad = arrays["inc__elevon_l"].copy()
    bad[0, 0, 0, 0] = np.nan
    _one_line_error(_write(tmp_path, arrays, inc__elevon_l=bad), "non-finite")


def test_shipped_file_is_reproduced_by_generator(tmp_path, arrays):
    """Regenerate to a temp path; every array except the dated provenance must be identical."""
    out = tmp_path / "regen.npz"
    save_tables(build(), out)
    regen = load_tables(out).arrays
    assert sorted(regen) == sorted(arrays)
    drifted = [k for k in arrays if k != "provenance" and not np.array_equal(arrays[k], regen[k])]
    assert not drifted, f"arrays differ from the generator, rerun python -m icelab.aero.build_surrogate: {drifted}"
