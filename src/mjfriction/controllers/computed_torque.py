"""P4's benchmark controller: computed torque with integration (= PID + acceleration feedforward).

Leonard & Krishnaprasad (P4) section 4, on the motor of eq. (5)
``thdd + c1*thd = -c2*Tf + c3*u``:

    v = thdd_d + kd*(thd_d - thd) + kp*(th_d - th) + ki*int(th_d - th)
    u = (v + c1*thd)/c3 + (c2/c3)*Tf_hat + dither

(eq. 7 with the model's friction replaced by the compensator's prediction
``Tf_hat``, taken from the observer's ``F_hat`` when one runs: AEC I, II, III).
P4 calls this "PID control for convenience". The gains are optimised on a
0.25 rad step for the plant's nominal constants and the actual sample period
by the step design of :mod:`mjfriction.design.pid_tuning` unless given. The integral is clamped while the input
saturates (anti-windup; the same rule is used in the tuning model).

Dither (P4 section 4): a square wave at ``dither_frequency`` (25 Hz, the
highest a 50 Hz loop can produce: +A, -A on alternate samples) of amplitude
``dither_ratio`` times the static friction, converted to volts by ``c2/c3``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError
from ..params import param
from ..registry import controllers
from .base import Controller

__all__ = ["ComputedTorqueParams", "ComputedTorque"]
"""``gains = "tuned"``: the function that optimises kp, kd, ki (keyword arguments c1, c2, c3, u_max,
fk, viscous, period, q_pos, q_vel, overshoot_weight, max_radius, delay; returns an object with
kp, kd, ki), registered under ``"step"`` by :mod:`mjfriction.papers.p4`."""

_SRC = "P4 section 4"


@dataclass(frozen=True)
class ComputedTorqueParams:
    """Parameters of the P4 benchmark (and of dither, which P4 adds to the same controller)."""

    gains: str = param("tuned", unit="", source=_SRC + " (gains optimised on a 0.25 rad step)",
                       choices=("tuned", "given"),
                       doc="tuned: optimise kp, kd, ki for this plant and period; given: use kp, kd, ki")
    kp: float = param(0.0, unit="1/s^2", source="scenario (gains = given)", doc="proportional gain", min=0.0)
    kd: float = param(0.0, unit="1/s", source="scenario (gains = given)", doc="derivative gain", min=0.0)
    ki: float = param(0.0, unit="1/s^3", source="scenario (gains = given)", doc="integral gain", min=0.0)
    tuning_period: float = param(0.0, unit="s", min=0.0,
                                 source="P4 Table 3: the sample rate is the only change (assumed: gains kept from 50 "
                                        "Hz)",
                                 doc="tuning: sample period the gains are optimised for; 0 = the control period")
    overshoot_weight: float = param(5.0, unit="s", min=0.0,
                                    source="assumed: 10 % overshoot costs as much as 0.5 s of rise time",
                                    doc="tuning: weight of the overshoot against the rise time")
    max_radius: float = param(0.9, unit="-", min=0.0, exclusive_min=True, max=1.0,
                              source="assumed: sampled-loop stability margin", doc="tuning: largest closed-loop |z|")
    design_fk: float = param(0.0813, unit="N·m", min=0.0, source="P4 section 4: kinetic friction 0.72 lbf·in",
                             doc="kinetic friction of the design model (tuning)")
    feedforward: bool = param(True, unit="", source="P4 section 4 (acceleration feedforward)", doc="add thdd_d/c3")
    compensate: bool = param(True, unit="", source="P4 eq. (7)", doc="add (c2/c3)*F_hat of the observer, if one runs")
    dither: bool = param(False, unit="", source=_SRC, doc="add the dither signal")
    dither_frequency: float = param(25.0, unit="Hz", min=0.0, exclusive_min=True,
                                    source=_SRC + " (25 Hz, the maximum at 50 Hz)", doc="dither frequency")
    dither_ratio: float = param(2.2, unit="-", min=0.0, source=_SRC + " (more than twice the static friction)",
                                doc="dither amplitude / static friction")
    static_friction: float = param(0.0976, unit="N·m", min=0.0,
                                   source="assumed: 1.2 x kinetic (P4 measured only the kinetic level)",
                                   doc="static friction the dither amplitude refers to")

    def validate(self, prefix: str) -> None:
        """Refuse ``gains = 'given'`` without positive ``kp`` and ``kd`` (``prefix``: the table's key in messages)."""
        if self.gains == "given" and not (self.kp > 0 and self.kd > 0):
            raise ConfigError(f"{prefix}.kp", "positive kp and kd when gains = 'given' (the defaults are 0: the "
                              "loop would run open)", got=self.kp, has_got=True, also=(f"{prefix}.kd",
                                                                                       f"{prefix}.gains"))


@controllers.register(params=ComputedTorqueParams)
class ComputedTorque(Controller):
    """See the module docstring."""

    name = "computed_torque"
    command_units = {"u": "V"}
    needs_constants = ("c1", "c2", "c3", "u_max")
    needs_signals = ("x", "v")
    needs_commands = ("u",)
    needs_coordinates = ("x",)

    def __init__(self, params: ComputedTorqueParams, constants, period: float,
                 resolutions: dict[str, float] | None = None, input_delay: float = 0.0, *, contract=None):
        self.p = params
        self.c = constants
        self.T = period
        if params.dither and params.dither_frequency > 0.5 / period + 1e-9:
            raise ConfigError("controller.dither_frequency", f"at most the Nyquist frequency {0.5 / period:g} Hz "
                              "of the control period", got=params.dither_frequency, has_got=True)
        res = resolutions or {}
        if params.gains == "tuned":
            from ..design.pid_tuning import tune_benchmark  # SciPy: imported when a design is asked for

            self.design = tune_benchmark(c1=constants.c1, c2=constants.c2, c3=constants.c3,
                                              u_max=constants.u_max, fk=params.design_fk, viscous=0.0,
                                              period=params.tuning_period or period,
                                              q_pos=res.get("x", 0.0), q_vel=res.get("v", 0.0),
                                              overshoot_weight=params.overshoot_weight, max_radius=params.max_radius,
                                              # the delay in seconds is the loop's; the tuner takes it as a
                                              # fraction of the period the gains are optimised for
                                              delay=input_delay * period / (params.tuning_period or period))
            self.kp, self.kd, self.ki = self.design.kp, self.design.kd, self.design.ki
        else:
            self.design = None
            self.kp, self.kd, self.ki = params.kp, params.kd, params.ki
        self.dither_volts = params.dither_ratio * params.static_friction * constants.c2 / constants.c3
        self.reset()

    def report(self):
        out = {"gains": self.p.gains, "kp": float(self.kp), "kd": float(self.kd), "ki": float(self.ki)}
        if self.design is not None:
            out.update(rise_time=float(self.design.rise_time), overshoot=float(self.design.overshoot),
                       radius=float(self.design.radius))
        return out

    def reset(self):
        self.integral = 0.0

    def step(self, t, y, r, estimate):
        """P4 eq. 7 at ``t``: ``u = (v + c1 thd)/c3`` with ``v = kp e + kd de/dt + ki int(e)`` (and the reference's
        acceleration fed forward) on the measured ``y`` against ``r``, plus ``(c2/c3) F_hat`` of the ``estimate``,
        clamping anti-windup and the dither's square wave."""
        c, p = self.c, self.p
        e = r["x_d"] - y["x"]
        v = self.kp * e + self.kd * (r["v_d"] - y["v"]) + self.ki * self.integral
        if p.feedforward:
            v += r["a_d"]
        u = (v + c.c1 * y["v"]) / c.c3
        if p.compensate and estimate is not None and "F_hat" in estimate:
            u += c.c2 / c.c3 * estimate["F_hat"]
        if abs(u) < c.u_max or u * e < 0:  # anti-windup (clamping)
            self.integral += self.T * e
        if p.dither:
            u += self.dither_volts * (
                1.0 if math.sin(2 * math.pi * p.dither_frequency * (t + self.T / 4)) >= 0 else -1.0
            )
        return {"u": u}
