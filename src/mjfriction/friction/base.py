"""Common interface of the friction laws, and the true-stick mechanism.

Sign convention (all laws): ``F`` is the friction force (or torque) in the
joint's positive direction *opposing* the motion, i.e. ``F`` has the sign of
the velocity while sliding; the generalised force applied to the joint is
``-F``.  Units: N and m/s for slide joints, N·m and rad/s for hinges.

A law is a frozen dataclass of its parameters with three methods:

* :meth:`FrictionLaw.initial_state` -- the internal state at rest (held by
  MuJoCo as the friction actuator's activation, ``n_state`` entries);
* :meth:`FrictionLaw.step` -- the single place that evaluates the force: from
  the joint velocity, the internal state and the *stick context* (the
  acceleration the joint would have from all other forces and its mobility)
  it returns the force for this physics step and the state at the end of it;
* :meth:`FrictionLaw.steady` -- the steady-state friction-velocity curve
  (vectorised), used for closed-form checks, plots and predictors.

The same objects serve as the plant's true friction (through
:mod:`mjfriction.injection`) and as predictors inside compensators and
observers (which call :meth:`~FrictionLaw.steady` or :meth:`~FrictionLaw.step`
without a stick context).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .modes import FREE, HELD, SLIDING, SLIP, STICK, StickContext, sgn
from .stick import solve_stick

__all__ = ["FrictionLaw", "StaticFrictionLaw", "StickContext", "STICK", "SLIP", "FREE", "HELD", "SLIDING", "sgn"]

@dataclass(frozen=True)
class FrictionLaw:
    """Base class of all friction laws (see the module docstring)."""

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""  # what it is, in a few words (the docs' table of laws)
    source: ClassVar[str] = ""  # the paper and equations it comes from
    n_state: ClassVar[int] = 0
    state_names: ClassVar[tuple[str, ...]] = ()
    state_units: ClassVar[tuple[str, ...]] = ()
    load_dependent: ClassVar[bool] = False
    """Whether the force depends on the joint's loads: the drive torque (the actuators that drive the joint,
    through their transmissions) and the external torque (gravity and the other bias forces, passive and
    applied forces) of the step, both in the joint's force unit. The injection hands them to :meth:`loaded`
    every step, before the stick solve."""

    def loaded(self, tau_drive: float, tau_ext: float) -> FrictionLaw:
        """The law at the loads of one step (:attr:`load_dependent` laws; the others are themselves)."""
        return self

    def initial_state(self) -> tuple[float, ...]:
        """Internal state at rest (one value per activation)."""
        return ()

    def step(self, v: float, state: tuple[float, ...] | np.ndarray, ctx: StickContext | None,
             h: float) -> tuple[float, tuple[float, ...]]:
        """Friction force for this step and the internal state at its end.

        Parameters
        ----------
        v
            Joint velocity at the start of the step (m/s or rad/s).
        state
            Internal state at the start of the step (``n_state`` values).
        ctx
            Stick context (only the plant has one; predictors pass ``None``).
        h
            Step length (s): the physics step in the plant, the sample period
            in a predictor.
        """
        raise NotImplementedError

    def steady(self, v: np.ndarray) -> np.ndarray:
        """Steady-state friction against constant velocity ``v`` (vectorised)."""
        raise NotImplementedError

    # -- the stick solve of several coupled joints (:mod:`.stick`) -----------------------------
    def role(self, v: float, state) -> str:
        """``FREE``, ``HELD`` or ``SLIDING`` at the start of a step (laws without true stick: ``FREE``)."""
        return FREE

    def hold_limit(self, s: float) -> float:
        """Largest force that holds the joint at rest against an applied force of direction ``s``."""
        raise NotImplementedError

    def breakaway_force(self, s: float) -> tuple[float, tuple[float, ...]]:
        """Force and state of a held joint that breaks away in direction ``s``."""
        raise NotImplementedError

    def slide(self, v: float) -> tuple[float, tuple[float, ...]]:
        """Force and state of a sliding joint that is not stopped in this step."""
        raise NotImplementedError

    def held_state(self) -> tuple[float, ...]:
        """State of a joint held at rest at the end of the step."""
        return ()

    def validate(self, prefix: str) -> None:  # pragma: no cover - overridden where needed
        """Cross-field checks (called after the fields are validated one by one)."""


@dataclass(frozen=True)
class StaticFrictionLaw(FrictionLaw):
    """A static (memoryless while sliding) law with true stick at rest.

    Subclasses give the sliding curve :meth:`slip_force` and the breakaway
    levels :meth:`breakaway`.  This class holds the stick/slip mode as the
    single internal state (``1`` stick, ``0`` slip) and implements, once for
    all static laws, the hybrid model of Leonard & Krishnaprasad (P4) eq. (1):
    at rest the friction equals the applied force up to the static level
    ("Fs*sgn(F) at rest"), while moving it follows the sliding curve.

    Notes
    -----
    Departure from a textbook statement of eq. (1), for the discrete-time
    simulator: the stick force is the dead-beat force of :class:`StickContext`
    (solved by :func:`~.stick.solve_stick`), which cancels both the applied force and
    the joint's residual velocity in one step, so a stuck joint does not creep
    (velocity zero to round-off).  A sliding joint sticks in the step where
    its velocity would cross zero, if the force needed to hold it is within
    the static level; otherwise it reverses.  Events are therefore resolved to
    one physics step.
    """

    n_state: ClassVar[int] = 1
    state_names: ClassVar[tuple[str, ...]] = ("mode",)
    state_units: ClassVar[tuple[str, ...]] = ("1=stick,0=slip",)

    def initial_state(self) -> tuple[float, ...]:
        """At rest the mode is stick."""
        return (STICK,)

    def slip_force(self, v: float, s: float) -> float:
        """Sliding friction (N or N·m, the sign of the motion).

        Parameters
        ----------
        v
            Joint velocity (m/s or rad/s).
        s
            The direction of sliding (±1): ``sgn(v)``, or at ``v = 0`` the direction the joint breaks away in.
        """
        raise NotImplementedError

    def breakaway(self, s: float) -> float:
        """Static level (magnitude, N or N·m): the largest force that holds the joint at rest.

        Parameters
        ----------
        s
            The direction (±1) of the force applied to the joint at rest.
        """
        raise NotImplementedError

    def role(self, v, state):
        """``HELD`` in stick mode or at zero velocity, else ``SLIDING``."""
        mode = state[0] if len(state) else SLIP
        return HELD if (mode == STICK or v == 0.0) else SLIDING

    def hold_limit(self, s):
        """The static level :meth:`breakaway`."""
        return self.breakaway(s)

    def breakaway_force(self, s):
        """The sliding force at zero velocity in direction ``s``, and the slip mode."""
        return self.slip_force(0.0, s), (SLIP,)

    def slide(self, v):
        """The sliding force at ``v``, and the slip mode."""
        return self.slip_force(v, sgn(v)), (SLIP,)

    def held_state(self):
        """The stick mode."""
        return (STICK,)

    def step(self, v, state, ctx, h):
        """The hybrid step of P4 eq. (1) (see :meth:`FrictionLaw.step`); a predictor (``ctx`` None) slides."""
        if ctx is None:  # predictor use: no information about the applied force
            return (self.slip_force(v, sgn(v)) if v != 0.0 else 0.0), (SLIP if v != 0.0 else STICK,)
        # one joint: the coupled solve is exactly this law's hybrid step
        f, new = solve_stick([self], [v], [tuple(state)], [ctx.a_free], [[ctx.minv]], h)
        return f[0], new[0]

    def steady(self, v):
        """The sliding curve :meth:`slip_force` in the direction of ``v``, 0 at rest (vectorised)."""
        v = np.asarray(v, dtype=float)
        out = np.zeros_like(v)
        flat_v, flat_o = v.reshape(-1), out.reshape(-1)
        for k, vk in enumerate(flat_v):
            flat_o[k] = self.slip_force(float(vk), sgn(float(vk))) if vk != 0.0 else 0.0
        return out


def exp_relax(x: float, target: float, rate: float, h: float) -> float:
    """Exact solution after ``h`` of ``dx/dt = rate*(target - x)`` with constant ``rate >= 0``."""
    return target + (x - target) * math.exp(-rate * h)
