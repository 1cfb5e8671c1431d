"""The bias callback compiled: the friction of every joint of a step, without the interpreter.

:mod:`mjfriction.injection` describes what the callback computes; this is the compiled form of
``Dispatcher._solve`` (same order of floating-point operations). A model and its data are described
to the callback by a *context*: one int64 array of addresses and sizes (the MjData arrays it reads
and writes, the friction joints' tables, scratch space), built in Python by :class:`Context` and
registered in a process-wide table the callback searches by the ``mjData`` pointer it is given.

Everything, the callback included, is compiled once and cached on disk (Numba ``cache=True``): the
table's address and MuJoCo's functions are symbols resolved when the cached code is loaded
(:func:`.memory.symbol_address`), never constants written into it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import cfunc, njit, types

from .laws import EXTENDED, LOAD_DRIVE, LOAD_EXT, NPARAM
from .memory import (
    address,
    as_pointer,
    f64_array,
    i32_array,
    i64_array,
    mj_applyFT,
    mj_solveM,
    pointer_as_int,
    symbol_address,
)
from .stick import solve

__all__ = ["Context", "TABLE", "callback"]

MAX_ENTRIES = 256
TABLE = np.zeros(2 * MAX_ENTRIES, np.int64)  # (data address, context address) pairs; 0 = free
"""Registered contexts (keep-alive is :class:`Context`'s job: a context removed from here is never read)."""

# context layout (int64 slots)
(M, D, K, NV, FIRST, NJD, NOD, NBODY, NU, P_PASSIVE, P_APPLIED, P_BIAS, P_FORCE, P_XFRC, P_XIPOS, P_QVEL, P_ACT,
 P_ACT_DOT, P_ROWADR, P_ROWNNZ, P_COLIND, P_MOMENT, P_INT, P_FLT, P_SCRATCH, NPER, P_QPOS,
 CTX_LEN) = range(28)


class Context:
    """What the callback needs of one (model, data) pair; owns every array it points to.

    Parameters
    ----------
    model, data
        The compiled model and its data (kept alive by the plant as long as the context is registered).
    codes, params
        The friction joints' law codes and parameter rows (:func:`.laws.pack`), in actuator order.
    actuator_ids, dofs, act_adrs
        Friction actuators, their joints' dofs and activation addresses (-1: no state).
    first_id
        The first friction actuator (its callback solves the step).
    joint_drives, joint_dofs, joint_gears, other_drives
        The drives, as in :class:`mjfriction.injection._Entry`.
    periodic
        ``(dof, qposadr, A, N, phi)`` terms: ``qfrc_applied[dof] = A*sin(N*q + phi)`` before each solve
        (:func:`mjfriction.injection.periodic_torque`, same order of operations).
    """

    def __init__(self, model, data, codes, params, actuator_ids, dofs, act_adrs, first_id, joint_drives, joint_dofs,
                 joint_gears, other_drives, periodic=()):
        k, nv, nu = len(codes), int(model.nv), int(model.nu)
        self.model, self.data = model, data
        slot = np.full(nu, -1, np.int64)
        slot[np.asarray(actuator_ids, int)] = np.arange(k)
        per = np.asarray(periodic, float).reshape(-1, 5)
        # ints: codes | dofs | act_adr | slot[nu] | joint drives | their dofs | other drives | periodic (dof, qadr)
        self.ints = np.concatenate([np.asarray(codes, np.int64), np.asarray(dofs, np.int64),
                                    np.asarray(act_adrs, np.int64), slot, np.asarray(joint_drives, np.int64),
                                    np.asarray(joint_dofs, np.int64), np.asarray(other_drives, np.int64),
                                    per[:, :2].astype(np.int64).reshape(-1)])
        # floats: params (k x NPARAM) | joint gears | h | periodic (A, N, phi)
        self.floats = np.concatenate([np.asarray(params, float).reshape(-1), np.asarray(joint_gears, float),
                                      [float(model.opt.timestep)], per[:, 2:].reshape(-1)])
        # scratch: rhs (k+1) x nv | sol (k+1) x nv | v | states | a | W (k x k) | f | new
        self.scratch = np.zeros(2 * (k + 1) * nv + 6 * k + k * k)
        self.scratch[:(k + 1) * nv].reshape(k + 1, nv)[np.arange(1, k + 1), np.asarray(dofs, int)] = 1.0  # unit rows
        self.arrays = (data.qfrc_passive, data.qfrc_applied, data.qfrc_bias, data.actuator_force, data.xfrc_applied,
                       data.xipos, data.qvel, data.act, data.act_dot, data.moment_rowadr, data.moment_rownnz,
                       data.moment_colind, data.actuator_moment)
        c = np.zeros(CTX_LEN, np.int64)
        c[M], c[D], c[K], c[NV], c[FIRST] = model._address, data._address, k, nv, first_id
        c[NJD], c[NOD], c[NBODY], c[NU] = len(joint_drives), len(other_drives), model.nbody, nu
        for slot_id, arr in zip(range(P_PASSIVE, P_MOMENT + 1), self.arrays, strict=True):
            c[slot_id] = address(arr) if arr.size else 0
        c[P_INT], c[P_FLT], c[P_SCRATCH] = address(self.ints), address(self.floats), address(self.scratch)
        c[NPER], c[P_QPOS] = len(per), address(data.qpos)
        self.ctx = c

    def register(self) -> None:
        free = np.flatnonzero(TABLE[0::2] == 0)
        if not free.size:
            raise RuntimeError(f"more than {MAX_ENTRIES} models with compiled friction in one process")
        e = int(free[0])
        TABLE[2 * e + 1] = address(self.ctx)
        TABLE[2 * e] = self.data._address  # last: the entry is complete when the callback can find it

    def unregister(self) -> None:
        hit = np.flatnonzero(TABLE[0::2] == self.data._address)
        for e in hit:
            TABLE[2 * e] = 0
            TABLE[2 * e + 1] = 0


@njit(cache=True)
def solve_entry(m, d, c):
    """``Dispatcher._solve`` compiled (see :mod:`mjfriction.injection`): every friction force of the step
    into the scratch array's ``f``, the laws' next states as activation rates."""
    k, nv, njd, nod = c[K], c[NV], c[NJD], c[NOD]
    nu, nbody = c[NU], c[NBODY]
    nper = c[NPER]
    ints = i64_array(c[P_INT], 3 * k + nu + 2 * njd + nod + 2 * nper)
    codes, dofs, act_adr = ints[0:k], ints[k:2 * k], ints[2 * k:3 * k]
    jd_ids = ints[3 * k + nu:3 * k + nu + njd]
    jd_dofs = ints[3 * k + nu + njd:3 * k + nu + 2 * njd]
    od_ids = ints[3 * k + nu + 2 * njd:3 * k + nu + 2 * njd + nod]
    flt = f64_array(c[P_FLT], k * NPARAM + njd + 1 + 3 * nper)
    params = flt[0:k * NPARAM].reshape((k, NPARAM))
    gears = flt[k * NPARAM:k * NPARAM + njd]
    h = flt[k * NPARAM + njd]
    ns = 2 * (k + 1) * nv + 6 * k + k * k
    scr = f64_array(c[P_SCRATCH], ns)
    rhs = scr[0:(k + 1) * nv].reshape((k + 1, nv))
    sol = scr[(k + 1) * nv:2 * (k + 1) * nv].reshape((k + 1, nv))
    o = 2 * (k + 1) * nv
    v, states, a = scr[o:o + k], scr[o + k:o + 2 * k], scr[o + 2 * k:o + 3 * k]
    W = scr[o + 3 * k:o + 3 * k + k * k].reshape((k, k))
    f, new = scr[o + 3 * k + k * k:o + 4 * k + k * k], scr[o + 4 * k + k * k:o + 5 * k + k * k]
    passive, applied, bias = f64_array(c[P_PASSIVE], nv), f64_array(c[P_APPLIED], nv), f64_array(c[P_BIAS], nv)
    force = f64_array(c[P_FORCE], nu)
    qvel = f64_array(c[P_QVEL], nv)
    if nper:  # position-periodic torques into qfrc_applied, before it is read
        for q in range(nper):
            dof, qadr = ints[3 * k + nu + 2 * njd + nod + 2 * q], ints[3 * k + nu + 2 * njd + nod + 2 * q + 1]
            pa = k * NPARAM + njd + 1 + 3 * q
            applied[dof] = flt[pa] * math.sin(flt[pa + 1] * f64_array(c[P_QPOS] + 8 * qadr, 1)[0] + flt[pa + 2])
    tau = rhs[0]
    for j in range(nv):
        tau[j] = passive[j] + applied[j] - bias[j]
    if c[P_XFRC] != 0:
        xfrc = f64_array(c[P_XFRC], 6 * nbody)
        for body in range(nbody):
            s = 0.0
            for q in range(6):
                s += abs(xfrc[6 * body + q])
            if s != 0.0:
                mj_applyFT(m, d, as_pointer(c[P_XFRC] + 8 * (6 * body)), as_pointer(c[P_XFRC] + 8 * (6 * body + 3)),
                           as_pointer(c[P_XIPOS] + 8 * (3 * body)), body, as_pointer(c[P_SCRATCH]))
    for i in range(k):  # a load-dependent law's external torque: everything but the drives, as it stands here
        if codes[i] == EXTENDED:
            params[i, LOAD_EXT] = tau[dofs[i]]
    for q in range(njd):
        tau[jd_dofs[q]] += gears[q] * force[jd_ids[q]]
    if nod:
        rowadr, rownnz = i32_array(c[P_ROWADR], nu), i32_array(c[P_ROWNNZ], nu)
        for q in range(nod):
            act = od_ids[q]
            adr, nnz = rowadr[act], rownnz[act]
            colind = i32_array(c[P_COLIND] + 4 * adr, nnz)
            moment = f64_array(c[P_MOMENT] + 8 * adr, nnz)
            for r in range(nnz):
                tau[colind[r]] += moment[r] * force[act]
    for i in range(k):  # ... and its drive torque: what the drives added
        if codes[i] == EXTENDED:
            params[i, LOAD_DRIVE] = tau[dofs[i]] - params[i, LOAD_EXT]
    # rows 1..k of rhs are the friction dofs' unit vectors, written once by Context (mj_solveM reads them)
    mj_solveM(m, d, as_pointer(c[P_SCRATCH] + 8 * (k + 1) * nv), as_pointer(c[P_SCRATCH]), k + 1)
    for i in range(k):
        a[i] = sol[0, dofs[i]]
        for j in range(k):
            W[i, j] = sol[1 + i, dofs[j]]
        v[i] = qvel[dofs[i]]
        states[i] = f64_array(c[P_ACT] + 8 * act_adr[i], 1)[0] if act_adr[i] >= 0 else 0.0
    solve(codes, params, v, states, a, W, h, f, new, False)
    for i in range(k):
        if act_adr[i] >= 0:
            f64_array(c[P_ACT_DOT] + 8 * act_adr[i], 1)[0] = (new[i] - states[i]) / h


_table_address = symbol_address("mjfriction_friction_table", address(TABLE))


@cfunc(types.float64(types.voidptr, types.voidptr, types.int32), cache=True)
def _bias(m, d, i):
    tab = i64_array(_table_address(), 2 * MAX_ENTRIES)
    daddr = pointer_as_int(d)
    for e in range(MAX_ENTRIES):
        if tab[2 * e] == daddr:
            c = i64_array(tab[2 * e + 1], CTX_LEN)
            if i == c[FIRST]:
                solve_entry(m, d, c)
            k, nv = c[K], c[NV]
            slot = i64_array(c[P_INT] + 8 * (3 * k + i), 1)[0]
            if slot < 0:
                return 0.0
            return -f64_array(c[P_SCRATCH] + 8 * (2 * (k + 1) * nv + 3 * k + k * k + slot), 1)[0]
    return 0.0


def callback():
    """The compiled bias callback (``mjfAct``: ``mjtNum (const mjModel*, const mjData*, int)``); it finds
    the context of the ``mjData`` it is given in :data:`TABLE` (an unknown one gets no friction)."""
    return _bias
