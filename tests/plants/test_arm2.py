"""The 2-link arm of models/arm2 on the generic MJCF plant: friction per joint, joint units, PD, coupled stick.

Mutations caught: a [friction.<joint>] table ignored or applied to every joint; law "none" leaving a
friction actuator in; reference, friction or command units that are not the joint's (m for a hinge);
per-coordinate metrics merged into one; the PD reading another coordinate's signals; the stuck arm solved
joint by joint (it sags); a sweep that cannot reach friction.<joint>.<param>.
"""

import json

import mujoco
import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.errors import ConfigError
from mjfriction.friction import Classical, LuGre
from mjfriction.paths import model_xml
from mjfriction.plants import MjcfParams, MjcfPlant
from mjfriction.run.scenario import load_scenario
from mjfriction.sinks.mcap_sink import read_mcap

ARM = "arm2_lugre_pd"


def _law(fs, fk):
    return Classical(fs_pos=fs, fs_neg=fs, fk_pos=fk, fk_neg=fk)


def test_two_link_arm_holds_at_rest_under_gravity():
    # Both links horizontal: gravity loads the shoulder with ~6.6 N·m and the elbow with ~1.2 N·m;
    # the static levels (10 and 3 N·m) hold them, but only together (the elbow's share of the shoulder's
    # load goes through the coupled inertia).
    laws = {"shoulder": _law(10.0, 8.0), "elbow": _law(3.0, 2.0)}
    with MjcfPlant(MjcfParams(), laws, model=str(model_xml("arm2"))) as p:
        vmax = 0.0
        for _ in range(2000):
            p.step(1)
            vmax = max(vmax, float(np.max(np.abs(p.data.qvel))))
        assert vmax < 1e-12
        f = p.friction_signals()["force"]
        # at rest the friction balances gravity exactly: the generalised gravity torques of the pose
        assert f["shoulder"] == pytest.approx(-float(p.data.qfrc_bias[0]), rel=1e-9)
        assert f["elbow"] == pytest.approx(-float(p.data.qfrc_bias[1]), rel=1e-9)


