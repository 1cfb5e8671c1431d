"""Velocity observers with Coulomb friction compensation (P3 chapter 3, and the full-order fix it proposes).

Both serve a plant that declares its continuous linearisation ``(A, B)`` with the state ``[x_m, x_u]``
(measured positions, then their velocities), as :class:`~mjfriction.plants.RotorConstants` does, and
both return the velocity estimates ``<velocity>_hat`` (for the controller, ``velocities = "observer"``)
and the friction compensation ``F_hat = fc*sgn(v_hat)`` of one joint's velocity (P3 section 2.2), which
the controller adds as ``F_hat/input_gain``. The observers are driven by the *linear* controller output
``u_c`` (P3: "the linear controller output is taken along instead of the total system input"): the
command applied minus the compensation they asked for.

**Reduced order** (``reduced_order``, P3 eqs. 3.3-3.5). With ``A = [[0, I], [A21, A22]]``,
``B = [0; B2]`` and ``L = diag(L1, L2)``, the observer of the unmeasured part is
``xu_hat' = A21 x_m + A22 xu_hat + B2 u_c + L (x_m' - xu_hat)``; it needs the position's derivative, so
it runs on ``z = xu_hat - L x_m`` (eq. 3.5):

.. math:: \\dot z = (A_{22} - L) z + ((A_{22} - L) L + A_{21}) x_m + B_2 u_c, \\qquad \\hat x_u = z + L x_m

discretised exactly over the control period (python-control ``c2d``, ZOH) with ``u_c`` held and ``x_m``
entering as the mean of its two samples (a first-order hold to second order in ``T``: holding the older
sample alone leaves an error of about ``L T/2`` times the velocity, 5 % at ``L = 100 1/s``, 1 ms). Its error
``e = x_u - xu_hat`` obeys ``e' = (A22 - L) e - [1/J1, 0]^T (F(x3) - F(x3_hat))``: a linear part in feedback
with a passive friction nonlinearity (:mod:`mjfriction.analysis.spr` gives the gains for which the
linear part is SPR).

**Full order** (``full_order``): the Luenberger predictor ``x_hat(k+1) = Ad x_hat(k) + Bd u_c(k) +
Lf (y(k) - C x_hat(k))``, ``y = x_m``, ``Lf`` placing the discrete observer poles at ``exp(p T)`` for the
continuous ``poles`` (python-control ``place`` on the dual system). The fix P3 section 4.3 proposes for
the chattering at rest: its velocity estimate is a filtered one (no direct ``L x_m`` feedthrough of the
encoder's quantised steps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..friction.base import sgn
from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["ReducedOrderParams", "ReducedOrder", "FullOrderParams", "FullOrder"]

_P3 = "P3 chapter 3"



class _VelocityObserver(Observer):
    """What both observers share: the plant's partition, the compensation, the linear input they are fed."""

    needs_constants = ("A", "B", "state", "positions", "position_map", "input_gain")

    def __init__(self, params, constants, period: float):
        c = constants
        self.p, self.T = params, period
        self.A, self.B = np.asarray(c.A, float), np.asarray(c.B, float).reshape(-1)
        self.positions = tuple(c.positions)
        self.needs_signals = self.positions  # the plant's measured positions (its constants name them)
        self.P = np.asarray(c.position_map, float)
        self.m = len(self.positions)
        self.velocities = tuple(c.state[self.m:])
        if params.compensate not in self.velocities:
            raise ConfigError("observer.compensate", "a velocity of the plant's state: " + ", ".join(self.velocities),
                              got=params.compensate, has_got=True)
        self.k = self.velocities.index(params.compensate)
        self.gain = float(c.input_gain)
        self.estimate_units = {**{f"{v}_hat": "rad/s" for v in self.velocities}, "F_hat": "N·m"}
        self.reset()

    def _xm(self, y) -> np.ndarray:
        return self.P @ np.array([y[p] for p in self.positions])

    def _out(self, vhat: np.ndarray) -> dict[str, float]:
        v, band = float(vhat[self.k]), self.p.band
        # P3 section 2.2: Coulomb compensation on the estimate; with a band, linear inside it (a boundary layer)
        f = self.p.fc * (sgn(v) if abs(v) >= band else v / band)
        self._f = f
        return {**{f"{v}_hat": float(x) for v, x in zip(self.velocities, vhat, strict=True)}, "F_hat": f}

    def applied(self, u) -> None:
        # the linear part of what the controller applied: the command minus the compensation asked for
        self._uc = float(next(iter(u.values()))) - self._f / self.gain


@dataclass(frozen=True)
class ReducedOrderParams:
    """Gains of P3's reduced-order observer and its compensation."""

    L1: float = param(100.0, unit="1/s", source="assumed: P3's gains are not legible; inside the SPR region, ten "
                      "times the controller's poles", doc="observer gain on the first velocity")
    L2: float = param(100.0, unit="1/s", source="assumed: as L1", doc="observer gain on the second velocity")
    fc: float = param(0.01, unit="N·m", min=0.0, source="P3 section 1.1 (the identified Coulomb level; here the "
                      "scenario's, assumed known exactly as in P3's simulation)",
                      doc="Coulomb level of the compensation (0: none)")
    compensate: str = param("w1", unit="", source="P3 eq. (1.1): the friction acts on the motor",
                            doc="the velocity whose sign the compensation takes")
    band: float = param(0.0, unit="rad/s", min=0.0, source="testbed (0: P3's pure sign)",
                        doc="velocity band inside which the compensation is linear, fc*v/band (a boundary layer)")


