"""True stick of several coupled joints: the stuck set's forces solved together.

One physics step of MuJoCo's semi-implicit Euler integrator moves the
velocities of the frictional joints ``D`` (``k`` of them) by

.. math:: v^+ = v + h\\,(a - W f),

where ``a = (M^{-1}\\tau)_D`` is the acceleration caused by every force except
friction, ``W = (M^{-1})_{DD}`` the joints' block of the inverse mass matrix
(their mobilities *and* their inertial coupling) and ``f`` the friction forces
(each opposing its joint's motion, as in :mod:`.base`).  A joint that sticks
must end the step at rest, ``v^+_i = 0``; for the stuck set ``S`` with the
other forces ``f_N`` known this is the linear system

.. math:: W_{SS} f_S = v_S / h + a_S - W_{SN} f_N,

solved with the whole block ``W_SS``: holding one joint changes the force the
others need (a 2-link arm, a slider riding on a slider).  Solving joint by
joint with the diagonal of ``W`` instead lets a stuck pair creep or break
away under a load that together they hold.

Which joints stick is an active-set search (:func:`solve_stick`):

1. *held*: joints at rest (or in the stick mode of their law) form ``S``;
   joints whose law does not hold (LuGre, Dahl, ...) and sliding joints
   take their own forces;
2. the forces of ``S`` are solved together; if some exceed their static
   level, the one with the largest ratio of required to static force breaks
   away (it slides in the direction of its required force, with the law's
   breakaway force), and the rest are solved again;
3. a sliding joint whose velocity would reach or cross zero in this step
   with the forces found joins ``S`` (it is *caught*), held up to the larger
   of its static level and its friction at the step's speed; if it cannot be
   held, it reverses: its friction at that speed opposes the end-of-step
   motion;
4. repeat until nothing changes (at most ``2k + 1`` rounds: every round
   releases or catches a joint, and no joint is released twice).

The friction is thus set-valued in the end-of-step velocity (the implicit, Moreau, step of the discrete
problem): held where the joint can end the step at rest, else opposing its end-of-step motion, its sliding
level taken at the step's speed. This is the clip of the stopping torque of BAM's simulator (Rhoban/bam,
``bam/simulate.py``) for every law continuous at rest, but where the law's static level exceeds its friction at
the step's speed (a Stribeck drop, a static level above the kinetic one): a joint arriving at rest is held up to
the static level, where BAM's clip lets it reverse for one step at the friction of its speed
(``tests/unit/test_reversal.py`` measures both).

For one joint this is exactly the hybrid model of
:class:`~.base.StaticFrictionLaw` (P4 eq. 1 with the dead-beat stick force),
with the same floating-point operations, so single-joint runs are unchanged
bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .modes import FREE, HELD, SLIDING, StickContext, StickLaw, sgn

__all__ = ["solve_stick"]


def solve_stick(laws: Sequence[StickLaw], v: Sequence[float], states: Sequence[tuple], a: Sequence[float],
                W, h: float, *, general: bool = False) -> tuple[list[float], list[tuple]]:
    """Friction forces of one step and the laws' states at its end (see the module docstring).

    Parameters
    ----------
    laws
        The law of each frictional joint (``k``).
    v : (k,)
        Joint velocities at the start of the step (m/s or rad/s).
    states
        Internal state of each law at the start of the step.
    a : (k,)
        Accelerations of the joints from every force except friction.
    W : (k, k)
        The joints' block of ``M^-1`` (symmetric positive definite), an array or nested lists.
    h
        Physics step (s).
    general
        Use the general active-set search even for one joint (tests compare it with the one-joint path).

    Returns
    -------
    forces, states
        ``forces[i]`` opposes joint ``i``'s motion (the generalised force is
        ``-forces[i]``); ``states[i]`` is law ``i``'s state after the step.
    """
    k = len(laws)
    W = W.tolist() if isinstance(W, np.ndarray) else W
    a = [float(x) for x in a]
    if k == 1 and not general:
        return _one(laws[0], v[0], states[0], a[0], W[0][0], h)
    f = [0.0] * k
    new: list[tuple] = [()] * k
    role = [law.role(v[i], states[i]) for i, law in enumerate(laws)]
    for i in range(k):
        if role[i] == SLIDING:
            f[i], new[i] = laws[i].slide(v[i])
    free = [i for i in range(k) if role[i] == FREE]
    # Laws that never hold (internal-state laws): their force does not depend on the others' except
    # through the stick context (only Karnopp's non-dead-beat band reads it), taken with the forces known so far.
    for i in free:
        f[i], new[i] = laws[i].step(v[i], states[i], StickContext(_a_eff(i, a, W, f), W[i][i], h), h)
    held = [i for i in range(k) if role[i] == HELD]
    caught: list[int] = []
    released: set[int] = set()
    for _ in range(2 * k + 1):
        stuck = held + caught
        if stuck:
            _hold_forces(stuck, v, a, W, f, h)
        worst, worst_ratio = -1, 0.0
        for i in stuck:
            s = sgn(f[i])
            if s == 0.0:
                continue
            level = laws[i].hold_limit(s) if i in held else _catch_limit(laws[i], s, v[i])
            if abs(f[i]) > level:
                ratio = abs(f[i]) / level if level > 0 else np.inf
                if worst < 0 or ratio > worst_ratio:
                    worst, worst_ratio = i, ratio
        if worst >= 0:
            released.add(worst)
            if worst in held:  # breakaway in the direction of the required force
                held.remove(worst)
                f[worst], new[worst] = laws[worst].breakaway_force(sgn(f[worst]))
            else:  # a sliding joint that cannot be stopped reverses: its friction opposes the new motion
                caught.remove(worst)
                s = sgn(f[worst])
                f_slide, new[worst] = laws[worst].slide(v[worst])
                f[worst] = s * abs(f_slide)
            continue
        catch = [j for j in range(k) if role[j] == SLIDING and j not in caught and j not in released
                 and (v[j] + h * (a[j] - _coupled(j, W, f))) * sgn(v[j]) <= 0.0]
        if not catch:
            break
        caught.extend(catch)
    for i in held + caught:
        new[i] = laws[i].held_state()
    return f, new


def _one(law: StickLaw, v: float, state: tuple, a: float, w: float, h: float) -> tuple[list[float], list[tuple]]:
    """:func:`solve_stick` for one joint: the same decisions and floating-point operations, without the
    bookkeeping of the general search (the hot path of every single-joint plant; a test keeps both equal)."""
    role = law.role(v, state)
    if role == FREE:
        f, new = law.step(v, state, StickContext(a, w, h), h)
        return [f], [new]
    if role == HELD:
        f = (v / h + a) / w
        s = sgn(f)
        if s != 0.0 and abs(f) > law.hold_limit(s):
            f, new = law.breakaway_force(s)
            return [f], [new]
        return [f], [law.held_state()]
    f, new = law.slide(v)
    if (v + h * (a - w * f)) * sgn(v) <= 0.0:  # the velocity reaches or crosses zero in this step
        f_hold = (v / h + a) / w
        s = sgn(f_hold)
        if s == 0.0 or abs(f_hold) <= max(law.hold_limit(s), abs(f)):
            return [f_hold], [law.held_state()]
        return [s * abs(f)], [new]  # an unheld reversal: the friction opposes the end-of-step motion
    return [f], [new]


def _catch_limit(law: StickLaw, s: float, v: float) -> float:
    """The most a sliding joint caught at rest in this step is held with: the larger of its static level and its
    friction at the step's speed (a friction that could stop the joint never reverses it)."""
    return max(law.hold_limit(s), abs(law.slide(v)[0]))


