"""MCAP/Rerun logs: channels, units, metadata; replay from MCAP alone; SIGTERM and divergence keep the log."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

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
    assert d.metadata["scenario"]["file"] == "p1_observer.toml"  # its name: no local path in a shared file
    from mcap.reader import make_reader

    with open(tmp_path / "run.mcap", "rb") as f:  # every field a schema declares is required (was: none)
        schemas = {s.name: json.loads(s.data) for s in make_reader(f).get_summary().schemas.values()}
    state = schemas["/state/true"]
    assert state["required"] == list(state["properties"]) and "x" in state["required"]


def test_replay_from_mcap_alone(tmp_path, scenario_path):
    run_scenario(scenario_path("p1_pid"), ["run.duration=2.0", "outputs.rerun=false", "outputs.plots=false"],
                 out_dir=tmp_path)
    assert not (tmp_path / "run.rrd").exists()
    assert main(["replay", str(tmp_path), "--save", str(tmp_path / "replay.rrd")]) == 0
    assert (tmp_path / "replay.rrd").stat().st_size > 1000


@pytest.mark.slow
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


def _run_poisoned(poison, from_t: float):
    """p1_pid for 1 s with ``poison(data)`` applied by the plant after its own inputs (Plant.prescribe, after
    MuJoCo checked the step) from ``from_t`` on; its result."""
    from mjfriction.run.scenario import load_scenario

    sc = load_scenario("p1_pid", set={"run.duration": 1.0, "outputs.rerun": False, "outputs.plots": False})
    plant = sc.build_plant()
    own = plant.prescribe

    def prescribe(t):
        own(t)
        if t >= from_t - 1e-9:
            poison(plant)

    plant.prescribe = prescribe
    return run_scenario(sc, plant=plant)


@pytest.mark.parametrize("from_t, caught", [(0.5, "at t = 0.5 s: non-finite"), (1.0, "non-finite plant state")])
def test_a_state_the_plant_imposes_is_checked(from_t, caught):
    """A NaN the plant writes into qpos itself (Plant.prescribe, after MuJoCo checked the step), here the
    wagon's driver: mid-run the next period finds it (the command computed from it, or MuJoCo's check of
    the next step), and after the last step the loop does (the run does not end "ok" with a NaN in its final
    sample). Mutation caught: the end-of-run check dropped."""
    def driver_nan(plant):
        plant.data.qpos[plant._qx1] = float("nan")  # the driver: no sensor reads it

    res = _run_poisoned(driver_nan, from_t)
    assert res.status == "diverged" and caught in res.message, res.message


def test_a_non_finite_friction_state_stops_the_run_in_its_period():
    """MuJoCo checks qpos, qvel and qacc but not the activations (the friction states): a NaN state is found by
    the loop's own check in the period it appears, not left to poison the friction and MuJoCo's next checks.
    Mutation caught: the per-period check of ``data.act`` dropped (the run then ends on MuJoCo's warning)."""
    def state_nan(plant):
        assert plant.data.act.size == 1
        plant.data.act[0] = float("nan")

    res = _run_poisoned(state_nan, 0.5)
    assert res.status == "diverged" and "at t = 0.5 s" in res.message \
        and "non-finite plant state" in res.message, res.message


def test_divergence_stops_with_message_and_keeps_log(tmp_path, scenario_path, capsys):
    code = main(["run", str(scenario_path("p1_pid")), "--set", "controller.kp=1e300", "--set", "controller.kd=1e300",
                 "--out", str(tmp_path), "--no-progress"])
    assert code == 1
    assert "diverged" in capsys.readouterr().err
    d = read_mcap(tmp_path / "run.mcap")
    assert d.metadata["run"]["status"] == "diverged" and len(d["/state/true"]["t"]) >= 1


def test_recorder_columns_grow_and_blocks_cover_the_record(scenario_path, monkeypatch):
    """The record does not depend on the preallocated capacity (grown from 1 sample by doubling), and the
    blocks handed to a sink are ``batch`` rows each (the last one shorter), in order, and together the whole
    record. Mutations caught: a growth that drops or repeats rows; a block boundary off by one; a last
    partial block never handed over (what a stopped run would lose from its MCAP)."""
    import mjfriction.run.runner as runner
    from mjfriction.run.recorder import Recorder

    ref = run_scenario(scenario_path("p1_observer"), ["run.duration=1.0"], write=False).data
    blocks = []

    class Sink:
        def open(self, units, columns, metadata):
            self.columns = columns
            blocks.append(sorted(metadata))

        def write_block(self, rows):
            blocks.append(rows.copy())

        def finish(self, run):
            blocks.append(("finished", run["status"]))

    def small(*a, capacity, batch, metadata, **k):
        return Recorder(*a[:4], [Sink()], metadata=metadata, capacity=1, batch=7)
    monkeypatch.setattr(runner, "Recorder", small)
    got = run_scenario(scenario_path("p1_observer"), ["run.duration=1.0"], write=False).data
    assert set(got.signals) == set(ref.signals)
    for g, sig in ref.signals.items():
        assert list(got.signals[g]) == list(sig)
        for n, v in sig.items():
            np.testing.assert_array_equal(got.signals[g][n], v)
    # the recorder opens its sinks with the run's metadata and finishes them with the run's status
    assert blocks[0] == ["plant", "scenario", "versions"] and blocks[-1] == ("finished", "ok")
    assert [len(b) for b in blocks[1:-1]] == [7] * 14 + [3]  # 101 samples
    assert got.metadata["run"]["status"] == "ok" and "wall_time_s" in got.metadata["run"]
    rows = np.concatenate(blocks[1:-1])
    np.testing.assert_array_equal(rows[:, 0], ref["/state/true"]["t"])


def test_mcap_payloads_are_json_of_named_numbers_and_null(tmp_path):
    """A finite row's payload is exactly what ``json.dumps`` writes (the template path, names with a quote,
    a percent sign and a non-ASCII character included); NaN and infinities are written as null and read back
    as NaN. Mutations caught: a template that formats differently from json (``%s``, ``%.17g``), a name not
    escaped, a NaN written as the bare token NaN (not JSON)."""
    from mjfriction.sinks.mcap_sink import McapSink

    names = ["t", 'a"b', "50%", "µ"]
    rows = np.array([[0.0, 0.1, -0.0, 1e-300], [0.01, np.nan, np.inf, 2.0 / 3.0], [0.02, 1e308, -np.inf, 5.0]])
    sink = McapSink(tmp_path / "x.mcap", flush_every=2)
    sink.open({"/g": {n: "m" for n in names}}, {"/g": [0, 1, 2, 3]})
    sink.write_block(rows[:2])
    sink.write_block(rows[2:])
    sink.finish()
    from mcap.reader import make_reader

    with open(tmp_path / "x.mcap", "rb") as f:
        payloads = [m.data.decode() for _, _, m in make_reader(f).iter_messages()]
    assert payloads[0] == json.dumps(dict(zip(names, rows[0].tolist(), strict=True)))
    assert payloads[1] == json.dumps({"t": 0.01, 'a"b': None, "50%": None, "µ": 2.0 / 3.0})
    assert payloads[2] == json.dumps({"t": 0.02, 'a"b': 1e308, "50%": None, "µ": 5.0})
    back = read_mcap(tmp_path / "x.mcap")["/g"]
    np.testing.assert_array_equal(np.column_stack([back[n] for n in names]),
                                  np.where(np.isfinite(rows), rows, np.nan))


def _mcap_is_whole(path):
    """The file has its footer and every message reads back (make_reader, the strict reader)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        n = sum(1 for _ in reader.iter_messages())
        summary = reader.get_summary()
    assert summary is not None and n > 0
    return n


@pytest.mark.slow
@pytest.mark.parametrize("stage", ["writer", "post-processing"])
def test_signal_inside_the_writer_or_after_the_loop_keeps_a_whole_log(tmp_path, scenario_path, monkeypatch, stage):
    """SIGINT (and a second one at once) raised from inside McapSink.write_block, or from the Rerun writer after the
    loop: the run stops at a period boundary (or completes), and the MCAP has its footer, the summary and the
    other files are written. Mutation caught: a signal handled as an exception thrown into the writer (was:
    "I/O operation on closed file", no footer, no summary)."""
    import os
    import signal as sig

    from mjfriction.sinks import mcap_sink, rerun_sink

    calls = {"n": 0}
    if stage == "writer":
        orig = mcap_sink.McapSink.write_block

        def write_block(self, rows):
            calls["n"] += 1
            if calls["n"] in (2, 3):  # two signals in a row, the second while the first is handled
                os.kill(os.getpid(), sig.SIGINT)
            return orig(self, rows)
        monkeypatch.setattr(mcap_sink.McapSink, "write_block", write_block)
    else:
        orig_rr = rerun_sink.write_rerun

        def write_rerun(*a, **k):
            os.kill(os.getpid(), sig.SIGINT)
            return orig_rr(*a, **k)
        monkeypatch.setattr(rerun_sink, "write_rerun", write_rerun)
    res = run_scenario(scenario_path("p1_pid"), ["run.duration=5.0"], out_dir=tmp_path)
    assert res.stopped_by == "SIGINT"
    n = _mcap_is_whole(res.files["mcap"])
    assert {"summary", "rerun", "plot"} <= set(res.files) and all(p.exists() for p in res.files.values())
    if stage == "writer":
        assert res.status == "interrupted" and "SIGINT" in res.message and n < 9 * 501
    else:
        channels = len(res.data.signals) + ("/pose" in res.data.signals)  # and /tf, the poses as frame transforms
        assert res.status == "ok" and n == channels * 501


@pytest.mark.slow
def test_random_signals_never_corrupt_the_log(tmp_path, scenario_path):
    """SIGINT or SIGTERM at random moments of a CLI run (start-up, loop, files): every run folder left
    behind holds a whole MCAP (footer included), and no traceback is printed."""
    rng = np.random.default_rng(12)
    for i in range(6):
        out = tmp_path / f"o{i}"
        p = subprocess.Popen([sys.executable, "-m", "mjfriction", "run", str(scenario_path("p1_pid")), "--set",
                              "run.duration=20.0", "--out", str(out), "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(float(rng.uniform(0.3, 4.0)))
        p.send_signal(signal.SIGINT if i % 2 == 0 else signal.SIGTERM)
        _, err = p.communicate(timeout=120)
        assert "Traceback" not in err, err
        if (out / "run.mcap").exists() and p.returncode == 1 and "interrupted by" in err:
            _mcap_is_whole(out / "run.mcap")
            assert (out / "summary.json").exists()


_KILLED_RUN = Path(__file__).with_name("killed_run.py")


@pytest.mark.slow
@pytest.mark.parametrize("killed_after, flush_every", [(537, 50), (1, 50), (120, 1)])
def test_kill_9_loses_at_most_one_flush_interval(tmp_path, scenario_path, killed_after, flush_every):
    """kill -9 right after sample ``killed_after``: the MCAP (no footer) reads back as whole samples, every
    sample up to the last flush, bit-identical to an uninterrupted run, and loses fewer than ``flush_every``.
    Mutation caught: the file flushed without closing the MCAP chunk (a killed writer then lost the whole
    open chunk: 0.36 s of P1 in the issue's corpus), or a chunk closed mid-sample."""
    out = tmp_path / "run"
    p = subprocess.run([sys.executable, str(_KILLED_RUN), str(scenario_path("p1_pid")), str(out), str(killed_after),
                        str(flush_every)], capture_output=True, text=True, timeout=300)
    assert p.returncode == -signal.SIGKILL, p.stderr
    d = read_mcap(out / "run.mcap")
    kept = {g: len(v["t"]) for g, v in d.signals.items()}
    assert len(set(kept.values())) <= 1, kept  # whole samples only
    n = next(iter(kept.values()), 0)
    assert n == killed_after // flush_every * flush_every and killed_after - n < flush_every
    full = run_scenario(scenario_path("p1_pid"), ["run.duration=20.0"], write=False).data
    for g, sig in d.signals.items():
        for name, v in sig.items():
            np.testing.assert_array_equal(v, full.signals[g][name][:n])


@pytest.mark.parametrize("name", ["p1_observer", "p3_move"])
def test_the_final_sample_logs_the_command_computed_at_t_duration(name):
    """Every logged sample at time t holds the command computed from the measurement at t, the last one at
    t = duration too: a run of D seconds ends with the sample a run of D + T has at D (the same noise draw,
    observer update and command). Mutation caught: the final sample holding the previous period's command
    (it did: its /command was u(D - T))."""
    from mjfriction import run_scenario

    short = run_scenario(name, set={"run.duration": 2.0}, write=False)
    T = short.scenario.run.control_period
    long = run_scenario(name, set={"run.duration": 2.0 + T}, write=False)
    for group, cols in short.data.signals.items():
        k = len(cols["t"]) - 1
        assert cols["t"][k] == pytest.approx(2.0)
        for key, col in cols.items():
            assert col[k] == long.data.signals[group][key][k] or (col[k] != col[k]), (group, key)


def test_summary_has_its_schema_version_the_plant_and_the_friction(tmp_path):
    """summary.json (schema 1) and the MCAP's metadata carry the plant's parameters, its constants from the
    compiled model and every law's parameters, so that a log can be identified alone. Mutation caught: the
    constants of the default parameters instead of the run's, the friction table missing."""
    res = run_scenario("p1_pid", set={"run.duration": 0.1, "plant.mass": 2.5}, out=tmp_path / "r")
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["schema_version"] == 1 and s["plant"]["mass"] == 2.5 and s["plant_constants"]["m"] == 2.5
    assert s["friction"]["law"] == "tustin" and s["friction"]["alpha0"] == 8.0
    back = read_mcap(tmp_path / "r" / "run.mcap")
    constants = json.loads(back.metadata["plant"]["constants_json"])
    assert constants == s["plant_constants"] == res.summary["plant_constants"]


def test_read_run_refuses_what_holds_no_run_and_says_when_it_reads_less(tmp_path, scenario_path):
    """read_run of an empty, random or magic-only run.mcap: a ConfigError naming the file (was: a RunData with 0
    channels and status ''); a truncated MCAP: what it holds, an IncompleteRunWarning with the samples read and
    the status 'incomplete' (was: a shorter run with status '', without a word); a damaged run.npz beside a good
    MCAP: the MCAP's data (was: BadZipFile). Mutations caught: the empty check dropped, the sidecar's zip error
    not caught, the warning given on a whole file."""
    import warnings

    from mjfriction.errors import ConfigError
    from mjfriction.run.runner import read_run
    from mjfriction.sinks.mcap_sink import IncompleteRunWarning

    out = tmp_path / "run"
    run_scenario(scenario_path("p1_pid"), ["run.duration=2.0", "outputs.rerun=false", "outputs.plots=false"],
                 out_dir=out)
    whole = read_mcap(out / "run.mcap")
    n = len(whole["/state/true"]["t"])
    with warnings.catch_warnings():
        warnings.simplefilter("error", IncompleteRunWarning)
        assert len(read_run(out)["/state/true"]["t"]) == n  # a whole file: no warning
    (out / "run.npz").write_bytes((out / "run.npz").read_bytes()[:100])
    np.testing.assert_array_equal(read_run(out)["/state/true"]["x"], whole["/state/true"]["x"])
    for name, data in (("empty", b""), ("random", bytes(range(256)) * 40), ("magic", b"\x89MCAP0\r\n")):
        bad = tmp_path / name / "run.mcap"
        bad.parent.mkdir()
        bad.write_bytes(data)
        with pytest.raises(ConfigError, match=str(bad)):
            read_run(bad.parent)
    cut = tmp_path / "cut" / "run.mcap"
    cut.parent.mkdir()
    cut.write_bytes((out / "run.mcap").read_bytes()[: (out / "run.mcap").stat().st_size // 2])
    with pytest.warns(IncompleteRunWarning, match="samples read"):
        d = read_run(cut.parent)
    assert 0 < len(d["/state/true"]["t"]) < n and d.run["status"] == "incomplete"


def test_mujoco_s_warnings_go_to_logging_not_to_a_file_in_the_working_folder(tmp_path):
    """A state MuJoCo finds non-finite, in a fresh program that imported the testbed: the warning is a record of
    the ``mujoco`` logger (on stderr) and no MUJOCO_LOG.TXT appears in the working folder (was: MuJoCo's default
    handler wrote one beside the user's files). Mutation caught: the handler not installed."""
    code = ("import mujoco, numpy as np, mjfriction.plants\n"
            "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><joint type=\"hinge\"/>"
            "<geom size=\"0.1\"/></body></worldbody></mujoco>')\n"
            "d = mujoco.MjData(m); d.qvel[0] = np.nan; mujoco.mj_step(m, d)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "QVEL" in r.stderr and not (tmp_path / "MUJOCO_LOG.TXT").exists()
