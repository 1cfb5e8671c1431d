"""Any MJCF model as a plant: its contract read from the file, friction actuators added through MjSpec.

A scenario names the model (``model = "<name>"`` for ``models/<name>/<name>.xml``,
or ``model = "path/to/robot.xml"``, relative to the scenario file) and lists
``[friction.<joint>]`` tables; nothing in the model needs editing by hand.

Contract read from the compiled model:

============== ================================== =====================================
what           from                               names and units
============== ================================== =====================================
joints         every ``slide`` and ``hinge``      m or rad
signals        each such joint                    ``<joint>`` (m, rad), ``<joint>_vel``
                                                  (m/s, rad/s)
commands       every actuator (named)             its name; joint units over its gear
coordinates    ``[plant] track`` (default: every  reference keys ``<joint>_d``,
               joint a joint-transmission drive   ``<joint>_vel_d``, ``<joint>_acc_d``
               acts on), in model order
friction       every slide or hinge joint         one ``general`` actuator
                                                  ``<joint>_friction`` (user bias)
                                                  appended after the drives
============== ================================== =====================================

The initial state is the keyframe ``[plant] keyframe`` (default ``home`` when
the model has one, else ``qpos0`` at rest).
"""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import mujoco
import numpy as np

from ..errors import ConfigError
from ..injection import dispatcher
from ..params import param
from .base import Plant
from .contract import Command, Contract, Coordinate, Joint, SignalSpec, constant

__all__ = ["MjcfParams", "MjcfConstants", "MjcfPlant", "read_model"]

_KINDS = {mujoco.mjtJoint.mjJNT_SLIDE: "slide", mujoco.mjtJoint.mjJNT_HINGE: "hinge"}


@dataclass(frozen=True)
class MjcfParams:
    """The ``[plant]`` table of a model given as an MJCF file (its physics is in the file)."""

    track: tuple[str, ...] = param((), unit="", source="scenario",
                                   doc="tracked joints (default: every joint a joint-transmission actuator drives)")
    keyframe: str = param("", unit="", source="scenario",
                          doc="keyframe of the initial state (default: 'home' if the model has one, else qpos0)")


@dataclass(frozen=True)
class MjcfConstants:
    """Constants of an MJCF plant at its initial state, per tracked coordinate (model order)."""

    inertia: tuple[float, ...] = constant("kg or kg·m^2", "diagonal of the mass matrix M(q0) (incl. armature)")
    damping: tuple[float, ...] = constant("N·s/m or N·m·s/rad", "joint damping")


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, kind, i) or ""


@functools.lru_cache(maxsize=32)
def _compiled(path: str, mtime: float) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(path)
    with dispatcher.compiling():
        return spec.compile()


def read_model(path: str | Path, key: str = "scenario.model") -> mujoco.MjModel:
    """Compile the MJCF file ``path``; a :class:`ConfigError` on ``key`` if it is not a readable MJCF model."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(key, "a registered plant, a model folder under models/, or a readable MJCF file "
                          "(.xml, relative to the scenario file)", got=str(path), has_got=True)
    try:
        return _compiled(str(p.resolve()), os.path.getmtime(p))
    except Exception as e:  # noqa: BLE001 - MuJoCo raises ValueError for parse and compile errors alike
        raise ConfigError(key, f"a readable MJCF file ({mujoco_message(e)})", got=str(path),
                          has_got=True) from None


def mujoco_message(e: Exception) -> str:
    """MuJoCo's error as one line, with what its later lines add (the XML line number, the element)."""
    lines = [ln.strip() for ln in str(e).strip().splitlines() if ln.strip()]
    if not lines:
        return type(e).__name__
    text = lines[0].rstrip(":")
    for ln in lines[1:]:
        m = re.search(r"Line number=(\d+)", ln)
        if m:
            text += f" at line {m.group(1)}"
            err = re.search(r"Error=(\w+)", ln)
            if err:
                text += f" ({err.group(1)})"
        elif not ln.startswith("Error="):
            text += f"; {ln}"
    return text


