"""Discrete PID design on a step: the gains of a computed torque with integration (PID + acceleration
feed-forward), optimised for rise time and overshoot on the sampled, delayed, saturated loop.

Generic control design (any plant of the form ``thdd + c1 thd = -c2 Tf + c3 u``); its first user is P4's
benchmark "PID", whose design P4 section 4 describes (the numbers below are P4's):

P4 section 4 optimised the benchmark's gains on the motor model (eq. 5, with
symmetric kinetic plus viscous friction), for a 0.25 rad step, with two
objectives: small overshoot and fast rise. The tool they used (CONSOLE) is
not available; here the two objectives are scalarised and minimised by
scipy's differential evolution (seeded, so deterministic; the cost is flat
in places, where a simplex stalls) over the closed-loop pole pattern:

    cost = t_rise(10-90 %) + overshoot_weight * overshoot   (s; overshoot as a fraction)

subject to the sampled linear loop having spectral radius <= ``max_radius``
(scipy ``cont2discrete``: ZOH plant, the controller at the sample period;
with a computation delay ``d*T`` the ZOH model is the modified one,
``x+ = Phi x + Gamma0 u_k + Gamma1 u_{k-1}``, Franklin, Powell & Workman,
*Digital Control of Dynamic Systems*, section 4.3.4).
The gains are parametrised by the continuous characteristic polynomial
``(s + alpha*w)(s^2 + 2*zeta*w*s + w^2) = s^3 + kd s^2 + kp s + ki``.

The step is simulated on the design model (not MuJoCo): 1 ms semi-implicit
Euler, classical friction with a stick band, the sensors' quantisation, the
input saturation, the zero-order hold and the computation delay, so that the
optimiser sees what limits the real loop.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution, minimize
from scipy.signal import cont2discrete

__all__ = ["StepDesign", "tune_benchmark", "step_response", "gains_from_poles", "sampled_radius"]


@dataclass(frozen=True)
class StepDesign:
    """Result of :func:`tune_benchmark`."""

    kp: float  # 1/s^2
    kd: float  # 1/s
    ki: float  # 1/s^3
    w: float
    zeta: float
    alpha: float
    rise_time: float  # s
    overshoot: float  # fraction
    radius: float  # spectral radius of the sampled linear loop
    cost: float


def gains_from_poles(w: float, zeta: float, alpha: float) -> tuple[float, float, float]:
    """``(kp, kd, ki)`` of ``(s + alpha*w)(s^2 + 2*zeta*w*s + w^2)``."""
    kd = 2 * zeta * w + alpha * w
    kp = w * w + 2 * zeta * alpha * w * w
    ki = alpha * w ** 3
    return kp, kd, ki


def _zoh(c1: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    """ZOH discretisation over ``t`` of the plant ``1/(s(s+c1))``: ``(e^{At}, int_0^t e^{As} ds B)`` (scipy)."""
    A, B = np.array([[0.0, 1.0], [0.0, -c1]]), np.array([[0.0], [1.0]])
    Ad, Bd, *_ = cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), t, method="zoh")
    return Ad, Bd


def sampled_radius(kp: float, kd: float, ki: float, c1: float, period: float, delay: float = 0.0) -> float:
    """Spectral radius of the sampled loop (plant ``1/(s(s+c1))`` in c3-normalised input, ZOH at ``period``).

    ``delay`` is the computation delay as a fraction of the period (0 to 1):
    ``u_{k-1}`` acts for ``delay*T``, then ``u_k`` (modified ZOH model; with
    ``delay = 0`` the extra state ``u_{k-1}`` only adds an eigenvalue at 0).
    """
    # states [theta, theta_dot, I, u_{k-1}]; reference 0: e = -theta, e_dot = -theta_dot, I_{k+1} = I_k + T*e
    # c3*u = -kp*theta - kd*theta_dot + ki*I + c1*theta_dot  (computed torque, viscous term cancelled)
    K = np.array([[-kp, -kd + c1, ki]])
    tau = min(max(delay, 0.0), 1.0) * period
    Phi_a, G0 = _zoh(c1, period - tau)  # the new command over the end of the period
    Phi_b, G_b = _zoh(c1, tau)  # the old command over its start
    Acl = np.zeros((4, 4))
    Acl[:2, :2] = Phi_a @ Phi_b
    Acl[:2, :3] += G0 @ K
    Acl[:2, 3:] = Phi_a @ G_b
    Acl[2, :] = [-period, 0.0, 1.0, 0.0]
    Acl[3, :3] = K
    return float(max(abs(np.linalg.eigvals(Acl))))


def step_response(kp: float, kd: float, ki: float, *, c1: float, c2: float, c3: float, u_max: float,
                  fk: float, viscous: float, period: float, q_pos: float, q_vel: float,
                  amplitude: float = 0.25, duration: float = 1.5, dt: float = 1e-3, delay: float = 0.0) -> np.ndarray:
    """Angle (rad) at every control instant of the design-model step response (see the module docstring).

    ``delay``: computation delay as a fraction of the period (the previous
    command acts for the first ``round(delay*period/dt)`` sub-steps). Plain Python: the optimiser calls it about
    4 000 times, about a tenth of a tuning's time (the rest is SciPy's).
    """
    n_sub = max(1, int(round(period / dt)))
    h = period / n_sub
    n = int(round(duration / period))
    n_delay = min(n_sub, int(round(delay * n_sub)))
    th = w = integ = u_old = 0.0
    out = np.empty(n + 1)
    for k in range(n + 1):
        out[k] = th
        y = round(th / q_pos) * q_pos if q_pos > 0 else th
        yv = round(w / q_vel) * q_vel if q_vel > 0 else w
        e = amplitude - y
        u = (kp * e + kd * (0.0 - yv) + ki * integ + c1 * yv) / c3
        if abs(u) < u_max or u * e < 0:  # anti-windup: integrate only while not pushing into the limit
            integ += period * e
        u = min(max(u, -u_max), u_max)
        for i in range(n_sub):
            drive = c3 * (u_old if i < n_delay else u) - c1 * w
            if w == 0.0 and abs(drive) <= c2 * fk:
                continue  # stuck: friction balances the drive
            a = drive - c2 * (fk * math.copysign(1.0, w if w != 0.0 else drive) + viscous * w)
            w_new = w + h * a
            if w != 0.0 and w_new * w < 0.0:  # crossed zero within the step: stop there
                w_new = 0.0
            w = w_new
            th += h * w
        u_old = u
    return out


def _crossing(y: np.ndarray, level: float, period: float) -> float:
    """First time ``y`` reaches ``level``, interpolated between samples (inf if never)."""
    above = np.nonzero(y >= level)[0]
    if not len(above):
        return math.inf
    k = int(above[0])
    if k == 0:
        return 0.0
    return (k - 1 + (level - y[k - 1]) / (y[k] - y[k - 1])) * period


def _metrics(y: np.ndarray, period: float, amplitude: float) -> tuple[float, float]:
    rise = _crossing(y, 0.9 * amplitude, period) - _crossing(y, 0.1 * amplitude, period)
    overshoot = max(0.0, float(y.max()) / amplitude - 1.0)
    return (rise if math.isfinite(rise) else 10.0), overshoot


@functools.lru_cache(maxsize=64)
def tune_benchmark(*, c1: float, c2: float, c3: float, u_max: float, fk: float, viscous: float, period: float,
                   q_pos: float, q_vel: float, overshoot_weight: float = 2.0, max_radius: float = 0.9,
                   amplitude: float = 0.25, delay: float = 0.0) -> StepDesign:
    """Optimise the benchmark gains (deterministic), cached in the process and on disk.

    Parameters are the design model (P4 eq. 5 constants, input limit, kinetic
    and viscous friction), the sample period, the sensor resolutions and the
    computation delay (fraction of the period). The disk cache
    (:mod:`mjfriction.design.cache`) is keyed by these, this file's source and the
    NumPy and SciPy versions; a miss prints one line on stderr while it tunes
    (about 2 s here: the step response is compiled) with BLAS limited to one thread, since the matrices are
    2x2 to 3x3 and threaded OpenBLAS under a busy second core turned each
    ``cont2discrete`` from 38 µs into up to 2.3 ms.
    """
    import sys

    import scipy
    from threadpoolctl import threadpool_limits

    from .cache import cached_json

    args = dict(c1=c1, c2=c2, c3=c3, u_max=u_max, fk=fk, viscous=viscous, period=period, q_pos=q_pos, q_vel=q_vel,
                overshoot_weight=overshoot_weight, max_radius=max_radius, amplitude=amplitude, delay=delay)

    def compute() -> dict:
        print(f"mjfriction: tuning the benchmark gains (P4, T = {period:g} s, delay {delay:g} T); "
              "cached for later runs", file=sys.stderr, flush=True)
        with threadpool_limits(limits=1):
            return _tune(**args).__dict__

    value, _, _ = cached_json("p4_benchmark_gains", args, compute, sources=(__file__,),
                              versions={"numpy": np.__version__, "scipy": scipy.__version__})
    return StepDesign(**value)


def _tune(*, c1, c2, c3, u_max, fk, viscous, period, q_pos, q_vel, overshoot_weight, max_radius, amplitude,
          delay) -> StepDesign:
    """The optimisation of :func:`tune_benchmark` (uncached)."""

    def unpack(z):
        return math.exp(z[0]), z[1], z[2]

    def cost(z):
        w, zeta, alpha = unpack(z)
        kp, kd, ki = gains_from_poles(w, zeta, alpha)
        rad = sampled_radius(kp, kd, ki, c1, period, delay)
        if rad > max_radius:
            return 10.0 + 100.0 * (rad - max_radius)
        y = step_response(kp, kd, ki, c1=c1, c2=c2, c3=c3, u_max=u_max, fk=fk, viscous=viscous, period=period,
                          q_pos=q_pos, q_vel=q_vel, amplitude=amplitude, delay=delay)
        rise, os_ = _metrics(y, period, amplitude)
        return rise + overshoot_weight * os_

    # log(w) from 1/s up to the Nyquist rate; zeta 0.4 .. 2; integrator pole at 0.02 .. 2 w
    bounds = [(0.0, math.log(math.pi / period)), (0.4, 2.0), (0.02, 2.0)]
    best = differential_evolution(cost, bounds, seed=0, tol=1e-8, maxiter=80, popsize=15, polish=False,
                                  init="sobol")
    local = minimize(cost, best.x, method="Nelder-Mead", options={"xatol": 1e-4, "fatol": 1e-6, "maxiter": 300})
    if local.fun < best.fun:
        best = local
    w, zeta, alpha = unpack(best.x)
    kp, kd, ki = gains_from_poles(w, zeta, alpha)
    y = step_response(kp, kd, ki, c1=c1, c2=c2, c3=c3, u_max=u_max, fk=fk, viscous=viscous, period=period,
                      q_pos=q_pos, q_vel=q_vel, amplitude=amplitude, delay=delay)
    rise, os_ = _metrics(y, period, amplitude)
    return StepDesign(kp=kp, kd=kd, ki=ki, w=w, zeta=zeta, alpha=alpha, rise_time=rise, overshoot=os_,
                      radius=sampled_radius(kp, kd, ki, c1, period, delay), cost=float(best.fun))
