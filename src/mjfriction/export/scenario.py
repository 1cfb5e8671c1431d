"""The files ``mjfriction export`` writes: a scenario's model with its friction (and a servo bench's firmware)
as engine-plugin elements (:mod:`mjfriction.engine.export` builds them), or MuJoCo's native equivalents, at
full precision; the writer every export uses (a user's robot with servos: :mod:`.robot`)."""

from __future__ import annotations

import ctypes
import os
from contextlib import contextmanager
from pathlib import Path

import mujoco

from ..engine import has_kernel
from ..engine import laws as kernel_laws
from ..engine.build import _libmujoco
from ..engine.export import plugin_spec, servo_spec
from ..errors import ConfigError
from ..plants.servo_pendulum import ServoPendulum
from ..run.scenario import load_scenario

__all__ = ["export_scenario", "native_form", "native_spec", "NATIVE_FORMS", "full_precision",
           "to_xml", "write_file"]


def export_scenario(path, overrides=(), out=None, plugins=(), native: bool = False) -> tuple[str, list[str]]:
    """The MJCF text of a scenario's model with its friction as plugin elements (``native``: as MuJoCo's own
    equivalents, :func:`native_spec`), and the notes to print (what of the scenario the file does not carry: the
    controller, sensors and references are the testbed's Python). Writes ``out`` when given (whole or not at
    all). Raises ConfigError naming the law without a kernel (or, ``native``, without an equivalent)."""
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
            elif not has_kernel(law):
                raise ConfigError(f"friction.{joint}.law", "a law with a kernel in the engine plugin ("
                                  + ", ".join(sorted(kernel_laws())) + "); a law written in Python runs in the "
                                  "testbed only", file=str(sc.path), got=law.name, has_got=True)
        firmware = isinstance(plant, ServoPendulum)
        if native:
            spec = native_spec(plant, notes)
        elif firmware:  # the servo bench: its firmware too (goal and enable the file's controls, BAM's start)
            period = float(sc.run.control_period)
            spec = servo_spec(plant, period)
            notes.append(f"the firmware ({plant.params.mode} mode, kp {plant.params.kp:g}) is the servo plugin's, "
                         f"updating every {period:g} s: the control 'motor' is the goal (rad), 'emf' the torque "
                         "enable (1/0); after a reset its goal limiter starts at 0 rad, as the testbed's bench")
        else:
            spec = plugin_spec(plant)
            if plant.unserved_periodic():
                notes.append("the scenario's position-periodic torques on joints without friction are not in the "
                             "file")
        xml = to_xml(spec, notes)
    notes.append("the controller, observer, sensors and reference are the testbed's (Python), not in the file: "
                 "drive the model's controls from your program")
    if out is not None:
        write_file(out, xml)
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
        ripple = plant.attachment.ripple_of(joint) or (0.0, 0.0, 0.0)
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


def write_file(out, text: str, check: bool = False) -> None:
    """``text`` into ``out``, whole or not at all (a temporary file beside it, renamed). ``check``: loaded by
    MuJoCo from that folder first (a file whose assets do not load there is not kept: ConfigError)."""
    out = Path(out)
    if out.is_dir():
        raise ConfigError("--out", "a file to write, not a folder", got=str(out), has_got=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        if check:
            try:
                mujoco.MjModel.from_xml_path(str(tmp))
            except Exception as e:  # noqa: BLE001 - MuJoCo's loader: its first line is the reason
                raise ConfigError("--out", f"a file MuJoCo loads from {out.parent} ({str(e).splitlines()[0]})",
                                  got=str(out), has_got=True) from None
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
