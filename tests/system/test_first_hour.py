"""A newcomer's first hour: their own law, controller, model and sweep, where a result was silently wrong or an
error did not help. Each test failed before its fix."""

from __future__ import annotations

import pytest

from mjfriction.cli import main


def _slider(tmp_path, laws: str = 'law = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\nfk_pos = 2.0\nfk_neg = 2.0\n'):
    """A user's own 1-dof MJCF slide with a limited motor, a classical friction and a joint PD."""
    xml = tmp_path / "slider.xml"
    xml.write_text('<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
                   '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
                   '<actuator><motor name="push" joint="s" ctrlrange="-40 40"/></actuator></mujoco>')
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nmodel = "slider.xml"\n[run]\nduration = 0.5\n[analysis]\ntail = 0.25\n'
                  f'[friction.s]\n{laws}[reference]\ntype = "step"\namplitude = -0.5\n'
                  '[controller]\ntype = "joint_pd"\nkp = [100.0]\nkd = [40.0]\n')
    return sc


def _sweep(tmp_path, metrics: str, body: str = "") -> str:
    sw = tmp_path / "sw.toml"
    sw.write_text(f'[sweep]\nscenario = "sc.toml"\nmetrics = [{metrics}]\n{body}'
                  '[[axis]]\nkey = "friction.s.fs_pos"\nvalues = [3.0, 3.5]\n')
    return str(sw)


@pytest.mark.slow
def test_a_sweep_metric_the_runs_do_not_report_is_refused_before_the_sweep(tmp_path, capsys):
    """``saturation_fraction`` (the runs report ``saturation_fraction.push``) came back as an empty column; it is
    refused with one line naming the key and the names the runs report, before any run. Mutation caught: the
    check by the metric's family only (``metric_base``), which accepted it."""
    _slider(tmp_path)
    out = tmp_path / "o"
    assert main(["sweep", _sweep(tmp_path, '"saturation_fraction"'), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sweep.metrics[0]" in err and "saturation_fraction.push" in err
    assert not out.exists()
    assert main(["sweep", _sweep(tmp_path, '"rms_error.s"'), "--out", str(out), "--no-progress"]) == 2
    assert "rms_error" in capsys.readouterr().err  # one coordinate: the bare name
    assert main(["sweep", _sweep(tmp_path, '"saturation_fraction.push", "rms_error"'), "--out", str(out),
                 "--no-progress"]) == 0
    import csv

    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 2 and all(r["saturation_fraction.push"] != "" and r["rms_error"] != "" for r in rows)


MY_LAW = ("from dataclasses import dataclass\nfrom typing import ClassVar\nfrom mjfriction.plugins import laws\n"
          "from mjfriction.friction.base import StaticFrictionLaw\nfrom mjfriction.params import param\n\n"
          "@laws.register\n@dataclass(frozen=True)\nclass TanhCV(StaticFrictionLaw):\n"
          "    name: ClassVar[str] = 'first_hour_cv'\n"
          "    fc: float = param(3.0, unit='N', source='assumed: an example', doc='Coulomb level', min=0.0)\n"
          "    def slip_force(self, v, s):\n        return self.fc * s + 2.0 * v\n"
          "    def breakaway(self, s):\n        return self.fc\n")


def _cli(*args, cwd=None):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "mjfriction", *args], capture_output=True, text=True, timeout=300,
                          cwd=cwd)


@pytest.mark.slow
def test_the_run_records_and_says_which_friction_path_ran(tmp_path):
    """A user's law (no kernel) runs on the Python callbacks: summary.json's friction_path says so with the reason
    (the law named), and the run's line says it; a shipped law says the engine plugin. Mutation caught: the
    path left unrecorded (the settings said run.injection = "native" while the callbacks ran)."""
    import json

    (tmp_path / "mylaw.py").write_text(MY_LAW)
    _slider(tmp_path)
    r = _cli("run", "sc.toml", "--plugin", "mylaw.py", "--set", 'friction.s={law="first_hour_cv"}', "--out", "o",
             "--no-progress", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["friction_path"] == "python" and "first_hour_cv" in s["friction_path_reason"]
    assert "Python callbacks" in r.stdout and "first_hour_cv" in r.stdout
    r = _cli("run", "sc.toml", "--out", "o2", "--no-progress", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "o2" / "summary.json").read_text())["friction_path"] == "engine"
    assert "friction on the engine plugin" in r.stdout