def test_friction_per_joint_tables(scenario_path):
    sc = load_scenario(scenario_path(ARM))
    sh, el = sc.friction["shoulder"], sc.friction["elbow"]
    assert isinstance(sh, LuGre) and isinstance(el, LuGre)
    assert (sh.fc, el.fc, el.fs) == (0.5, 0.3, 0.45) and el.sigma0 == sh.sigma0 == 100.0  # inherits the rest
    from mjfriction.run.scenario import validate_raw

    base = load_scenario(scenario_path(ARM), ["run.duration=0.1", "analysis.tail=0.1"])
    raw = {**base.raw, "friction": {**base.raw["friction"], "elbow": {"law": "none"}}}
    sc = validate_raw(raw, base.path)
    assert sc.friction["elbow"] is None and sc.resolved()["friction"]["elbow"] == {"law": "none"}
    with pytest.raises(ConfigError, match="friction.elbow.fc"):  # another law: LuGre's keys are errors there
        validate_raw({**raw, "friction": {**raw["friction"], "elbow": {"law": "classical", "fc": 0.3}}}, base.path)
    other = validate_raw({**raw, "friction": {**raw["friction"], "elbow": {"law": "classical", "fs_pos": 2.0}}},
                         base.path)
    assert isinstance(other.friction["elbow"], Classical) and other.friction["elbow"].fs_pos == 2.0
    assert other.friction["elbow"].fk_pos == Classical().fk_pos  # its own defaults
    res = run_scenario(sc, write=False)
    plant = res.scenario.build_plant()
    try:
        names = [mujoco.mj_id2name(plant.model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(plant.model.nu)]
        assert names == ["shoulder_motor", "elbow_motor", "shoulder_friction"]
    finally:
        plant.close()
    assert set(res.data.signals["/friction/true"]) == {"t", "shoulder"}


def test_arm_logs_in_joint_units_and_metrics_per_coordinate(scenario_path, tmp_path):
    res = run_scenario(scenario_path(ARM), ["run.duration=1.0", "analysis.tail=1.0"], out_dir=tmp_path)
    assert res.ok
    units = read_mcap(res.files["mcap"]).units
    assert units["/reference"] == {
        "t": "s",
        "shoulder_d": "rad",
        "shoulder_vel_d": "rad/s",
        "shoulder_acc_d": "rad/s^2",
        "elbow_d": "rad",
        "elbow_vel_d": "rad/s",
        "elbow_acc_d": "rad/s^2",
    }
    assert units["/friction/true"] == {"t": "s", "shoulder": "N·m", "elbow": "N·m"}
    assert units["/friction/state"] == {"t": "s", "shoulder.z": "rad", "elbow.z": "rad"}
    assert units["/command"] == {"t": "s", "shoulder_motor": "N·m", "elbow_motor": "N·m"}
    summary = json.loads(res.files["summary"].read_text())
    assert {"rms_error.shoulder", "rms_error.elbow", "friction_ptp_tail.elbow", "regime.shoulder"} <= set(summary)
    assert not any(k.endswith(("_m", "_rad")) for k in summary)
    e = res.data.signals["/reference"]["elbow_d"] - res.data.signals["/state/true"]["elbow"]
    assert summary["rms_error.elbow"] == pytest.approx(float(np.sqrt(np.mean(e ** 2))), rel=1e-9)


def test_pd_arm_at_rest_balances_gravity_and_friction(scenario_path):
    # Hold at 0 with the PD: once at rest, motor torque + gravity + friction = 0 on each hinge, and the
    # LuGre friction at rest is within its static level (|sigma0 z| <= fs): a closed-form equilibrium check.
    from mjfriction.run.scenario import validate_raw

    sc = load_scenario(scenario_path(ARM), ["run.duration=6.0"])
    raw = {**sc.raw, "reference": {"type": "hold", "value": 0.0}}
    raw.pop("sensors")  # ideal sensors: the equilibrium is exact
    res = run_scenario(validate_raw(raw, sc.path), write=False)
    st, cmd, fr = res.data.signals["/state/true"], res.data.signals["/command"], res.data.signals["/friction/true"]
    assert max(abs(st["shoulder_vel"][-1]), abs(st["elbow_vel"][-1])) < 1e-6
    plant = res.scenario.build_plant()
    try:
        d = plant.data
        d.qpos[:] = [st["shoulder"][-1], st["elbow"][-1]]
        d.qvel[:] = 0.0
        mujoco.mj_forward(plant.model, d)
        gravity = -d.qfrc_bias.copy()  # generalised gravity force at rest
    finally:
        plant.close()
    for i, (j, motor) in enumerate((("shoulder", "shoulder_motor"), ("elbow", "elbow_motor"))):
        f = fr[j][-1]
        assert cmd[motor][-1] + gravity[i] - f == pytest.approx(0.0, abs=1e-4)  # damping: v ~ 0
        assert abs(f) <= res.scenario.friction[j].fs + 1e-9


def test_user_mjcf_file_by_path(tmp_path):
    xml = tmp_path / "m" / "slider.xml"
    xml.parent.mkdir()
    xml.write_text('<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
                   '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
                   '<actuator><motor name="push" joint="s"/></actuator></mujoco>')
    sc_file = tmp_path / "sc.toml"
    sc_file.write_text(
        '[scenario]\nmodel = "m/slider.xml"\n[run]\nduration = 1.0\n'
        '[friction.s]\nlaw = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\nfk_pos = 2.0\nfk_neg = 2.0\n'
        '[reference]\ntype = "step"\namplitude = 0.1\n[controller]\ntype = "joint_pd"\nkp = [100.0]\nkd = [20.0]\n'
    )
    res = run_scenario(sc_file, write=False)
    assert res.ok and res.data.units["/state/true"]["s"] == "m" and res.data.units["/friction/true"]["s"] == "N"
    assert res.summary["rms_error"] > 0 and "rms_error.s" not in res.summary  # one coordinate: plain names



def test_pd_gains_one_per_coordinate(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(
        '[scenario]\nmodel="arm2"\n[friction]\nlaw="lugre"\n[controller]\ntype="joint_pd"\nkp=[1.0, 2.0, 3.0]\n'
    )
    with pytest.raises(
        ConfigError, match=r"key 'controller.kp': expected 1 or 2 gains \(one per tracked coordinate: shoulder, elbow\)"
    ):
        load_scenario(f)


def test_sweep_addresses_friction_of_one_joint(tmp_path, scenario_path):
    from mjfriction.sweep import load_sweep

    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nscenario = "{scenario_path(ARM)}"\nmetrics = ["rms_error.elbow"]\n'
                 '[[axis]]\nkey = "friction.elbow.fc"\nvalues = [0.1, 0.2]\n')
    sw = load_sweep(f)
    assert [t.overrides for t in sw.tasks] == [(("friction.elbow.fc", 0.1),), (("friction.elbow.fc", 0.2),)]
    assert sw.unit("friction.elbow.fc") == "N or N·m"
    from mjfriction.sweep.driver import _metric_units  # the sweep plots' labels: the coordinate's own unit

    f.write_text(
        f'[sweep]\nscenario = "{scenario_path(ARM)}"\nmetrics = ["rms_error.elbow", "friction_ptp_tail.shoulder"]\n'
        '[[axis]]\nkey = "friction.elbow.fc"\nvalues = [0.1, 0.2]\n'
    )
    units = _metric_units(load_sweep(f))
    assert units["rms_error.elbow"][0] == "rad" and units["friction_ptp_tail.shoulder"][0] == "N·m"


def test_pd_reads_only_its_coordinates(scenario_path):
    from test_conformance import _Declared

    from mjfriction.controllers import build_controller

    sc = load_scenario(scenario_path(ARM))
    plant = sc.build_plant()
    try:
        ctl = build_controller(sc.controller_type, sc.controller, plant, sc.run.control_period)
        coords = sc.contract.coordinates
        y = _Declared(plant.true_state(), [s for c in coords for s in (c.position, c.velocity)], "signal")
        u = ctl.step(0.0, y, _Declared(sc.reference(0.1), [k for c in coords for k in c.keys], "reference key"), None)
        assert set(u) == {"shoulder_motor", "elbow_motor"}
        r = sc.reference(0.1)
        assert u["elbow_motor"] == pytest.approx(60.0 * r["elbow_d"] + 5.0 * r["elbow_vel_d"])  # from rest at 0
    finally:
        plant.close()


def _pendulum_with_frictionloss(tmp_path, friction_toml: str):
    xml = tmp_path / "pend.xml"
    xml.write_text('<mujoco><default><joint frictionloss="0.3" damping="0.02"/></default><worldbody>'
                   '<body name="b"><joint name="hinge" type="hinge" axis="0 1 0" armature="0.01"/>'
                   '<geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.02" mass="1"/></body></worldbody>'
                   '<actuator><motor name="tau" joint="hinge" ctrlrange="-5 5"/></actuator></mujoco>')
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nmodel = "pend.xml"\n[run]\nduration = 0.5\n' + friction_toml +
                  '[reference]\ntype = "step"\namplitude = 0.2\n[controller]\ntype = "joint_pd"\nkp = [20.0]\n'
                  'kd = [2.0]\n')
    return sc


