"""Friction injection into MuJoCo through user actuator callbacks.

Each frictional joint carries an MJCF ``general`` actuator with
``gaintype="fixed" gainprm="0" biastype="user"`` (and ``dyntype="user"`` with
``actdim = n_state`` for laws with internal state).  Its force is the bias,
computed here by the joint's :class:`~mjfriction.friction.FrictionLaw`; the
law's internal state (Dahl/LuGre ``z``, the stick/slip mode of static laws)
lives in the actuator's activation ``data.act`` and MuJoCo integrates it.

MuJoCo's ``mjcb_act_*`` callbacks are global to the process and shared by all
threads, so one :class:`Dispatcher` per process serves every registered model
(looked up by the model's address).  Facts of mujoco 4.0.1 this design rests
on (measured, see the README):

* in ``mj_fwdActuation`` the dynamics callback of an actuator runs *before*
  the forces, and the bias callback of an actuator sees the forces of the
  actuators declared before it -- so friction actuators are declared after the
  drives, and all the law's work is done in the bias callback, which also
  writes ``act_dot``: ``(state_next - state)/h``, which MuJoCo's Euler update
  of the activation turns into exactly ``state_next`` (the dynamics callback
  only returns the rate already there);
* compiling a model with user actuators fails while a Python callback is
  installed: use :meth:`Dispatcher.compiling` around ``MjSpec.compile``;
* installed callbacks turn on profiling timers that halve the speed of tiny
  models; :meth:`Dispatcher.unregister` of the last model calls
  ``mj_resetCallbacks``.

Parallel runs must use processes, not threads.
"""

from __future__ import annotations

import atexit
import contextlib
import threading
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .errors import ConfigError
from .friction import FrictionLaw, StickContext

__all__ = ["FrictionBinding", "Dispatcher", "dispatcher"]


@dataclass
class FrictionBinding:
    """One friction actuator of a compiled model.

    Attributes
    ----------
    actuator : str
        Name of the friction actuator.
    joint : str
        Name of the joint it acts on.
    law : FrictionLaw
        The true friction law.
    """

    actuator: str
    joint: str
    law: FrictionLaw
    actuator_id: int = -1
    dof: int = -1
    act_adr: int = -1


@dataclass
class _Entry:
    model: mujoco.MjModel
    bindings: dict[int, FrictionBinding]
    drive_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    drive_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    drive_gears: np.ndarray = field(default_factory=lambda: np.zeros(0))
    h: float = 0.0


class Dispatcher:
    """Process-wide owner of MuJoCo's actuator callbacks (see the module docstring)."""

    def __init__(self) -> None:
        self._entries: dict[int, _Entry] = {}
        self._installed = False
        self._lock = threading.Lock()

    # -- installation -------------------------------------------------------
    def _install(self) -> None:
        if not self._installed:
            mujoco.set_mjcb_act_dyn(self._dyn)
            mujoco.set_mjcb_act_bias(self._bias)
            self._installed = True

    def _uninstall(self) -> None:
        if self._installed:
            mujoco.set_mjcb_act_dyn(None)
            mujoco.set_mjcb_act_bias(None)
            mujoco.mj_resetCallbacks()
            self._installed = False

    @contextlib.contextmanager
    def compiling(self):
        """Context in which models may be compiled (callbacks removed, then restored)."""
        with self._lock:
            was = self._installed
            self._uninstall()
            try:
                yield
            finally:
                if was and self._entries:
                    self._install()

    # -- registration -------------------------------------------------------
    def register(self, model: mujoco.MjModel, bindings: list[FrictionBinding]) -> None:
        """Serve the friction actuators ``bindings`` of ``model`` from now on."""
        if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise ConfigError("physics.integrator", "Euler or implicitfast (RK4 would evaluate the "
                              "friction state update four times per step)")
        entry = _Entry(model=model, bindings={}, h=float(model.opt.timestep))
        friction_ids = set()
        for b in bindings:
            aid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, b.actuator)
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, b.joint)
            if aid < 0 or jid < 0:
                raise ConfigError("model", f"an actuator '{b.actuator}' on joint '{b.joint}'")
            if model.actuator_biastype[aid] != mujoco.mjtBias.mjBIAS_USER:
                raise ConfigError(f"actuator {b.actuator}", "biastype 'user'")
            if model.actuator_actnum[aid] != b.law.n_state:
                raise ConfigError(f"actuator {b.actuator}", f"actdim = {b.law.n_state} for law '{b.law.name}'")
            b.actuator_id, b.dof = aid, int(model.jnt_dofadr[jid])
            b.act_adr = int(model.actuator_actadr[aid])
            entry.bindings[aid] = b
            friction_ids.add(aid)
        first_friction = min(friction_ids) if friction_ids else model.nu
        ids, dofs, gears = [], [], []
        for aid in range(model.nu):
            if aid in friction_ids:
                continue
            if aid > first_friction:
                raise ConfigError(f"actuator {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, aid)}",
                                  "every drive actuator declared before the friction actuators")
            if model.actuator_trntype[aid] != mujoco.mjtTrn.mjTRN_JOINT:
                raise ConfigError(f"actuator {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, aid)}",
                                  "a joint transmission (the stick force needs the drive's generalised force)")
            ids.append(aid)
            dofs.append(int(model.jnt_dofadr[model.actuator_trnid[aid, 0]]))
            gears.append(float(model.actuator_gear[aid, 0]))
        entry.drive_ids, entry.drive_dofs, entry.drive_gears = np.array(ids, int), np.array(dofs, int), np.array(gears)
        with self._lock:
            self._entries[model._address] = entry
            self._install()

    def unregister(self, model: mujoco.MjModel) -> None:
        """Stop serving ``model``; the last one out resets MuJoCo's callbacks."""
        with self._lock:
            self._entries.pop(model._address, None)
            if not self._entries:
                self._uninstall()

    def close(self) -> None:
        """Forget every model and reset the callbacks (registered with ``atexit``)."""
        with self._lock:
            self._entries.clear()
            self._uninstall()

    # -- the callbacks ------------------------------------------------------
    @staticmethod
    def _dyn(m, d, i):
        # The rate was (or will be) written by the bias callback; see the module docstring.
        return float(d.act_dot[m.actuator_actadr[i]])

    def _bias(self, m, d, i):
        entry = self._entries[m._address]
        b = entry.bindings[i]
        # Generalised force of everything but this friction (constraint forces excluded).
        tau = d.qfrc_passive + d.qfrc_applied - d.qfrc_bias
        if entry.drive_ids.size:
            np.add.at(tau, entry.drive_dofs, entry.drive_gears * d.actuator_force[entry.drive_ids])
        for j, other in entry.bindings.items():
            if j < i:  # friction forces computed earlier in this step
                tau[other.dof] += d.actuator_force[j]
        x = np.empty(m.nv)
        mujoco.mj_solveM(m, d, x.reshape(1, -1), tau.reshape(1, -1))
        e = np.zeros(m.nv)
        e[b.dof] = 1.0
        y = np.empty(m.nv)
        mujoco.mj_solveM(m, d, y.reshape(1, -1), e.reshape(1, -1))
        n = b.law.n_state
        state = d.act[b.act_adr:b.act_adr + n]
        f, new = b.law.step(float(d.qvel[b.dof]), tuple(state), StickContext(float(x[b.dof]), float(y[b.dof]), entry.h), entry.h)
        if n:
            d.act_dot[b.act_adr:b.act_adr + n] = (np.asarray(new) - state) / entry.h
        return -f


dispatcher = Dispatcher()
"""The process's single dispatcher."""
atexit.register(dispatcher.close)
