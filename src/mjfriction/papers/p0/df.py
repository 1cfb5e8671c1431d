"""P0 section 3: the describing function of the Karnopp block with its compensator, and the limit cycles it predicts.

**The velocity form (what predicts).** In slip the true friction and the compensation are functions of the
velocity alone: ``phi(v) = (Fc - g Fc_hat) sgn(v)`` outside the stick band, 0 inside (where the mass sticks
only for the instants the velocity crosses zero in a sliding cycle). With the mass and the linear part
``G`` closed around it, ``m v' = -G v - phi(v)``, a limit cycle ``v = A sin(wt)`` needs
``N_phi(A) = -(j w m + G(jw))`` (:func:`N_velocity`: the harmonic balance of the static ``phi``). For design 1
(``G = 2 zeta m wn + m wn^2/s``) the imaginary part gives ``w = wn`` and the real part
``N_phi(A) = -2 zeta m wn``: a cycle exists only while ``Fc < g Fc_hat`` (over-compensation) and then,
the band aside, ``4 (g Fc_hat - Fc)/(pi A) = 2 zeta m wn``, ``A = 2 (g Fc_hat - Fc)/(pi zeta m wn)``; the
gain that removes it is ``g = Fc/Fc_hat``, a little more with the band (0.688 for P0's numbers:
:func:`predict_design1`). For design 2 (``G = k/wn^2``) the imaginary part forces
``w = 0``: no cycle, a drift at ``v* = (g Fc_hat - Fc)/(k/wn^2)`` where that lies outside the band
(:func:`predict_design2`).

**The block form (P0's).**

The nonlinear block (P0: input the applied force, output the velocity) is the mass with its Karnopp friction
and the compensator: its input is the controller's force ``u(t) = a sin(wt)``, the mass gets
``Fe = u + g F_comp(v, u)`` (P0 eq. 3), its output is the velocity ``v``. ``N(a, w)`` is the first harmonic
of the simulated steady ``v`` over ``a`` (:func:`mjfriction.analysis.describing_function.first_harmonic`),
simulated on the same MuJoCo plant and compensator class as the closed loop, at the same 1 kHz.

Design 1's linear part (force from velocity, the reference constant) is ``G(s) = 2 zeta m wn + m wn^2/s``
(P0 eq. 5 with ``A1 = m wn^2``, ``A2 = (2 zeta/wn) s + 1``); a limit cycle would solve
``1 + G(jw) N(a, w) = 0`` (P0 eq. 6). In this form it does not predict: an over-compensated block driven
alone has no restoring force and drifts, so its steady first harmonic is undefined (README, P0); the
closed loop's own harmonics do balance (tested).
"""

from __future__ import annotations

import math

import numpy as np

from ...analysis.describing_function import first_harmonic

__all__ = ["block_df", "block_df_closed_form", "G_design1", "velocity_nonlinearity", "N_velocity", "predict_design1",
           "predict_design1_exact", "predict_design2"]


def block_df(a: float, w: float, friction: tuple[float, float], compensator: tuple[float, float], g: float,
             periods: int = 3, settle: int = 2, T: float = 1e-3, dv: float = 0.02) -> complex:
    """``N(a, w)`` of the block (module docstring): true friction ``(Fc, Fs)``, compensator levels ``(Fc, Fs)``,
    the stick band ``dv`` (m/s) of both."""
    from ...friction import Karnopp
    from ...observers.karnopp_compensator import KarnoppCompensator, KarnoppCompensatorParams
    from ...plants import Servo, ServoParams

    comp = KarnoppCompensator(KarnoppCompensatorParams(fc=compensator[0], fs=compensator[1], g=g, dv=dv), None, T)
    P = 2 * math.pi / w
    n = int(round((settle + periods) * P / T))
    keep = int(round(settle * P / T))
    with Servo(ServoParams(), {"mass_slide": Karnopp(fc=friction[0], fs=friction[1], dv=dv)}) as p:
        n_sub = int(round(T / p.dt))
        t = np.arange(n) * T
        v = np.empty(n)
        for k in range(n):
            s = p.true_state()
            v[k] = s["v"]
            u = a * math.sin(w * t[k])
            f = u + comp.update(t[k], s, {}, {})["F_hat"]
            comp.applied({"F": f})
            p.set_command({"F": f})
            p.step(n_sub)
    sel = slice(keep, keep + int(round(periods * P / T)) + 1)
    return first_harmonic(t[sel], v[sel], w, a)


