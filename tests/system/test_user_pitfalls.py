"""Off the shipped path: a user's own model and controller, where a run used to be silently wrong (issue 26)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mjfriction.cli import main
from mjfriction.runner import read_run, run_scenario


def _slider(tmp_path, kp: float, ctrlrange: str = 'ctrlrange="-40 40"'):
    xml = tmp_path / "slider.xml"
    xml.write_text('<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
                   '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
                   f'<actuator><motor name="push" joint="s" {ctrlrange}/></actuator></mujoco>')
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nmodel = "slider.xml"\n[run]\nduration = 1.0\n[analysis]\ntail = 0.5\n'
                  '[friction.s]\nlaw = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\nfk_pos = 2.0\nfk_neg = 2.0\n'
                  f'[reference]\ntype = "step"\namplitude = -0.5\n[controller]\ntype = "joint_pd"\nkp = [{kp}]\n'
                  'kd = [40.0]\n')
    return sc


def test_a_saturated_command_is_logged_as_asked_and_as_applied_and_warned(tmp_path, capsys):
    """A PD asking -200 N of a +-40 N actuator: /command keeps what it asked, /command/applied what MuJoCo applied
    (clamped), summary.json gives saturation_fraction.push, and the run's line warns on stderr. Mutations
    caught: the applied group logging the asked value, the fraction counting periods inside the range, no
    warning, limits missing from the MCAP metadata."""
    sc = _slider(tmp_path, kp=400.0)
    out = tmp_path / "o"
    assert main(["run", str(sc), "--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    data = read_run(out)
    asked, applied = data.signals["/command"]["push"], data.signals["/command/applied"]["push"]
    assert asked.min() <= -199.0 and applied.min() == -40.0 and np.all(np.abs(applied) <= 40.0)
    np.testing.assert_array_equal(applied, np.clip(asked, -40.0, 40.0))
    summary = json.loads((out / "summary.json").read_text())
    frac = summary["saturation_fraction.push"]
    assert frac == pytest.approx(float(np.mean(np.abs(asked) >= 40.0)), rel=1e-11) and 0.05 < frac < 1.0
    assert "warning: command 'push' at its actuator's ctrlrange" in err and f"{frac:.1%}" in err
    assert json.loads(data.metadata["plant"]["command_limits_json"]) == {"push": [-40.0, 40.0]}


def test_an_unsaturated_or_unlimited_command_is_not_warned(tmp_path, capsys):
    """The same slider with a gentle PD: a fraction below the threshold and no warning; without ctrlrange, no
    applied group and no fraction (nothing clamps). Mutation caught: a warning on every limited command."""
    res = run_scenario(_slider(tmp_path, kp=20.0), write=False)
    assert res.summary["saturation_fraction.push"] < res.scenario.analysis.saturation_warn
    unlimited = run_scenario(_slider(tmp_path, kp=400.0, ctrlrange=""), write=False)
    assert "/command/applied" not in unlimited.data.signals
    assert not any(k.startswith("saturation_fraction") for k in unlimited.summary)


def _pd(tmp_path, kd: float):
    xml = tmp_path / "slider.xml"
    xml.write_text('<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
                   '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
                   '<actuator><motor name="push" joint="s" ctrlrange="-40 40"/></actuator></mujoco>')
    sc = tmp_path / "pd.toml"
    sc.write_text('[scenario]\nmodel = "slider.xml"\n[run]\nduration = 2.0\ncontrol_period = 0.01\n'
                  '[analysis]\ntail = 1.0\n[friction.s]\nlaw = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\n'
                  'fk_pos = 2.0\nfk_neg = 2.0\n[reference]\ntype = "step"\namplitude = -0.5\n'
                  f'[controller]\ntype = "joint_pd"\nkp = [100.0]\nkd = [{kd}]\n')
    return sc


def test_a_chattering_sampled_pd_is_named_in_the_summary_and_warned(tmp_path, capsys):
    """kd T / m = 3 > 2: the sampled PD's velocity loop is unstable and the command flips every period against
    its range (100 sign changes per second at 100 Hz), the velocity swings 0.2 m/s about a step's zero reference
    velocity: summary chatter is true and the run's line says so; the same PD with kd T / m = 0.1 settles
    (chatter false, no warning). Mutations caught: chatter judged on the velocity alone (a stuck joint), on
    the sign changes alone, the flag never set."""
    assert main(["run", str(_pd(tmp_path, 600.0)), "--out", str(tmp_path / "bad"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    s = json.loads((tmp_path / "bad" / "summary.json").read_text())
    assert s["chatter"] is True and s["command_sign_changes_per_s_tail"] > 90.0
    assert s["velocity_ptp_tail"] > 0.1 and s["reference_velocity_ptp_tail"] == 0.0
    assert "chatters over the tail window" in err
    assert main(["run", str(_pd(tmp_path, 20.0)), "--out", str(tmp_path / "good"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    s = json.loads((tmp_path / "good" / "summary.json").read_text())
    assert s["chatter"] is False and "chatters" not in err
