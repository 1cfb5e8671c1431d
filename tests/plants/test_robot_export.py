"""Identified servos on a whole robot (mjfriction.export.robot, ``mjfriction export --params ... --joint A --joint B``)
on ``examples/arm6``: a 6-joint STS3215 arm written as a lab writes one (classes with frictionloss and damping,
position actuators, keyframes, meshes in a meshdir, an included defaults file).

Each test names the mutation it catches.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjfriction.cli import main
from mjfriction.engine import load_plugin
from mjfriction.export.robot import export_robot, put_servo, read_servo
from mjfriction.paths import models_dir

load_plugin()

ROOT = Path(__file__).resolve().parents[2]
ARM = ROOT / "examples" / "arm6" / "arm6.xml"
JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper")
FITS = models_dir() / "servo_pendulum" / "identified"
M6, M1 = str(FITS / "m6.json"), str(FITS / "m1.json")


def _export(tmp_path, *extra, joints=JOINTS, replace=True, out=None):
    out = out or tmp_path / "out" / "arm.xml"
    args = ["export", "--params", M6, "--model", str(ARM), "--kp", "32", "--period", "0.005", "--out", str(out)]
    for j in joints:
        args += ["--joint", j]
    return main(args + (["--replace"] if replace else []) + list(extra)), out


@pytest.fixture(scope="module")
def arm_file(tmp_path_factory):
    """The whole arm exported in one call, shoulder_lift with M1's fit, written in another folder."""
    tmp = tmp_path_factory.mktemp("arm")
    joints = [*JOINTS[:1], f"{JOINTS[1]}={M1}", *JOINTS[2:]]
    rc, out = _export(tmp, joints=joints)
    assert rc == 0
    return out


def _step(m, d, seconds):
    for _ in range(int(round(seconds / m.opt.timestep))):
        mujoco.mj_step(m, d)


def test_one_call_puts_a_servo_on_every_named_joint_each_with_its_fit(arm_file):
    """Six joints, one command: each has its goal, enable and friction actuators and its instances, the
    model's own position actuators are gone, and ``--joint NAME=FILE`` gave that joint the other fit. Mutation
    caught: only the last --joint exported (the old CLI), the per-joint file ignored."""
    from mjfriction.engine import plugin_config
    from mjfriction.identification.model import read_model

    spec = mujoco.MjSpec.from_file(str(arm_file))
    names = [a.name for a in spec.actuators]
    assert names == [f"{j}_{x}" for j in JOINTS for x in ("goal", "enable", "friction")]
    cfg = {p.name: dict(p.config) for p in spec.plugins}
    assert cfg["shoulder_lift_friction"] == plugin_config(read_model(M1).law)
    assert cfg["elbow_flex_friction"] == plugin_config(read_model(M6).law)
    assert float(cfg["shoulder_lift_servo"]["kt"]) == read_model(M1).actuator.kt
    for j in JOINTS:
        joint = spec.joint(j)
        assert joint.frictionloss == 0.0 and not any(joint.damping)


def test_a_joint_the_model_drives_or_brakes_is_refused_without_replace(tmp_path, capsys):
    """Without --replace: one line naming the joint, its actuator and its frictionloss and damping, exit 2,
    nothing written. Mutation caught: the model's position actuator left fighting the servo, the class default
    frictionloss kept beside the fit's friction."""
    rc, out = _export(tmp_path, joints=("elbow_flex",), replace=False)
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "'elbow_flex' has actuator 'elbow_flex', frictionloss 0.1, damping 0.6" in err and "--replace" in err
    assert not out.parent.exists() or not any(out.parent.iterdir())


def test_replace_says_what_it_removed_and_keeps_the_other_controls_and_keyframes(tmp_path, capsys):
    """Three of six joints: the other three position actuators stay, with their keyframe controls; each key's
    servo goal is the key's joint position and its enable 1. Mutation caught: keyframe controls padded with 0
    (goal 0 rad, torque off), the kept controls shifted."""
    rc, out = _export(tmp_path, joints=("shoulder_lift", "elbow_flex", "wrist_flex"))
    text = capsys.readouterr().out
    assert rc == 0
    assert "joint 'elbow_flex': removed the model's actuator 'elbow_flex'" in text
    assert "joint 'elbow_flex': removed its frictionloss 0.1 and damping 0.6" in text
    stock = mujoco.MjModel.from_xml_path(str(ARM))
    m = mujoco.MjModel.from_xml_path(str(out))
    for k in range(stock.nkey):
        np.testing.assert_array_equal(m.key_qpos[k], stock.key_qpos[k])
        for i in range(m.nu):
            name = m.actuator(i).name
            if name.endswith("_goal"):
                expect = stock.key_qpos[k, stock.joint(name[:-5]).qposadr[0]]
            elif name.endswith("_enable"):
                expect = 1.0
            elif name.endswith("_friction"):
                expect = 0.0
            else:
                expect = stock.key_ctrl[k, stock.actuator(name).id]
            assert m.key_ctrl[k, i] == expect, (k, name)