def block_df_closed_form(a: float, w: float, friction: tuple[float, float], compensator: tuple[float, float],
                         g: float, m: float = 2.0) -> complex | None:
    """``N(a, w)`` of the block in closed form, P0 appendix eqs. (16)-(18), in the limit of a thin stick band.

    With ``Fs~ = Fs - g Fs_hat`` and ``Fc~ = g Fc_hat - Fc`` the mass breaks away at ``a sin(w t1) = Fs~``
    (``t1 = 0`` when the compensator's static level reaches the true one, P0's eq. (13) case; then the mass
    breaks away again as soon as it stops while the force is positive, and has no stick-slip cycle), slides with
    ``m y' = a sin(wt) + Fc~ sgn(y)`` (eq. 16), i.e. ``y(t) = a/(m w) (cos w t1 - cos w t) + Fc~/m (t - t1)``
    (eq. 17, from ``y(t1) = 0``), and sticks from the first ``t2 > t1`` with ``y(t2) = 0`` until the next
    half period's break-away. The output has half-wave symmetry, so ``N = (2 w/(pi a)) int_{t1}^{t2} y(t)
    (sin wt + j cos wt) dt`` (eq. 18; the first harmonic of :func:`first_harmonic`, by quadrature of eq. 17).
    P0 starts at ``y(t1) = dv``; here the band is thin (the simulated block tends to this as ``dv -> 0``,
    tested). ``0`` if the force never breaks the mass away; ``None`` where the block has no such stick-slip
    cycle (it does not stop within the half period, or breaks away again at once): it drifts, and its
    first harmonic is not defined (module docstring)."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    (fc, fs), (fc_hat, fs_hat) = friction, compensator
    fs_net, fc_net = fs - g * fs_hat, g * fc_hat - fc
    if a <= fs_net:
        return 0j
    wt1 = math.asin(fs_net / a) if fs_net > 0 else 0.0
    t1, half = wt1 / w, math.pi / w

    def y(t: float) -> float:  # eq. (17)
        return a / (m * w) * (math.cos(wt1) - math.cos(w * t)) + fc_net / m * (t - t1)

    ts = np.linspace(t1, t1 + half, 4001)[1:]
    ys = np.array([y(t) for t in ts])
    stop = np.nonzero(ys <= 0.0)[0]
    if not len(stop) or stop[0] == 0:
        return None
    t2 = brentq(y, ts[stop[0] - 1], ts[stop[0]], xtol=1e-14)
    # it stays stuck until t1 + half only if the force on [t2, half] stays below the break-away level
    if a * (1.0 if w * t2 < math.pi / 2 else max(math.sin(w * t2), 0.0)) > fs_net:
        return None
    b1 = quad(lambda t: y(t) * math.sin(w * t), t1, t2, limit=200, epsabs=1e-13)[0]
    a1 = quad(lambda t: y(t) * math.cos(w * t), t1, t2, limit=200, epsabs=1e-13)[0]
    return 2 * w / (math.pi * a) * complex(b1, a1)


def G_design1(w: float, m: float = 2.0, wn: float = 2.0, zeta: float = 0.5) -> complex:
    """Design 1's linear part, force from velocity: ``2 zeta m wn + m wn^2/(j w)``."""
    return 2 * zeta * m * wn + m * wn * wn / (1j * w)


def velocity_nonlinearity(fc: float, fc_hat: float, g: float, dv: float):
    """``phi(v)``: the true Coulomb level minus the compensation's, outside the stick band (module docstring)."""
    d = fc - g * fc_hat

    def phi(v: float) -> float:
        return d * (1.0 if v > 0 else -1.0) if abs(v) >= dv else 0.0
    return phi


def N_velocity(A: float, fc: float, fc_hat: float, g: float, dv: float) -> float:
    """The describing function of :func:`velocity_nonlinearity` at the velocity amplitude ``A`` (real: static, odd)."""
    from ...analysis.describing_function import static_df

    return static_df(velocity_nonlinearity(fc, fc_hat, g, dv), A).real


