"""The files ``mjfriction export`` writes: a scenario's model, or a user's model with an identified servo, with
the friction and the firmware as engine-plugin elements (:mod:`.export` builds them), at full precision."""

from __future__ import annotations

import ctypes
from contextlib import contextmanager

import mujoco

from .export import attach_law, attach_servo, plugin_spec

__all__ = ["export_scenario", "export_servo", "native_form", "native_spec", "NATIVE_FORMS", "full_precision",
           "to_xml"]


def export_scenario(path, overrides=(), out=None, plugins=(), native: bool = False) -> tuple[str, list[str]]:
    """The MJCF text of a scenario's model with its friction as plugin elements (``native``: as MuJoCo's own
    equivalents, :func:`native_spec`), and the notes to print (what of the scenario the file does not carry: the
    controller, sensors and references are the testbed's Python). Writes ``out`` when given (whole or not at
    all). Raises ConfigError naming the law without a kernel (or, ``native``, without an equivalent)."""
    from ..errors import ConfigError
    from ..run.scenario import load_scenario

    sc = load_scenario(path, overrides, plugins=plugins)
    notes = []
    with sc.build_plant() as plant:
        for joint, law in plant.friction.items():
            if native:
                try:
                    native_form(law)
                except ValueError as e:
                    raise ConfigError(f"friction.{joint}.law", str(e), file=str(sc.path), got=law.name,
                                      has_got=True) from None
            elif law.name not in _kernel_laws():
                raise ConfigError(f"friction.{joint}.law", "a law with a kernel in the engine plugin ("
                                  + ", ".join(sorted(_kernel_laws())) + "); a law written in Python runs in the "
                                  "testbed only", file=str(sc.path), got=law.name, has_got=True)
        if native:
            spec = native_spec(plant, notes)
        else:
            spec = plugin_spec(plant)
            if plant.unserved_periodic():
                notes.append("the scenario's position-periodic torques on joints without friction are not in the "
                             "file")
        xml = to_xml(spec, notes)
    notes.append("the controller, observer, sensors and reference are the testbed's (Python), not in the file: "
                 "drive the model's own actuators from your program")
    if out is not None:
        _write(out, xml)
    return xml, notes


NATIVE_FORMS = {
    "lugre": "MuJoCo's dcmotor LuGre (a passive dcmotor, input none: lugre = sigma0 sigma1 fc fs vs; sigma2 as "
             "joint damping)",
    "coulomb_viscous": "joint frictionloss (the Coulomb level) and damping (the viscous coefficient)",
}
"""The laws with a native MuJoCo equivalent, and what ``export --native`` writes for them."""


def native_form(law) -> tuple[str, dict[str, float]]:
    """``("lugre", {...})`` or ``("coulomb_viscous", {"fc": ..., "b": ...})`` for a law MuJoCo has natively:
    LuGre, or a law that reduces to Coulomb plus viscous friction (classical or Stribeck with one level, the same
    both ways; the extended law with its base and viscous terms only). Raises ValueError saying what fits."""
    name = law.name
    if name == "lugre":
        return "lugre", {k: float(getattr(law, k)) for k in ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs")}
    if name == "classical" and law.fs_pos == law.fs_neg == law.fk_pos == law.fk_neg \
            and law.viscous_pos == law.viscous_neg:
        return "coulomb_viscous", {"fc": float(law.fk_pos), "b": float(law.viscous_pos)}
    if name == "stribeck" and law.fs == law.fk:
        return "coulomb_viscous", {"fc": float(law.fk), "b": float(law.viscous)}
    if name == "extended" and not any(getattr(law, k) for k in (
            "friction_stribeck", "load_friction_base", "load_friction_stribeck", "load_friction_motor",
            "load_friction_external", "load_friction_motor_stribeck", "load_friction_external_stribeck",
            "load_friction_motor_quad", "load_friction_external_quad")):
        return "coulomb_viscous", {"fc": float(law.friction_base), "b": float(law.friction_viscous)}
    raise ValueError("a law with a native MuJoCo equivalent for --native: lugre (dcmotor's LuGre), or Coulomb plus "
                     "viscous friction (classical or stribeck with fs = fk, one level both ways; extended with base "
                     "and viscous terms only); the others need the engine plugin (export without --native)")


def _add_damping(joint, b: float) -> None:
    """``b`` added to a joint's linear damping coefficient (MjSpec's ``damping`` holds the coefficients of a
    polynomial in the velocity; the first is the linear one)."""
    coefficients = [float(x) for x in joint.damping]
    coefficients[0] += b
    joint.damping = coefficients


def native_spec(plant, notes: list[str]) -> mujoco.MjSpec:
    """A built plant's model with its friction as MuJoCo's own elements (:func:`native_form`): a LuGre joint's
    friction actuator becomes a passive ``dcmotor`` with ``lugre`` (``sigma2`` added to the joint's damping, a
    ripple on the joint as its ``cogging``); a Coulomb-viscous joint's is removed and the joint gets
    ``frictionloss`` and ``damping`` (a ripple on it as a passive dcmotor's ``cogging``)."""
    spec = plant.load_spec()  # built again: the plant's own spec may carry the plugin's elements
    spec.option.timestep = plant.dt
    plant.edit_spec(spec)
    names = plant.attach_friction(spec)
    for joint, law in plant.friction.items():
        form, prm = native_form(law)
        a, j = spec.actuator(names[joint]), spec.joint(joint)
        ripple = plant.ripple_of(joint) or (0.0, 0.0, 0.0)
        if form == "lugre":
            a.dyntype, a.actdim = mujoco.mjtDyn.mjDYN_NONE, -1
            a.set_to_dcmotor(motorconst=[0.0, 0.0], resistance=1.0, cogging=list(ripple),
                             lugre=[prm["sigma0"], prm["sigma1"], prm["fc"], prm["fs"], prm["vs"]],
                             ctrlspec=int(mujoco.mjtCtrlInput.mjINPUT_NONE))
            _add_damping(j, prm["sigma2"])
        else:
            spec.delete(a)
            j.frictionloss = prm["fc"]
            _add_damping(j, prm["b"])
            if any(ripple):
                c = spec.add_actuator(name=names[joint], target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
                c.set_to_dcmotor(motorconst=[0.0, 0.0], resistance=1.0, cogging=list(ripple),
                                 ctrlspec=int(mujoco.mjtCtrlInput.mjINPUT_NONE))
        notes.append(f"joint '{joint}': {law.name} as {NATIVE_FORMS[form]}")
    notes.append("MuJoCo's native friction is not the testbed's: frictionloss creeps below its level unless noslip "
                 "is on, dcmotor's LuGre integrates its bristle state by Euler (docs/engine-plugin.md, 'Native')")
    return spec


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