def test_a_models_own_frictionloss_beside_an_injected_law_is_refused_or_replaced(tmp_path, capsys):
    """A hinge with frictionloss 0.3 (from a default class) and a Dahl law: refused with exit 2 and one line naming
    the joint, the attribute and the key; with [friction] replace_model_friction = true the compiled model has no
    frictionloss left, damping and armature stay, and the run's summary and resolved scenario record it.
    Mutations caught: the check reading the spec's joint (misses the default class), both frictions kept, the
    model's damping zeroed with it, the removal not recorded."""
    from mjfriction.cli import main

    sc = _pendulum_with_frictionloss(tmp_path, '[friction.hinge]\nlaw = "dahl"\nsigma = 500.0\nfc = 0.2\n')
    code = main(["run", str(sc), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "sc.toml" in err[0] and "friction.hinge" in err[0] and "frictionloss" in err[0]
    assert "replace_model_friction = true" in err[0] and not (tmp_path / "o").exists()
    sc = _pendulum_with_frictionloss(tmp_path, '[friction]\nreplace_model_friction = true\n'
                                     '[friction.hinge]\nlaw = "dahl"\nsigma = 500.0\nfc = 0.2\n')
    scenario = load_scenario(sc)
    plant = scenario.build_plant()
    try:
        dof = plant.model.jnt_dofadr[0]
        assert plant.model.dof_frictionloss[dof] == 0.0 and plant.model_friction_removed == {"hinge": 0.3}
        assert plant.model.dof_damping[dof] == 0.02 and plant.model.dof_armature[dof] == 0.01
    finally:
        plant.close()
    res = run_scenario(sc, write=False)
    assert res.ok and res.summary["model_friction_removed"] == {"hinge": 0.3}
    assert res.summary["friction"]["replace_model_friction"] is True
    bad = _pendulum_with_frictionloss(tmp_path, '[friction]\nreplace_model_friction = "yes"\n'
                                      '[friction.hinge]\nlaw = "dahl"\n')
    with pytest.raises(ConfigError, match="friction.replace_model_friction"):
        load_scenario(bad)
