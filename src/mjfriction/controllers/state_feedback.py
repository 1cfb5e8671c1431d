"""Discrete state feedback ``u = -K (x - x_d) + F_hat/g`` with velocities by prefiltered differences.

For a plant that declares its continuous linearisation (``A``, ``B`` at the operating point, state
``[positions, velocities]``), the positions it measures and how they map onto the state's positions
(:class:`~mjfriction.plants.PendulumConstants` is one):

* the state is rebuilt from the measurements: positions by ``position_map``, velocities by direct
  differences of prefiltered positions (``velocities = "differences"``, :mod:`mjfriction.design.differencing`;
  no observer, as P2 III.D) or taken from the observer's estimate (``velocities = "observer"``: its
  ``<velocity>_hat`` entries, e.g. P3's reduced-order observer);
* ``K`` is the discrete LQR gain (``gains = "lqr"``): ``(A, B)`` discretised with a zero-order hold
  at the control period and ``K = dlqr(Ad, Bd, Q, R)`` by python-control (the steady-state
  solution of P2 eq. 4); or pole placement of the continuous ``(A, B)`` (``gains = "place"``,
  ``poles``; python-control ``place``, or Ackermann's ``acker`` where a pole repeats, as P3's four
  poles at -10 do); or a gain given in the scenario (``gains = "given"``, ``k``);
* ``input_scale`` multiplies the feedback: a gain computed for a command in other units (P2's
  printed K, see :mod:`mjfriction.papers.p2.design`) is applied as ``u = input_scale*(-K x)``;
* with an observer, its friction estimate ``F_hat`` (a force) is added as a command through the
  plant's input gain: ``u = -K x + F_hat/input_gain`` (P2 eq. 6 with ``F_hat`` in newtons).

The command is limited to the plant's ``u_max`` (the amplifier; MuJoCo's ``ctrlrange`` clamps too).
The reference gives ``<state>_d`` for each state name (default 0: regulation at the operating point).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.differencing import PrefilteredDifference
from ..design.linear import discrete_lqr, place_poles, portable, zoh
from ..errors import ConfigError
from ..params import param
from ..registry import controllers
from .base import Controller

__all__ = ["StateFeedbackParams", "StateFeedback", "discrete_lqr", "place_poles", "zoh"]

_P2 = "P2 eq. (5)"


@dataclass(frozen=True)
class StateFeedbackParams:
    """Design of the state feedback (defaults: P2's, for the pendulum's 6-state model)."""

    gains: str = param("lqr", unit="", choices=("lqr", "place", "given"), source="testbed",
                       doc="'lqr': dlqr of the plant's own linearisation; 'place': its poles at 'poles'; "
                       "'given': the gain k")
    poles: tuple[float, ...] = param((-10.0, -10.0, -10.0, -10.0), unit="1/s",
                                     source="P3 section 2.1 (all four poles at -10)",
                                     doc="continuous closed-loop poles when gains = 'place' (real)")
    velocities: str = param("differences", unit="", choices=("differences", "observer"),
                            source="P2 III.D (differences); P3 chapter 3 (observer)",
                            doc="velocities by differences of prefiltered positions, or the observer's estimate")
    q: tuple[float, ...] = param((25.0, 100.0, 1000.0, 0.0, 110.0, 0.0), unit="per state unit^2", min=0.0,
                                 source=f"{_P2}: Q = diag[25 100 1000 0 110 0] (as far as the OCR shows)",
                                 doc="diagonal of the state weight Q")
    r: float = param(0.1, unit="1/V^2", source=f"{_P2}: R = 0.1", doc="input weight R", min=0.0, exclusive_min=True)
    k: tuple[float, ...] = param((9.43, -368.10, 497.21, 13.82, -5.99, 57.96), unit="V per state unit",
                                 source=f"{_P2} (printed K; unstable on the printed model, see docs/p2-pendulum.md)",
                                 doc="the gain when gains = 'given'")
    input_scale: float = param(1.0, unit="-", source="testbed (1: the gain is in the plant's command units)",
                               doc="factor from the gain's command unit to the plant's: u = input_scale*(-K x)")
    prefilter_hz: float = param(20.0, unit="Hz", min=0.0,
                                source="assumed: P2 prefilters the positions but gives no cut-off; 20 Hz is 10x "
                                "the fastest open-loop pole (11 1/s) and well below Nyquist at 8 ms (62.5 Hz)",
                                doc="cut-off of the first-order position prefilter (0: raw differences)")

    def validate(self, prefix: str) -> None:
        """Refuse a design without what it needs: gains for ``given``, stable poles for ``place`` (``prefix``: the
        table's key in messages)."""
        if self.gains == "given" and not self.k:
            raise ConfigError(f"{prefix}.k", "one gain per state when gains = 'given'")
        if self.gains == "place" and not all(p < 0 for p in self.poles):
            raise ConfigError(f"{prefix}.poles", "stable real poles (negative numbers)", got=list(self.poles),
                              has_got=True)


@controllers.register(params=StateFeedbackParams)
class StateFeedback(Controller):
    """See the module docstring."""

    name = "state_feedback"
    needs_constants = ("A", "B", "state", "positions", "position_map", "input_gain", "u_max")

    def __init__(self, params: StateFeedbackParams, constants, period: float, resolutions=None,
                 input_delay: float = 0.0, *, contract):
        c = constants
        self.params, self.T = params, period
        self.state = tuple(c.state)
        n = len(self.state)
        if len(params.q) != n and params.gains == "lqr":
            raise ConfigError("controller.q", f"{n} weights, one per state ({', '.join(self.state)})",
                              got=list(params.q), has_got=True)
        if params.gains == "place" and len(params.poles) != n:
            raise ConfigError("controller.poles", f"{n} poles, one per state ({', '.join(self.state)})",
                              got=list(params.poles), has_got=True)
        if params.gains == "given" and len(params.k) != n:
            raise ConfigError("controller.k", f"{n} gains, one per state ({', '.join(self.state)})",
                              got=list(params.k), has_got=True)
        commands = list(contract.command_units)
        if len(commands) != 1:
            raise ConfigError("controller.type", "a plant with one command (state_feedback has one input)",
                              got=self.name, has_got=True)
        self.command = commands[0]
        self.command_units = contract.command_units
        self.positions = tuple(c.positions)
        self.needs_signals = self.positions
        # it reads the reference of every state it regulates (0 where the reference has none)
        self.needs_coordinates = tuple(c.name for c in contract.coordinates)
        self.P = np.asarray(c.position_map, float)
        self.A, self.B = np.asarray(c.A, float), np.asarray(c.B, float)
        self.gain, self.u_max = float(c.input_gain), float(c.u_max)
        self.K = {"lqr": lambda: portable(discrete_lqr(self.A, self.B, period, params.q, params.r)),
                  "place": lambda: portable(place_poles(self.A, self.B, params.poles)),
                  "given": lambda: np.asarray(params.k, float)}[params.gains]()
        Ad, Bd = zoh(self.A, self.B, period)
        self.rho = float(np.max(np.abs(np.linalg.eigvals(Ad - params.input_scale * np.outer(Bd, self.K)))))
        self.diff = PrefilteredDifference(len(self.positions), period, params.prefilter_hz)
        self._keys = [f"{s}_d" for s in self.state]
        self._hat = [f"{s}_hat" for s in self.state[len(self.positions):]]  # the observer's velocity keys
        self.reset()

    def report(self) -> dict[str, float | str]:
        out = {"gains": self.params.gains, "input_scale": self.params.input_scale,
               "closed_loop_spectral_radius": self.rho}
        out.update({f"K_{s}": float(k) for s, k in zip(self.state, self.K, strict=True)})
        return out

    def reset(self) -> None:
        self.diff.reset()

    def estimate_state(self, y, estimate=None) -> np.ndarray:
        """The state rebuilt from the measured positions (map, then prefiltered differences or the
        observer's velocity estimates)."""
        meas = self.P @ np.array([y[p] for p in self.positions])
        if self.params.velocities == "observer":
            if estimate is None or any(k not in estimate for k in self._hat):
                raise ValueError(f"controller.velocities = 'observer' needs an observer estimating "
                                 f"{', '.join(self._hat)}")
            return np.concatenate([meas, [estimate[k] for k in self._hat]])
        _yf, v = self.diff.update(meas)
        return np.concatenate([meas, v])

    def step(self, t, y, r, estimate):
        """``u = -K x + F_hat/input_gain`` (P2 eq. 6) on the state built from the measured ``y`` (velocities by
        differences or an observer's ``estimate``) about the reference ``r``."""
        x = self.estimate_state(y, estimate)
        xd = np.array([r.get(k, 0.0) for k in self._keys])
        u = -self.params.input_scale * float(self.K @ (x - xd))
        if estimate is not None and "F_hat" in estimate:
            u += estimate["F_hat"] / self.gain  # P2 eq. (6): the friction estimate as a command
        return {self.command: min(max(u, -self.u_max), self.u_max)}
