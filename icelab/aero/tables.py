"""Aerodynamic tables as data: the `.npz` format, its validator, loader and writer.

The format is documented array by array in docs/aero_format.md. Every table has 6 coefficient
channels first, in the order ``schema.COEFFS`` = (CL, CD, CY, Cl, Cm, Cn); angles are in degrees.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from icelab import schema

FORMAT_NAME = "icelab-aero"
FORMAT_VERSION = 1
DAMPING_NAMES = ("Clp", "Cmq", "Cnr", "Clr", "Cnp")  # per rad of p_hat, q_hat, r_hat
SURROGATE_FILE = "ice_surrogate_aero.npz"
_N_C = len(schema.COEFFS)
# Archive limits, checked from headers before decompressing (the shipped surrogate: 38 arrays, 1.2 MB)
MAX_MEMBERS, MAX_HEADER = 256, 10_000
MAX_ARRAY_BYTES, MAX_TOTAL_BYTES = 64 * 2**20, 256 * 2**20


class AeroFileError(ValueError):
    """A missing or malformed aero file; the message is one line: ``aero file <path>: <problem>``."""

    def __init__(self, path: str | Path, problem: str):
        self.path = str(path)
        self.problem = " ".join(str(problem).split())  # always one line
        super().__init__(f"aero file {self.path}: {self.problem}")


@dataclass(frozen=True, eq=False)
class AeroTables:
    """Validated tables (deg axes; coefficient channels first, order schema.COEFFS)."""

    alpha_deg: np.ndarray  # (na,)
    beta_deg: np.ndarray  # (nb,)
    delta_deg: tuple[np.ndarray, ...]  # 11 axes, schema.EFFECTORS order
    base: np.ndarray  # (6, na, nb)
    increments: tuple[np.ndarray, ...]  # 11 x (6, na, nb, nd_i)
    interactions: tuple[tuple[int, int, np.ndarray], ...]  # (i_a, i_b, (6, na, nd_a, nd_b))
    damping: np.ndarray  # (5, na): DAMPING_NAMES, per rad
    provenance: str
    source: str

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """The file's arrays by name (what `save_tables` writes)."""
        out = {
            "format_name": np.array(FORMAT_NAME),
            "format_version": np.array(FORMAT_VERSION, dtype=np.int64),
            "provenance": np.array(self.provenance),
            "coeff_names": np.array(schema.COEFFS),
            "effector_names": np.array(schema.EFFECTORS),
            "damping_names": np.array(DAMPING_NAMES),
            "angle_unit": np.array("deg"),
            "damping_unit": np.array("per_rad"),
            "alpha_deg": self.alpha_deg,
            "beta_deg": self.beta_deg,
            "base": self.base,
            "damping": self.damping,
        }
        for name, ax, inc in zip(schema.EFFECTORS, self.delta_deg, self.increments, strict=True):
            out[f"delta_deg__{name}"] = ax
            out[f"inc__{name}"] = inc
        for ia, ib, tab in self.interactions:
            out[f"inter__{schema.EFFECTORS[ia]}__{schema.EFFECTORS[ib]}"] = tab
        return out


def surrogate_path() -> Path:
    """Path of the shipped surrogate file (inside the installed package)."""
    return Path(str(resources.files("icelab") / "data" / SURROGATE_FILE))


def save_tables(tables: AeroTables, path: str | Path) -> None:
    """Write `tables` as a compressed `.npz` (no pickled objects)."""
    np.savez_compressed(path, **tables.arrays)


def load_tables(source: str | Path = "surrogate") -> AeroTables:
    """Load and validate tables from ``"surrogate"`` (the shipped file) or a path; raises AeroFileError."""
    path = surrogate_path() if str(source) == "surrogate" else Path(source)
    if path.is_dir():
        raise AeroFileError(path, "is a directory, not an .npz file")
    if not path.is_file():
        raise AeroFileError(path, "no such file")
    with open(path, "rb") as fh:
        if fh.read(4) != b"PK\x03\x04":  # every .npz is a zip archive
            raise AeroFileError(path, "not an .npz archive (no zip header)")
    check_archive(path)
    try:
        z = np.load(path, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise AeroFileError(path, "not an .npz archive (a single .npy array?)")
        with z:
            data = {k: z[k] for k in z.files}
    except AeroFileError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise AeroFileError(path, f"not a readable .npz archive ({type(exc).__name__}: {exc})") from None
    except MemoryError:
        raise AeroFileError(path, "its arrays do not fit in memory") from None
    return validate(data, path)


def check_archive(path: Path) -> None:
    """Refuse an archive from its headers alone, before anything is decompressed: member names, the
    uncompressed sizes the zip directory states, and each .npy header (dtype, shape, bytes). Only the first
    bytes of each member (its .npy header) are inflated. Raises AeroFileError."""
    try:
        with zipfile.ZipFile(path) as zf:
            infos = zf.infolist()
            if len(infos) > MAX_MEMBERS:
                raise AeroFileError(path, f"{len(infos)} members in the archive (at most {MAX_MEMBERS})")
            total = sum(i.file_size for i in infos)
            if total > MAX_TOTAL_BYTES:
                raise AeroFileError(path, f"{total:,} bytes uncompressed (at most {MAX_TOTAL_BYTES:,})")
            for info in infos:
                _check_member(zf, info, path)
    except AeroFileError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise AeroFileError(path, f"not a readable .npz archive ({type(exc).__name__}: {exc})") from None


def _check_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path) -> None:
    if not info.filename.endswith(".npy") or "/" in info.filename or info.is_dir():
        raise AeroFileError(path, f"archive member {info.filename!r} is not an .npy array")
    with zf.open(info) as fh:  # inflates only what is read: the magic and the header
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(fh, max_header_size=MAX_HEADER)
        else:
            shape, _, dtype = np.lib.format.read_array_header_2_0(fh, max_header_size=MAX_HEADER)
    name = info.filename[:-4]
    if dtype.hasobject or dtype.kind not in "fiubU":
        raise AeroFileError(path, f"array '{name}' has dtype {dtype} (numbers or text only)")
    nbytes = int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
    if nbytes > MAX_ARRAY_BYTES or nbytes > info.file_size:
        raise AeroFileError(
            path,
            f"array '{name}' {dtype} {shape} is {nbytes:,} bytes (the archive says "
            f"{info.file_size:,}; at most {MAX_ARRAY_BYTES:,})",
        )


