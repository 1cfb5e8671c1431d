"""Nonlinear friction observer of the Friedland-Park type (P1 eqs. 23-24, reconstructed)."""

from __future__ import annotations

from dataclasses import dataclass

from ..friction import Tustin
from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["FriedlandParkParams", "FriedlandPark"]


@dataclass(frozen=True)
class FriedlandParkParams:
    """Gains and known friction parameters of the observer."""

    gain: float = param(100.0, unit="N/(m/s)^p",
                        source="assumed: P1 gives no legible value; with p = 1 the estimate's time constant m/(l*p) "
                        "= 10 ms, one control period (docs/p1-wagon.md, 'The observer's start')",
                        doc="observer gain l", min=0.0, exclusive_min=True)
    power: float = param(1.0, unit="-",
                         source="assumed: P1 gives no legible value; p = 1 keeps the gain at the slow sliding just "
                         "after a breakaway (p = 2 vanishes there: the wagon stuck 17 % of its first 10 s)",
                         doc="exponent p of |v|^p", min=1.0)
    mu0: float = param(
        8.0, unit="N", source="assumed: P1 gives no initial value; the known static level alpha0, the dynamic "
        "level's upper bound (mu <= alpha0): the estimate then leaves rest as the law does, from alpha0, where "
        "mu0 = 0 dropped the compensation from 8 N to -0.1 N at every breakaway (352 jumps above 4 N in 10 s)",
        doc="initial estimate of mu"
    )
    alpha0: float = param(8.0, unit="N", source="P1 section IV", doc="known static level alpha0")
    alpha2: float = param(12.0, unit="N·s/m", source="P1 section IV", doc="known velocity-weakening slope alpha2")
    x_stri: float = param(
        5e-3, unit="m/s", source="P1 section IV", doc="known Stribeck velocity", min=0.0, exclusive_min=True
    )
    rest_direction: str = param("reference", unit="", source="assumed: P1 is silent; as P0 eq. (3), see Notes",
                                doc="direction of F_hat when the measured velocity is zero",
                                choices=("reference", "none"))


@observers.register(params=FriedlandParkParams)
class FriedlandPark(Observer):
    """Estimate of the dynamic friction level ``mu`` of the Tustin law and of the force.

    With ``F = mu*sigma(v) + F_known(v)`` (:meth:`~mjfriction.friction.Tustin.split`)
    and the wagon model ``m*vdot = f_other - F``, ``f_other = k*rho + c*rho_dot + U``:

    .. math::

        \\hat\\mu = z - l |v|^p, \\qquad
        \\dot z = \\frac{l p |v|^{p-1} \\operatorname{sgn}(v)}{m}
                 \\left(f_{other} - F_{known}(v) - \\hat\\mu\\,\\sigma(v)\\right),

    so that ``d(mu - mu_hat)/dt = -(l p |v|^(p-1) sgn(v) sigma(v)/m) (mu - mu_hat)``,
    which decays whenever the wagon slides (``sgn(v)*sigma(v) >= 0``).  The
    estimate is ``F_hat = mu_hat*sigma(v) + F_known(v)``.

    Notes
    -----
    Friedland & Park (1992), as cited by P1 [4],[6]-[8]: P1's eqs. (23)-(24)
    are garbled (a contact pressure scaling survives), so the observer is
    rebuilt from its standard form for the reconstructed Tustin law.  ``z`` is
    advanced by forward Euler at the control period with the command held
    during the last period; ``v`` is the measured velocity.  At rest
    (measured ``v = 0``) the law's sign is undefined: with
    ``rest_direction = "reference"`` the estimate is the breakaway limit
    ``alpha0*sgn(v_d)`` in the direction of the desired velocity (as the
    Karnopp compensator of P0 eq. 3 uses the command's sign), with ``"none"``
    it is 0.
    """

    name = "friedland_park"
    estimate_units = {"F_hat": "N", "mu_hat": "N"}
    needs_constants = ("m", "k", "c", "v1")
    needs_signals = ("x", "v", "x1")
    needs_commands = ("U",)
    needs_coordinates = ("x",)

    def __init__(self, params: FriedlandParkParams, constants, period: float):
        self.p = params
        self.c = constants
        self.T = period
        self.model = Tustin(alpha0=params.alpha0, mu=params.mu0, alpha2=params.alpha2, x_stri=params.x_stri)
        self.reset()

    def reset(self):
        self.z = self.p.mu0
        self._last = None

    def _estimate(self, v: float, v_d: float) -> dict[str, float]:
        mu_hat = self.z - self.p.gain * abs(v) ** self.p.power
        if v == 0.0:
            s = ((v_d > 0) - (v_d < 0)) if self.p.rest_direction == "reference" else 0.0
            return {"F_hat": self.p.alpha0 * s, "mu_hat": mu_hat}
        sigma, known = self.model.split(v)
        return {"F_hat": mu_hat * sigma + known, "mu_hat": mu_hat}

    def update(self, t, y, r, u_prev):
        """One period of the Friedland-Park observer (P1 eqs. 23-24) from the measured ``y`` and last command ``u``
        (``r`` names the rest direction); returns ``F_hat`` and ``mu_hat``."""
        p, c = self.p, self.c
        v = y["v"]
        if self._last is not None:  # advance z over the last period with the data of its start
            v0, f_other0 = self._last
            sigma, known = self.model.split(v0)
            mu_hat = self.z - p.gain * abs(v0) ** p.power
            sv = (v0 > 0) - (v0 < 0)
            grad = p.gain * p.power * abs(v0) ** (p.power - 1.0) * sv / c.m
            self.z += self.T * grad * (f_other0 - known - mu_hat * sigma)
        rho = y["x1"] - y["x"]
        rho_dot = c.v1 - v
        self._pending_spring = c.k * rho + c.c * rho_dot
        est = self._estimate(v, r["v_d"])
        self._v = v
        return est

    def applied(self, u: dict[str, float]) -> None:
        """Record the command applied from now on (called by the loop after the controller)."""
        self._last = (self._v, self._pending_spring + u["U"])
