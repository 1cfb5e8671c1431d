"""Linear control design: ZOH discretisation, pole placement, discrete LQR (python-control), portable gains."""

from __future__ import annotations

import numpy as np

__all__ = ["zoh", "place_poles", "discrete_lqr", "portable"]


def zoh(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of ``(A, B)`` at ``T`` (python-control ``c2d``)."""
    import control
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):  # 6x6 matrices: threaded BLAS only costs (docs/benchmarks.md, 'Tuned gains are kept')
        sysd = control.c2d(control.ss(A, np.reshape(B, (len(A), -1)), np.eye(len(A)), 0.0), T, method="zoh")
    return np.asarray(sysd.A), np.asarray(sysd.B)


def place_poles(A, B, poles) -> np.ndarray:
    """``K`` (1 x n) with ``eig(A - B K) = poles`` (python-control ``place``; ``acker`` for repeated poles)."""
    import control
    from threadpoolctl import threadpool_limits

    poles = np.asarray(poles, float)
    with threadpool_limits(1):
        B2 = np.reshape(np.asarray(B, float), (len(A), -1))
        K = (control.place(A, B2, poles) if len(set(poles.tolist())) == len(poles)
             else control.acker(A, B2, poles))
    return np.asarray(K, float).reshape(-1)


def portable(K: np.ndarray, digits: int = 9) -> np.ndarray:
    """A designed gain rounded to ``digits`` significant digits, so that it is the same double on any machine.

    The design (MuJoCo's finite-difference linearisation, LAPACK's Riccati and pole-placement solvers) differs
    between CPUs and BLAS kernels in the last bits; a loop that chatters under quantisation and noise amplifies
    that into different logs (docs/p2-pendulum.md, 'On any machine'). Nine digits are far below any design
    tolerance and far above round-off (1e-16 relative).
    """
    return np.array([float(f"{k:.{digits}g}") for k in np.asarray(K, float).reshape(-1)])


def discrete_lqr(A, B, T: float, q, r: float) -> np.ndarray:
    """``K`` (1 x n) of the discrete LQR (P2 eq. 4) for the ZOH discretisation of ``(A, B)`` at ``T``."""
    import control
    from threadpoolctl import threadpool_limits

    Ad, Bd = zoh(np.asarray(A, float), np.asarray(B, float), T)
    with threadpool_limits(1):
        K, _S, _E = control.dlqr(Ad, Bd, np.diag(q), np.atleast_2d(r))
    return np.asarray(K).reshape(-1)