def test_a_logged_friction_is_paired_with_the_velocity_it_was_computed_from(tmp_path):
    """``/friction/true`` at a sample is the force of the physics step ending there, computed from the state one
    physics step before: with ``log_period = physics_dt``, the previous sample. A slide oscillating through zero
    under Karnopp (outside its band the force is ``fc sgn(v)``): the pairing of
    :func:`mjfriction.analysis.pairing.friction_with_velocity` gives the law's force on every sample, the
    same-sample pairing is off by ``2 fc`` where the velocity jumps across the band. Mutation caught: the
    helper pairing each force with its own sample's velocity."""
    import numpy as np

    from mjfriction import run_scenario
    from mjfriction.analysis.pairing import friction_with_velocity

    sc = _slider(tmp_path, 'law = "karnopp"\nfc = 2.0\nfs = 3.0\ndv = 1e-4\n')
    short = ["run.physics_dt=0.001", "run.control_period=0.001", "run.log_period=0.001", "controller.kp=[400.0]",
             "controller.kd=[0.0]", "outputs.rerun=false"]
    res = run_scenario(str(sc), short, write=False, progress=False)
    v, f, exact = friction_with_velocity(res.data, "s", "s_vel")
    assert exact
    out = np.abs(v) > 1e-4  # outside the band: the sliding branch, a function of v alone
    assert out.sum() > 100
    np.testing.assert_allclose(f[out], 2.0 * np.sign(v[out]), rtol=0, atol=1e-12)
    st, fr = res.data.signals["/state/true"], res.data.signals["/friction/true"]
    same = np.abs(st["s_vel"]) > 1e-4
    assert np.max(np.abs(fr["s"][same] - 2.0 * np.sign(st["s_vel"][same]))) == pytest.approx(4.0)


BAD_CONTROLLER = ("from dataclasses import dataclass\nfrom mjfriction.plugins import controllers\n"
                  "from mjfriction.controllers.base import Controller\n\n"
                  "@dataclass(frozen=True)\nclass P:\n    pass\n\n"
                  "@controllers.register(name='first_hour_bad', params=P)\nclass Bad(Controller):\n"
                  "    def __init__(self, params, constants, period, resolutions=None, input_delay=0.0,\n"
                  "                 contract=None):\n        pass\n"
                  "    def step(self, t, y, r, estimate):\n        return {'u': 1.0}\n")


@pytest.mark.slow
def test_a_controller_returning_a_command_the_plant_lacks_is_one_line_and_no_file(tmp_path):
    """A user's controller returning ``{"u": ...}`` on a plant whose command is ``push``: one line naming the
    controller, the key and the plant's commands, exit 2, and no run.mcap (was: a KeyError traceback from
    plants/base.py, exit 1, a partial log). Mutation caught: the first command not checked."""
    (tmp_path / "bad.py").write_text(BAD_CONTROLLER)
    _slider(tmp_path)
    r = _cli("run", "sc.toml", "--plugin", "bad.py", "--set", 'controller={type="first_hour_bad"}', "--out", "o",
             "--no-progress", cwd=tmp_path)
    err = r.stderr.strip()
    assert r.returncode == 2 and len(err.splitlines()) == 1, err
    assert "first_hour_bad" in err and "'u'" in err and "push" in err and "Traceback" not in err
    assert not (tmp_path / "o" / "run.mcap").exists() and not (tmp_path / "o" / "summary.json").exists()


def test_changing_a_parts_kind_replaces_its_table_in_run_and_in_a_sweep(tmp_path, capsys):
    """``--set friction.law=...`` on a shipped scenario of another law, ``--set controller.type="none"``, and a
    sweep's ``[set] friction = {law = ...}`` all replace the part's table (were: the old law's keys refused,
    blamed on the shipped file; the sweep's table merged into the base's). Parameters given beside the kind
    apply in any order. Mutation caught: the override merged into the old kind's table."""
    from mjfriction import load_scenario
    from mjfriction.sweep import load_sweep

    sc = load_scenario("p0_design1", ['friction.law="tustin"'])
    assert type(next(iter(sc.friction.values()))).__name__ == "Tustin"
    sc = load_scenario("p0_design1", ["friction.mu=3.0", 'friction.law="tustin"'])  # the order does not matter
    assert next(iter(sc.friction.values())).mu == 3.0
    assert load_scenario("p0_design1", ['controller.type="none"']).controller_type == "none"
    assert load_scenario("p0_design1", set={"friction": {"law": "tustin", "mu": 2.5}}).friction
    _slider(tmp_path)
    sw = tmp_path / "kind.toml"
    sw.write_text('[sweep]\nscenario = "sc.toml"\nmetrics = ["rms_error"]\n'
                  '[set]\nfriction.s = {law = "tustin", mu = 1.5}\n[[axis]]\nkey = "analysis.tail"\n'
                  'values = [0.2, 0.25]\n')
    base = load_sweep(sw).base
    law = base.friction["s"]
    assert type(law).__name__ == "Tustin" and law.mu == 1.5
    assert main(["run", "p0_design1", "--set", 'friction.law="tustin"', "--set", "run.duration=0.05",
                 "--set", "analysis.tail=0.05", "--out", str(tmp_path / "r"), "--no-progress"]) == 0


