"""A model's friction as engine-plugin elements: what ``mjfriction export`` writes.

:func:`attach_law` turns one actuator of an :class:`mujoco.MjSpec` (or a new one on a joint) into a
``mjfriction.friction`` plugin actuator with its own plugin instance (``<extension><plugin><instance>`` with
the law's ``<config>``); :func:`plugin_spec` does it for every friction actuator of a built plant, so the
file runs in any MuJoCo program that loaded the library (:func:`mjfriction.engine.load_plugin`).
"""

from __future__ import annotations

import ctypes
from contextlib import contextmanager

import mujoco

from . import PLUGIN, load_plugin, plugin_config

__all__ = ["attach_law", "attach_servo", "plugin_spec", "servo_spec", "SERVO", "SERVO_KEYS"]

SERVO = "mjfriction.servo"
"""The registered name of the servo-firmware actuator plugin."""

SERVO_KEYS = {
    "voltage": ("kp", "vin", "error_gain", "error_gain_ratio", "max_duty", "goal_rate", "kt", "R", "current_limit",
                "ff_coulomb", "ff_viscous"),
    "current_pd": ("kp", "vin", "goal_rate", "kt", "R", "damping", "max_current"),
    "torque_pd": ("kp", "goal_rate", "damping", "max_torque", "torque_ratio"),
}
"""The firmware constants each mode reads (:class:`~mjfriction.actuators.Firmware`), besides ``mode`` and ``period``;
the library refuses a key its mode does not use."""


def attach_law(spec: mujoco.MjSpec, joint: str, law, name: str) -> mujoco.MjsActuator:
    """Make the actuator ``name`` of ``spec`` (added on ``joint`` if there is none) the friction plugin
    actuator of ``law`` on ``joint``: joint transmission, gear 1, ``actdim`` the law's number of states, its
    plugin instance named after it. Returns the actuator."""
    load_plugin()
    config = plugin_config(law)  # a law without a kernel: TypeError, before the spec is touched
    return _plugin_actuator(spec, name, joint, _instance(spec, PLUGIN, name, config), law.n_state)


def _instance(spec: mujoco.MjSpec, plugin: str, name: str, config: dict[str, str]) -> mujoco.MjsPlugin:
    spec.activate_plugin(plugin)  # idempotent
    p = spec.add_plugin(name=name, plugin_name=plugin, active=True)
    p.config = config
    return p


