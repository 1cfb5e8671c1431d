"""A model's friction and servo as engine-plugin elements (what the engine path and ``mjfriction export`` use).

:func:`attach_law` turns one actuator of an :class:`mujoco.MjSpec` (or a new one on a joint) into a
``mjfriction.friction`` plugin actuator with its own plugin instance (``<extension><plugin><instance>`` with
the law's ``<config>``); :func:`plugin_spec` does it for every friction actuator of a built plant, so the
file runs in any MuJoCo program that loaded the library (:func:`mjfriction.engine.load_plugin`).
"""

from __future__ import annotations

import mujoco

from ..actuators.firmware import MODE_KEYS
from . import PLUGIN, load_plugin, plugin_config

__all__ = ["attach_law", "instance_config", "attach_servo", "plugin_spec", "servo_spec", "SERVO"]

SERVO = "mjfriction.servo"
"""The registered name of the servo-firmware actuator plugin."""



def attach_law(spec: mujoco.MjSpec, joint: str, law, name: str,
               ripple: tuple[float, float, float] | None = None) -> mujoco.MjsActuator:
    """Make the actuator ``name`` of ``spec`` (added on ``joint`` if there is none) the friction plugin
    actuator of ``law`` on ``joint``: joint transmission, gear 1, ``actdim`` the law's number of states, its
    plugin instance named after it. ``ripple`` ``(A, N, phi)``: a position-periodic torque ``A sin(N q + phi)``
    on the joint, written into ``qfrc_applied`` before each step's solve (a motor's ripple; N·m or N, 1/rad or
    1/m, rad). Returns the actuator."""
    config = instance_config(law, ripple)  # a law without a kernel: TypeError, before the spec is touched
    return _plugin_actuator(spec, name, joint, _instance(spec, PLUGIN, name, config), law.n_state)


def instance_config(law, ripple: tuple[float, float, float] | None = None) -> dict[str, str]:
    """The ``<config>`` of a ``mjfriction.friction`` instance: the law's (:func:`~mjfriction.engine.plugin_config`)
    and the ripple's keys where there is one."""
    load_plugin()
    config = plugin_config(law)
    if ripple is not None:
        config.update(zip(("ripple_amplitude", "ripple_periods", "ripple_phase"),
                          (repr(float(x)) for x in ripple), strict=True))
    return config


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
                 name: str = "servo", *, latency: float = 0.0, start: str = "position") -> None:
    """Make the actuators ``goal`` and ``enable`` of ``spec`` (added on ``joint`` where missing; ``enable`` None:
    none, the torque always on) the servo-firmware plugin's on ``joint``: the goal's control is the goal
    position and its force the motor's torque, the enable's control the torque enable and its force the back-EMF
    term. ``firmware``: an object with the fields of
    :class:`~mjfriction.plants.servo_pendulum.ServoPendulumParams` (mode and constants); ``period``: the firmware's
    sample period (s, a whole number of physics steps); ``latency``: the command latency (s, a whole number of
    periods; the first goal held until it arrives); ``start``: after a reset, the rate-limited goal starts at the
    joint's position (``"position"``: a keyframe reset holds the pose) or at 0 (``"zero"``: BAM's bench, what
    the identification replays). Call it before :func:`attach_law` on the same joint (the friction must see the
    servo's torque of the same step)."""
    load_plugin()
    config = {"mode": firmware.mode, "period": repr(float(period)), "start": start}
    if latency:
        config["latency"] = repr(float(latency))
    config.update({k: repr(float(getattr(firmware, k))) for k in MODE_KEYS[firmware.mode]})
    p = _instance(spec, SERVO, name, config)
    for actuator in (goal, enable):
        if actuator is not None:
            _plugin_actuator(spec, actuator, joint, p, 0)


def servo_spec(plant, period: float) -> mujoco.MjSpec:
    """A copy of a built servo bench's model (:class:`~mjfriction.plants.servo_pendulum.ServoPendulum`) with its
    firmware (``motor`` and ``emf``, ``period`` s a sample) and its friction as plugin actuators."""

    spec = plant.load_spec()  # built again, not copied: the servo's instance must precede the friction's
    spec.option.timestep = plant.dt
    plant.edit_spec(spec)
    plant.attach_friction(spec)
    attach_servo(spec, "shaft", plant.params, period, "motor", "emf", name="servo", start="zero")
    for joint, law in plant.friction.items():
        if law is not None:
            attach_law(spec, joint, law, plant.attachment.actuators[joint], plant.attachment.ripple_of(joint))
    return spec


def plugin_spec(plant) -> mujoco.MjSpec:
    """A copy of a built plant's model specification with each friction actuator a plugin actuator (the same
    names, the same actuator order: the controls keep their indices), a position-periodic torque on a
    frictional joint in its instance. A plant on the engine path is that model already."""
    spec = plant.spec_copy()
    if plant.engine:
        return spec
    for joint, law in plant.friction.items():
        if law is not None:
            attach_law(spec, joint, law, plant.attachment.actuators[joint], plant.attachment.ripple_of(joint))
    return spec
