"""Identified servos on a whole robot: a params file's firmware and friction put on joints of any ``MjSpec``.

:func:`read_servo` reads and checks a fit (``params.json`` or one of BAM's files) for a robot's joint: the
firmware constants against the bench's declared ranges, the supply, gain and period as a servo on a robot runs
them. :func:`put_servo` puts it on one joint of a spec: the firmware (``mjfriction.servo``: controls
``<joint>_goal``, rad, and ``<joint>_enable``), the friction (``mjfriction.friction``) and the identified rotor
inertia as the joint's armature, refusing a joint the model already drives or brakes (an actuator, a
``frictionloss``, a ``damping``) unless ``replace``, and rewriting every keyframe's controls (the goal at the
key's joint position, the torque enabled, the model's other controls kept). :func:`export_robot` is
``mjfriction export --params ... --joint A --joint B=OTHER.json``: a user's file with servos on every named
joint, its asset paths rewritten for the folder it is written to, checked to load there, never over its input.
"""

from __future__ import annotations

import math
import os
import types
from dataclasses import dataclass
from pathlib import Path

import mujoco

from ..actuators.firmware import MODE_KEYS
from ..engine import has_kernel
from ..engine.export import attach_law, attach_servo
from ..errors import ConfigError
from ..identification.model import read_model
from .scenario import to_xml, write_file

__all__ = ["ServoFit", "read_servo", "put_servo", "export_robot"]

_ROBOT_SETS = ("kp", "vin", "damping")  # the firmware constants a robot's servo takes from the call, not the fit


@dataclass(frozen=True)
class ServoFit:
    """A fit read for a robot's joint: its law, its firmware at the robot's gain and supply, and where from."""

    path: str
    law: object  # the identified friction law
    firmware: types.SimpleNamespace  # the fields attach_servo reads
    armature: float  # kg·m²
    latency: float  # s
    description: str  # the actuator description's name
    q_offset: float  # rad: the bench's arm tilt (not a robot's)


def _number(value, option: str, what: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)) \
            or (positive and not float(value) > 0.0) or (not positive and float(value) < 0.0):
        raise ConfigError(option, what, got=value, has_got=True)
    return float(value)


def read_servo(params, *, kp: float, period: float, vin: float | None = None, actuator=None) -> ServoFit:
    """The fit of ``params`` (a path) as a servo running at firmware gain ``kp`` every ``period`` s, on the
    supply ``vin`` (V; default: the fit's, else its description's). Raises ConfigError naming the file's key or
    the option (``--kp``, ``--period``, ``--vin``): a gain or period that is not a finite number of its range,
    a constant outside the bench's declared range, a law without a kernel, a latency that is not a whole number
    of periods."""
    kp = _number(kp, "--kp", "the firmware gain the servo runs at (a finite number >= 0)")
    period = _number(period, "--period", "the firmware's sample period (a finite number of s > 0)", positive=True)
    if vin is not None:
        vin = _number(vin, "--vin", "the supply voltage (a finite number of V > 0)", positive=True)
    bench = read_model(params, actuator)
    a = bench.actuator
    if not has_kernel(bench.law):
        raise ConfigError("friction.law", "a law with a kernel in the engine plugin", file=str(params),
                          got=bench.law.name, has_got=True)
    supply = vin if vin is not None else a.vin if a.vin is not None else a.default_vin
    if supply is None and a.mode != "torque_pd":
        raise ConfigError("--vin", f"the supply voltage (the description '{a.name}' gives none)")
    if a.mode != "torque_pd" and not supply > 0.0:
        raise ConfigError("--vin" if vin is not None else "plant.vin", "a supply voltage > 0 V", got=supply,
                          has_got=True, file=None if vin is not None else str(params))
    steps = round(a.latency / period)
    if a.latency and abs(steps * period - a.latency) > 1e-9 * a.latency:
        raise ConfigError("plant.latency", f"a whole number of firmware periods of {period:g} s (or give --period "
                          "a divisor of it)", file=str(params), got=a.latency, has_got=True)
    damping = a.damping if a.damping is not None else a.default_damping
    fit = {k: getattr(a, k) for k in MODE_KEYS[a.mode] if k not in _ROBOT_SETS}
    firmware = types.SimpleNamespace(mode=a.mode, **fit, kp=kp, vin=supply or 0.0, damping=damping)
    return ServoFit(path=str(params), law=bench.law, firmware=firmware, armature=float(a.armature),
                    latency=float(a.latency), description=a.name, q_offset=float(a.q_offset))


def _joint(spec: mujoco.MjSpec, joint: str):
    hinges = [x for x in spec.joints if x.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)]
    for j in hinges:
        if j.name == joint:
            return j
    raise ConfigError("--joint", "a hinge or slide joint of the model: " + ", ".join(j.name for j in hinges),
                      got=joint, has_got=True)


def _on_joint(spec: mujoco.MjSpec, joint: str) -> list:
    return [a for a in spec.actuators if a.trntype == mujoco.mjtTrn.mjTRN_JOINT and a.target == joint]


