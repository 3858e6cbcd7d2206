"""The sweep summary written without pandas (icelab.store.summary_table) is what pandas wrote: the same CSV text
and the same table read back from the Parquet file, for every column kind a sweep produces."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from icelab.store import summary_table


def _pandas(rows, tmp_path):
    """The previous writer: pd.DataFrame(rows), mixed object columns as text, to_parquet and to_csv. One
    difference, on purpose: a row without a key is None here (empty), where pandas made it NaN and a text
    column then said "nan"."""
    names = list(summary_table.columns(rows))
    frame = pd.DataFrame([{k: r.get(k) for k in names} for r in rows])
    for col in frame.columns:
        if frame[col].dtype == object:
            kinds = {type(v) for v in frame[col] if v is not None}
            if len(kinds) > 1 or kinds - {str}:
                frame[col] = frame[col].map(lambda v: None if v is None else str(v))
    frame.to_parquet(tmp_path / "want.parquet", index=False)
    return frame.to_csv(index=False)


ROWS = [
    {"run_id": "a-1", "status": "completed", "reason": "", "seed": 0, "delta_bar": 5.6, "m.rms": 0.013205, "m.ok": True,
     "m.none": None, "m.t_fail_s": None, "m.big": 6568.100190690707, "m.tiny": 1e-05, "m.inf": math.inf},
    {"run_id": "a-2", "status": "diverged", "reason": 'alpha 31.5 deg left the table, "quoted"', "seed": 1,
     "delta_bar": 17, "m.rms": float("nan"), "m.ok": False, "m.none": None, "m.t_fail_s": 0.72, "m.big": 1e16,
     "m.tiny": np.float64(2.5e-300), "m.inf": -math.inf, "m.mixed": 3},
    {"run_id": "a-3", "status": "failed", "reason": "x,y", "seed": 2, "delta_bar": "56.4rad", "m.ok": True,
     "m.none": None, "m.t_fail_s": 3, "m.mixed": "three", "m.only_here": 7},
]  # fmt: skip


@pytest.mark.parametrize("n", [1, 2, 3])
def test_the_summary_is_what_pandas_wrote(tmp_path, n):
    rows = ROWS[:n]
    want_csv = _pandas(rows, tmp_path)
    cols = summary_table.columns(rows)
    assert summary_table.to_csv(cols) == want_csv
    summary_table.write_parquet(cols, tmp_path / "got.parquet")
    got, want = pd.read_parquet(tmp_path / "got.parquet"), pd.read_parquet(tmp_path / "want.parquet")
    pd.testing.assert_frame_equal(got, want)


def test_column_kinds():
    k = summary_table.kind
    assert (k([None, None]), k([True, False]), k([True, None]), k([1, 2]), k([1, None])) == (
        "null", "bool", "text", "int", "float")  # fmt: skip
    assert (k([1, 2.5]), k([1.0, float("nan")]), k(["a", None]), k([1, "a"]), k([True, 1])) == (
        "float", "float", "text", "text", "text")  # fmt: skip


def test_writing_the_summary_imports_no_pandas(tmp_path):
    import json
    import subprocess
    import sys

    code = (
        "import sys, json\n"
        "from pathlib import Path\n"
        "from icelab.store import summary_table\n"
        "cols = summary_table.columns(json.loads(sys.argv[2]))\n"
        "summary_table.write_parquet(cols, Path(sys.argv[1]))\n"
        "summary_table.to_csv(cols)\n"
        "print('pandas' in sys.modules)\n"
    )
    rows = json.dumps([{k: v for k, v in r.items() if not isinstance(v, float) or math.isfinite(v)} for r in ROWS])
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "s.parquet"), rows], capture_output=True, text=True
    )
    assert out.stdout.strip() == "False", out.stderr
