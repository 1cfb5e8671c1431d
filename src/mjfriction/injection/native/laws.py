"""The friction laws compiled: one kernel per law, transcribed from :mod:`mjfriction.friction`.

The Python laws stay the readable reference; each function here repeats its law's arithmetic in the
same order (so the results are the same doubles), and ``tests/plants/test_native.py`` compares every law,
method by method, in stick, slip and the transitions, bit for bit. A law is a code and a parameter
vector (:func:`pack`); its state is one number (every law here has ``n_state`` 0 or 1).

Methods (as in :class:`~mjfriction.friction.base.FrictionLaw`): ``role``, ``hold_limit``,
``breakaway_force``, ``slide``, ``held_state`` and ``step`` (the force of a law that does not hold,
with the stick context ``a``, ``w`` and the step ``h``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...friction import Classical, Dahl, Karnopp, LuGre, ModifiedDahl, Stribeck, Tustin, Walrath
from ...friction.base import FREE, HELD, SLIDING
from ...friction.extended import ExtendedFriction

__all__ = ["pack", "CODES", "ROLE_FREE", "ROLE_HELD", "ROLE_SLIDING", "EXTENDED", "LOAD_DRIVE", "LOAD_EXT"]

TUSTIN, CLASSICAL, STRIBECK, KARNOPP, LUGRE, DAHL, MODIFIED_DAHL, WALRATH, EXTENDED = range(1, 10)
ROLE_FREE, ROLE_HELD, ROLE_SLIDING = 0, 1, 2
ROLES = {ROLE_FREE: FREE, ROLE_HELD: HELD, ROLE_SLIDING: SLIDING}
STICK, SLIP = 1.0, 0.0
NPARAM = 16
LOAD_DRIVE, LOAD_EXT = NPARAM - 2, NPARAM - 1
"""The parameter slots where the callback writes a load-dependent law's drive and external torques every step."""