def _need(data: dict, path, name: str) -> np.ndarray:
    if name not in data:
        raise AeroFileError(path, f"missing array '{name}'")
    return data[name]


def _text(data: dict, path, name: str) -> str:
    a = _need(data, path, name)
    if a.dtype.kind != "U" or a.ndim != 0:
        raise AeroFileError(path, f"'{name}' must be a 0-d string array")
    return str(a)


def _names(data: dict, path, name: str, expected: tuple[str, ...]) -> None:
    a = _need(data, path, name)
    if a.dtype.kind != "U" or tuple(a.tolist()) != tuple(expected):
        raise AeroFileError(path, f"'{name}' must be {list(expected)}, got {a.tolist()}")


def _axis(data: dict, path, name: str, min_len: int = 4) -> np.ndarray:
    a = _need(data, path, name)
    if a.dtype.kind != "f" or a.ndim != 1 or a.size < min_len:
        raise AeroFileError(path, f"axis '{name}' must be a 1-d float array of >= {min_len} points")
    a = np.ascontiguousarray(a, dtype=np.float64)
    if not np.all(np.isfinite(a)) or not np.all(np.diff(a) > 0):
        raise AeroFileError(path, f"axis '{name}' must be finite and strictly increasing")
    return a


def _table(data: dict, path, name: str, shape: tuple[int, ...]) -> np.ndarray:
    a = _need(data, path, name)
    if a.dtype.kind != "f" or a.shape != shape:
        raise AeroFileError(path, f"array '{name}' must be float with shape {shape}, got {a.dtype} {a.shape}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise AeroFileError(path, f"array '{name}' has non-finite values")
    return a


def validate(data: dict[str, np.ndarray], path: str | Path = "<memory>") -> AeroTables:
    """Check names, version, units, axes and shapes; return AeroTables or raise AeroFileError."""
    if _text(data, path, "format_name") != FORMAT_NAME:
        raise AeroFileError(path, f"format_name is not '{FORMAT_NAME}'")
    ver = _need(data, path, "format_version")
    if ver.dtype.kind not in "iu" or ver.ndim != 0 or int(ver) != FORMAT_VERSION:
        raise AeroFileError(path, f"format_version must be the integer {FORMAT_VERSION}, got {ver!r}")
    provenance = _text(data, path, "provenance")
    _names(data, path, "coeff_names", schema.COEFFS)
    _names(data, path, "effector_names", schema.EFFECTORS)
    _names(data, path, "damping_names", DAMPING_NAMES)
    if _text(data, path, "angle_unit") != "deg":
        raise AeroFileError(path, "angle_unit must be 'deg'")
    if _text(data, path, "damping_unit") != "per_rad":
        raise AeroFileError(path, "damping_unit must be 'per_rad'")
    alpha, beta = _axis(data, path, "alpha_deg"), _axis(data, path, "beta_deg")
    if not np.allclose(beta, -beta[::-1], rtol=0, atol=1e-12):
        raise AeroFileError(path, "axis 'beta_deg' must be symmetric about 0 (left/right mirror)")
    na, nb = alpha.size, beta.size
    deltas, incs = [], []
    for i, name in enumerate(schema.EFFECTORS):
        ax = _axis(data, path, f"delta_deg__{name}")
        lo, hi = schema.EFFECTOR_MIN_DEG[i], schema.EFFECTOR_MAX_DEG[i]
        if ax[0] > lo or ax[-1] < hi:
            raise AeroFileError(path, f"axis 'delta_deg__{name}' must cover the limits {lo}..{hi} deg")
        deltas.append(ax)
        incs.append(_table(data, path, f"inc__{name}", (_N_C, na, nb, ax.size)))
    inters = []
    for key in sorted(k for k in data if k.startswith("inter__")):
        parts = key.split("__")
        if len(parts) != 3 or parts[1] not in schema.EFFECTORS or parts[2] not in schema.EFFECTORS:
            raise AeroFileError(path, f"'{key}' must be named inter__<effector>__<effector>")
        ia, ib = schema.EFFECTORS.index(parts[1]), schema.EFFECTORS.index(parts[2])
        if ia == ib:
            raise AeroFileError(path, f"'{key}' pairs an effector with itself")
        shape = (_N_C, na, deltas[ia].size, deltas[ib].size)
        inters.append((ia, ib, _table(data, path, key, shape)))
    return AeroTables(
        alpha_deg=alpha,
        beta_deg=beta,
        delta_deg=tuple(deltas),
        base=_table(data, path, "base", (_N_C, na, nb)),
        increments=tuple(incs),
        interactions=tuple(inters),
        damping=_table(data, path, "damping", (len(DAMPING_NAMES), na)),
        provenance=provenance,
        source=str(path),
    )