def test_a_keyframe_reset_holds_the_pose(arm_file):
    """From each key (and from mj_resetData's zero pose after it) the servos hold: no lurch toward 0 rad, the
    deviation within the P loop's sag under gravity (10-16 mrad here), no creep once settled. Before, the
    firmware's rate-limited goal started at 0 rad after a reset and the arm lurched up to 0.61 rad. Mutation
    caught: the limiter started at 0 after a reset, keyframe goals of 0."""
    m = mujoco.MjModel.from_xml_path(str(arm_file))
    d = mujoco.MjData(m)
    for reset in (lambda: mujoco.mj_resetDataKeyframe(m, d, 0), lambda: mujoco.mj_resetDataKeyframe(m, d, 1),
                  lambda: mujoco.mj_resetData(m, d)):
        reset()
        q0, worst = d.qpos.copy(), 0.0
        for _ in range(int(1.0 / m.opt.timestep)):
            mujoco.mj_step(m, d)
            worst = max(worst, float(np.abs(d.qpos - q0).max()))
        q1 = d.qpos.copy()
        _step(m, d, 1.0)
        assert worst < 0.03, worst
        assert float(np.abs(d.qpos - q1).max()) < 1e-6  # held by the friction, rad over 1 s


def test_the_stock_arm_creeps_where_the_servo_arm_holds(arm_file):
    """The comparison the export is for: the stock arm (frictionloss, MuJoCo's soft friction) creeps under
    gravity from its home key; the servo arm does not move once settled. Mutation caught: a friction that does
    not hold (the test above would creep too)."""
    stock = mujoco.MjModel.from_xml_path(str(ARM))
    d = mujoco.MjData(stock)
    mujoco.mj_resetDataKeyframe(stock, d, 0)
    _step(stock, d, 1.0)
    q1 = d.qpos.copy()
    _step(stock, d, 1.0)
    assert float(np.abs(d.qpos - q1).max()) > 1e-5


def test_a_step_moves_the_joint_and_torque_off_lets_it_fall(arm_file):
    """A 0.2 rad goal step on the elbow is reached (90 % within 0.3 s); the torque enable off lets the loaded
    shoulder fall. Mutation caught: the goal control not wired, the enable ignored."""
    m = mujoco.MjModel.from_xml_path(str(arm_file))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    _step(m, d, 0.5)
    e = m.joint("elbow_flex").qposadr[0]
    q0 = d.qpos[e]
    d.ctrl[m.actuator("elbow_flex_goal").id] += 0.2
    _step(m, d, 0.3)
    assert d.qpos[e] - q0 > 0.9 * 0.2
    s = m.joint("shoulder_lift").qposadr[0]
    before = d.qpos[s]
    d.ctrl[m.actuator("shoulder_lift_enable").id] = 0.0
    _step(m, d, 0.5)
    assert abs(d.qpos[s] - before) > 0.1