def _coupled(j: int, W: list[list[float]], f: list[float]) -> float:
    """``(W f)_j``, summed in index order (for one joint: exactly ``W_jj f_j``)."""
    acc = 0.0
    row = W[j]
    for k, fl in enumerate(f):
        if fl != 0.0 or k == j:
            acc += row[k] * fl
    return acc


def _a_eff(i: int, a: list[float], W: list[list[float]], f: list[float]) -> float:
    """Acceleration of joint ``i`` from everything but its own friction, the others' forces included."""
    others = 0.0
    row = W[i]
    for k, fl in enumerate(f):
        if k != i and fl != 0.0:
            others += row[k] * fl
    return a[i] - others if others != 0.0 else a[i]


def _hold_forces(stuck: list[int], v, a: list[float], W: list[list[float]], f: list[float], h: float) -> None:
    """Solve ``W_SS f_S = v_S/h + a_S - W_SN f_N`` in place (scalar division for one joint)."""
    if len(stuck) == 1:
        i = stuck[0]
        f[i] = 0.0
        f[i] = (v[i] / h + _a_eff(i, a, W, f)) / W[i][i]
        return
    for i in stuck:
        f[i] = 0.0
    rhs = np.array([v[i] / h + _a_eff(i, a, W, f) for i in stuck])
    sol = np.linalg.solve(np.array([[W[i][j] for j in stuck] for i in stuck]), rhs)
    for i, x in zip(stuck, sol, strict=True):
        f[i] = float(x)
