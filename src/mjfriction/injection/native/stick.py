"""The stick solve compiled: :func:`mjfriction.friction.stick.solve_stick`, transcribed.

Same decisions and floating-point operations as the Python reference for one joint (bit for bit,
tested). For several stuck joints the linear system ``W_SS f_S = ...`` is solved by NumPy's
``linalg.solve`` in the reference and by Numba's (LAPACK ``gesv`` through SciPy) here: the two may
differ in the last bits, so the coupled case is tested to 1e-12 relative.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .laws import ROLE_FREE, ROLE_HELD, ROLE_SLIDING, breakaway_force, held_state, hold_limit, role, sgn, slide, step

__all__ = ["solve", "solve_one"]


@njit(cache=True)
def solve_one(code, p, v, state, a, w, h):
    """``_one`` of :mod:`mjfriction.friction.stick`: ``(force, state)`` of a single frictional joint."""
    r = role(code, p, v, state)
    if r == ROLE_FREE:
        return step(code, p, v, state, a, w, h)
    if r == ROLE_HELD:
        f = (v / h + a) / w
        s = sgn(f)
        if s != 0.0 and abs(f) > hold_limit(code, p, s):
            return breakaway_force(code, p, s)
        return f, held_state(code)
    f, new = slide(code, p, v)
    if (v + h * (a - w * f)) * sgn(v) <= 0.0:  # the velocity reaches or crosses zero in this step
        f_hold = (v / h + a) / w
        s = sgn(f_hold)
        if s == 0.0 or abs(f_hold) <= hold_limit(code, p, s):
            return f_hold, held_state(code)
    return f, new


@njit(cache=True)
def _a_eff(i, a, W, f):
    others = 0.0
    for k in range(f.size):
        if k != i and f[k] != 0.0:
            others += W[i, k] * f[k]
    return a[i] - others if others != 0.0 else a[i]


@njit(cache=True)
def _coupled(j, W, f):
    acc = 0.0
    for k in range(f.size):
        if f[k] != 0.0 or k == j:
            acc += W[j, k] * f[k]
    return acc


@njit(cache=True)
def _hold_forces(stuck, n, v, a, W, f, h):
    if n == 1:
        i = stuck[0]
        f[i] = 0.0
        f[i] = (v[i] / h + _a_eff(i, a, W, f)) / W[i, i]
        return
    for q in range(n):
        f[stuck[q]] = 0.0
    rhs = np.empty(n)
    A = np.empty((n, n))
    for q in range(n):
        i = stuck[q]
        rhs[q] = v[i] / h + _a_eff(i, a, W, f)
        for r in range(n):
            A[q, r] = W[i, stuck[r]]
    sol = np.linalg.solve(A, rhs)
    for q in range(n):
        f[stuck[q]] = sol[q]


@njit(cache=True)
def solve(codes, params, v, states, a, W, h, f, new, general):
    """Forces ``f`` and states ``new`` (written in place) of ``k`` coupled frictional joints."""
    k = codes.size
    if k == 1 and not general:
        f[0], new[0] = solve_one(codes[0], params[0], v[0], states[0], a[0], W[0, 0], h)
        return
    roles = np.empty(k, np.int64)
    for i in range(k):
        f[i] = 0.0
        new[i] = states[i]
        roles[i] = role(codes[i], params[i], v[i], states[i])
    for i in range(k):
        if roles[i] == ROLE_SLIDING:
            f[i], new[i] = slide(codes[i], params[i], v[i])
    for i in range(k):
        if roles[i] == ROLE_FREE:
            f[i], new[i] = step(codes[i], params[i], v[i], states[i], _a_eff(i, a, W, f), W[i, i], h)
    # held + caught, in that order (the reference's list concatenation): held joints in index order,
    # then the caught ones in the order they were caught
    held = np.zeros(k, np.bool_)
    for i in range(k):
        held[i] = roles[i] == ROLE_HELD
    caught_order = np.empty(k, np.int64)
    n_caught = 0
    is_caught = np.zeros(k, np.bool_)
    released = np.zeros(k, np.bool_)
    stuck = np.empty(k, np.int64)
    for _ in range(2 * k + 1):
        n = 0
        for i in range(k):
            if held[i]:
                stuck[n] = i
                n += 1
        for q in range(n_caught):
            stuck[n] = caught_order[q]
            n += 1
        if n:
            _hold_forces(stuck, n, v, a, W, f, h)
        worst, worst_ratio = -1, 0.0
        for q in range(n):
            i = stuck[q]
            s = sgn(f[i])
            if s == 0.0:
                continue
            level = hold_limit(codes[i], params[i], s)
            if abs(f[i]) > level:
                ratio = abs(f[i]) / level if level > 0 else np.inf
                if worst < 0 or ratio > worst_ratio:
                    worst, worst_ratio = i, ratio
        if worst >= 0:
            released[worst] = True
            if held[worst]:
                held[worst] = False
                f[worst], new[worst] = breakaway_force(codes[worst], params[worst], sgn(f[worst]))
            else:
                m = 0
                for q in range(n_caught):
                    if caught_order[q] != worst:
                        caught_order[m] = caught_order[q]
                        m += 1
                n_caught = m
                is_caught[worst] = False
                f[worst], new[worst] = slide(codes[worst], params[worst], v[worst])
            continue
        added = 0
        catch = np.empty(k, np.int64)
        for j in range(k):
            if roles[j] == ROLE_SLIDING and not is_caught[j] and not released[j] \
                    and (v[j] + h * (a[j] - _coupled(j, W, f))) * sgn(v[j]) <= 0.0:
                catch[added] = j
                added += 1
        if added == 0:
            break
        for q in range(added):
            caught_order[n_caught] = catch[q]
            n_caught += 1
            is_caught[catch[q]] = True
    for i in range(k):
        if held[i] or is_caught[i]:
            new[i] = held_state(codes[i])
