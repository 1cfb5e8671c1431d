"""P2's LQR gain against the compiled model's: the printed K, its instability, and the input-unit factor.

P2 eq. (5) prints ``K = [9.43 -368.10 497.21 13.82 -5.99 57.96]`` for ``Q = diag[25 100 1000 0 110 0]``,
``R = 0.1``, ``T = 8 ms``. On the printed ``(A, B)`` (and on the compiled model, which matches them within
0.6 %) that K gives a sampled closed loop with spectral radius about 1.35: unstable. ``dlqr`` of the same
Q, R on the same model gives a K about 2.2 times smaller, of the same shape; a K of the printed size comes
out when ``B`` is scaled by a factor ``gamma`` of about 1/3. So the printed K most likely belongs to a
command unit ``gamma`` times the model's volt (``B u = gamma B u'``, ``u = gamma u'``): applied as
``u = gamma*(-K x)`` it is close to the loop P2 designed. :func:`input_factor` estimates ``gamma`` as the
least-squares fit of ``dlqr(Ad, gamma Bd, Q, R)`` to the printed K (relative errors, SciPy's bounded
scalar minimiser), and :func:`report` lists everything beside the printed numbers.
"""

from __future__ import annotations

import numpy as np

from ...design.linear import discrete_lqr, zoh
from .identification import printed

__all__ = ["spectral_radius", "input_factor", "report"]


def spectral_radius(A, B, K, T: float, scale: float = 1.0) -> float:
    """Largest |eigenvalue| of the ZOH loop ``x+ = (Ad - scale*Bd K) x``."""
    Ad, Bd = zoh(np.asarray(A, float), np.asarray(B, float), T)
    return float(np.max(np.abs(np.linalg.eigvals(Ad - scale * np.outer(Bd, K)))))


def input_factor(A, B, T: float, q, r: float, K_printed) -> tuple[float, np.ndarray, float]:
    """``(gamma, dlqr K for gamma*B, largest relative error of that K against the printed one)``."""
    from scipy.optimize import minimize_scalar

    Kp = np.asarray(K_printed, float)

    def err(g):
        return float(np.sum((discrete_lqr(A, g * np.asarray(B), T, q, r) / Kp - 1.0) ** 2))

    res = minimize_scalar(err, bounds=(0.05, 2.0), method="bounded", options={"xatol": 1e-6})
    K = discrete_lqr(A, res.x * np.asarray(B), T, q, r)
    return float(res.x), K, float(np.max(np.abs(K / Kp - 1.0)))


def report(A_model, B_model) -> dict:
    """The K of each design beside the printed one, with the spectral radius of each loop."""
    ref = printed()
    T, q, r = ref.T, ref.Q, ref.R
    K_model = discrete_lqr(A_model, B_model, T, q, r)
    K_ref = discrete_lqr(ref.A, ref.B, T, q, r)
    gamma, K_gamma, err = input_factor(A_model, B_model, T, q, r, ref.K)
    return {
        "K_printed": ref.K, "K_dlqr_model": K_model, "K_dlqr_printed_model": K_ref, "gamma": gamma,
        "K_dlqr_gamma": K_gamma, "K_gamma_max_rel_error": err,
        "radius_printed_K_on_printed_model": spectral_radius(ref.A, ref.B, ref.K, T),
        "radius_printed_K_on_model": spectral_radius(A_model, B_model, ref.K, T),
        "radius_printed_K_scaled_on_model": spectral_radius(A_model, B_model, ref.K, T, gamma),
        "radius_dlqr_on_model": spectral_radius(A_model, B_model, K_model, T),
    }