@observers.register(params=ReducedOrderParams)
class ReducedOrder(_VelocityObserver):
    """See the module docstring."""

    name = "reduced_order"

    def __init__(self, params: ReducedOrderParams, constants, period: float):
        from ..design.linear import zoh

        super().__init__(params, constants, period)
        m = self.m
        if m != 2:
            raise ConfigError("observer.type", "a plant with two measured positions (P3's gains L1, L2)",
                              got=self.name, has_got=True)
        A21, A22, B2 = self.A[m:, :m], self.A[m:, m:], self.B[m:]
        self.L = np.diag([params.L1, params.L2])
        F = A22 - self.L
        G = np.column_stack([F @ self.L + A21, B2])  # inputs (x_m, u_c)
        self.Phi, self.Gam = zoh(F, G, period)

    def reset(self) -> None:
        self.z = None
        self._f = 0.0
        self._uc = 0.0
        self._xm_prev = None

    def update(self, t, y, r, u_prev):
        """One period of the reduced-order velocity observer (P3 eqs. 3.3-3.5) from the measured positions ``y``, its
        own compensation held over the period; returns the velocity estimates and the Coulomb compensation."""
        xm = self._xm(y)
        if self.z is None:  # start at rest: xu_hat = 0
            self.z = -self.L @ xm
        else:  # z(k) from z(k-1) over the period (eq. 3.5): u_c(k-1) held, x_m by the mean of its two samples
            self.z = self.Phi @ self.z + self.Gam @ np.concatenate([0.5 * (self._xm_prev + xm), [self._uc]])
        self._xm_prev = xm
        return self._out(self.z + self.L @ xm)


@dataclass(frozen=True)
class FullOrderParams:
    """Poles of the full-order observer (the fix of P3 section 4.3) and its compensation."""

    poles: tuple[float, ...] = param(
        (-20.0, -25.0, -30.0, -35.0),
        unit="1/s",
        source="assumed: two to 3.5 times the controller's poles (-10), a fifth of the "
        "reduced-order gains: a filtered velocity estimate",
        doc="continuous observer poles",
    )
    fc: float = param(0.01, unit="N·m", min=0.0, source="as observer.fc of reduced_order",
                      doc="Coulomb level of the compensation (0: none)")
    compensate: str = param("w1", unit="", source="P3 eq. (1.1)", doc="the velocity whose sign the compensation takes")
    band: float = param(0.0, unit="rad/s", min=0.0, source="testbed (0: P3's pure sign)",
                        doc="velocity band inside which the compensation is linear, fc*v/band (a boundary layer)")

    def validate(self, prefix: str) -> None:
        """Refuse poles that are not distinct and negative (``prefix``: the table's key in messages)."""
        if not all(p < 0 for p in self.poles) or len(set(self.poles)) != len(self.poles):
            raise ConfigError(f"{prefix}.poles", "distinct negative poles", got=list(self.poles), has_got=True)


@observers.register(params=FullOrderParams)
class FullOrder(_VelocityObserver):
    """See the module docstring."""

    name = "full_order"

    def __init__(self, params: FullOrderParams, constants, period: float):
        import control
        from threadpoolctl import threadpool_limits

        from ..design.linear import zoh

        super().__init__(params, constants, period)
        n = len(self.A)
        if len(params.poles) != n:
            raise ConfigError("observer.poles", f"{n} poles, one per state", got=list(params.poles), has_got=True)
        self.Ad, Bd = zoh(self.A, self.B, period)
        self.Bd = Bd.reshape(-1)
        self.C = np.hstack([np.eye(self.m), np.zeros((self.m, n - self.m))])
        with threadpool_limits(1):
            self.Lf = np.asarray(control.place(self.Ad.T, self.C.T, np.exp(np.asarray(params.poles) * period))).T

    def reset(self) -> None:
        self.x = None
        self._f = 0.0
        self._uc = 0.0
        self._y_prev = None

    def update(self, t, y, r, u_prev):
        """One period of the full-order observer (a predictor) from the measured positions ``y``, its own compensation
        held over the period; returns the velocity estimates and the Coulomb compensation."""
        xm = self._xm(y)
        if self.x is None:
            self.x = np.concatenate([xm, np.zeros(len(self.A) - self.m)])
        else:  # predictor: x_hat(k) from x_hat(k-1), u_c(k-1) and y(k-1)
            self.x = self.Ad @ self.x + self.Bd * self._uc + self.Lf @ (self._y_prev - self.C @ self.x)
        self._y_prev = xm
        return self._out(self.x[self.m:])