def _plugin_actuator(spec: mujoco.MjSpec, name: str, joint: str, instance, actdim: int) -> mujoco.MjsActuator:
    """The actuator ``name`` (added on ``joint`` if there is none) as a plugin actuator of ``instance``: joint
    transmission, gear 1, no built-in gain, bias or dynamics."""
    try:
        a = spec.actuator(name)
    except (KeyError, ValueError):
        a = None
    if a is None:
        a = spec.add_actuator(name=name, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    a.target, a.trntype = joint, mujoco.mjtTrn.mjTRN_JOINT
    a.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    a.gaintype, a.gainprm = mujoco.mjtGain.mjGAIN_FIXED, [1.0] + [0.0] * 9
    a.biastype, a.biasprm = mujoco.mjtBias.mjBIAS_NONE, [0.0] * 10
    a.dyntype, a.actdim = mujoco.mjtDyn.mjDYN_NONE, actdim
    a.plugin = instance
    return a


def attach_servo(spec: mujoco.MjSpec, joint: str, firmware, period: float, goal: str, enable: str | None,
                 name: str = "servo") -> None:
    """Make the actuators ``goal`` and ``enable`` of ``spec`` (added on ``joint`` where missing; ``enable`` None:
    none, the torque always on) the servo-firmware plugin's on ``joint``: the goal's control is the goal
    position and its force the motor's torque, the enable's control the torque enable and its force the back-EMF
    term. ``firmware``: an object with the fields of
    :class:`~mjfriction.plants.servo_pendulum.ServoPendulumParams` (mode and constants); ``period``: the firmware's
    sample period (s, a whole number of physics steps). Call it before :func:`attach_law` on the same joint (the
    friction must see the servo's torque of the same step)."""
    load_plugin()
    config = {"mode": firmware.mode, "period": repr(float(period))}
    config.update({k: repr(float(getattr(firmware, k))) for k in SERVO_KEYS[firmware.mode]})
    p = _instance(spec, SERVO, name, config)
    for actuator in (goal, enable):
        if actuator is not None:
            _plugin_actuator(spec, actuator, joint, p, 0)


def servo_spec(plant, period: float) -> mujoco.MjSpec:
    """A copy of a built servo bench's model (:class:`~mjfriction.plants.servo_pendulum.ServoPendulum`) with its
    firmware (``motor`` and ``emf``, ``period`` s a sample) and its friction as plugin actuators."""
    from ..injection import dispatcher

    with dispatcher.compiling():
        spec = plant._spec.copy()
    attach_servo(spec, "shaft", plant.params, period, "motor", "emf", name="servo")
    for joint, law in plant.friction.items():
        if law is not None:
            attach_law(spec, joint, law, plant._friction_actuators[joint])
    return spec


def plugin_spec(plant) -> mujoco.MjSpec:
    """A copy of a built plant's model specification with each friction actuator a plugin actuator (the same
    names, the same actuator order: the controls keep their indices)."""
    from ..injection import dispatcher

    with dispatcher.compiling():
        spec = plant._spec.copy()
    for joint, law in plant.friction.items():
        if law is not None:
            attach_law(spec, joint, law, plant._friction_actuators[joint])
    return spec


def export_scenario(path, overrides=(), out=None, plugins=()) -> tuple[str, list[str]]:
    """The MJCF text of a scenario's model with its friction as plugin elements, and the notes to print (what
    of the scenario the file does not carry: the controller, sensors and references are the testbed's Python).
    Writes ``out`` when given (whole or not at all). Raises ConfigError naming the law without a kernel."""
    from ..errors import ConfigError
    from ..scenario import load_scenario

    sc = load_scenario(path, overrides, plugins=plugins)
    notes = []
    with sc.build_plant() as plant:
        for joint, law in plant.friction.items():
            if law is not None and law.name not in _kernel_laws():
                raise ConfigError(f"friction.{joint}.law", "a law with a kernel in the engine plugin ("
                                  + ", ".join(sorted(_kernel_laws())) + "); a law written in Python runs in the "
                                  "testbed only", file=str(sc.path), got=law.name, has_got=True)
        spec = plugin_spec(plant)
        if plant.periodic_torques():
            notes.append("the scenario's position-periodic joint torques (a motor's ripple) are not in the file")
        xml = to_xml(spec, notes)
    notes.append("the controller, observer, sensors and reference are the testbed's (Python), not in the file: "
                 "drive the model's own actuators from your program")
    if out is not None:
        _write(out, xml)
    return xml, notes


@contextmanager
def full_precision():
    """MuJoCo's XML writer at 17 significant digits, the shortest that reads back as the same doubles (its
    default is 6: a plant's computed mass position or a fit's armature would come back rounded). The writer's
    own switch, ``_mjPRIVATE__set_xml_precision`` of ``libmujoco`` (what MuJoCo's tests use); yields whether it
    was found."""
    from .build import _libmujoco

    lib = ctypes.CDLL(str(_libmujoco(mujoco)))
    try:
        get, put = lib._mjPRIVATE__get_xml_precision, lib._mjPRIVATE__set_xml_precision
    except AttributeError:
        yield False
        return
    old = get()
    put(17)
    try:
        yield True
    finally:
        put(old)


def to_xml(spec: mujoco.MjSpec, notes: list[str]) -> str:
    """``spec`` as MJCF text at full precision (a note where this MuJoCo lacks the switch)."""
    with full_precision() as full:
        xml = spec.to_xml()
    if not full:
        notes.append("this MuJoCo's XML writer keeps 6 significant digits: the file's numbers are rounded")
    return xml


def _kernel_laws() -> set[str]:
    from . import laws

    return set(laws())


def _write(out, text: str) -> None:
    import os
    from pathlib import Path

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, out)