def test_a_sweep_takes_a_shipped_scenario_by_name(tmp_path):
    """``scenario = "p0_design1"`` in a user's sweep file (no such file beside it) is the shipped scenario, as
    ``mjfriction run p0_design1`` takes it (was: refused with "did you mean p0_design1?"); a file of that name
    beside the sweep file comes first. Mutation caught: the name looked up beside the sweep file only."""
    from mjfriction.sweep import load_sweep

    sw = tmp_path / "mine.toml"
    sw.write_text('[sweep]\nscenario = "p0_design1"\nmetrics = ["final_error"]\n'
                  '[[axis]]\nkey = "plant.mass"\nvalues = [1.0, 2.0]\n')
    s = load_sweep(sw)
    assert s.base.info.name == "p0_design1" and len(s.tasks) == 2


@pytest.mark.parametrize("law,says", [("coulomb", "'classical' with fs_* = fk_*"), ("lugree", "did you mean 'lugre'"),
                                      ("my_law", "--plugin FILE")])
def test_an_unknown_law_says_which_shipped_law_covers_it_and_how_to_add_ones_own(law, says, capsys):
    """``law = "coulomb"`` (the name most users type first) names the shipped law that is Coulomb friction; a
    misspelt name gets the close one; every unknown law says how to add a law of one's own (--plugin), as the
    controller's error does. Mutation caught: the bare list of shipped laws."""
    assert main(["run", "p0_design1", "--set", f'friction={{law="{law}"}}', "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and says in err and "--plugin" in err and "friction.law" in err, err


def test_a_model_file_that_is_not_mjcf_is_blamed_on_scenario_model(tmp_path, capsys):
    """``model =`` naming a colon-separated system file beside a ``[plant]`` table: the error names
    ``scenario.model`` and the parse failure (was: ``plant.mass`` not a known key). Mutation caught: the plant's
    parameters checked against the MJCF plant's before its model is read."""
    (tmp_path / "wagon_sys.xml").write_text("mass:1.0\nstiffness:2.0\n")
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nmodel = "wagon_sys.xml"\n[plant]\nmass = 1.0\n')
    assert main(["run", str(sc), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "scenario.model" in err and "MJCF" in err and "plant.mass" not in err, err


@pytest.mark.parametrize("total", [6, 3, 10, 37, 1000])
def test_progress_in_a_pipe_prints_each_line_once(total):
    """Written to a pipe, progress is a plain line per tenth of the work at most, each line once, the last at
    100 % (was: a sweep of 6 runs printed "33 %" twice, "100 %" twice: one line per tenth crossed). Mutation
    caught: a line printed per tenth crossed in one step."""
    import io

    from mjfriction.run.progress import Progress

    out = io.StringIO()
    with Progress(total, "job", unit="runs", stream=out, clock=iter(range(10_000)).__next__) as p:
        for _ in range(total):
            p.update(1)
    lines = out.getvalue().splitlines()
    fractions = [ln.split(":")[1].split("(")[0].strip() for ln in lines]
    assert len(fractions) == len(set(fractions)) and len(lines) <= 10 and fractions[-1] == "100%", lines


def test_the_runs_line_counts_from_the_import(tmp_path, capsys, monkeypatch):
    """The run's "in all" counts from when mjfriction was imported (the imports, and any one-time compile,
    are what the user waited for too): with the import placed 1000 s back, the line says at least 1000 s.
    Mutation caught: the clock started at the scenario's run (it said 3.19 s after a 20 s first run)."""
    import re
    import time

    import mjfriction

    _slider(tmp_path)
    monkeypatch.setattr(mjfriction, "_STARTED", time.perf_counter() - 1000.0)
    assert main(["run", str(tmp_path / "sc.toml"), "--out", str(tmp_path / "o"), "--no-progress", "--no-worker"]) == 0
    total = float(re.search(r"\(([0-9.e+-]+) s in all", capsys.readouterr().out).group(1))
    assert total >= 1000.0
