"""MCAP/Rerun logs: channels, units, metadata; replay from MCAP alone; SIGTERM and divergence keep the log."""

import json
import signal
import subprocess
import sys
import time

import numpy as np

from mjfriction import run_scenario
from mjfriction.cli import main
from mjfriction.sinks.mcap_sink import read_mcap


def test_mcap_channels_units_and_metadata(tmp_path, scenario_path):
    r = run_scenario(scenario_path("p1_observer"), ["run.duration=3.0"], out_dir=tmp_path)
    d = read_mcap(tmp_path / "run.mcap")
    assert set(d.signals) >= {"/state/true", "/state/measured", "/command", "/friction/true", "/friction/estimate",
                              "/friction/mode", "/pose", "/reference"}
    assert d.units["/state/true"]["x"] == "m" and d.units["/command"]["U"] == "N"
    resolved = json.loads(d.metadata["scenario"]["resolved_json"])
    assert resolved["friction"]["law"] == "tustin" and "mujoco" in d.metadata["versions"]
    assert d.metadata["run"]["status"] == "ok"
    np.testing.assert_array_equal(d["/state/true"]["x"], r.signal("/state/true", "x"))  # lossless JSON floats


def test_replay_from_mcap_alone(tmp_path, scenario_path):
    run_scenario(scenario_path("p1_pid"), ["run.duration=2.0", "outputs.rerun=false", "outputs.plots=false"],
                 out_dir=tmp_path)
    assert not (tmp_path / "run.rrd").exists()
    assert main(["replay", str(tmp_path), "--save", str(tmp_path / "replay.rrd")]) == 0
    assert (tmp_path / "replay.rrd").stat().st_size > 1000


def test_sigterm_leaves_readable_mcap(tmp_path, scenario_path):
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "mjfriction.cli", "run", str(scenario_path("p1_observer")),
                          "--set", "run.duration=1000.0", "--out", str(out), "--no-progress"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for _ in range(200):  # wait until the run is under way
        if (out / "run.mcap").exists() and (out / "run.mcap").stat().st_size > 20000:
            break
        time.sleep(0.1)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 1 and "interrupted by SIGTERM" in err and "run.mcap" in err
    d = read_mcap(out / "run.mcap")
    t = d["/state/true"]["t"]
    assert len(t) > 10 and t[-1] < 1000.0 and d.metadata["run"]["status"] == "interrupted"


def test_divergence_stops_with_message_and_keeps_log(tmp_path, scenario_path, capsys):
    code = main(["run", str(scenario_path("p1_pid")), "--set", "controller.kp=1e300", "--set", "controller.kd=1e300",
                 "--out", str(tmp_path), "--no-progress"])
    assert code == 1
    assert "diverged" in capsys.readouterr().err
    d = read_mcap(tmp_path / "run.mcap")
    assert d.metadata["run"]["status"] == "diverged" and len(d["/state/true"]["t"]) >= 1


def test_record_stopped_mid_sample_keeps_whole_samples(scenario_path):
    """A signal can stop a run between two groups of one sample: the record is trimmed, metrics still work."""
    from mjfriction.analysis.metrics import summarize
    from mjfriction.runner import run_scenario
    from mjfriction.sinks.recorder import GROUPS, Recorder

    res = run_scenario(scenario_path("p1_observer"), ["run.duration=1.0"], write=False)
    assert {len(res.data.signals[g]["t"]) for g in res.data.signals} == {101}
    rec = Recorder.__new__(Recorder)  # an in-memory record with one group one sample ahead
    rec.units = res.data.units
    rec._names = {g: list(u) for g, u in res.data.units.items()}
    rec._rows = {g: [list(r) for r in zip(*(res.data.signals[g][n] for n in rec._names[g]))] for g in rec._names}
    first = next(g for g in GROUPS if g in rec._rows)
    rec._rows[first].append(list(rec._rows[first][-1]))
    d = rec.data()
    assert {len(d.signals[g]["t"]) for g in d.signals} == {101}
    assert summarize(d)[0]["samples"] == 101