@dataclass
class _Keys:
    """Every keyframe of a spec as compiled (full rows), and what maps actuators to its controls and states."""

    actuators: list[str]  # in control order
    act: dict[str, list[int]]  # actuator -> its activation indices
    qadr: dict[str, int]  # joint -> qpos address
    rows: list[dict[str, list[float]]]  # per key: qpos, qvel, act, ctrl, mpos, mquat


def _keyframes(spec: mujoco.MjSpec) -> _Keys:
    m = spec.compile()
    names = [m.actuator(i).name for i in range(m.nu)]
    act = {names[i]: list(range(int(m.actuator_actadr[i]), int(m.actuator_actadr[i]) + int(m.actuator_actnum[i])))
           for i in range(m.nu)}
    rows = [{f: [float(x) for x in getattr(m, f"key_{f}")[i]] for f in ("qpos", "qvel", "act", "ctrl", "mpos",
                                                                          "mquat")} for i in range(m.nkey)]
    return _Keys(names, act, {m.joint(i).name: int(m.jnt_qposadr[i]) for i in range(m.njnt)}, rows)


def _rewrite_keys(spec: mujoco.MjSpec, keys: _Keys, gone: set[str], joint: str, n_state: int) -> None:
    """Every key whole again (MjSpec drops a key's qpos when an actuator is deleted after a compile): its state as
    it was, the removed actuators' controls and states out, the servo's goal at the key's joint position, its
    torque on, its friction state 0."""
    kept = [i for i, n in enumerate(keys.actuators) if n not in gone]
    kept_act = [q for n in keys.actuators if n not in gone for q in keys.act[n]]
    for key, row in zip(spec.keys, keys.rows, strict=True):
        key.qpos, key.qvel = row["qpos"], row["qvel"]
        key.act = [row["act"][q] for q in kept_act] + [0.0] * n_state
        key.ctrl = [row["ctrl"][i] for i in kept] + [row["qpos"][keys.qadr[joint]], 1.0, 0.0]
        if row["mpos"]:
            key.mpos, key.mquat = row["mpos"], row["mquat"]


def put_servo(spec: mujoco.MjSpec, joint: str, fit, *, period: float, kp: float | None = None,
              vin: float | None = None, actuator=None, replace: bool = False, start: str = "position") -> list[str]:
    """Put the servo ``fit`` on ``joint`` of ``spec``; returns the notes to print.

    ``fit`` is a params file (its path; read and checked by :func:`read_servo` at gain ``kp``, supply ``vin``,
    description ``actuator``) or a :class:`ServoFit` read once for several joints.

    Adds the actuators ``<joint>_goal`` (goal position, rad) and ``<joint>_enable`` (torque enable) of a
    ``mjfriction.servo`` instance updating every ``period`` s, then ``<joint>_friction`` (the identified law),
    and sets the joint's armature to the fit's rotor inertia. A joint the model already drives (an actuator
    with a joint transmission on it) or brakes (``frictionloss``, ``damping``) is refused naming it, unless
    ``replace``: those actuators are removed, the joint's frictionloss and damping set to 0, and the notes say
    so. Every keyframe's controls are rewritten: the goal at the key's joint position, the torque enabled, the
    model's other controls kept. Raises ConfigError (``--joint``, ``--period``) and leaves ``spec`` untouched
    where it does."""
    if not isinstance(fit, ServoFit):
        if kp is None:
            raise ConfigError("--kp", "the firmware gain the servo runs at (kp=...) with a params file")
        fit = read_servo(fit, kp=kp, period=period, vin=vin, actuator=actuator)
    j = _joint(spec, joint)
    h = float(spec.option.timestep)
    steps = round(period / h)
    if steps < 1 or abs(steps * h - period) > 1e-9 * period:
        raise ConfigError("--period", f"a whole number of the model's physics steps of {h:g} s", got=period,
                          has_got=True)
    mine = (f"{joint}_goal", f"{joint}_enable", f"{joint}_friction")
    taken = {a.name for a in spec.actuators} | {p.name for p in spec.plugins}
    for n in (*mine, f"{joint}_servo"):
        if n in taken:
            raise ConfigError("--joint", f"a model without an actuator or plugin instance named '{n}' (the name of "
                              "one the servo adds)", got=joint, has_got=True)
    drives = _on_joint(spec, joint)
    brakes = [k for k, on in (("frictionloss", float(j.frictionloss) > 0.0), ("damping", _damping(j))) if on]
    if (drives or brakes) and not replace:
        what = [f"actuator '{a.name}'" for a in drives] + [f"{k} {_value(j, k):g}" for k in brakes]
        raise ConfigError("--joint", f"a joint the model neither drives nor brakes: '{joint}' has "
                          f"{', '.join(what)} (--replace removes them; the servo's fit carries its friction)",
                          got=joint, has_got=True)
    keys = _keyframes(spec)
    notes = []
    gone = {a.name for a in drives}
    for a in drives:
        spec.delete(a)
    if drives:
        notes.append(f"joint '{joint}': removed the model's actuator{'s' if len(drives) > 1 else ''} "
                     + ", ".join(f"'{n}'" for n in sorted(gone)) + " (replaced by the servo)")
    if brakes:
        notes.append(f"joint '{joint}': removed its " + " and ".join(f"{k} {_value(j, k):g}" for k in brakes)
                     + " (the fit's friction replaces them)")
        j.frictionloss = 0.0
        j.damping = [0.0] * len(j.damping)
    notes.append(f"joint '{joint}': armature {fit.armature:.6g} kg·m² (the identified rotor inertia; the model had "
                 f"{float(j.armature):.6g})")
    j.armature = fit.armature
    f = fit.firmware
    attach_servo(spec, joint, f, steps * h, mine[0], mine[1], name=f"{joint}_servo", latency=fit.latency,
                 start=start)
    goal, enable = spec.actuator(mine[0]), spec.actuator(mine[1])
    if j.range[0] < j.range[1] and _limited(spec, j):
        goal.ctrlrange, goal.ctrllimited = [float(j.range[0]), float(j.range[1])], 1
    enable.ctrlrange, enable.ctrllimited = [0.0, 1.0], 1
    attach_law(spec, joint, fit.law, mine[2])
    _rewrite_keys(spec, keys, gone, joint, fit.law.n_state)
    notes.append(f"joint '{joint}': controls {mine[0]} (goal position, rad) and {mine[1]} (torque enable, 1/0); "
                 f"the firmware ('{fit.description}', {f.mode} mode, kp {f.kp:g}"
                 f"{f', {f.vin:g} V' if f.vin else ''}"
                 f"{f', latency {fit.latency:g} s' if fit.latency else ''}) updates every {steps * h:g} s"
                 + ("; keyframes: the goal at the key's position, the torque on" if keys.rows else ""))
    return notes


