"""A plant's friction on its model: which path computes it, what the engine plugin writes, the model's own
friction policed, and the friction's readout.

:class:`FrictionAttachment` is made on the plant's specification before the one compile and bound to the
compiled model after it:

* the path: the engine plugin (``mjfriction.friction``, inside ``mj_step``) where every law has a kernel in it
  and the library loads here, else MuJoCo's Python callbacks (:mod:`mjfriction.injection`, a law written in
  Python or ``run.injection = "python"``; docs/injection.md);
* on the engine path, a position-periodic torque on a frictional joint (P4's ripple) is written by that joint's
  plugin instance, configured before the compile (so the model is compiled once); the other periodic torques
  are imposed by Python (:meth:`unserved`);
* the model's own dry friction (joint ``frictionloss``) on a joint that gets a law is refused, or with
  ``replace_model_friction`` set to zero in the compiled model (:meth:`bind`);
* the friction states at rest on a reset, the bindings served by the process-wide dispatcher while the plant
  is open, and the true force, states and modes read out (:meth:`signals`, :meth:`write`, :meth:`units`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..engine import engine_serves
from ..engine.export import attach_law
from ..errors import ConfigError
from ..friction import FrictionLaw
from ..injection import FrictionBinding, dispatcher
from .contract import Contract, Joint

__all__ = ["FrictionAttachment", "Ripple"]

Ripple = tuple[float, float, float]
"""A position-periodic joint torque ``A sin(N q + phi)``: ``(A, N, phi)`` (joint force unit, 1/rad, rad)."""


class FrictionAttachment:
    """The friction laws of a plant's joints attached to its specification (see the module docstring).

    Parameters
    ----------
    spec
        The plant's specification, its friction actuators sized for their laws; on the engine path each
        becomes a ``mjfriction.friction`` plugin actuator.
    friction
        Frictional joint -> its law (only the joints with friction).
    actuators
        Frictional joint -> its friction actuator's name.
    ripples
        Joint -> the position-periodic torque on it (a plant's :meth:`~mjfriction.plants.base.Plant.
        periodic_torques`); those on frictional joints are written by their plugin instances on the engine path.
    native
        The engine plugin where every law has a kernel in it (False: the Python callbacks).
    """

    def __init__(self, spec: mujoco.MjSpec, friction: dict[str, FrictionLaw], actuators: dict[str, str],
                 ripples: dict[str, Ripple], native: bool = True):
        self.friction, self.actuators, self.ripples = friction, actuators, dict(ripples)
        self.engine = native and bool(friction) and engine_serves(friction.values())
        self.served = {j: r for j, r in self.ripples.items() if j in friction} if self.engine else {}
        if self.engine:
            for joint, law in friction.items():
                attach_law(spec, joint, law, actuators[joint], self.served.get(joint))
        self.bindings = [FrictionBinding(actuator=actuators[j], joint=j, law=law) for j, law in friction.items()]
        self.model_friction_removed: dict[str, float] = {}
        self._open = False

    @property
    def path(self) -> str:
        """``"engine"``, ``"python"`` or ``"none"`` (no friction law on the plant)."""
        return "none" if not self.friction else ("engine" if self.engine else "python")

    def python_path_reason(self) -> str:
        """Why the friction runs on the Python callbacks ("" where it does not): a law without a kernel in the
        engine plugin (named), the plugin not loadable here, or the Python path asked for."""
        if self.path != "python":
            return ""
        from ..engine import BuildError, has_kernel

        try:
            own = [f"'{law.name}' on joint {j}" for j, law in self.friction.items() if not has_kernel(law)]
        except BuildError as e:  # the library neither loads nor builds here
            return f"the engine plugin is not available here ({e})"
        if own:
            return f"law {', '.join(own)} has no kernel in the engine plugin (a law written in Python)"
        return 'run.injection = "python"'

    def ripple_of(self, joint: str) -> Ripple | None:
        """The position-periodic torque on ``joint`` (served by its instance or not), or None."""
        return self.ripples.get(joint)

    def unserved(self) -> tuple[str, ...]:
        """The joints whose periodic torque no friction solve writes (a joint without friction, or every joint
        on the Python path of a plant without friction): Python imposes them around each step."""
        if not self.engine:
            return () if self.friction else tuple(self.ripples)
        return tuple(j for j in self.ripples if j not in self.served)

    def bind(self, model: mujoco.MjModel, replace_model_friction: bool) -> None:
        """After the compile: police the model's own ``frictionloss`` on every frictional joint (refused, or
        zeroed with ``replace_model_friction``: :attr:`model_friction_removed`, joint -> the value). The model's
        damping and armature are kept: they are no dry friction (docs/models.md)."""
        for joint in self.friction:
            dof = int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)])
            value = float(model.dof_frictionloss[dof])
            if value == 0.0:
                continue
            if not replace_model_friction:
                raise ConfigError(f"friction.{joint}", f"no MJCF frictionloss on joint '{joint}' beside its injected "
                                  "law (both would act); remove it from the model, or set [friction] "
                                  "replace_model_friction = true to replace it", got=f"frictionloss={value:g}",
                                  has_got=True)
            model.dof_frictionloss[dof] = 0.0
            self.model_friction_removed[joint] = value

    def open(self, model: mujoco.MjModel, data: mujoco.MjData, periodic: tuple) -> None:
        """Serve the friction of ``model`` from now on (the dispatcher's book; ``periodic``: the resolved
        periodic torques ``(dof, qposadr, A, N, phi)`` the Python callback writes on the Python path)."""
        if self._open:
            return
        dispatcher.register(model, self.bindings, data, periodic=() if self.engine else periodic, engine=self.engine)
        self._open = True
        # the readout's values in units()' order (forces, states, modes) as indexes into MjData (the bindings
        # hold their addresses once registered)
        force_ids, state_adr, mode_adr = [], [], []
        for b in self.bindings:
            force_ids.append(b.actuator_id)
            for k, nm in enumerate(b.law.state_names):
                (mode_adr if nm == "mode" else state_adr).append(b.act_adr + k)
        self._index = (np.array(force_ids, dtype=np.intp), np.array(state_adr + mode_adr, dtype=np.intp))

    def close(self, model: mujoco.MjModel) -> None:
        """Release ``model`` from the dispatcher (:meth:`open` takes it back)."""
        if self._open:
            dispatcher.unregister(model)
            self._open = False

    def reset(self, data: mujoco.MjData) -> None:
        """Every law's internal state at rest."""
        for b in self.bindings:
            data.act[b.act_adr:b.act_adr + b.law.n_state] = b.law.initial_state()

    def signals(self, data: mujoco.MjData) -> dict[str, dict[str, float]]:
        """True friction force (the one applied during the last step, ``-actuator_force``), internal states and
        mode of every frictional joint."""
        out: dict[str, dict[str, float]] = {"force": {}, "state": {}, "mode": {}}
        for b in self.bindings:
            out["force"][b.joint] = -float(data.actuator_force[b.actuator_id])
            for k, nm in enumerate(b.law.state_names):
                val = float(data.act[b.act_adr + k])
                (out["mode"] if nm == "mode" else out["state"])[f"{b.joint}.{nm}"] = val
        return out

    def write(self, data: mujoco.MjData, out: np.ndarray) -> None:
        """:meth:`signals`' values into ``out`` in :meth:`units`' order, no dictionary made."""
        forces, acts = self._index
        nf = len(forces)
        np.negative(data.actuator_force[forces], out=out[:nf])
        out[nf:] = data.act[acts]

    def units(self, contract: Contract) -> dict[str, dict[str, str]]:
        """Units of :meth:`signals` (the joint's force unit; the laws' state units in joint units)."""
        out: dict[str, dict[str, str]] = {"force": {}, "state": {}, "mode": {}}
        for b in self.bindings:
            joint = contract.joint(b.joint)
            out["force"][b.joint] = joint.force_unit
            for nm, unit in zip(b.law.state_names, b.law.state_units, strict=True):
                (out["mode"] if nm == "mode" else out["state"])[f"{b.joint}.{nm}"] = _in_joint_units(unit, joint)
        return out


def _in_joint_units(unit: str, joint: Joint) -> str:
    """A law's ``"N or N·m"``-style unit resolved for ``joint`` (slide: the first, hinge: the second)."""
    if " or " not in unit:
        return unit
    first, second = unit.split(" or ", 1)
    return first if joint.kind == "slide" else second
