"""Plant base class: an MJCF model edited through MjSpec, with friction injected.

A plant knows its model, its parameters, its friction joints, its inputs
(commands and kinematically prescribed joints) and the true signals it
exposes.  It knows nothing of controllers, observers or sensors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import mujoco
import numpy as np

from ..friction import FrictionLaw
from ..injection import FrictionBinding, dispatcher
from ..paths import model_xml

__all__ = ["Plant", "Signal"]


@dataclass(frozen=True)
class Signal:
    """A logged scalar: name, unit and meaning."""

    name: str
    unit: str
    doc: str = ""


class Plant:
    """Base of all plants (see the module docstring).

    Subclasses set ``model_name``, ``Params``, ``friction_joints`` (joint ->
    friction actuator name) and implement :meth:`edit_spec`,
    :meth:`initial_state`, :meth:`prescribe`, :meth:`true_state` and
    :meth:`constants`.
    """

    model_name: ClassVar[str]
    Params: ClassVar[type]
    friction_joints: ClassVar[dict[str, str]]
    commands: ClassVar[dict[str, Signal]]  # command name -> actuator name carried in Signal.doc
    state_signals: ClassVar[tuple[Signal, ...]]
    bodies: ClassVar[tuple[str, ...]] = ()
    position_unit: ClassVar[str] = "m"  # unit of the reference x_d and of the tracked signal "x"

    def __init__(self, params: Any, friction: dict[str, FrictionLaw], *, physics_dt: float | None = None):
        self.params = params
        self.friction = dict(friction)
        spec = mujoco.MjSpec.from_file(str(model_xml(self.model_name)))
        if physics_dt is not None:
            spec.option.timestep = physics_dt
        self.edit_spec(spec)
        for joint, actuator in self.friction_joints.items():
            law = self.friction[joint]
            a = spec.actuator(actuator)
            a.actdim = law.n_state
            a.dyntype = mujoco.mjtDyn.mjDYN_USER if law.n_state else mujoco.mjtDyn.mjDYN_NONE
        with dispatcher.compiling():
            self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._bindings = [FrictionBinding(actuator=a, joint=j, law=self.friction[j])
                          for j, a in self.friction_joints.items()]
        dispatcher.register(self.model, self._bindings)
        self._ctrl_ids = {name: self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, sig.doc) for name, sig in self.commands.items()}
        self._body_ids = [self._id(mujoco.mjtObj.mjOBJ_BODY, b) for b in self.bodies]
        self.reset()

    # -- helpers --------------------------------------------------------------
    def _id(self, kind: mujoco.mjtObj, name: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise KeyError(f"model '{self.model_name}' has no {kind.name[6:].lower()} named '{name}'")
        return i

    def sensor(self, name: str) -> float:
        """Current value of the scalar MJCF sensor ``name``."""
        i = self._id(mujoco.mjtObj.mjOBJ_SENSOR, name)
        return float(self.data.sensordata[self.model.sensor_adr[i]])

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def dt(self) -> float:
        """Physics step (s)."""
        return float(self.model.opt.timestep)

    # -- to be provided by subclasses -----------------------------------------
    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Apply ``self.params`` to the model specification."""
        raise NotImplementedError

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(qpos, qvel)`` at t = 0."""
        raise NotImplementedError

    def prescribe(self, t: float) -> None:
        """Impose the kinematic inputs (if any) for the step starting at ``t``."""

    def true_state(self) -> dict[str, float]:
        """True values of ``state_signals``."""
        raise NotImplementedError

    def constants(self) -> dict[str, float]:
        """Model constants derived from the compiled model (for controllers/observers)."""
        raise NotImplementedError

    # -- simulation -----------------------------------------------------------
    def reset(self) -> None:
        """Initial state, friction states at rest, forward pass."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        qpos, qvel = self.initial_state()
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        for b in self._bindings:
            n = b.law.n_state
            d.act[b.act_adr:b.act_adr + n] = b.law.initial_state()
        self.prescribe(0.0)
        mujoco.mj_forward(m, d)

    def set_command(self, u: dict[str, float]) -> None:
        """Hold the commands ``u`` (zero-order hold until the next call)."""
        for name, value in u.items():
            self.data.ctrl[self._ctrl_ids[name]] = value

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps, imposing the kinematic inputs before each."""
        m, d = self.model, self.data
        for _ in range(n):
            self.prescribe(d.time)
            mujoco.mj_step(m, d)
        self.prescribe(d.time)
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_sensorPos(m, d)
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mj_sensorVel(m, d)

    def friction_signals(self) -> dict[str, dict[str, float]]:
        """True friction force, internal states and mode of every friction joint.

        The force is the one applied during the last step (``-actuator_force``).
        """
        out: dict[str, dict[str, float]] = {"force": {}, "state": {}, "mode": {}}
        for b in self._bindings:
            out["force"][b.joint] = -float(self.data.actuator_force[b.actuator_id])
            for k, nm in enumerate(b.law.state_names):
                val = float(self.data.act[b.act_adr + k])
                (out["mode"] if nm == "mode" else out["state"])[f"{b.joint}.{nm}"] = val
        return out

    def friction_units(self) -> dict[str, dict[str, str]]:
        """Units of :meth:`friction_signals`."""
        out: dict[str, dict[str, str]] = {"force": {}, "state": {}, "mode": {}}
        for b in self._bindings:
            out["force"][b.joint] = "N" if self.model.jnt_type[self._id(mujoco.mjtObj.mjOBJ_JOINT, b.joint)] == mujoco.mjtJoint.mjJNT_SLIDE else "N·m"
            for nm, unit in zip(b.law.state_names, b.law.state_units):
                (out["mode"] if nm == "mode" else out["state"])[f"{b.joint}.{nm}"] = unit
        return out

    def body_positions(self) -> np.ndarray:
        """World positions (n_bodies, 3) of ``bodies`` (m), for 3-D replay."""
        return self.data.xpos[self._body_ids].copy()

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count), only the non-zero ones."""
        out = {}
        for name, w in mujoco.mjtWarning.__members__.items():
            if name == "mjNWARNING":
                continue
            n = int(self.data.warning[int(w)].number)
            if n:
                out[name] = n
        return out

    def close(self) -> None:
        """Release the model from the friction dispatcher."""
        dispatcher.unregister(self.model)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
