"""The dispatcher of MuJoCo's user actuator callbacks: friction injection, the Python reference path.

Each frictional joint carries an MJCF ``general`` actuator with
``gaintype="fixed" gainprm="0" biastype="user"`` (and ``dyntype="user"`` with
``actdim = n_state`` for laws with internal state).  Its force is the bias,
computed here by the joint's :class:`~mjfriction.friction.FrictionLaw`; the
law's internal state (Dahl/LuGre ``z``, the stick/slip mode of static laws)
lives in the actuator's activation ``data.act`` and MuJoCo integrates it.

MuJoCo's ``mjcb_act_*`` callbacks are global to the process and shared by all
threads, so one :class:`Dispatcher` per process serves every registered model
(looked up by the model's address).  Facts of mujoco 4.0.1 this design rests
on (measured, see docs/injection.md):

* in ``mj_fwdActuation`` the dynamics callback of an actuator runs *before*
  the forces, and the bias callback of an actuator sees the forces of the
  actuators declared before it -- so friction actuators are declared after the
  drives, and the bias callback of the *first* friction actuator does the
  work for all of them: it builds the generalised force of everything but
  friction (passive, applied, Cartesian applied, bias, and every drive through
  its transmission's ``actuator_moment``, so tendon and other transmissions
  count), solves ``M^-1`` for it and for the friction joints' unit vectors
  (``mj_solveM``), and hands the joints' accelerations and their block of
  ``M^-1`` to :func:`~mjfriction.friction.stick.solve_stick`, which holds the
  stuck joints *together* (coupled joints, several stuck at once) and
  releases those whose required force exceeds their static level; the other
  friction callbacks of the step return the forces found.  It also writes
  ``act_dot``: ``(state_next - state)/h``, which MuJoCo's Euler update of the
  activation turns into exactly ``state_next`` (the dynamics callback only
  returns the rate already there);
* compiling a model with user actuators fails while a Python callback is
  installed: use :meth:`Dispatcher.compiling` around ``MjSpec.compile``;
* the dispatcher sets and clears only its own two callbacks: the user's
  (``mjcb_control``, ...) and the timer MuJoCo's Python bindings install at
  import (``mjcb_time``, which ``d.timer`` counts with and which costs about
  40 % of a bare step on a tiny model) are left as they were; an actuator
  callback another part of the process set is refused, not replaced.

Constraint forces (joint limits, contacts, equality constraints) are not in
the stick computation: a stuck joint that also presses on a limit or a
contact is held against the smooth forces only.

Parallel runs must use processes, not threads.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import threading
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..errors import ConfigError
from ..friction import FrictionLaw
from ..friction.stick import solve_stick

__all__ = ["FrictionBinding", "Dispatcher", "dispatcher", "periodic_torque"]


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
    bindings: list[FrictionBinding]  # in actuator order
    first_id: int  # the first friction actuator: its callback solves every friction of the step
    joint_drives: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # drives on a joint: moment = gear
    joint_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    joint_gears: np.ndarray = field(default_factory=lambda: np.zeros(0))
    other_drives: tuple[int, ...] = ()  # tendon, site, body, ... transmissions: moments read each step
    dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    forces: list[float] = field(default_factory=list)
    slot: dict[int, int] = field(default_factory=dict)  # actuator id -> index in bindings
    h: float = 0.0
    views: _Views | None = None
    laws: tuple = ()  # the bindings' laws, in the same order
    loaded: bool = False  # a law among them depends on the joints' loads (FrictionLaw.load_dependent)
    engine: bool = False  # the engine plugin serves it (plugin actuators): no callback is needed for it
    periodic: tuple = ()  # (dof, qposadr, amplitude, periods, phase): position-periodic torques written each step


class _Views:
    """The arrays of one MjData the stick solve reads, wrapped once (a wrapper costs ~1 µs per access)."""

    def __init__(self, d: mujoco.MjData, entry: _Entry):
        self.d = d
        self.passive, self.applied, self.bias = d.qfrc_passive, d.qfrc_applied, d.qfrc_bias
        self.xfrc, self.xipos, self.force = d.xfrc_applied, d.xipos, d.actuator_force
        self.qvel, self.act, self.act_dot = d.qvel, d.act, d.act_dot
        k, nv = len(entry.bindings), entry.model.nv
        self.rhs = np.zeros((k + 1, nv))  # row 0: the generalised force, rows 1..k: unit vectors of the dofs
        self.rhs[np.arange(1, k + 1), entry.dofs] = 1.0
        self.sol = np.empty_like(self.rhs)
        self.states = [(b.act_adr, b.act_adr + b.law.n_state) for b in entry.bindings]


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, kind, i) or f"#{i}"


class Dispatcher:
    """Process-wide owner of MuJoCo's actuator callbacks (see the module docstring)."""

    def __init__(self) -> None:
        self._entries: dict[int, _Entry] = {}
        self._installed: str | None = None  # None or "python"
        self._lock = threading.RLock()  # compiling() may nest (an export inside a caller's compiling block)

    # -- installation -------------------------------------------------------
    @property
    def mode(self) -> str | None:
        """The callbacks installed now: ``"python"`` (some registered model has friction actuators that are not
        the engine plugin's) or None."""
        return self._installed

    def _wanted(self) -> str | None:
        return "python" if any(not e.engine for e in self._entries.values()) else None

    def _install(self) -> None:
        want = self._wanted()
        if want == self._installed:
            return
        self._uninstall()
        if want == "python":
            for name, get in (("mjcb_act_dyn", mujoco.get_mjcb_act_dyn), ("mjcb_act_bias", mujoco.get_mjcb_act_bias)):
                if get() is not None:  # another part of this process owns it: replacing it would be silent
                    raise ConfigError("run.injection", f"MuJoCo's {name} callback free for a law written in Python "
                                      "(another part of this process set it; the engine plugin needs none)")
            mujoco.set_mjcb_act_dyn(self._dyn)
            mujoco.set_mjcb_act_bias(self._bias)
        self._installed = want

    def _uninstall(self) -> None:
        # only the two callbacks set here: mj_resetCallbacks would also clear the user's own (mjcb_control, ...)
        # and the timer MuJoCo's Python bindings install (d.timer would stop counting)
        if self._installed:
            mujoco.set_mjcb_act_dyn(None)
            mujoco.set_mjcb_act_bias(None)
        self._installed = None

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

    def engine_for(self, model: mujoco.MjModel) -> bool:
        """Whether the engine plugin serves ``model``'s friction (registered with ``engine``)."""
        e = self._entries.get(model._address)
        return e is not None and e.engine

    # -- registration -------------------------------------------------------
    def register(self, model: mujoco.MjModel, bindings: list[FrictionBinding], data: mujoco.MjData | None = None,
                 periodic: tuple = (), engine: bool = False) -> None:
        """Serve the friction actuators ``bindings`` of ``model`` from now on (``data``: unused, kept for the
        callers that name the MjData the model is stepped with).

        The Python callbacks serve a model whose friction actuators are MuJoCo user actuators (a law written
        in Python, or ``run.injection = "python"``). ``periodic`` terms ``(dof, qposadr, A, N, phi)`` make the
        callback write ``qfrc_applied[dof] = A*sin(N*qpos[qposadr] + phi)`` at the start of every step (a torque
        ripple realised without Python between two control samples). With ``engine``, the friction actuators are the
        engine plugin's (``mjfriction.friction``, :mod:`mjfriction.engine`): they are checked and kept here (the
        bindings' addresses), and no callback is installed for them.

        Raises
        ------
        ConfigError
            If a friction actuator is missing, does not drive the joint it is
            bound to through a joint transmission with gear 1, acts on a joint
            that is not a slide or a hinge, has the wrong ``actdim``; if a
            drive is declared after a friction actuator; or if another actuator
            of the model has a user bias that nothing here computes.
        """
        if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise ConfigError("physics.integrator", "Euler or implicitfast (RK4 would evaluate the "
                              "friction state update four times per step)")
        for b in bindings:
            _bind(model, b, engine)
        bindings = sorted(bindings, key=lambda b: b.actuator_id)
        if len({b.dof for b in bindings}) != len(bindings):
            raise ConfigError("model", "one friction actuator per joint")
        friction_ids = {b.actuator_id for b in bindings}
        first = min(friction_ids) if friction_ids else model.nactuator
        joint_drives, joint_dofs, joint_gears, other = _drive_outputs(model, friction_ids, first, engine)
        entry = _Entry(model=model, bindings=bindings, first_id=first, joint_drives=np.array(joint_drives, int),
                       joint_dofs=np.array(joint_dofs, int), joint_gears=np.array(joint_gears),
                       other_drives=tuple(other), dofs=np.array([b.dof for b in bindings], int),
                       forces=[0.0] * len(bindings), slot={b.actuator_id: k for k, b in enumerate(bindings)},
                       h=float(model.opt.timestep), laws=tuple(b.law for b in bindings),
                       loaded=any(b.law.load_dependent for b in bindings),
                       periodic=tuple((int(a), int(b), float(c), float(n), float(f)) for a, b, c, n, f in periodic))
        entry.engine = engine
        with self._lock:
            self._entries[model._address] = entry
            try:
                self._install()
            except ConfigError:
                del self._entries[model._address]
                raise

    def unregister(self, model: mujoco.MjModel) -> None:
        """Stop serving ``model``; the last one out resets MuJoCo's callbacks."""
        with self._lock:
            self._entries.pop(model._address, None)
            if not self._entries:
                self._uninstall()
            else:
                self._install()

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
        if i == entry.first_id:  # first friction actuator of this evaluation: solve all of them together
            self._solve(entry, m, d)
        return -entry.forces[entry.slot[i]]

    @staticmethod
    def _solve(entry: _Entry, m, d) -> None:
        """Every friction force of the step, and the laws' next states as activation rates."""
        v = entry.views
        if v is None or v.d is not d:
            v = entry.views = _Views(d, entry)
        for dof, qadr, amp, periods, phase in entry.periodic:  # position-periodic torques (e.g. a motor's ripple)
            v.applied[dof] = periodic_torque(amp, periods, phase, float(d.qpos[qadr]))
        # Generalised force of everything but friction (constraint forces excluded): passive, applied
        # (joint and Cartesian) and bias forces, and the drives through their transmissions' moments
        # (a joint transmission's moment is its gear).
        tau = v.passive + v.applied - v.bias
        if np.count_nonzero(v.xfrc):
            for body in np.flatnonzero(np.abs(v.xfrc).sum(axis=1)):
                mujoco.mj_applyFT(m, d, v.xfrc[body, :3], v.xfrc[body, 3:], v.xipos[body], int(body), tau)
        external = tau[entry.dofs].tolist() if entry.loaded else None  # the friction joints' external torques
        if entry.joint_drives.size:
            np.add.at(tau, entry.joint_dofs, entry.joint_gears * v.force[entry.joint_drives])
        for a in entry.other_drives:
            adr, nnz = d.moment_rowadr[a], d.moment_rownnz[a]
            tau[d.moment_colind[adr:adr + nnz]] += d.actuator_moment[adr:adr + nnz] * v.force[a]
        v.rhs[0] = tau
        mujoco.mj_solveM(m, d, v.sol, v.rhs)
        sol = v.sol[:, entry.dofs].tolist()  # row 0: free accelerations a; rows 1..k: the block W of M^-1
        h = entry.h
        act = v.act
        states = [tuple(act[i:j].tolist()) for i, j in v.states]
        laws = entry.laws
        if external is not None:  # load-dependent laws see this step's drive and external torques
            total = tau[entry.dofs].tolist()
            laws = [law.loaded(t - e, e) if law.load_dependent else law
                    for law, t, e in zip(laws, total, external, strict=True)]
        forces, new = solve_stick(laws, v.qvel[entry.dofs].tolist(), states,
                                  sol[0], sol[1:], h)
        entry.forces = forces
        for (i, j), st, nw in zip(v.states, states, new, strict=True):
            if j > i:
                v.act_dot[i:j] = [(x - y) / h for x, y in zip(nw, st, strict=True)]


