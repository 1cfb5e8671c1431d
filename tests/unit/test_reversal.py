"""The stick solve against BAM's clip of the stopping torque, step by step, on one joint.

BAM's simulator (Rhoban/bam, ``bam/simulate.py``) takes the friction budget at the current speed
(``frictionloss + damping |dq|``) and clips it to the stopping torque ``tau_stop = I dq / dt + tau``, opposing
``tau_stop``: the implicit (Moreau) step, friction set-valued in the end-of-step velocity. Written again here
as the oracle (``_bam_step``), it is compared with :func:`~mjfriction.friction.stick.solve_stick` on 20 000
random steps of a Coulomb-viscous law (the velocity update only; BAM's position update differs by
construction).

* Where the joint keeps sliding through the step, the two give the same end-of-step velocity to round-off (a
  test that passes; mutation caught: a slide force without its viscous term or in another direction).
* Where the velocity reaches or crosses zero within the step, ours holds against the static level (BAM: the
  friction at the current speed) and at an unheld reversal keeps the old direction's friction for the whole
  step: an expected failure, with the measured gap (issue 43, "the implicit step, exactly").
"""

import math

import numpy as np
import pytest

from mjfriction.friction import Stribeck
from mjfriction.friction.stick import solve_stick

FC, B, INERTIA, H = 0.11, 0.04, 0.03, 0.005  # N·m, N·m·s/rad, kg·m², s: an STS3215-sized shaft
LAW = Stribeck(fs=FC, fk=FC, viscous=B, v_stribeck=0.01, shape=1.0)  # Coulomb-viscous (no Stribeck drop)


def _bam_step(v: float, tau: float) -> float:
    tau_stop = INERTIA / H * v + tau
    friction = -math.copysign(1.0, tau_stop) * min(abs(tau_stop), FC + B * abs(v)) if tau_stop else 0.0
    return v + (tau + friction) / INERTIA * H


def _ours(v: float, tau: float) -> float:
    f, _ = solve_stick([LAW], [v], [(0.0,)], [tau / INERTIA], [[1.0 / INERTIA]], H)
    return v + H * (tau / INERTIA - f[0] / INERTIA)


def _cases():
    rng = np.random.default_rng(0)
    for _ in range(20_000):
        v = float(rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-4, 0.5))
        yield v, float(rng.normal(0.0, 1.0))


def _gaps():
    """|v+ ours - v+ BAM| of the steps where the joint keeps sliding, and of those where its velocity reaches or
    crosses zero within the step (where friction at its speed would stop it: held, or reversing)."""
    sliding, crossing = [], []
    for v, tau in _cases():
        ours, bam = _ours(v, tau), _bam_step(v, tau)
        stops = (v + H * (tau - math.copysign(FC + B * abs(v), v)) / INERTIA) * v <= 0.0
        (crossing if stops else sliding).append(abs(ours - bam))
    return np.array(sliding), np.array(crossing)


def test_the_solve_is_bam_s_clip_where_the_joint_keeps_sliding():
    sliding, crossing = _gaps()
    assert len(sliding) > 5_000 and len(crossing) > 5_000
    assert sliding.max() < 1e-12, sliding.max()  # rad/s


@pytest.mark.xfail(strict=True, reason="where the velocity reaches zero within the step the solve holds against the "
                   "static level (BAM: the friction at the current speed), and at an unheld reversal keeps the old "
                   "direction's sliding friction for the whole step (friction helps the reversal) where BAM's clip "
                   "opposes the end-of-step motion: measured up to 0.0425 rad/s apart over 20 000 random steps; a "
                   "solve doing what the clip does agrees to 4.4e-16 rad/s (issue 43)")
def test_the_solve_is_bam_s_clip_where_the_velocity_reaches_zero():
    _, crossing = _gaps()
    assert crossing.max() < 1e-12, crossing.max()
