"""Issue 28, item 4: control characters (C0, DEL, C1) and non-UTF-8 bytes are refused in overrides at compose
time, and escaped wherever stored text is printed (icelab list, icelab show) or rendered (pages); JSON output is
strict JSON."""

import json

import pytest
from faults import fake_cli  # noqa: F401 (fake_cli is the cli fixture)
from report_synth import synth_run, write_run_dir

from icelab.composition.compose import ConfigError, compose_config

pytestmark = pytest.mark.reliability
SHORT = "sim.duration_s=0.2"
OSC52 = "\x1b]52;c;aGk=\x07"  # writes the clipboard of the terminal that prints it
RAW = ("\x1b", "\x07", "\x7f", "\x9b", "\x85", "\x00", "\udcff")


@pytest.mark.parametrize(
    "value",
    [f"+note={OSC52}", "+note=a\x00b", "+note=\x7f", "+note=a\x9b31m", "+note=\x85", "seed=1\t", "+note=a\udcff"],
    ids=["OSC 52", "NUL", "DEL", "C1 CSI", "C1 NEL", "tab", "non-UTF-8 byte"],
)
@pytest.mark.parametrize("sweep", [False, True], ids=["run", "sweep"])
def test_an_unprintable_override_is_refused_before_anything_is_written(cli, tmp_path, value, sweep):
    args = ("run", "sim1", "-m", SHORT, "seed=0,1", value) if sweep else ("run", "sim1", SHORT, value)
    res = cli(*args)
    assert res.exit_code == 2, res.output
    (line,) = res.stderr.strip().splitlines()
    assert "overrides are printable text" in line and not any(c in line for c in RAW), repr(line)
    assert not (tmp_path / "runs").exists()
    with pytest.raises(ConfigError, match="printable"):
        compose_config("sim1", [value])


def _strings(obj):
    if isinstance(obj, dict):
        obj = list(obj.values())
    if isinstance(obj, list):
        return [s for v in obj for s in _strings(v)]
    return [obj] if isinstance(obj, str) else []


def test_stored_control_characters_are_escaped_in_list_show_and_pages(cli, tmp_path):
    run = synth_run("adp", n=50)
    run.metrics["note"] = OSC52 + "\x9b31m\x7f"
    hostile = f"+note={OSC52}"
    run_id = "sim1-adp-0123456789"
    write_run_dir(tmp_path / "runs", run, run_id, overrides=[hostile])  # another user's store
    outputs = {}
    readers = (("list",), ("list", "--all"), ("list", "--json"), ("list", "--csv"))
    for args in (*readers, ("show", run_id), ("show", run_id, "--json")):
        res = cli(*args)
        assert res.exit_code == 0, res.output
        outputs[" ".join(args)] = res.stdout
    res = cli("report", run_id)
    assert res.exit_code == 0, res.output
    for page in (f"run-{run_id}.html", "runs.html"):
        outputs[page] = (tmp_path / "reports" / page).read_text(encoding="utf-8")
    for name, text in outputs.items():
        assert not any(c in text for c in RAW), (name, [c for c in RAW if c in text])
        if "--json" in name:  # JSON escapes: the string reads back unchanged
            assert any(OSC52 in v for v in _strings(json.loads(text))), name
        else:
            assert "\\x1b]52;c;aGk=\\x07" in text, name


def _refuse(constant):
    raise ValueError(f"not strict JSON: {constant}")


def test_show_json_is_strict_json(cli, tmp_path):
    run = synth_run("adp", n=50)
    run.metrics.update(ctrl_time_mean_us=float("nan"), W_final=[1.0, float("inf")], nested={"x": float("-inf")})
    write_run_dir(tmp_path / "runs", run, "sim1-adp-0123456789")
    res = cli("show", "sim1-adp-0123456789", "--json")
    assert res.exit_code == 0, res.output
    metrics = json.loads(res.stdout, parse_constant=_refuse)["metrics"]
    assert metrics["ctrl_time_mean_us"] is None and metrics["W_final"] == [1.0, None]
    assert metrics["nested"] == {"x": None}