class MjcfPlant(Plant):
    """A plant on any MJCF model (see the module docstring)."""

    Params: ClassVar[type] = MjcfParams
    Constants: ClassVar[type] = MjcfConstants

    @classmethod
    def declare(cls, params: MjcfParams, model: str | None = None) -> Contract:
        """The contract read from the MJCF file ``model`` (its joints, actuators and sensors) with ``params``' choices
        (tracked joints, friction joints)."""
        if model is None:
            raise ValueError("an MJCF plant needs the model's path")
        m = read_model(model)
        J, A = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_ACTUATOR
        joints = []
        for j in range(m.njnt):
            kind = _KINDS.get(mujoco.mjtJoint(int(m.jnt_type[j])))
            if kind is None:
                continue
            name = _name(m, J, j)
            if not name:
                raise ConfigError("scenario.model", f"a name on every slide and hinge joint (joint #{j} has none)",
                                  file=str(model))
            joints.append(Joint(name, kind))
        if not joints:
            raise ConfigError("scenario.model", "a model with a slide or hinge joint (the plant's coordinates are its "
                              "joints; this one has none)", file=str(model))
        by_name = {j.name: j for j in joints}
        commands, drives = [], {}
        for a in range(m.nu):
            name = _name(m, A, a)
            if not name:
                raise ConfigError(
                    "scenario.model", f"a name on every actuator (actuator #{a} has none)", file=str(model)
                )
            gear = float(m.actuator_gear[a, 0])
            unit = "-"
            if int(m.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT):
                jn = _name(m, J, int(m.actuator_trnid[a, 0]))
                if jn in by_name:
                    drives.setdefault(jn, name)
                    unit = by_name[jn].force_unit if gear == 1.0 else f"{by_name[jn].force_unit}/{gear:g}"
            elif int(m.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_TENDON):
                unit = "N" if gear == 1.0 else f"N/{gear:g}"
            commands.append(Command(name, name, unit, f"control of actuator {name}"))
        track = params.track or tuple(j.name for j in joints if j.name in drives)
        for i, t in enumerate(track):
            if t not in by_name:
                raise ConfigError(f"plant.track[{i}]", "a slide or hinge joint of the model: " + ", ".join(by_name),
                                  got=t, has_got=True)
        signals = []
        for j in joints:
            u = j.unit
            signals += [SignalSpec(j.name, u, f"joint {j.name}", "joint position"),
                        SignalSpec(f"{j.name}_vel", f"{u}/s", f"joint {j.name}", "joint velocity")]
        coords = tuple(Coordinate(t, t, position=t, velocity=f"{t}_vel", acceleration=f"{t}_acc",
                                  unit=by_name[t].unit, command=drives.get(t, "")) for t in track)
        if params.keyframe and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, params.keyframe) < 0:
            raise ConfigError("plant.keyframe", "a keyframe of the model", got=params.keyframe, has_got=True)
        return Contract(model=Path(model).stem, joints=tuple(joints), commands=tuple(commands), signals=tuple(signals),
                        coordinates=coords, constants=MjcfConstants, friction_joints=tuple(by_name))

    def __init__(self, params: MjcfParams, friction, *, physics_dt: float | None = None, model: str | None = None,
                 native: bool = True, replace_model_friction: bool = False):
        self._path = str(model)
        self.model_name = Path(self._path).stem
        m = read_model(self._path)
        self.bodies = tuple(n for n in (_name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, m.nbody)) if n)
        super().__init__(params, friction, physics_dt=physics_dt, model=model, native=native,
                         replace_model_friction=replace_model_friction)

    def load_spec(self) -> mujoco.MjSpec:
        return mujoco.MjSpec.from_file(self._path)

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Nothing: the physics is the file's."""

    def attach_friction(self, spec: mujoco.MjSpec) -> dict[str, str]:
        """One friction actuator per joint with a law, appended after the model's own actuators."""
        names = {a.name for a in spec.actuators}
        out = {}
        for joint, law in self.friction.items():
            name = f"{joint}_friction"
            if name in names:
                raise ConfigError(f"friction.{joint}", f"a model without an actuator named '{name}' "
                                  "(the name of the friction actuator added for this joint)")
            spec.add_actuator(name=name, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[0.0] * 10,
                              biastype=mujoco.mjtBias.mjBIAS_USER,
                              dyntype=mujoco.mjtDyn.mjDYN_USER if law.n_state else mujoco.mjtDyn.mjDYN_NONE,
                              actdim=law.n_state)
            out[joint] = name
        return out

    def post_compile(self) -> None:
        m = self.model
        J = mujoco.mjtObj.mjOBJ_JOINT
        self._joints = [(j.name, int(m.jnt_qposadr[self._id(J, j.name)]), int(m.jnt_dofadr[self._id(J, j.name)]))
                        for j in self.contract.joints]
        key = self.params.keyframe or ("home" if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home") >= 0 else "")
        self._key = self._id(mujoco.mjtObj.mjOBJ_KEY, key) if key else -1

    def initial_state(self):
        m = self.model
        if self._key >= 0:
            return m.key_qpos[self._key].copy(), m.key_qvel[self._key].copy()
        return m.qpos0.copy(), np.zeros(m.nv)

    def true_state(self) -> dict[str, float]:
        d = self.data
        out = {}
        for name, q, v in self._joints:
            out[name] = float(d.qpos[q])
            out[f"{name}_vel"] = float(d.qvel[v])
        return out

    def constants(self) -> MjcfConstants:
        """Diagonal of ``M`` at the initial state (``mj_fullM``) and the joint damping, per tracked coordinate."""
        m = self.model
        d = mujoco.MjData(m)
        qpos, qvel = self.initial_state()
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        dof = {name: v for name, _q, v in self._joints}
        dofs = [dof[c.joint] for c in self.contract.coordinates]
        return MjcfConstants(inertia=tuple(float(M[i, i]) for i in dofs),
                             damping=tuple(float(np.ravel(m.dof_damping[i])[0]) for i in dofs))
