"""Speed of identified servos on a whole robot: the 6-joint arm of ``examples/arm6`` in a C loop, as ratios.

Five models of the same arm, each stepped ``N`` times from its ``home`` keyframe in one ``mujoco.rollout`` call
(a C loop: no interpreter between steps), its controls held at the key's:

* ``bare``: the arm's bodies and joints only (no actuator, no frictionloss, no damping, no joint limits: the
  arm falls freely, as cheap as its dynamics): the baseline;
* ``as shipped``: the file as it comes (six ``position`` actuators, frictionloss and damping on every joint);
* ``servo + friction``: ``mjfriction export --params m6.json --joint ... --replace`` on all six joints
  (the firmware plugin and the identified friction on each);
* ``servo only``: the same file without the friction actuators;
* ``idle layout``: the bare arm with the servo arm's 18 actuators doing nothing (zero-gain ``general``
  actuators, six with an activation): MuJoCo's own cost of that layout, the floor of any plugin using it.

Every case is timed in turn, ``--repeats`` rounds, each divided by the bare arm's time taken right before it
(side by side, so a busy machine slows both alike); the table gives the median ratio of steps per second to the
bare arm (1.0: as fast) and the round-to-round range.

Run: ``python benchmarks/robot_speed.py [--repeats 9] [--csv FILE]`` (prints a Markdown table).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from mjfriction.engine import load_plugin
from mjfriction.export.robot import export_robot
from mjfriction.paths import models_dir

ROOT = Path(__file__).resolve().parents[1]
ARM = ROOT / "examples" / "arm6" / "arm6.xml"
JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper")
N = 20_000


def _bare() -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(ARM))
    for a in list(spec.actuators):
        spec.delete(a)
    for j in spec.joints:  # nothing on the joints, and no limits (a falling arm at its stops would cost a solve)
        j.frictionloss, j.damping = 0.0, [0.0] * len(j.damping)
        j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    for k in list(spec.keys):
        spec.delete(k)
    spec.add_key(name="home", qpos=list(mujoco.MjModel.from_xml_path(str(ARM)).key_qpos[0]))
    return spec.compile()


def _idle_layout() -> mujoco.MjModel:
    """The bare arm with the servo arm's actuator layout doing nothing: per joint two zero-gain ``general``
    actuators and a third with an activation (``integrator`` dynamics), as the goal, the enable and the
    friction: what MuJoCo itself costs for that layout, the floor of any plugin using it."""
    spec = mujoco.MjSpec.from_file(str(ARM))
    for a in list(spec.actuators):
        spec.delete(a)
    for k in list(spec.keys):
        spec.delete(k)
    for j in spec.joints:
        j.frictionloss, j.damping = 0.0, [0.0] * len(j.damping)
        j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        for role in ("goal", "enable", "friction"):
            a = spec.add_actuator(name=f"{j.name}_{role}", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            a.gainprm = [0.0] * 10
            if role == "friction":
                a.dyntype, a.actdim = mujoco.mjtDyn.mjDYN_INTEGRATOR, 1
    spec.add_key(name="home", qpos=list(mujoco.MjModel.from_xml_path(str(ARM)).key_qpos[0]))
    return spec.compile()


def _servo_file(folder: Path) -> Path:
    out = folder / "arm6_servo.xml"
    params = models_dir() / "servo_pendulum" / "identified" / "m6.json"
    export_robot(ARM, {j: str(params) for j in JOINTS}, kp=32.0, period=0.005, replace=True, out=out)
    return out


def _without(path: Path, plugin: str) -> mujoco.MjModel:
    """The servo arm without the actuators (and instances) of ``plugin``; keyframe controls cut to match."""
    spec = mujoco.MjSpec.from_file(str(path))
    m = spec.compile()
    keep = [i for i in range(m.nu) if not (m.actuator_plugin[i] >= 0 and
                                           spec.plugins[int(m.actuator_plugin[i])].plugin_name == plugin)]
    rows = [(list(m.key_qpos[k]), [float(m.key_ctrl[k, i]) for i in keep]) for k in range(m.nkey)]
    for a in [spec.actuators[i] for i in range(m.nu) if i not in keep]:
        spec.delete(a)
    for p in [p for p in spec.plugins if p.plugin_name == plugin]:
        spec.delete(p)
    for key, (qpos, ctrl) in zip(spec.keys, rows, strict=True):
        key.qpos, key.ctrl, key.act = qpos, ctrl, []
    return spec.compile()


def _time(m: mujoco.MjModel) -> float:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ctrl = np.tile(d.ctrl, (1, N, 1)) if m.nu else None
    t = time.perf_counter()
    rollout.rollout(m, d, state[None], ctrl, nstep=N)
    return time.perf_counter() - t


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--csv")
    args = ap.parse_args(argv)
    load_plugin()
    with tempfile.TemporaryDirectory() as tmp:
        servo = _servo_file(Path(tmp))
        cases = {"as shipped (6 position actuators, frictionloss, damping)": mujoco.MjModel.from_xml_path(str(ARM)),
                 "servo + friction on 6 joints": mujoco.MjModel.from_xml_path(str(servo)),
                 "servo only": _without(servo, "mjfriction.friction"),
                 "the same 18 actuators idle (zero-gain general, 6 with an activation; no plugin)": _idle_layout()}
    bare = _bare()
    ratios = {name: [] for name in cases}
    for m in cases.values():  # warm-up
        _time(m), _time(bare)
    for _ in range(args.repeats):
        for name, m in cases.items():
            base = _time(bare)
            ratios[name].append(base / _time(m))
    rows = [(name, statistics.median(r), min(r), max(r)) for name, r in ratios.items()]
    print(f"| arm6, {N} steps of {bare.opt.timestep:g} s in a C loop (mujoco.rollout) | steps/s vs the bare arm "
          "(median) | range |")
    print("|---|---|---|")
    for name, med, lo, hi in rows:
        print(f"| {name} | {med:.2f} | {lo:.2f}-{hi:.2f} |")
    if args.csv:
        with open(args.csv, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["case", "ratio_to_bare_median", "ratio_min", "ratio_max", "repeats", "steps"])
            for name, med, lo, hi in rows:
                w.writerow([name, f"{med:.3f}", f"{lo:.3f}", f"{hi:.3f}", args.repeats, N])


if __name__ == "__main__":
    main()