def periodic_torque(amp: float, periods: float, phase: float, q: float) -> float:
    """``amp*sin(periods*q + phase)``: a position-periodic joint torque such as a motor's ripple (the one
    formula of it; the engine plugin's friction solve repeats it in the same order of operations)."""
    return amp * math.sin(periods * q + phase)


dispatcher = Dispatcher()
"""The process's single dispatcher."""
atexit.register(dispatcher.close)


_A, _J = mujoco.mjtObj.mjOBJ_ACTUATOR, mujoco.mjtObj.mjOBJ_JOINT
_SLIDE_OR_HINGE = (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE))


def _bind(model: mujoco.MjModel, b: FrictionBinding, engine: bool) -> None:
    """Check that the friction actuator of binding ``b`` drives its joint as the laws assume (a joint
    transmission, gear 1, a slide or hinge, the law's number of states, a user bias or the engine plugin) and
    fill in its addresses."""
    aid = mujoco.mj_name2id(model, _A, b.actuator)
    jid = mujoco.mj_name2id(model, _J, b.joint)
    if aid < 0 or jid < 0:
        raise ConfigError("model", f"an actuator '{b.actuator}' on joint '{b.joint}'")
    where = f"actuator {b.actuator}"
    if int(model.actuator_trntype[aid]) != int(mujoco.mjtTrn.mjTRN_JOINT) or int(model.actuator_trnid[aid, 0]) != jid:
        raise ConfigError(where, f"a joint transmission on joint '{b.joint}' (the friction is bound to it)")
    if int(model.jnt_type[jid]) not in _SLIDE_OR_HINGE:
        raise ConfigError(where, f"a slide or hinge joint (joint '{b.joint}' is a "
                          f"{mujoco.mjtJoint(int(model.jnt_type[jid])).name[6:].lower()} joint)")
    if float(model.actuator_gear[aid, 0]) != 1.0:
        raise ConfigError(where, "gear 1 (the friction force is in joint units)",
                          got=float(model.actuator_gear[aid, 0]), has_got=True)
    if engine:
        if int(model.actuator_plugin[aid]) < 0:
            raise ConfigError(where, "a mjfriction.friction plugin actuator (the engine path)")
    elif model.actuator_biastype[aid] != mujoco.mjtBias.mjBIAS_USER:
        raise ConfigError(where, "biastype 'user'")
    if model.actuator_actnum[aid] != b.law.n_state:
        raise ConfigError(where, f"actdim = {b.law.n_state} for law '{b.law.name}'")
    b.actuator_id, b.dof = aid, int(model.jnt_dofadr[jid])
    b.act_adr = int(model.actuator_actadr[aid])