def predict_design1(fc: float, fc_hat: float, g: float, dv: float = 0.02, m: float = 2.0, wn: float = 2.0,
                    zeta: float = 0.5) -> dict | None:
    """Design 1's predicted limit cycle (``w = wn``, ``N_phi(A) = -2 zeta m wn``), or ``None`` if there is none."""
    from scipy.optimize import brentq

    target = -2 * zeta * m * wn
    f = lambda A: N_velocity(A, fc, fc_hat, g, dv) - target  # noqa: E731
    # the band makes N_phi vanish at A = dv: two crossings, the smaller an unstable cycle, the larger (where
    # N_phi - target turns positive as A grows) the stable one, which the simulation settles into
    grid = np.logspace(np.log10(1.01 * dv), 2.0, 300)
    vals = np.array([f(A) for A in grid])
    up = np.nonzero((vals[:-1] < 0) & (vals[1:] >= 0))[0]
    if not len(up):  # N_phi never reaches the target: no cycle (e.g. under-compensation, N_phi > 0)
        return None
    i = int(up[-1])
    A = brentq(f, grid[i], grid[i + 1], xtol=1e-10)
    return {"v_amplitude": A, "w": wn, "period": 2 * math.pi / wn, "x_amplitude": A / wn}


def predict_design1_exact(fc: float, fc_hat: float, g: float, m: float = 2.0, wn: float = 2.0,
                          zeta: float = 0.5) -> dict | None:
    """Design 1's cycle by Tsypkin's exact method (:mod:`mjfriction.analysis.relay_loop`), the band left out.

    The velocity form ``m v' = -G v - phi(v)`` with ``phi = -(g Fc_hat - Fc) sgn(v)`` is a relay loop: a relay of
    level ``M = g Fc_hat - Fc`` on ``e = v`` and ``W(s) = -s/(m s^2 + 2 zeta m wn s + m wn^2)`` from the relay's
    output to ``y = -v``. The describing function keeps the square wave's first harmonic only and puts the
    cycle at ``w = wn``; the exact switching condition keeps them all (for P0's numbers ``w = 1.732`` rad/s,
    ``sqrt(3)`` to 5 digits). ``None`` when ``M <= 0`` (no cycle: under- or exact compensation)."""
    from ...analysis.relay_loop import relay_cycle, relay_output

    M = g * fc_hat - fc
    if M <= 0:
        return None
    c, K = 2 * zeta * m * wn, m * wn * wn
    W = lambda s: -s / (m * s * s + c * s + K)  # noqa: E731
    cyc = relay_cycle(W, M, (0.05 * wn, 20.0 * wn))
    if cyc is None:
        return None
    x = relay_output(lambda s: W(s) / s, M, cyc["w"], cyc["t"], n=2000)  # -x: the velocity's integral
    return {"v_amplitude": cyc["amplitude"], "w": cyc["w"], "period": cyc["period"],
            "x_amplitude": 0.5 * float(np.ptp(x))}


def predict_design2(fc: float, fc_hat: float, g: float, k: float, dv: float = 0.02, wn: float = 2.0) -> dict:
    """Design 2: no cycle (``w = 0``); the drift velocity ``v*`` where ``phi(v*) + (k/wn^2) v* = 0`` lies outside
    the band, else none (the mass ends in the band, where no harmonic balance of a sliding cycle applies)."""
    v = -(fc - g * fc_hat) / (k / wn ** 2)
    return {"drift": v if abs(v) >= dv else 0.0, "w": 0.0}


def plot_nyquist(path, cases, title: str, m: float = 2.0, wn: float = 2.0, zeta: float = 0.5, dv: float = 0.02):
    """P0's Nyquist diagram in the velocity form: ``L(jw) = 1/(j w m + G(jw))`` of design 1 and ``-1/N_phi(A)``
    for each ``(label, fc, fc_hat, g)`` of ``cases``; an intersection is a predicted limit cycle."""
    from ...analysis.plots import save_figure, subplots

    w = np.logspace(-1.5, 1.5, 600)
    L = 1.0 / (1j * w * m + G_design1(w, m, wn, zeta))
    fig, ax = subplots(figsize=(6.4, 4.6))
    ax.plot(L.real, L.imag, "k-", lw=1.2, label="L(jw) = 1/(jwm + G(jw)), design 1")
    A = np.logspace(np.log10(1.05 * dv), 1, 120)
    for label, fc, fc_hat, g in cases:
        N = np.array([N_velocity(a, fc, fc_hat, g, dv) for a in A])
        ok = N != 0
        ax.plot(-1.0 / N[ok], np.zeros(ok.sum()), lw=3, alpha=0.6, label=f"-1/N(A): {label}")
        pred = predict_design1(fc, fc_hat, g, dv, m, wn, zeta)
        if pred is not None:
            ax.plot([-1.0 / N_velocity(pred["v_amplitude"], fc, fc_hat, g, dv)], [0.0], "ro", ms=6)
    ax.axhline(0, color="0.7", lw=0.6)
    ax.set_xlim(-0.1, 0.4)
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return save_figure(fig, path, title)
