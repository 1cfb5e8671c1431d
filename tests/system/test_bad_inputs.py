"""A corpus of bad inputs (issue 12): each exits 2 with a one-line message naming the file and key,
no traceback, and nothing written.

Each case is one class of what a hostile or careless user tried; a regression of any fix shows up as a
traceback (the test errors), another exit code, a message without the key, or a file written.
"""

import json
import os
from pathlib import Path

import pytest

from mjfriction.cli import main

ROOT = Path(__file__).resolve().parents[2]
P1 = str(ROOT / "scenarios" / "p1_pid.toml")
MAP = str(ROOT / "scenarios" / "p1_stickslip_map.toml")

# (argv after the command, key named in the message)
RUN_SET = [
    (["run.duration=1e307"], "run.duration"),  # was: OverflowError traceback
    (["run.physics_dt=1e-320"], "run.physics_dt"),  # a subnormal (was: OverflowError traceback, then run.duration)
    (["run.physics_dt=1e-200"], "run.duration"),  # was: accepted, hangs
    (["run.duration=1e9"], "run.duration"),  # was: accepted, memory grows without bound
    (["run.log_period=1e-3", "run.control_period=1e-3", "run.duration=3000.0"], "run.duration"),  # samples limit
    (["run.duration=100000.0"], "run.duration"),  # was: blamed on run.log_period, which the user had not touched
    (["friction.mu=9.0"], "friction.mu"),  # Tustin's dynamic level above its static alpha0 = 8 (was: accepted)
    (["plant.mass=1e-300"], "plant"),  # was: MuJoCo compile ValueError traceback
    (['scenario.name="a\\u0000b"'], "scenario.name"),  # was: "embedded null byte"
    (['scenario.name="../../x"'], "scenario.name"),  # was: output folder outside runs/
    (['scenario.name="/tmp/abs"'], "scenario.name"),
    (["controller.type=computed_torque"], "controller.type"),  # was: KeyError 'c2' traceback
    (["disturbance.body=nobody", "disturbance.impulse=1.0"], "disturbance.body"),  # no such body
    (["disturbance.body=wagon", "disturbance.duration=0.015"], "disturbance.duration"),  # not a multiple of T
    (["disturbance.body=wagon", "disturbance.direction=[0.0, 0.0, 0.0]"], "disturbance.direction"),
    (["limits.nothing=1.0"], "limits.nothing"),  # not a signal of the plant
    (["limits.x=-1.0"], "limits.x"),  # not a positive bound
    (['limits.x="far"'], "limits.x"),
    (["run.duration=1.0", "analysis.tail=50.0"], "analysis.tail"),  # was: ran, the tail window the whole second
    (["analysis.rms_start=500.0"], "analysis.rms_start"),  # was: an RMS window after the run's end
    (["run.duration=2.0", "analysis.rms_start=1.0", "analysis.rms_length=5.0"], "analysis.rms_length"),
]


def test_given_gains_without_gains(tmp_path, capsys):
    """P4's controller with gains = 'given' and no gains: refused, naming the key (was: ran with every gain 0)."""
    out = tmp_path / "out"
    _check(capsys, main(["run", str(ROOT / "scenarios" / "p4_pid.toml"), "--set", "controller.gains=given", "--out",
                         str(out), "--no-progress"]), "controller.kp")
    assert not out.exists()


def test_crosscheck_shorter_than_its_window(tmp_path, capsys):
    """crosscheck --duration inside the RMS window's start: refused, naming --duration (was: nan printed)."""
    _check(capsys, main(["crosscheck", "--duration", "3", "--out", str(tmp_path / "cc")]), "--duration")
    assert not (tmp_path / "cc").exists()


def _check(capsys, code, key, expected_code=2):
    """Exit code, one line, no traceback, the key named (or, for ``key`` None, a whole-file error)."""
    err = capsys.readouterr().err
    assert code == expected_code, err
    assert (f"key '{key}'" in err if key is not None else "key '" not in err) and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    return err


@pytest.mark.parametrize("sets,key", RUN_SET, ids=[" ".join(s) for s, _ in RUN_SET])
def test_run_set(tmp_path, capsys, sets, key):
    out = tmp_path / "out"
    argv = ["run", P1, "--out", str(out), "--no-progress"]
    for s in sets:
        argv += ["--set", s]
    _check(capsys, main(argv), key)
    assert not out.exists()