# law class -> (code, parameter names in the kernel's order)
CODES = {
    Tustin: (TUSTIN, ("alpha0", "mu", "alpha2", "x_stri")),
    Classical: (CLASSICAL, ("fs_pos", "fs_neg", "fk_pos", "fk_neg", "viscous_pos", "viscous_neg")),
    Stribeck: (STRIBECK, ("fs", "fk", "viscous", "v_stribeck", "shape")),
    Karnopp: (KARNOPP, ("fc", "fs", "dv", "viscous", "deadbeat")),
    LuGre: (LUGRE, ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs")),
    Dahl: (DAHL, ("sigma", "fc", "exponent")),
    ModifiedDahl: (MODIFIED_DAHL, ("alpha0", "alpha1", "alpha2", "eps", "v0", "discretisation", "switch_ratio")),
    Walrath: (WALRATH, ("tc", "sigma", "omega")),
    ExtendedFriction: (EXTENDED, ("friction_base", "friction_stribeck", "load_friction_base", "load_friction_stribeck",
                                  "load_friction_motor", "load_friction_external", "load_friction_motor_stribeck",
                                  "load_friction_external_stribeck", "load_friction_motor_quad",
                                  "load_friction_external_quad", "dtheta_stribeck", "alpha", "friction_viscous",
                                  "directional")),
}


def pack(law) -> tuple[int, np.ndarray]:
    """``(code, parameters)`` of a law for the kernels; a law without a kernel raises TypeError."""
    try:
        code, names = CODES[type(law)]
    except KeyError:
        raise TypeError(f"no compiled kernel for the law {type(law).__name__}") from None
    p = np.zeros(NPARAM)
    for k, n in enumerate(names):
        v = getattr(law, n)
        p[k] = (1.0 if v == "paper" else 0.0) if n == "discretisation" else float(v)
    return code, p


@njit(cache=True)
def sgn(x):
    """:func:`~mjfriction.friction.base.sgn`."""
    return float((x > 0.0) - (x < 0.0))


@njit(cache=True)
def exp_relax(x, target, rate, h):
    """:func:`~mjfriction.friction.base.exp_relax`."""
    return target + (x - target) * math.exp(-rate * h)


@njit(cache=True)
def is_static(code):
    return code == TUSTIN or code == CLASSICAL or code == STRIBECK or code == EXTENDED


@njit(cache=True)
def extended_level(p, v):
    """:meth:`~mjfriction.friction.extended.ExtendedFriction.level` at the loads in ``p[LOAD_DRIVE]``,
    ``p[LOAD_EXT]``."""
    tm, te = p[LOAD_DRIVE], p[LOAD_EXT]
    stribeck = math.exp(-(abs(v / p[10]) ** p[11]))
    if p[13] != 0.0:  # directional
        f = p[0] + abs(te * p[5] - tm * p[4])
        f += stribeck * p[1]
        f += abs(te * p[7] - tm * p[6]) * stribeck
        if sgn(te) != sgn(tm):
            quad = 0.0
            if abs(te) < abs(tm):
                quad += p[9] * abs(te) ** 2
            if abs(te) > abs(tm):
                quad += p[8] * abs(tm) ** 2
            f += stribeck * quad
        return f
    g = abs(te - tm)
    f = p[0] + p[2] * g
    f += stribeck * p[1]
    f += p[3] * g * stribeck
    return f


@njit(cache=True)
def slip_force(code, p, v, s):
    """``slip_force`` of the static laws (Tustin, Classical, Stribeck, Extended)."""
    if code == EXTENDED:
        return s * extended_level(p, v) + p[12] * v
    if code == TUSTIN:
        e = math.exp(-abs(v) / p[3])
        return max(p[1] + (p[0] - p[1]) * e - p[2] * abs(v), 0.0) * s
    if code == CLASSICAL:
        if s > 0:
            return p[2] + p[4] * v
        return -p[3] + p[5] * v
    # STRIBECK
    drop = (p[0] - p[1]) * math.exp(-((abs(v) / p[3]) ** p[4]))
    return (p[1] + drop) * s + p[2] * v


@njit(cache=True)
def role(code, p, v, state):
    if is_static(code):
        return ROLE_HELD if (state == STICK or v == 0.0) else ROLE_SLIDING
    if code == KARNOPP:
        return ROLE_HELD if (p[4] != 0.0 and abs(v) < p[2]) else ROLE_FREE
    return ROLE_FREE


@njit(cache=True)
def hold_limit(code, p, s):
    if code == TUSTIN:
        return p[0]
    if code == CLASSICAL:
        return p[0] if s > 0 else p[1]
    if code == STRIBECK:
        return p[0]
    if code == EXTENDED:
        return extended_level(p, 0.0)
    return p[1]  # KARNOPP: fs


@njit(cache=True)
def breakaway_force(code, p, s):
    """``(force, state)`` of a held joint breaking away in direction ``s``."""
    if code == KARNOPP:
        return s * p[1], 0.0
    return slip_force(code, p, 0.0, s), SLIP


@njit(cache=True)
def slide(code, p, v):
    return slip_force(code, p, v, sgn(v)), SLIP


@njit(cache=True)
def held_state(code):
    return STICK if is_static(code) else 0.0


@njit(cache=True)
def dahl_relax(f, v, h, sigma, fc, i):
    """:func:`~mjfriction.friction.dahl.dahl_relax`."""
    s = sgn(v)
    if s == 0.0 or h <= 0.0:
        return f
    u = 1.0 - f * s / fc
    w = abs(u)
    a = sigma * abs(v) / fc
    if w == 0.0:
        w_new = 0.0
    elif i == 1.0:
        w_new = w * math.exp(-a * h)
    else:
        base = w ** (1.0 - i) - (1.0 - i) * a * h
        w_new = 0.0 if base <= 0.0 else base ** (1.0 / (1.0 - i))
    return s * fc * (1.0 - math.copysign(w_new, u))


@njit(cache=True)
def step(code, p, v, state, a, w, h):
    """``step`` of a law in the FREE role: ``(force, state at the end of the step)``."""
    if code == LUGRE:
        z = state
        if v == 0.0:
            return p[0] * z, z
        g = p[3] + (p[4] - p[3]) * math.exp(-((v / p[5]) ** 2))
        z_new = exp_relax(z, g * sgn(v) / p[0], p[0] * abs(v) / g, h)
        return p[0] * z + p[1] * (z_new - z) / h + p[2] * v, z_new
    if code == DAHL:
        return state, dahl_relax(state, v, h, p[0], p[1], p[2])
    if code == MODIFIED_DAHL:
        z = state
        force = z + p[2] * v
        if p[5] == 0.0:  # exact
            fv = (p[0] + p[1] * math.exp(-((v / p[4]) ** 2))) * sgn(v)
            z_new = exp_relax(z, fv, abs(v) / p[3], h)
        else:
            r = h * abs(v) / p[3]
            if r > p[6]:
                z_new = p[0] * sgn(v)
            else:
                fv = (p[0] + p[1] * math.exp(-((v / p[4]) ** 2))) * sgn(v)
                z_new = (1.0 - r) * z + r * fv
        return force, z_new
    if code == WALRATH:
        if p[2] > 0.0:
            rate = p[2]
        else:
            rate = p[1] * abs(v) / p[0] if p[0] > 0.0 else 0.0
        return state, exp_relax(state, p[0] * sgn(v), rate, h)
    if code == KARNOPP:
        if abs(v) >= p[2]:
            return p[0] * sgn(v) + p[3] * v, 0.0
        f = a / w  # the original (not dead-beat) band force; the dead-beat band is the HELD role
        return math.copysign(min(abs(f), p[1]), f), 0.0
    return 0.0, state  # pragma: no cover - static laws never take this role
