"""The sweep summary's table (rows of params and scalar metrics) as Parquet and CSV without pandas (~0.25 s of
import in a run process), with pandas' reading of the same rows: ``pd.DataFrame(rows)`` with mixed-type
columns turned to text, then ``to_parquet`` / ``to_csv(index=False)`` (tests/test_summary_table.py). A row
without a key reads as missing (empty); pandas wrote "nan" for it in a text column.

Column kinds, as pandas infers them: all missing (null); bools without a gap (bool); ints without a gap (int64);
ints and floats, or ints with a gap (float64, a gap is NaN); text, or any other mix (string, each value as str).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

NULL, BOOL, INT, FLOAT, TEXT = "null", "bool", "int", "float", "text"


def columns(rows: list[dict[str, Any]]) -> dict[str, list[Any]]:
    """Every key of the rows in first-seen order, each with one value per row (None where a row lacks it)."""
    names: dict[str, None] = {}
    for row in rows:
        names.update(dict.fromkeys(row))
    return {name: [row.get(name) for row in rows] for name in names}


def _category(v: Any) -> type:
    for t in (bool, int, float, str):  # bool before int; numpy floats are floats
        if isinstance(v, t):
            return t
    return object


def kind(values: list[Any]) -> str:
    present = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    types = {_category(v) for v in present}
    gap = len(present) < len(values)
    if not types:
        return FLOAT if any(isinstance(v, float) for v in values) else NULL
    if types == {bool} and not gap:
        return BOOL
    if types == {int} and not gap:
        return INT
    if types <= {int, float}:
        return FLOAT
    return TEXT


def typed(values: list[Any], k: str) -> list[Any]:
    if k == FLOAT:
        return [math.nan if v is None else float(v) for v in values]
    if k == TEXT:
        return [None if v is None else str(v) for v in values]
    return values


def _cell(v: Any, k: str) -> str:
    if v is None or (k == FLOAT and math.isnan(v)):
        return ""
    return repr(v) if k == FLOAT else str(v)


def to_csv(cols: dict[str, list[Any]]) -> str:
    kinds = {name: kind(vals) for name, vals in cols.items()}
    vals = {name: typed(v, kinds[name]) for name, v in cols.items()}
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(cols)
    n = len(next(iter(cols.values()), []))
    for i in range(n):
        w.writerow([_cell(vals[name][i], kinds[name]) for name in cols])
    return out.getvalue()


def write_parquet(cols: dict[str, list[Any]], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    kinds = [kind(vals) for vals in cols.values()]
    arrays = [_arrow(typed(vals, k), k) for vals, k in zip(cols.values(), kinds, strict=True)]
    pq.write_table(pa.table(arrays, names=list(cols)), path)


def _arrow(values: list[Any], k: str) -> Any:
    """An Arrow array of one column from its buffers (pa.array imports pandas: ~0.25 s); a NaN float is null,
    as pandas writes it."""
    import numpy as np
    import pyarrow as pa

    n = len(values)
    if k == NULL:
        return pa.nulls(n)
    if k == FLOAT:
        x = np.array(values, dtype=np.float64)
        valid = ~np.isnan(x)
        return pa.Array.from_buffers(pa.float64(), n, [_bitmap(valid), pa.py_buffer(x)], int(n - valid.sum()))
    if k == INT:
        return pa.Array.from_buffers(pa.int64(), n, [None, pa.py_buffer(np.array(values, dtype=np.int64))])
    if k == BOOL:
        return pa.Array.from_buffers(pa.bool_(), n, [None, _bits(np.array(values, dtype=bool))])
    valid = np.array([v is not None for v in values], dtype=bool)
    data = [v.encode() if v is not None else b"" for v in values]
    offsets = np.zeros(n + 1, dtype=np.int32)
    np.cumsum([len(b) for b in data], out=offsets[1:])
    buffers = [_bitmap(valid), pa.py_buffer(offsets), pa.py_buffer(b"".join(data))]
    return pa.Array.from_buffers(pa.string(), n, buffers, int(n - valid.sum()))


def _bits(bits: Any) -> Any:
    """Arrow's bit-packed, least-significant-bit-first buffer of a bool array."""
    import numpy as np
    import pyarrow as pa

    return pa.py_buffer(np.packbits(bits, bitorder="little"))


def _bitmap(valid: Any) -> Any:
    """The validity buffer: None when every value is there."""
    return None if valid.all() else _bits(valid)
