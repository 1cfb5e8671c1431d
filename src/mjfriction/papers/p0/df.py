"""P0 section 3: the describing function of the Karnopp block with its compensator, and the limit cycles it predicts.

The nonlinear block (P0: input the applied force, output the velocity) is the mass with its Karnopp friction
and the compensator: its input is the controller's force ``u(t) = a sin(wt)``, the mass gets
``Fe = u + g F_comp(v, u)`` (P0 eq. 3), its output is the velocity ``v``. ``N(a, w)`` is the first harmonic
of the simulated steady ``v`` over ``a`` (:func:`mjfriction.analysis.describing_function.first_harmonic`),
simulated on the same MuJoCo plant and compensator class as the closed loop, at the same 1 kHz.

Design 1's linear part (force from velocity, the reference constant) is ``G(s) = 2 zeta m wn + m wn^2/s``
(P0 eq. 5 with ``A1 = m wn^2``, ``A2 = (2 zeta/wn) s + 1``); a limit cycle solves ``1 + G(jw) N(a, w) = 0``
(P0 eq. 6), found here by SciPy's ``fsolve`` in ``(log a, w)``. The predicted position amplitude is
``|v_1|/w = a |N|/w``.
"""

from __future__ import annotations

import math

import numpy as np

from ...analysis.describing_function import first_harmonic

__all__ = ["block_df", "G_design1", "predict"]


def block_df(a: float, w: float, friction: tuple[float, float], compensator: tuple[float, float], g: float,
             periods: int = 3, settle: int = 2, T: float = 1e-3) -> complex:
    """``N(a, w)`` of the block (module docstring): true friction ``(Fc, Fs)``, compensator levels ``(Fc, Fs)``."""
    from ...friction import Karnopp
    from ...observers.karnopp_compensator import KarnoppCompensator, KarnoppCompensatorParams
    from ...plants import Servo, ServoParams

    comp = KarnoppCompensator(KarnoppCompensatorParams(fc=compensator[0], fs=compensator[1], g=g), None, T)
    P = 2 * math.pi / w
    n = int(round((settle + periods) * P / T))
    keep = int(round(settle * P / T))
    with Servo(ServoParams(), {"mass_slide": Karnopp(fc=friction[0], fs=friction[1])}) as p:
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


def G_design1(w: float, m: float = 2.0, wn: float = 2.0, zeta: float = 0.5) -> complex:
    """Design 1's linear part, force from velocity: ``2 zeta m wn + m wn^2/(j w)``."""
    return 2 * zeta * m * wn + m * wn * wn / (1j * w)


def predict(friction, compensator, g: float, guess=(10.0, 1.8), G=G_design1) -> dict:
    """The limit cycle ``1 + G(jw) N(a, w) = 0`` near ``guess`` = (force amplitude a, w): a, w, the predicted
    position amplitude, and the residual."""
    from scipy.optimize import fsolve

    def eq(z):
        a, w = math.exp(z[0]), z[1]
        r = 1.0 + G(w) * block_df(a, w, friction, compensator, g)
        return [r.real, r.imag]

    z, info, ok, _msg = fsolve(eq, [math.log(guess[0]), guess[1]], full_output=True, epsfcn=1e-4)
    a, w = math.exp(z[0]), z[1]
    N = block_df(a, w, friction, compensator, g)
    return {"a": a, "w": w, "period": 2 * math.pi / w, "x_amplitude": a * abs(N) / w,
            "residual": float(np.hypot(*eq(z))), "converged": ok == 1}