def _damping(j) -> bool:
    return any(float(x) != 0.0 for x in j.damping)  # MjSpec's damping: a polynomial's coefficients in velocity


def _value(j, k: str) -> float:
    v = getattr(j, k)
    return float(v[0]) if k == "damping" else float(v)


def _limited(spec: mujoco.MjSpec, j) -> bool:
    if j.limited == mujoco.mjtLimited.mjLIMITED_TRUE:
        return True
    return j.limited == mujoco.mjtLimited.mjLIMITED_AUTO and bool(spec.compiler.autolimits)


def _rebase_assets(spec: mujoco.MjSpec, model: Path, out: Path) -> list[str]:
    """Point the spec's asset folders at the model's files from ``out``'s folder: ``meshdir`` (meshes, skins,
    height fields) and ``texturedir`` (textures), where the model has such files (an include was read in
    already: its assets are the model's)."""
    notes = []
    base, dest = model.resolve().parent, out.resolve().parent
    spec.modelfiledir = str(dest) + os.sep  # the compile in to_xml resolves the paths as the written file will
    uses = {"meshdir": any(x.file for x in [*spec.meshes, *spec.skins, *spec.hfields]),
            "texturedir": any(x.file or any(x.cubefiles) for x in spec.textures)}
    for attr, used in uses.items():
        old = getattr(spec, attr) or ""
        if not used or os.path.isabs(old):
            continue
        new = os.path.relpath(base / old, dest)
        if new != (old or "."):
            setattr(spec, attr, new)
            notes.append(f"{attr} '{old or '.'}' written as '{new}' (the model's files, from {dest})")
    return notes


def export_robot(model, joints: dict[str, str], *, kp: float, period: float, vin: float | None = None,
                 actuator=None, replace: bool = False, out=None) -> tuple[str, list[str]]:
    """The MJCF text of a user's ``model`` with a servo on each joint of ``joints`` (joint -> params file), and
    the notes to print (:func:`put_servo`, one joint after another in the order given). Writes ``out`` when
    given: never over ``model``, a file that MuJoCo loads from its folder (asset paths rewritten; loaded back
    before it is kept), whole or not at all. Raises ConfigError naming the option or the file's key."""
    model = Path(model)
    if out is not None:
        out = Path(out)
        if out.exists() and out.is_dir():
            raise ConfigError("--out", "a file to write, not a folder", got=str(out), has_got=True)
        if out.exists() and model.exists() and os.path.samefile(out, model):
            raise ConfigError("--out", "a file other than --model (the input is never overwritten)", got=str(out),
                              has_got=True)
    fits = {}
    for params in joints.values():
        if params not in fits:
            fits[params] = read_servo(params, kp=kp, period=period, vin=vin, actuator=actuator)
    try:
        spec = mujoco.MjSpec.from_file(str(model))
    except Exception as e:  # noqa: BLE001 - MuJoCo's parser: its message is the one line
        raise ConfigError("--model", f"an MJCF model MuJoCo reads ({str(e).splitlines()[0]})", got=str(model),
                          has_got=True) from None
    notes = []
    for joint, params in joints.items():
        notes += put_servo(spec, joint, fits[params], period=period, replace=replace)
    offsets = {f.q_offset for f in fits.values() if f.q_offset}
    if offsets:
        notes.append("the fit's q_offset (the bench arm's tilt) is the bench's, not in the file")
    if out is not None:
        notes += _rebase_assets(spec, model, out)
    xml = to_xml(spec, notes)
    if out is not None:
        write_file(out, xml, check=True)
    return xml, notes
