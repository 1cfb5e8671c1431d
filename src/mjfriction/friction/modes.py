"""The primitives the friction laws and the stick solve share: the stick/slip modes, the joints' roles in
the solve, the sign function and the stick context (:mod:`.base` re-exports them; :mod:`.stick` imports
them from here, so the two modules do not import each other)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

__all__ = ["StickContext", "StickLaw", "STICK", "SLIP", "FREE", "HELD", "SLIDING", "sgn"]

STICK = 1.0
"""Mode value of a static law while the contact sticks."""
SLIP = 0.0
"""Mode value of a static law while the contact slides."""

FREE, HELD, SLIDING = "free", "held", "sliding"
"""Roles of a joint in the stick solve of :mod:`.stick` (:meth:`FrictionLaw.role`): its force does not
depend on whether it is held (``free``); it is at rest and may be held (``held``); it slides and may be
stopped in this step (``sliding``)."""


def sgn(x: float) -> float:
    """Sign function with ``sgn(0) = 0``."""
    return (x > 0.0) - (x < 0.0)


@dataclass(frozen=True)
class StickContext:
    """What a static law needs to hold a joint exactly at rest (one joint; several: :mod:`.stick`).

    The dead-beat stick force follows from MuJoCo's semi-implicit Euler step
    ``v+ = v + h*(a_free - minv*F)``: ``v+ = 0`` gives ``F = (v/h + a_free)/minv``,
    which at rest (``v = 0``) is the applied force the friction balances
    (:func:`~.stick.solve_stick` computes it).

    Attributes
    ----------
    a_free : float
        Acceleration of the joint (m/s² or rad/s²) caused by every force except
        this friction, ``(M^-1 tau)_i``.
    minv : float
        Mobility ``(M^-1)_ii`` of the joint (1/kg or 1/(kg·m²)).
    h : float
        Physics time step (s).
    """

    a_free: float
    minv: float
    h: float


class StickLaw(Protocol):
    """What the stick solve (:func:`~.stick.solve_stick`) asks of a law: every
    :class:`~.base.FrictionLaw` is one (declared here so that the solve needs no import of the base class)."""

    def step(self, v: float, state, ctx, h: float) -> tuple[float, tuple[float, ...]]:
        """The force at velocity ``v`` and the internal ``state`` after a step ``h`` (``ctx``: the joint's
        stick context; :meth:`mjfriction.friction.base.FrictionLaw.step`)."""

    def role(self, v: float, state) -> str:
        """``FREE``, ``HELD`` or ``SLIDING`` at the start of a step, at ``v`` and ``state``."""

    def hold_limit(self, s: float) -> float:
        """Largest force that holds the joint at rest against an applied force of direction ``s``."""

    def breakaway_force(self, s: float) -> tuple[float, tuple[float, ...]]:
        """Force and state of a held joint that breaks away in direction ``s``."""

    def slide(self, v: float) -> tuple[float, tuple[float, ...]]:
        """Force and state of a joint sliding at ``v`` that is not stopped in this step."""

    def held_state(self) -> tuple[float, ...]: ...
