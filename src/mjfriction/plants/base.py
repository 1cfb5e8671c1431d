"""Plant base class: an MJCF model edited through MjSpec, with friction injected.

A plant knows its model, its parameters, its friction joints, its inputs
(commands and kinematically prescribed joints) and the true signals it
exposes.  It knows nothing of controllers, observers or sensors.
"""

from __future__ import annotations

import logging
import math
from typing import Any, ClassVar

import mujoco
import numpy as np

from ..errors import ConfigError
from ..friction import FrictionLaw
from ..injection import dispatcher, periodic_torque
from ..paths import model_xml
from .attachment import FrictionAttachment
from .contract import Command, Contract, Coordinate, Joint, SignalSpec

__all__ = ["Plant"]

_MUJOCO_LOG = logging.getLogger("mujoco")


def _mujoco_warning(message: str) -> None:
    """MuJoCo's warnings (a diverging state, a full contact buffer) as records of the ``mujoco`` logger: printed
    on stderr unless the program configures logging, and never a ``MUJOCO_LOG.TXT`` in the working folder, which
    MuJoCo's default handler writes. The run reads MuJoCo's warning counters itself (``mujoco_warnings``)."""
    _MUJOCO_LOG.warning("%s", message)


if mujoco.get_mju_user_warning() is None:  # a host program's own handler stays
    mujoco.set_mju_user_warning(_mujoco_warning)


