"""docs/reliability.md lists every test marked `reliability`, with its number of cases, and the totals."""

import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reliability.md"


def collected() -> Counter:
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-o", "addopts=", "-m", "reliability", "tests"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    return Counter(line.split("[")[0] for line in out.splitlines() if "::" in line)


def documented() -> Counter:
    rows = re.findall(r"^\| `(tests/[^`]+)` \| (\d+) \|", DOC.read_text(), re.M)
    return Counter({name: int(n) for name, n in rows})


def test_the_doc_lists_every_reliability_test_with_its_cases():
    got, doc = collected(), documented()
    assert got, "no reliability tests collected"
    assert doc == got, {"missing from the doc": dict(got - doc), "not in the suite": dict(doc - got)}
    total = re.search(r"Total: (\d+) tests, (\d+) cases\.", DOC.read_text())
    assert total and (int(total[1]), int(total[2])) == (len(got), sum(got.values()))
