"""The servo's firmware loop, run once per control period: the Python reference of every mode.

:class:`Firmware` turns the goal, the measured angle and velocity into the drive's command for the next period,
held until the next update. Its equations are BAM's actuator models, written again from their documentation and
source (Rhoban/bam, ``bam/actuator.py``, ``bam/erob/actuator.py``, ``bam/unitree/actuator.py``):

``voltage`` (``VoltageControlledActuator``, the STS3215, MX, XL series)::

    g     <- clip(goal, g - r T, g + r T)                  goal-rate limiter (r = goal_rate; 0: none), g(0) = 0
    d      = (g - q) kp error_gain error_gain_ratio         duty cycle
    d     <- clip(d, (kt dq - R I_max)/vin, (kt dq + R I_max)/vin)     current limit (I_max > 0 only)
    d     <- clip(d, -max_duty, max_duty);   V = vin d      the drive: kt/R V - kt^2/R dq (the model's actuators)

``current_pd`` (``ErobActuator``)::

    I = clip((g - q) kp - damping sqrt(kp) dq, +-max_current) e;   tau = clip(kt I, -kt/R vin - kt^2/R dq,
                                                                              kt/R vin - kt^2/R dq)

``torque_pd`` (``UnitreeGo1Actuator``)::

    tau = clip((g - q) kp torque_ratio - damping dq, +-max_torque) e

with ``e`` the torque enable. The compiled replay (:mod:`mjfriction.identification.replay`) repeats these
operations in the same order and is tested to give the same doubles.
"""

from __future__ import annotations

import math

from .description import MODES, SETTINGS

__all__ = ["Firmware", "MODE_CODES", "MODE_KEYS", "FEED_FORWARD"]

MODE_CODES = {"voltage": 0, "current_pd": 1, "torque_pd": 2}
"""The modes' numbers in the compiled replay."""

_READS = ("kp", "vin", "error_gain", "error_gain_ratio", "max_duty", "goal_rate", "current_limit", "kt", "R", "damping",
          "max_current", "max_torque", "torque_ratio")  # the settings update() reads (of its mode)
FEED_FORWARD = ("ff_coulomb", "ff_viscous")
"""The voltage loop's optional friction feed-forward (a compensator in the loop, not a firmware's)."""
MODE_KEYS: dict[str, tuple[str, ...]] = {
    mode: tuple(k for k in SETTINGS if k in _READS and mode in SETTINGS[k][2]) + (FEED_FORWARD if mode == "voltage"
                                                                                   else ())
    for mode in MODES}
"""The constants :meth:`Firmware.update` reads in each mode (the description's settings of that mode): what the
engine plugin's servo is configured with."""


class Firmware:
    """One servo's firmware (its settings: an object with the fields of
    :class:`~mjfriction.plants.servo_pendulum.ServoPendulumParams`)."""

    def __init__(self, p):
        self.p = p
        self.mode = MODE_CODES[p.mode]
        self.duty_gain = p.kp * p.error_gain * p.error_gain_ratio
        self.reset()

    def reset(self) -> None:
        self.goal_smooth = 0.0  # BAM's limiter state starts at 0 (not at the first position)

    def update(self, goal: float, q: float, dq: float, period: float, enable: float) -> tuple[float, float]:
        """The drive's command for the next ``period`` s: ``(motor, emf)``, the ``motor`` actuator's control
        (voltage mode: V; the PD modes: N·m) and the back-EMF actuator's (the enable in voltage mode, else 0)."""
        p = self.p
        before = self.goal_smooth
        if p.goal_rate > 0.0:
            step = p.goal_rate * period
            self.goal_smooth = min(max(goal, self.goal_smooth - step), self.goal_smooth + step)
        else:
            self.goal_smooth = goal
        g = self.goal_smooth
        if self.mode == 0:
            duty = (g - q) * self.duty_gain
            if p.ff_coulomb or p.ff_viscous:  # a friction compensator in the loop (testbed, not the firmware)
                r = (g - before) / period
                sign = (r > 0.0) - (r < 0.0)
                duty += p.R / p.kt * (p.ff_coulomb * sign + p.ff_viscous * r) / p.vin
            if p.current_limit > 0.0:
                center = p.kt * dq / p.vin
                span = p.R * p.current_limit / p.vin
                duty = min(max(duty, center - span), center + span)
            duty = min(max(duty, -p.max_duty), p.max_duty)
            return p.vin * duty * enable, enable
        if self.mode == 1:
            amps = (g - q) * p.kp - p.damping * math.sqrt(p.kp) * dq
            amps = min(max(amps, -p.max_current), p.max_current) * enable
            bound = p.kt / p.R * p.vin
            emf = p.kt * p.kt * dq / p.R
            return min(max(p.kt * amps, -bound - emf), bound - emf), 0.0
        tau = (g - q) * p.kp * p.torque_ratio - p.damping * dq
        return min(max(tau, -p.max_torque), p.max_torque) * enable, 0.0