def _drive_outputs(model: mujoco.MjModel, friction_ids: set[int], first: int, engine: bool):
    """The force outputs of every other actuator (passive ones, with no control, included), as the plugin
    reads them: ``(joint outputs, their dofs, their gears, other outputs)``. On the Python path every drive is
    declared before the friction actuators; no other actuator has a user bias."""
    joint_drives, joint_dofs, joint_gears, other = [], [], [], []
    for aid in range(model.nactuator):
        if aid in friction_ids:
            continue
        if model.actuator_biastype[aid] == mujoco.mjtBias.mjBIAS_USER:
            raise ConfigError(f"actuator {_name(model, _A, aid)}", "a bias other than 'user' (only the friction "
                              "actuators have a user bias, computed by their laws)")
        if aid > first and not engine:  # the plugin's solve runs after every built-in actuator's force
            raise ConfigError(f"actuator {_name(model, _A, aid)}",
                              "every drive actuator declared before the friction actuators")
        single = (int(model.actuator_trntype[aid]) == int(mujoco.mjtTrn.mjTRN_JOINT)
                  and int(model.actuator_outnum[aid]) == 1
                  and int(model.jnt_type[model.actuator_trnid[aid, 0]]) in _SLIDE_OR_HINGE)
        start = int(model.actuator_outadr[aid])
        for o in range(start, start + int(model.actuator_outnum[aid])):
            if single:  # a joint transmission's moment is its gear
                joint_drives.append(o)
                joint_dofs.append(int(model.jnt_dofadr[model.actuator_trnid[aid, 0]]))
                joint_gears.append(float(model.actuator_gear[o, 0]))
            else:
                other.append(o)
    return joint_drives, joint_dofs, joint_gears, other