def test_the_file_loads_from_its_own_folder_and_the_input_is_untouched(arm_file, tmp_path):
    """Written in another folder, the file loads in a fresh process whose working directory is elsewhere (the
    meshdir rewritten; the include read in); the input's bytes are unchanged. Mutation caught: relative mesh
    paths kept (a file that does not load), the model overwritten."""
    before = ARM.read_bytes()
    code = ("import sys, mujoco; mujoco.mj_loadPluginLibrary(sys.argv[1]); "
            "m = mujoco.MjModel.from_xml_path(sys.argv[2]); print(m.nmesh, m.nu)")
    r = subprocess.run([sys.executable, "-c", code, load_plugin(), str(arm_file)], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["2", "18"]
    assert ARM.read_bytes() == before


def test_export_onto_an_exported_file_adds_servos(tmp_path, capsys):
    """Three joints, then the other three on the exported file: the second file has all six servos and steps.
    Mutation caught: the friction solve's leader the first friction instance (a servo added after it refused,
    'expected every other plugin actuator before ...')."""
    rc, first = _export(tmp_path, joints=JOINTS[:3])
    assert rc == 0
    second = tmp_path / "out" / "arm_all.xml"
    args = ["export", "--params", M6, "--model", str(first), "--kp", "32", "--period", "0.005", "--out", str(second),
            "--replace"]
    for j in JOINTS[3:]:
        args += ["--joint", j]
    assert main(args) == 0
    m = mujoco.MjModel.from_xml_path(str(second))
    assert sum(m.actuator(i).name.endswith("_goal") for i in range(m.nu)) == 6
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    _step(m, d, 0.5)
    assert np.all(np.isfinite(d.qpos))


def _params(tmp_path, edit) -> str:
    doc = json.loads(Path(M6).read_text())
    edit(doc)
    p = tmp_path / "fit.json"
    p.write_text(json.dumps(doc))
    return str(p)


@pytest.mark.parametrize("case,key", [
    (["--period", "nan"], "--period"), (["--period", "inf"], "--period"), (["--kp", "inf"], "--kp"),
    (["--vin", "0"], "--vin"), (["--vin", "-12"], "--vin"), (["--period", "0.0045"], "--period"),
    (["--joint", "knee"], "--joint"), (["--joint", "elbow_flex,wrist_flex"], "--joint"),
    (["--joint", "elbow_flex", "--joint", "elbow_flex"], "--joint"),
    ("R=0", "plant.R"), ("max_duty=-0.5", "plant.max_duty"), ("armature=-1", "plant.armature"),
    ("no alpha", "friction.alpha"), ("latency=0.007", "plant.latency"),
    ("out=model", "--out"), ("out=folder", "--out")])
def test_bad_input_is_one_line_naming_the_option_or_key_and_nothing_is_written(tmp_path, capsys, case, key):
    """Each: exit 2, one line naming the option or the params file's key, no file (and no temporary file) left.
    Mutation caught: a traceback (nan, inf, a zero supply, R = 0, a folder as --out), a params file written
    with max_duty < 0 or armature < 0, a missing friction parameter exported at its default (alpha 1.35), the
    user's model overwritten."""
    params, out, joints, extra = M6, tmp_path / "o" / "arm.xml", ["elbow_flex"], []
    edits = {"R=0": lambda d: d["plant"].update(R=0.0), "max_duty=-0.5": lambda d: d["plant"].update(max_duty=-0.5),
             "armature=-1": lambda d: d["plant"].update(armature=-1.0),
             "no alpha": lambda d: d["friction"].pop("alpha"),
             "latency=0.007": lambda d: d["plant"].update(latency=0.007)}
    model = ARM
    if isinstance(case, str) and case in edits:
        params = _params(tmp_path, edits[case])
    elif case == "out=model":
        folder = tmp_path / "copy"
        shutil.copytree(ARM.parent, folder)
        model = out = folder / "arm6.xml"
    elif case == "out=folder":
        out = tmp_path / "o"
        out.mkdir()
    elif "--joint" in case:
        joints, extra = [], case
    else:
        extra = case
    before = model.read_bytes()
    args = ["export", "--params", params, "--model", str(model), "--kp", "32", "--period", "0.005", "--out", str(out),
            "--replace"]
    for j in joints:
        args += ["--joint", j]
    argv = args + extra
    if "--period" in extra:  # the later --period wins in argparse: replace the default one
        i = argv.index("--period")
        del argv[i:i + 2]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and f"'{key}'" in err, err
    assert model.read_bytes() == before
    if case != "out=model" and case != "out=folder":
        assert not out.exists()
    assert not list(tmp_path.rglob(".*.tmp"))


def test_the_python_route_is_the_cli_s(tmp_path):
    """``read_servo`` + ``put_servo`` on an MjSpec (the documented Python route) give the CLI's file, and refuse
    what it refuses. Mutation caught: two routes with different checks."""
    spec = mujoco.MjSpec.from_file(str(ARM))
    fit = read_servo(M6, kp=32.0, period=0.005)
    with pytest.raises(Exception, match="--replace"):
        put_servo(spec, "elbow_flex", fit, period=0.005)
    put_servo(spec, JOINTS[0], M1, kp=32.0, period=0.005, replace=True)  # a params file in one call
    for j in JOINTS[1:]:
        put_servo(spec, j, fit, period=0.005, replace=True)
    xml, _ = export_robot(ARM, {JOINTS[0]: M1, **dict.fromkeys(JOINTS[1:], M6)}, kp=32.0, period=0.005,
                          replace=True)
    from mjfriction.export.scenario import to_xml

    assert to_xml(spec, []) == xml
    bad = _params(tmp_path, lambda d: d["plant"].update(max_duty=-0.5))
    with pytest.raises(Exception, match="plant.max_duty"):
        put_servo(mujoco.MjSpec.from_file(str(ARM)), "elbow_flex", bad, kp=32.0, period=0.005, replace=True)


def test_a_fit_s_latency_is_carried_by_the_servo(tmp_path):
    """A fit with 10 ms of command latency (two 5 ms periods): the file's servo delays the goal by exactly two
    periods: from rest, the joint's trajectory after a goal step is the no-latency one shifted by 10 ms, bit
    for bit. Mutation caught: the latency refused (the old export) or dropped, a delay of one period."""
    late = _params(tmp_path, lambda d: d["plant"].update(latency=0.01))
    runs = []
    for params in (M6, late):
        out = tmp_path / f"l{len(runs)}.xml"
        export_robot(ARM, {"elbow_flex": params}, kp=32.0, period=0.005, replace=True, out=out)
        m = mujoco.MjModel.from_xml_path(str(out))
        m.opt.gravity[:] = 0.0
        d = mujoco.MjData(m)
        mujoco.mj_resetData(m, d)
        g = m.actuator("elbow_flex_goal").id
        d.ctrl[m.actuator("elbow_flex_enable").id] = 1.0
        trace = []
        for i in range(400):
            d.ctrl[g] = 0.3 if i >= 40 else 0.0
            mujoco.mj_step(m, d)
            trace.append(d.qpos[m.joint("elbow_flex").qposadr[0]])
        runs.append(np.array(trace))
    shift = int(round(0.01 / m.opt.timestep))
    assert np.any(runs[0] != 0.0)
    np.testing.assert_array_equal(runs[1][shift:], runs[0][:-shift])


def test_a_scenario_s_own_firmware_exports(tmp_path):
    """``mjfriction export sts3215_m1_sine``: the servo bench's firmware is in the file (a ``mjfriction.servo``
    instance with the scenario's kp and BAM's start at 0), and the file stepped with the scenario's goals gives
    the testbed's run of the scenario, sample by sample. Mutation caught: the firmware dropped (the motor a
    plain actuator the user must drive with volts, as before)."""
    from mjfriction import run_scenario

    out = tmp_path / "bench.xml"
    assert main(["export", "sts3215_m1_sine", "--out", str(out)]) == 0
    spec = mujoco.MjSpec.from_file(str(out))
    servo = [dict(p.config) for p in spec.plugins if p.plugin_name == "mjfriction.servo"]
    assert len(servo) == 1 and servo[0]["start"] == "zero" and float(servo[0]["kp"]) == 16.0
    res = run_scenario("sts3215_m1_sine", write=False)
    q, goal = res.signal("/state/true", "q"), res.signal("/command", "goal")
    enable = res.signal("/command", "enable")
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    mujoco.mj_resetData(m, d)
    replay = []
    for i in range(len(q)):
        replay.append(d.qpos[0])
        d.ctrl[m.actuator("motor").id], d.ctrl[m.actuator("emf").id] = goal[i], enable[i]
        mujoco.mj_step(m, d)
    np.testing.assert_array_equal(np.array(replay), q)


def test_the_engine_plugin_page_s_robot_example_runs(monkeypatch):
    """The Python block of docs/engine-plugin.md's "A whole robot" runs as written (from the repository root)
    and leaves the arm holding ``home`` after its goal step. Mutation caught: the page's example out of step
    with the API."""
    import re

    text = (ROOT / "docs" / "engine-plugin.md").read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if "put_servo" in b)
    monkeypatch.chdir(ROOT)
    scope = {}
    exec(compile(block, "docs/engine-plugin.md", "exec"), scope)  # noqa: S102 - the page's own example
    m, d = scope["m"], scope["d"]
    e = m.joint("elbow_flex").qposadr[0]
    assert abs(d.qpos[e] - (1.57 + 0.2)) < 0.05 and np.all(np.isfinite(d.qpos))