def export_servo(params, model, joint: str, *, kp: float, period: float, vin: float | None = None,
                 actuator=None, out=None) -> tuple[str, list[str]]:
    """The MJCF text of a user's ``model`` with an identified servo on ``joint``: the firmware of the params
    file's actuator description (``mjfriction.servo``: controls ``<joint>_goal``, rad, and ``<joint>_enable``) at
    gain ``kp`` updating every ``period`` s, the identified friction (``mjfriction.friction``) and the identified
    rotor inertia as the joint's armature; and the notes to print. Writes ``out`` when given. Raises ConfigError
    naming the option or the file's key."""
    import types

    from ..errors import ConfigError
    from ..identification.model import read_model

    bench = read_model(params, actuator)
    a = bench.actuator
    if a.latency:
        raise ConfigError("plant.latency", "no command latency (the engine plugin's firmware has none; it runs in "
                          "the testbed's replay only)", file=str(params), got=a.latency, has_got=True)
    if bench.law.name not in _kernel_laws():
        raise ConfigError("friction.law", "a law with a kernel in the engine plugin", file=str(params),
                          got=bench.law.name, has_got=True)
    supply = vin if vin is not None else a.vin if a.vin is not None else a.default_vin
    if supply is None and a.mode != "torque_pd":
        raise ConfigError("--vin", f"the supply voltage (the description '{a.name}' gives none)")
    if not kp >= 0.0:
        raise ConfigError("--kp", "the firmware gain the servo runs at (>= 0)", got=kp, has_got=True)
    try:
        spec = mujoco.MjSpec.from_file(str(model))
    except Exception as e:  # noqa: BLE001 - MuJoCo's parser: its message is the one line
        raise ConfigError("--model", f"an MJCF model MuJoCo reads ({str(e).splitlines()[0]})", got=str(model),
                          has_got=True) from None
    j = spec.joint(joint) if joint in {x.name for x in spec.joints} else None
    if j is None or j.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
        raise ConfigError("--joint", "a hinge or slide joint of the model: " + ", ".join(
            x.name for x in spec.joints if x.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)),
            got=joint, has_got=True)
    h = float(spec.option.timestep)
    steps = round(period / h)
    if steps < 1 or abs(steps * h - period) > 1e-9 * period:
        raise ConfigError("--period", f"a whole number of the model's physics steps of {h:g} s", got=period,
                          has_got=True)
    names = {x.name for x in spec.actuators}
    mine = (f"{joint}_goal", f"{joint}_enable", f"{joint}_friction")
    for n in mine:
        if n in names:
            raise ConfigError("--joint", f"a model without an actuator named '{n}' (the name of the actuator added)",
                              got=joint, has_got=True)
    damping = a.damping if a.damping is not None else a.default_damping
    firmware = types.SimpleNamespace(**{k: getattr(a, k) for k in ("mode", "error_gain", "error_gain_ratio",
                                                                    "max_duty", "goal_rate", "kt", "R",
                                                                    "current_limit", "max_current", "max_torque",
                                                                    "torque_ratio", "ff_coulomb", "ff_viscous")},
                                     kp=kp, vin=supply or 0.0, damping=damping)
    notes = [f"joint '{joint}': armature {a.armature:.6g} kg·m² (the identified rotor inertia; the model had "
             f"{float(j.armature):.6g})",
             f"controls: {mine[0]} (goal position, rad) and {mine[1]} (torque enable, 1/0); the firmware "
             f"('{a.name}', {a.mode} mode, kp {kp:g}{f', {supply:g} V' if supply else ''}) updates every "
             f"{period:g} s"]
    j.armature = a.armature
    attach_servo(spec, joint, firmware, steps * h, mine[0], mine[1], name=f"{joint}_servo")
    attach_law(spec, joint, bench.law, mine[2])
    if bench.actuator.q_offset:
        notes.append(f"the fit's q_offset ({a.q_offset:.4g} rad, the bench arm's tilt) is the bench's, not in the "
                     "file")
    xml = to_xml(spec, notes)
    if out is not None:
        _write(out, xml)
    return xml, notes
