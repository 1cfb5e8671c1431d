"""The P4 motor built on MuJoCo's native ``dcmotor`` actuator, as a cross-check of :mod:`.dcmotor`.

Our plant injects friction through a user actuator and the ripple through
``qfrc_applied``. The twin built here uses none of that: one ``dcmotor``
actuator carries the motor, the back-EMF, the ripple (``cogging``) and the
LuGre friction (``lugre``), all computed by MuJoCo itself.

Mapping, checked term by term with ``mj_forward`` on mujoco 4.0.1 (see
``tests/papers/test_p4_native.py``): the quasi-static ``dcmotor`` applies

.. math:: \\tau = \\frac{K_n}{R}(u - K_n\\dot\\theta) + A\\sin(N\\theta + \\phi) - (\\sigma_0 z + \\sigma_1 \\dot z),
          \\qquad \\dot z = \\dot\\theta - \\sigma_0 |\\dot\\theta| z / g(\\dot\\theta)

with ``g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2)`` (MuJoCo's dcmotor note; the
LuGre law of Canudas de Wit et al. 1995, eqs. 2-4, without ``sigma2``).
Our eq. (5) plant is ``J thdd = -b thd - Tf + K u + Tr``, so:

* ``K_n/R = K`` (torque per volt) and the back-EMF ``K_n^2/R`` is a share of
  ``b``: ``R = 1`` ohm, ``K_n = K`` when ``K^2 <= b``, otherwise
  ``R = b/K^2`` so that the back-EMF is all of ``b``; the rest of ``b``, plus
  LuGre's ``sigma2``, stays joint damping;
* ``cogging = (A_r, N_r, phi_r)`` is our ripple, same form;
* ``lugre = (sigma0, sigma1, Fc, Fs, vs)``; ``z`` is the actuator's
  activation, integrated by MuJoCo's Euler step (ours is integrated exactly
  with the velocity frozen over the step).
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import mujoco

from ...friction import FrictionLaw, LuGre
from ...plants.dcmotor import DCMotor, DCMotorParams

__all__ = ["NativeDCMotor", "native_mapping"]


def native_mapping(p: DCMotorParams, law: LuGre | None) -> dict[str, float]:
    """Native ``dcmotor`` attributes equivalent to our plant (see the module docstring)."""
    K, b = p.motor_constant, p.damping
    R = 1.0 if K * K <= b else b / (K * K)
    Kn = K * R
    damping = b - Kn * Kn / R + (law.sigma2 if law is not None else 0.0)
    return {"motorconst": Kn, "resistance": R, "joint_damping": max(damping, 0.0),
            "back_emf_damping": Kn * Kn / R}


class NativeDCMotor(DCMotor):
    """The P4 motor on MuJoCo's ``dcmotor`` (+ ``cogging`` + ``lugre``), no callbacks.

    A :class:`~mjfriction.plants.base.Plant` like :class:`DCMotor` (same
    signals, command and constants), so the same controllers run on it.
    ``friction`` maps ``rotor_hinge`` to a :class:`~mjfriction.friction.LuGre`
    law, or is empty for a frictionless twin; LuGre is the only law with a
    native counterpart.
    """

    friction_joints: ClassVar[dict[str, str]] = {}  # no user actuator: MuJoCo computes the friction

    def __init__(self, params: DCMotorParams, friction: dict[str, FrictionLaw], *, physics_dt: float | None = None):
        law = friction.get("rotor_hinge")
        if law is not None and not isinstance(law, LuGre):
            raise ValueError(f"the native dcmotor has LuGre friction only, not {type(law).__name__}")
        self.law = law
        self.mapping = native_mapping(params, law)
        super().__init__(params, {}, physics_dt=physics_dt)

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """The plant's edits, then MuJoCo's native ``dcmotor`` actuator on ``spec`` with LuGre and cogging in place of
        the testbed's friction and ripple."""
        super().edit_spec(spec)  # same inertia, damping, gear and ctrlrange edits as our plant
        p, law, mp = self.params, self.law, self.mapping
        for name in ("rotor_friction", "motor"):
            spec.delete(spec.actuator(name))
        spec.joint("rotor_hinge").damping = [mp["joint_damping"], 0.0, 0.0]
        a = spec.add_actuator(name="motor", target="rotor_hinge", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        lugre = [0.0] * 5 if law is None else [law.sigma0, law.sigma1, law.fc, law.fs, law.vs]
        a.set_to_dcmotor(motorconst=[mp["motorconst"], 0.0], resistance=mp["resistance"],
                         cogging=[p.ripple_amplitude, p.ripple_periods, p.ripple_phase], lugre=lugre)
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrlrange = [-p.voltage_limit, p.voltage_limit]

    def periodic_torques(self):
        """None: the ripple is the actuator's ``cogging``."""
        return []

    def true_state(self) -> dict[str, float]:
        d = self.data
        x = float(d.qpos[self._q])
        return {"x": x, "v": float(d.qvel[self._dof]), "ripple": self.ripple(x)}

    def friction_signals(self) -> dict[str, dict[str, float]]:
        """LuGre torque ``sigma0 z + sigma1 dz/dt + sigma2 v`` at the current state, and ``z``."""
        out: dict[str, dict[str, float]] = {"force": {}, "state": {}, "mode": {}}
        if self.law is not None:
            z, zdot = float(self.data.act[0]), float(self.data.act_dot[0])
            law = self.law
            out["force"]["rotor_hinge"] = (
                law.sigma0 * z + law.sigma1 * zdot + law.sigma2 * float(self.data.qvel[self._dof])
            )
            out["state"]["rotor_hinge.z"] = z
        return out

    def friction_units(self) -> dict[str, dict[str, str]]:
        out: dict[str, dict[str, str]] = {"force": {}, "state": {}, "mode": {}}
        if self.law is not None:
            out["force"]["rotor_hinge"], out["state"]["rotor_hinge.z"] = "N·m", "rad"
        return out

    def constants(self) -> dict[str, float]:
        """As :meth:`DCMotor.constants`; ``b`` and ``K`` are the parameters the native mapping splits up."""
        c = super().constants()
        b, K = self.params.damping, self.params.motor_constant
        return dataclasses.replace(c, b=b, K=K, c1=b / c.J, c3=K / c.J)