def _out_cases(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    return {"existing file": f, "under a file": f / "sub"}


@pytest.mark.parametrize("case", ["existing file", "under a file"])
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_out_not_a_writable_folder(tmp_path, capsys, case, command):
    out = _out_cases(tmp_path)[case]
    before = sorted(p.name for p in tmp_path.iterdir())
    target = P1 if command == "run" else MAP
    _check(capsys, main([command, target, "--out", str(out), "--no-progress"]), "--out")
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root writes to read-only folders")
def test_out_in_a_read_only_folder(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        _check(capsys, main(["run", P1, "--out", str(ro / "x"), "--no-progress"]), "--out")
        assert not (ro / "x").exists()
    finally:
        ro.chmod(0o755)


def test_sweep_file_not_utf8(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_bytes(b"[sweep]\nname = \"\xff\xfe\"\n")
    err = _check(capsys, main(["sweep", str(f), "--out", str(tmp_path / "o")]), None)
    assert str(f) in err and "UTF-8" in err  # was: UnicodeDecodeError traceback
    assert not (tmp_path / "o").exists()


def test_sweep_too_many_runs(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nscenario = "{P1}"\nmetrics = ["rms_error"]\n'
                 '[[axis]]\nkey = "plant.damping"\nrange = [0.0, 1.0]\nnum = 1000000000\n')
    _check(capsys, main(["sweep", str(f), "--out", str(tmp_path / "o")]), "sweep.max_runs")  # was: MemoryError
    assert not (tmp_path / "o").exists()


def test_sweep_whose_runs_are_shorter_than_the_tail(tmp_path, capsys):
    """A duration axis down to 10 s under a tail of 40 s given in [set]: refused before the first run, naming
    the axis (was: 100 runs labelled "stick-slip" on a window longer than each)."""
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nscenario = "{P1}"\nmetrics = ["regime"]\n[set]\n"analysis.tail" = 40.0\n'
                 '[[axis]]\nkey = "run.duration"\nvalues = [80.0, 10.0]\n')
    err = _check(capsys, main(["sweep", str(f), "--out", str(tmp_path / "o")]), "axis[0]")
    assert "run.duration = 10" in err and "analysis.tail = 40" in err
    assert not (tmp_path / "o").exists()


def test_sweep_name_is_not_a_path(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nname = "../../elsewhere"\nscenario = "{P1}"\nmetrics = ["rms_error"]\n'
                 '[[axis]]\nkey = "plant.damping"\nvalues = [1.0, 2.0]\n')
    _check(capsys, main(["sweep", str(f)]), "sweep.name")


def test_sweep_folder_with_a_foreign_sweep_json(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "sweep.json").write_text("[]")  # was: AttributeError
    _check(capsys, main(["sweep", MAP, "--out", str(out), "--no-progress"]), "--out")
    assert sorted(p.name for p in out.iterdir()) == ["sweep.json"]


def test_list_missing_folder_and_non_utf8_file(tmp_path, capsys):
    _check(capsys, main(["list", "--dir", str(tmp_path / "nope")]), "--dir")  # was: exit 0, silent
    (tmp_path / "bad.toml").write_bytes(b"\xff\xfe")
    assert main(["list", "--dir", str(tmp_path)]) == 0  # was: UnicodeDecodeError traceback
    assert "not a UTF-8 text file" in capsys.readouterr().out


@pytest.mark.parametrize("payload", [b"[1, 2, 3]", b"not json", b'{"t": "x"}', b'{"t": [1]}'])
def test_replay_of_foreign_mcap(tmp_path, capsys, payload):
    from mcap.writer import Writer

    f = tmp_path / "x.mcap"
    with open(f, "wb") as fh:
        w = Writer(fh)
        w.start()
        sid = w.register_schema(name="s", encoding="jsonschema", data=b"{}")
        cid = w.register_channel(topic="/state/true", message_encoding="json", schema_id=sid)
        w.add_message(cid, log_time=0, data=payload, publish_time=0)
        w.finish()
    _check(capsys, main(["replay", str(f), "--save", str(tmp_path / "x.rrd")]), "RUN")  # was: tracebacks
    assert not (tmp_path / "x.rrd").exists()


def test_replay_save_in_missing_folder(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", P1, "--set", "run.duration=0.1", "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    _check(capsys, main(["replay", str(out), "--save", str(tmp_path / "nodir" / "x.rrd")]), "--save")
    assert not (tmp_path / "nodir").exists()


def test_second_writer_of_an_out_folder_is_refused(tmp_path, capsys):
    # was: two runs into one --out both exit 0 with a corrupt run.mcap; two sweeps run every point twice
    from mjfriction.paths import LOCK_NAME, output_lock

    out = tmp_path / "o"
    with output_lock(out):  # another process writing the folder (flock: a second open conflicts too)
        err = _check(capsys, main(["run", P1, "--set", "run.duration=0.1", "--out", str(out), "--no-progress"]),
                     "--out")
        assert f"process {os.getpid()} holds it" in err
        _check(capsys, main(["sweep", MAP, "--out", str(out), "--no-progress"]), "--out")
    assert sorted(p.name for p in out.iterdir()) == []  # the lock's file goes with the lock (was: left behind)
    assert main(["run", P1, "--set", "run.duration=0.1", "--out", str(out), "--no-progress"]) == 0  # released
    assert not (out / LOCK_NAME).exists() and (out / "run.mcap").exists()


def test_reused_out_keeps_nothing_of_the_previous_run(tmp_path):
    # was: a reused --out kept the old plot.png and run.rrd beside the new run.mcap
    out = tmp_path / "o"
    assert main(["run", P1, "--set", "run.duration=0.1", "--out", str(out), "--no-progress"]) == 0
    assert {"plot.png", "run.rrd"} <= {p.name for p in out.iterdir()}
    assert main(["run", P1, "--set", "run.duration=0.1", "--set", "outputs.plots=false", "--set", "outputs.rerun=false",
                 "--out", str(out), "--no-progress"]) == 0
    assert not (out / "plot.png").exists() and not (out / "run.rrd").exists() and (out / "run.mcap").exists()


@pytest.mark.parametrize("address", ["127.0.0.1:1", "no-port", "ray://127.0.0.1:99999"])
def test_sweep_on_a_ray_address_that_does_not_answer(tmp_path, capsys, address):
    # was: --address 127.0.0.1:1 hung > 120 s after writing sweep.json and results.csv
    import ray  # noqa: F401 - installed with the tests (.[test,ray]): an import that fails fails the test
    out = tmp_path / "o"
    err = _check(capsys, main(["sweep", MAP, "--executor", "ray", "--address", address, "--out", str(out),
                               "--no-progress"]), "--address")
    assert address in err and not out.exists()


def test_list_into_a_closed_pipe_is_quiet(tmp_path):
    # was: BrokenPipeError traceback for `mjfriction list | head -1`
    import subprocess
    import sys

    for unbuffered in ("1", ""):  # a write per line, or one at the end
        env = {**os.environ, "PYTHONUNBUFFERED": unbuffered}
        p = subprocess.Popen([sys.executable, "-m", "mjfriction", "list"], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, env=env)
        if unbuffered:
            p.stdout.readline()
        p.stdout.close()  # the reader leaves (after one line, as `head -1` does)
        err = p.stderr.read().decode()
        assert p.wait(timeout=60) == 1 and err == "", err


MINIMAL = """[scenario]
name = "my_servo"
model = "servo"
[run]
duration = 10.0
control_period = 1e-3
[friction]
law = "karnopp"
fc = 4.0
fs = 16.7
dv = 0.02
[reference]
type = "step"
amplitude = 2.0
[controller]
type = "servo"
design = "pd"
[observer]
type = "karnopp_compensator"
fc = 6.0
"""


@pytest.mark.slow
def test_the_default_tail_is_a_window_the_run_has_in_run_and_sweep(tmp_path, capsys):
    """A 10 s scenario without [analysis] tail (the default 20 s): run and each sweep run summarise their last
    half (tail_window_s 5 s; was: the window cut to the whole run without a word, the step itself summarised
    as max_abs_error_tail 2.0 m and regime stick-slip, while a sweep refused it); a tail given longer than the
    run is still refused. Mutations caught: the default tail not fitted to a run's own duration, the fitted
    tail taken from the base scenario in a sweep."""
    f = tmp_path / "my_servo.toml"
    f.write_text(MINIMAL)
    assert main(["run", str(f), "--out", str(tmp_path / "r"), "--no-progress"]) == 0
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["tail_window_s"] == pytest.approx(5.0, abs=2e-3) and s["max_abs_error_tail"] < 1.0
    assert s["max_abs_error_run"] == pytest.approx(2.0)
    sw = tmp_path / "s.toml"
    sw.write_text(f'[sweep]\nscenario = "{f}"\nmetrics = ["tail_window_s"]\n[[axis]]\nkey = "run.duration"\n'
                  'values = [4.0, 60.0]\n')
    assert main(["sweep", str(sw), "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    rows = (tmp_path / "o" / "results.csv").read_text()
    assert ",2.0" in rows and ",20.0" in rows, rows  # each run's own: half of 4 s, 20 s of 60 s
    capsys.readouterr()
    _check(capsys, main(["run", str(f), "--set", "analysis.tail=12.0", "--out", str(tmp_path / "x"),
                         "--no-progress"]), "analysis.tail")


def test_a_model_without_a_joint_is_refused(tmp_path, capsys):
    """An MJCF with no slide or hinge joint (``<mujoco/>``): one line naming scenario.model (was: the run went on
    with no coordinate and ended in a sink's traceback, 'zip() argument 2 is shorter than argument 1')."""
    (tmp_path / "m.xml").write_text("<mujoco/>")
    f = tmp_path / "s.toml"
    f.write_text('[scenario]\nname = "s"\nmodel = "m.xml"\n[run]\nduration = 1.0\ncontrol_period = 0.01\n'
                 '[friction]\nlaw = "stribeck"\n')
    _check(capsys, main(["run", str(f), "--out", str(tmp_path / "o"), "--no-progress"]), "scenario.model")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("sets,key,close", [
    (['controller.type="wagon_pdi"'], "controller.type", "'wagon_pid'"),
    (['observer.type="friedland_prak"'], "observer.type", "'friedland_park'"),
    (["plant.stifness=1.0"], "plant.stifness", "'stiffness'"),
    (['reference.type="stepp"'], "reference.type", "'step'"),
    (['friction.law="tustn"'], "friction.law", "'tustin'"),
])
def test_an_unknown_name_offers_the_close_ones(tmp_path, capsys, sets, key, close):
    """Every unknown-name error names the close shipped names (was: a law's only; a controller, observer or
    reference type, a key listed every choice without one). Mutation caught: the hint dropped from one kind."""
    argv = ["run", P1, "--out", str(tmp_path / "o"), "--no-progress"]
    for s in sets:
        argv += ["--set", s]
    err = _check(capsys, main(argv), key)
    assert f"did you mean {close}" in err


def test_a_full_disk_ends_a_run_and_identify_in_one_line_with_nothing_half_written(tmp_path, capsys, monkeypatch):
    """ENOSPC injected where the run writes its files (one process, --no-worker): exit 1, one line naming the
    file and the full disk, and none of the run's files left in its folder (was: a traceback, a truncated MCAP
    that read_run took for a shorter run with status ''); `identify evaluate` likewise one line. Mutation
    caught: the partial files kept, the OSError's traceback printed."""
    import errno

    from mjfriction.run import runner

    def full(out, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", str(out / "summary.json"))

    monkeypatch.setattr(runner, "_write", full)
    out = tmp_path / "o"
    code = main(["run", P1, "--set", "run.duration=0.5", "--out", str(out), "--no-progress", "--no-worker"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "no space left" in err[0] and "summary.json" in err[0], err
    assert not any((out / f).exists() for f in runner.RUN_FILES)
    from mjfriction.identification import evaluate

    def full_eval(out, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", str(out))

    monkeypatch.setattr(evaluate, "write_evaluation", full_eval)
    logs = ROOT / "data" / "sts3215" / "logs" / "sysid_sts3215_brutal_2025-03-17_164922.json.gz"
    code = main(["identify", "evaluate", "--logs", str(logs), "--params",
                 str(ROOT / "data" / "sts3215" / "published" / "m1.json"), "--out", str(tmp_path / "e")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "no space left" in err[0], err


def test_a_full_disk_while_identify_writes_leaves_none_of_its_files(tmp_path, monkeypatch):
    """ENOSPC at the third of a log's CSVs: write_evaluation removes the CSVs it had written and raises (was:
    partial CSVs left for a reader to take for the evaluation). Mutation caught: the clean-up dropped."""
    import builtins
    import errno

    from mjfriction.identification.evaluate import write_evaluation
    from mjfriction.identification.logs import read_logs
    from mjfriction.identification.model import read_model

    logs = read_logs(ROOT / "data" / "sts3215" / "logs")[:4]
    model = read_model(ROOT / "data" / "sts3215" / "published" / "m1.json")
    real_open, opened = builtins.open, []

    def full_open(path, mode="r", *a, **k):
        if "w" in mode and str(path).endswith(".csv"):
            opened.append(path)
            if len(opened) == 3:
                raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real_open(path, mode, *a, **k)

    monkeypatch.setattr(builtins, "open", full_open)
    with pytest.raises(OSError):
        write_evaluation(tmp_path / "e", logs, [lg.position for lg in logs], model)
    monkeypatch.undo()
    assert list((tmp_path / "e").iterdir()) == []


def test_a_full_disk_ends_a_sweep_in_one_line(tmp_path, capsys, monkeypatch):
    """ENOSPC when a sweep appends a run's row (one worker, in this process): exit 1, one line naming
    results.csv and the full disk (was: a traceback). Mutation caught: the one-line handler dropped."""
    import errno

    from mjfriction.sweep import results

    def full(self, row):
        raise OSError(errno.ENOSPC, "No space left on device", str(self.path))

    monkeypatch.setattr(results.ResultsFile, "append", full)
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nscenario = "{P1}"\nmetrics = ["rms_error"]\n[set]\n"run.duration" = 0.2\n'
                 '[[axis]]\nkey = "plant.damping"\nvalues = [1.0, 2.0]\n')
    code = main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1", "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "results.csv" in err[0] and "no space left" in err[0], err