class Plant:
    """Base of all plants (see the module docstring).

    A subclass declares its contract (:mod:`.contract`) as class data --
    ``joints``, ``commands``, ``signals``, ``coordinates``, the ``Constants``
    dataclass, ``friction_joints`` (joint -> friction actuator of the MJCF) --
    or overrides :meth:`declare` when the contract comes from the model file
    (:class:`~.mjcf.MjcfPlant`); and it implements :meth:`edit_spec`,
    :meth:`initial_state`, :meth:`prescribe`, :meth:`true_state` and
    :meth:`constants`.

    Parameters
    ----------
    params
        The plant's parameter dataclass (``Params``), the scenario's ``[plant]`` table.
    friction
        Frictional joint -> its law; a joint left out (or mapped to ``None``, the scenario's
        ``law = "none"``) has no friction: its friction actuator is removed from the model.
    physics_dt
        The physics step (s); default: the model's own ``timestep``.
    model
        The MJCF file, where the contract comes from a file (:class:`~.mjcf.MjcfPlant`).
    native
        The friction on the engine plugin where every law has a kernel in it (otherwise, and with False,
        MuJoCo's Python callbacks: ``run.injection``).
    replace_model_friction
        Zero the model's own joint ``frictionloss`` on the frictional joints (``[friction]
        replace_model_friction``) instead of refusing it.
    """

    model_name: ClassVar[str]
    Params: ClassVar[type]
    Constants: ClassVar[type]
    joints: ClassVar[tuple[Joint, ...]] = ()
    commands: ClassVar[tuple[Command, ...]] = ()
    signals: ClassVar[tuple[SignalSpec, ...]] = ()
    coordinates: ClassVar[tuple[Coordinate, ...]] = ()
    friction_joints: ClassVar[dict[str, str]] = {}
    bodies: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def declare(cls, params: Any, model: str | None = None) -> Contract:
        """The plant's contract, without compiling anything (``model``: the scenario's model entry)."""
        return Contract(model=cls.model_name, joints=cls.joints, commands=cls.commands, signals=cls.signals,
                        coordinates=cls.coordinates, constants=cls.Constants,
                        friction_joints=tuple(cls.friction_joints))

    def __init__(self, params: Any, friction: dict[str, FrictionLaw | None], *, physics_dt: float | None = None,
                 model: str | None = None, native: bool = True, replace_model_friction: bool = False):
        self.params = params
        self.contract = self.declare(params, model)
        unknown = [j for j in friction if j not in self.contract.friction_joints]
        if unknown:
            raise ValueError(f"plant '{self.contract.model}' has no frictional joint {unknown[0]!r} "
                             f"(its frictional joints: {', '.join(self.contract.friction_joints)})")
        self.friction = {j: law for j, law in friction.items() if law is not None}
        spec = self.load_spec()
        if physics_dt is not None:
            spec.option.timestep = physics_dt
        self.edit_spec(spec)
        ripples = {joint: (amp, n, phi) for joint, amp, n, phi in self.periodic_torques()}
        self.attachment = FrictionAttachment(spec, self.friction, self.attach_friction(spec), ripples, native)
        self.model = self._compile(spec)  # once: the ripples the plugin writes are configured already
        self._spec = spec
        self.attachment.bind(self.model, replace_model_friction)
        self.data = mujoco.MjData(self.model)
        self.post_compile()
        self._periodic = tuple((int(self.model.jnt_dofadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, joint)]),
                                int(self.model.jnt_qposadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, joint)]), *r)
                               for joint, r in ripples.items())
        self._open = False
        # Python must impose the inputs before every step only where no friction solve realises them
        self._per_step = bool(self.attachment.unserved()) and (self.engine or not self.attachment.bindings)
        self._ctrl_ids = {c.name: self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, c.actuator) for c in self.contract.commands}
        self._body_ids = [self._id(mujoco.mjtObj.mjOBJ_BODY, b) for b in self.bodies]
        ids = self._body_ids  # consecutive ids (the usual case) index as a slice: a view, no copy per sample
        self._body_index = slice(ids[0], ids[-1] + 1) if ids and ids == list(range(ids[0], ids[-1] + 1)) else ids
        self._xpos, self._xquat = self.data.xpos, self.data.xquat  # live views of MjData, made once
        self._friction_own = type(self).friction_signals is Plant.friction_signals  # else write_friction reads it
        self.open()

    @property
    def engine(self) -> bool:
        """Whether the engine plugin computes the friction (:class:`~.attachment.FrictionAttachment`)."""
        return self.attachment.engine

    @property
    def model_friction_removed(self) -> dict[str, float]:
        """Joint -> the model's own ``frictionloss`` zeroed (``[friction] replace_model_friction``)."""
        return self.attachment.model_friction_removed

    @property
    def friction_path(self) -> str:
        """Which path computes the friction: ``"engine"`` (the plugin, inside ``mj_step``), ``"python"`` (MuJoCo's
        user callbacks calling the readable laws) or ``"none"`` (no friction law on the plant)."""
        return self.attachment.path

    @property
    def python_path_reason(self) -> str:
        """Why the friction runs on the Python callbacks ("" where it does not)."""
        return self.attachment.python_path_reason()

    @staticmethod
    def _compile(spec: mujoco.MjSpec) -> mujoco.MjModel:
        with dispatcher.compiling():
            try:
                return spec.compile()
            except ValueError as e:  # MuJoCo refuses the edited model (e.g. a mass of 1e-300 kg)
                msg = str(e).strip().splitlines()[0] if str(e).strip() else "compile error"
                raise ConfigError("plant", f"parameters MuJoCo can compile ({msg})") from None

    def unserved_periodic(self) -> tuple[str, ...]:
        """The joints whose periodic torque no friction solve writes: Python imposes them."""
        return self.attachment.unserved()

    def open(self) -> None:
        r"""Serve this plant's friction from now on (the constructor calls it) and reset it: a plant
        :meth:`close`\ d and opened again runs as one just built, without compiling its model again."""
        if not self._open:
            self.attachment.open(self.model, self.data, self._periodic)
            self._open = True
        self.reset()

    def post_compile(self) -> None:
        """Hook: called once, right after the model is compiled and its data made, before anything reads
        them (the friction binding, :meth:`periodic_torques`, :meth:`initial_state`): the place to look up
        the addresses a plant keeps (joint ``qpos``/``dof`` indices, keyframes). Default: nothing."""

    def use_data(self, data: mujoco.MjData) -> None:
        """Step this plant's model with another MjData (e.g. dm_control's): the engine plugin makes its working
        arrays with every MjData, and the Python callbacks find a model's friction by the model: nothing to do."""

    def load_spec(self) -> mujoco.MjSpec:
        """The model specification (the plant's own MJCF under ``models/``)."""
        return mujoco.MjSpec.from_file(str(model_xml(self.model_name)))

    def attach_friction(self, spec: mujoco.MjSpec) -> dict[str, str]:
        """Size the friction actuators of ``spec`` for their laws (remove the unused); joint -> actuator."""
        for joint, actuator in self.friction_joints.items():
            a = spec.actuator(actuator)
            law = self.friction.get(joint)
            if law is None:
                spec.delete(a)
                continue
            a.actdim = law.n_state
            a.dyntype = mujoco.mjtDyn.mjDYN_USER if law.n_state else mujoco.mjtDyn.mjDYN_NONE
        return {j: a for j, a in self.friction_joints.items() if j in self.friction}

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
        """Simulated time (s)."""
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
        """Impose the inputs that are not in the model (if any) at ``t``: called before and after each
        :meth:`step` call, i.e. once per control period. Inputs that must change between two periods are
        realised in the model (the wagon's driver) or by the friction callback (:meth:`periodic_torques`)."""

    def periodic_torques(self) -> list[tuple[str, float, float, float]]:
        """Position-periodic joint torques ``(joint, A, N, phi)``, ``A*sin(N*q + phi)``, from the parameters
        (called before the compile): written into ``qfrc_applied`` at the start of every physics step by the
        friction solve (the joint's plugin instance, or the Python callback), and by the plant around each
        :meth:`step` call (none by default)."""
        return []

    def _impose(self, t: float) -> None:
        """:meth:`prescribe` and the periodic torques at the current position."""
        d = self.data
        for dof, qadr, amp, periods, phase in self._periodic:
            d.qfrc_applied[dof] = periodic_torque(amp, periods, phase, float(d.qpos[qadr]))
        self.prescribe(t)

    def true_state(self) -> dict[str, float]:
        """True values of the declared signals."""
        raise NotImplementedError

    def constants(self):
        """The contract's ``Constants``, filled from the compiled model (for controllers/observers)."""
        raise NotImplementedError

    # -- simulation -----------------------------------------------------------
    def reset(self) -> None:
        """Initial state, friction states at rest, forward pass."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        qpos, qvel = self.initial_state()
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        self.attachment.reset(d)
        self._impose(0.0)
        mujoco.mj_forward(m, d)

    def command_limits(self) -> dict[str, tuple[float, float]]:
        """The commands MuJoCo clamps (their actuator's ``ctrlrange``, where ``ctrllimited``): name -> (lo, hi)
        in the command's unit. A plant that turns a command into another control (a firmware) overrides it."""
        m = self.model
        return {name: (float(m.actuator_ctrlrange[i, 0]), float(m.actuator_ctrlrange[i, 1]))
                for name, i in self._ctrl_ids.items() if m.actuator_ctrllimited[i]}

    def set_command(self, u: dict[str, float]) -> None:
        """Hold the commands ``u`` (zero-order hold until the next call)."""
        for name, value in u.items():
            self.data.ctrl[self._ctrl_ids[name]] = value

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps in one ``mj_step(m, d, n)`` (no Python between them), the inputs
        imposed before and after (:meth:`prescribe`)."""
        m, d = self.model, self.data
        if self._per_step:  # periodic torques but no callback to write them: Python does it, step by step
            for _ in range(n):
                self._impose(d.time)
                mujoco.mj_step(m, d)
        else:
            self._impose(d.time)
            mujoco.mj_step(m, d, n)
        self._impose(d.time)
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_sensorPos(m, d)
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mj_sensorVel(m, d)

    def friction_signals(self) -> dict[str, dict[str, float]]:
        """True friction force, internal states and mode of every friction joint.

        The force is the one applied during the last step (``-actuator_force``).
        """
        return self.attachment.signals(self.data)

    def write_friction(self, out: np.ndarray) -> None:
        """:meth:`friction_signals`' values into ``out`` (e.g. the recorder's row), in :meth:`friction_units`'
        order: every force, then every state, then every mode; no dictionary made per sample where the plant
        keeps the base :meth:`friction_signals`."""
        if self._friction_own:
            self.attachment.write(self.data, out)
            return
        sig, units = self.friction_signals(), self.friction_units()
        out[:] = [sig[g].get(n, math.nan) for g in ("force", "state", "mode") for n in units[g]]

    def friction_units(self) -> dict[str, dict[str, str]]:
        """Units of :meth:`friction_signals` (the joint's force unit; the laws' state units in joint units)."""
        return self.attachment.units(self.contract)

    def body_positions(self) -> np.ndarray:
        """World positions (n_bodies, 3) of ``bodies`` (m), for 3-D replay."""
        return self.data.xpos[self._body_ids]  # indexing by a list copies

    def spec_copy(self) -> mujoco.MjSpec:
        """A copy of the specification the model was compiled from (the scenario's edits, the friction
        attached)."""
        with dispatcher.compiling():  # copying compiles nothing, but a Python callback must not run meanwhile
            return self._spec.copy()

    def mjcf_xml(self) -> str:
        """The MJCF of the model as compiled (the shipped file with the scenario's edits and the friction
        actuators added), for the MCAP's attachment."""
        with dispatcher.compiling():  # to_xml compiles the spec, which fails under a Python callback
            return self._spec.to_xml()

    def body_poses(self) -> np.ndarray:
        """World poses (n_bodies, 7) of ``bodies``: position (m) and orientation quaternion ``(w, x, y, z)``
        (MuJoCo's ``xquat``), for 3-D replay and the MCAP's frame transforms."""
        out = np.empty((len(self._body_ids), 7))
        self.write_body_poses(out)
        return out

    def write_body_poses(self, out: np.ndarray) -> None:
        """:meth:`body_poses` into ``out`` (an ``(n_bodies, 7)`` view, e.g. of the recorder's row): no array
        made per sample."""
        out[:, :3] = self._xpos[self._body_index]
        out[:, 3:] = self._xquat[self._body_index]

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
        """Release the model from the friction dispatcher (:meth:`open` takes it back)."""
        if self._open:
            self.attachment.close(self.model)
            self._open = False

    def __enter__(self):
        """The plant itself (closed on exit)."""
        return self

    def __exit__(self, *exc):
        """Release the plant's friction (:meth:`close`)."""
        self.close()
