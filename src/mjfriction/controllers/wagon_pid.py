"""PID with model feedforward for the wagon (Merzouki et al. 2002, P1 eq. 20)."""

from __future__ import annotations

from dataclasses import dataclass

from ..params import param
from ..registry import controllers
from .base import Controller

__all__ = ["WagonPIDParams", "WagonPID"]


@dataclass(frozen=True)
class WagonPIDParams:
    """Gains of P1 eq. (20) (defaults: P1 section IV)."""

    kp: float = param(5.0, unit="N/m", source="P1 section IV", doc="proportional gain Kp", min=0.0)
    kd: float = param(2.5, unit="N·s/m", source="P1 section IV", doc="derivative gain KD", min=0.0)
    ki: float = param(0.5, unit="N/(m·s)", source="P1 section IV (printed '.5N')", doc="integral gain KI", min=0.0)
    feedforward: bool = param(
        True, unit="", source="P1 eq. (20)", doc="add the model terms m*rho_dd + c*rho_d + k*rho_d"
    )
    compensate: bool = param(
        True, unit="", source="P1 eq. (20)", doc="add the observer's friction estimate F_hat (if an observer runs)"
    )


@controllers.register(params=WagonPIDParams)
class WagonPID(Controller):
    """``U = Kp*e + KD*e_dot + KI*int(e) + feedforward + F_hat`` (P1 eq. 20).

    Notes
    -----
    Written in wagon coordinates with ``U`` pushing the wagon forward and the
    error ``e = x_d - x``, which equals P1's ``rho - rho_d`` (``rho = x1 - x``
    the string elongation, ``rho_d = x1 - x_d``, eq. 21).  From
    ``m*xdd = k*rho + c*rho_dot + U - F`` the model feedforward that makes the
    error dynamics those of P1 eq. (27),
    ``(m p^3 + (c+KD) p^2 + (k+Kp) p + KI) e = p*(F - F_hat)``, is
    ``m*xdd_d - (c*rho_dot_d + k*rho_d)``; P1 writes the same terms with the
    opposite sign because its eq. (19) takes ``U`` along ``rho``.  The
    integral is a forward-Euler sum at the control period; ``e_dot`` uses the
    measured velocity.
    """

    name = "wagon_pid"
    command_units = {"U": "N"}
    needs_constants = ("m", "k", "c", "v1")
    needs_signals = ("x", "v", "x1")
    needs_commands = ("U",)
    needs_coordinates = ("x",)

    def __init__(self, params: WagonPIDParams, constants, period: float,
                 resolutions: dict[str, float] | None = None, input_delay: float = 0.0, *, contract=None):
        self.p = params
        self.c = constants
        self.T = period
        self.reset()

    def reset(self):
        self.integral = 0.0

    def step(self, t, y, r, estimate):
        """P1 eq. 20 at ``t``: ``kp e + kd de/dt + ki int(e)`` on the wagon's measured ``y`` against ``r``, the model
        terms ``m a_d - (c rho_dot_d + k rho_d)`` fed forward and the observer's ``estimate`` ``F_hat`` added."""
        p, c = self.p, self.c
        e = r["x_d"] - y["x"]
        e_dot = r["v_d"] - y["v"]
        u = p.kp * e + p.kd * e_dot + p.ki * self.integral
        self.integral += self.T * e
        if p.feedforward:
            rho_d = y["x1"] - r["x_d"]
            rho_dot_d = c.v1 - r["v_d"]
            u += c.m * r["a_d"] - (c.c * rho_dot_d + c.k * rho_d)
        if p.compensate and estimate is not None:
            u += estimate["F_hat"]
        return {"U": u}
