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


MY_LAW = ("from dataclasses import dataclass\nfrom typing import ClassVar\nfrom mjfriction import register_law\n"
          "from mjfriction.friction.base import StaticFrictionLaw\nfrom mjfriction.params import param\n\n"
          "@register_law\n@dataclass(frozen=True)\nclass TanhCV(StaticFrictionLaw):\n"
          "    name: ClassVar[str] = 'first_hour_cv'\n"
          "    fc: float = param(3.0, unit='N', source='assumed: an example', doc='Coulomb level', min=0.0)\n"
          "    def slip_force(self, v, s):\n        return self.fc * s + 2.0 * v\n"
          "    def breakaway(self, s):\n        return self.fc\n")


def _cli(*args, cwd=None):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "mjfriction", *args], capture_output=True, text=True, timeout=300,
                          cwd=cwd)


def test_the_run_records_and_says_which_friction_path_ran(tmp_path):
    """A user's law (no kernel) runs on the Python callbacks: summary.json's friction_path says so with the reason
    (the law named), and the run's line says it; a shipped law says the engine plugin. The line's "in all"
    counts from the import (what the user waited for). Mutation caught: the path left unrecorded (the settings
    said run.injection = "native" while the callbacks ran)."""
    import json
    import re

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
    loop, total = map(float, re.search(r"in ([0-9.e+-]+) s of simulation loop \(([0-9.e+-]+) s in all", r.stdout)
                      .groups())
    assert total > loop + 0.1  # the imports (MuJoCo, NumPy, SciPy: more than 0.1 s anywhere) are in it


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
