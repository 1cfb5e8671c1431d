"""The stick solve against BAM's clip of the stopping torque, step by step, on one joint.

BAM's simulator (Rhoban/bam, ``bam/simulate.py``) takes the friction budget at the current speed
(``frictionloss + damping |dq|``) and clips it to the stopping torque ``tau_stop = I dq / dt + tau``, opposing
``tau_stop``: the implicit (Moreau) step, friction set-valued in the end-of-step velocity, its level taken at the
step's speed. Written again here as the oracle (``_bam_step``), it is compared with
:func:`~mjfriction.friction.stick.solve_stick` on 20 000 random steps (the velocity update only; BAM's position
update differs by construction).

* A Coulomb-viscous law (BAM's M1): the same end-of-step velocity to round-off where the joint keeps sliding,
  where it is held and where it reverses. Mutations caught: the old direction's friction kept through an unheld
  reversal (0.0425 rad/s off), a hold against the static level alone (a joint that the viscous part of its
  friction would stop left sliding), a slide force without its viscous term.
* A law whose static level exceeds its friction at speed (a Stribeck drop, BAM's M2-M6): the two differ only
  where a joint arriving at rest needs more than its friction at its speed but no more than its static level:
  held here, reversing for a step in BAM's clip; the gap is measured and bounded by that excess.
"""

import math

import numpy as np

from mjfriction.friction import Stribeck
from mjfriction.friction.stick import solve_stick

FC, B, INERTIA, H = 0.11, 0.04, 0.03, 0.005  # N·m, N·m·s/rad, kg·m², s: an STS3215-sized shaft
FS, VS = 0.16, 0.05  # N·m, rad/s: a Stribeck drop from 0.16 to 0.11 N·m


def _bam_step(v: float, tau: float, budget: float) -> float:
    tau_stop = INERTIA / H * v + tau
    friction = -math.copysign(1.0, tau_stop) * min(abs(tau_stop), budget) if tau_stop else 0.0
    return v + (tau + friction) / INERTIA * H


def _ours(law, v: float, tau: float) -> float:
    f, _ = solve_stick([law], [v], [(0.0,)], [tau / INERTIA], [[1.0 / INERTIA]], H)
    return v + H * (tau / INERTIA - f[0] / INERTIA)


def _cases():
    rng = np.random.default_rng(0)
    for _ in range(20_000):
        v = float(rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-4, 0.5))
        yield v, float(rng.normal(0.0, 1.0))


def test_the_solve_is_bam_s_clip_for_a_coulomb_viscous_law():
    law = Stribeck(fs=FC, fk=FC, viscous=B, v_stribeck=0.01, shape=1.0)  # no drop: BAM's M1
    held = reversed_ = 0
    worst = 0.0
    for v, tau in _cases():
        ours, bam = _ours(law, v, tau), _bam_step(v, tau, FC + B * abs(v))
        worst = max(worst, abs(ours - bam))
        held += abs(ours) < 1e-15
        reversed_ += ours * v < 0.0 and abs(ours) >= 1e-15
    print(f"Coulomb-viscous: {held} steps held, {reversed_} reversed of 20000")
    assert held > 1_000 and reversed_ > 1_000  # both kinds of step are sampled
    assert worst < 1e-12, worst  # rad/s


def test_where_the_static_level_exceeds_the_friction_at_speed_the_joint_is_held():
    law = Stribeck(fs=FS, fk=FC, viscous=B, v_stribeck=VS, shape=1.0)
    gaps, excess = [], []
    for v, tau in _cases():
        at_speed = law.slide(v)[0]
        ours, bam = _ours(law, v, tau), _bam_step(v, tau, abs(at_speed))
        f_hold = INERTIA / H * v + tau
        if abs(ours - bam) > 1e-12:
            assert abs(ours) < 1e-15 and abs(at_speed) < abs(f_hold) <= FS  # only there, and held
            gaps.append(abs(bam))
            excess.append((abs(f_hold) - abs(at_speed)) * H / INERTIA)
    assert len(gaps) > 20
    np.testing.assert_allclose(gaps, excess, rtol=1e-9)  # BAM's one-step reversal: the excess times h / I
    print(f"Stribeck drop: {len(gaps)} of 20000 steps held here where BAM's clip reverses, by up to "
          f"{max(gaps):.4f} rad/s for one step")
