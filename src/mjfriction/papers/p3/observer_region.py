"""P3 chapter 3 on the compiled rotor: where in the (L1, L2) plane the observer's error dynamics are SPR, and
the simulated error dynamics at chosen gains.

The reduced-order observer's error ``e = x_u - xu_hat`` obeys ``e' = (A22 - L) e - [1/J1, 0]^T psi`` with
``psi = F(x3) - F(x3_hat)`` passive (``psi e3 >= 0`` for a friction ``F`` that does not decrease with the
velocity, P3's Coulomb law). With ``A22 - L = [[a, b], [c, d]]``, ``a = A22[0,0] - L1``,
``d = A22[1,1] - L2``, the linear part is SPR iff ``-(a + d) > 0`` and ``ad - bc > 0`` (P3 eqs. 3.11-3.12;
:func:`mjfriction.analysis.spr.spr_2x2`), and then the error converges exponentially (Khalil, Theorem
6.1 / the circle criterion). :func:`region` maps it; :func:`error_run` simulates the error dynamics on
the MuJoCo plant: the motor driven by a known linear input plus the compensation on the estimate, as in
the loop, with the observer started at rest while the rotor spins.
"""

from __future__ import annotations

import numpy as np

from ...analysis.spr import is_spr, spr_2x2

__all__ = ["error_matrix", "region", "boundary_L1", "error_run", "plot_region"]


def error_matrix(A: np.ndarray, L1: float, L2: float) -> np.ndarray:
    """``A22 - diag(L1, L2)`` of the rotor's linearisation ``A`` (state ``[q1, q2, w1, w2]``)."""
    return np.asarray(A, float)[2:, 2:] - np.diag([L1, L2])


def region(A, L1: np.ndarray, L2: np.ndarray, numeric: bool = False) -> np.ndarray:
    """Boolean grid ``[i, j]``: the linear part is SPR at ``(L1[j], L2[i])`` (closed form, or numerically)."""
    out = np.zeros((len(L2), len(L1)), bool)
    for i, l2 in enumerate(L2):
        for j, l1 in enumerate(L1):
            F = error_matrix(A, l1, l2)
            out[i, j] = is_spr(F, [1.0, 0.0], [1.0, 0.0]) if numeric else spr_2x2(*F.ravel())
    return out


def boundary_L1(A, L2: float) -> float:
    """The L1 on the boundary ``ad - bc = 0`` at ``L2`` (where ``a + d < 0`` holds): ``a = bc/d``."""
    F = error_matrix(A, 0.0, L2)
    a0, b, c, d = F.ravel()
    return float(a0 - b * c / d)


def error_run(L1: float, L2: float, duration: float = 8.0, fc: float = 0.01, w0=(2.0, -1.0), plant=None):
    """Simulated observer error: ``(t, |e|)`` with the rotor started at rates ``w0`` and the observer at rest.

    The motor gets ``u = u_c + F_hat/Km``, ``u_c = 1 V sin(2 pi 0.5 t)`` (a known excitation) and
    ``F_hat = fc sgn(w1_hat)`` from the observer, P3's error structure; 1 kHz, ideal encoders.
    """
    import mujoco

    from ...friction import Classical
    from ...observers.state_observers import ReducedOrder, ReducedOrderParams
    from ...plants import Rotor, RotorParams

    own = plant is None
    law = Classical(fs_pos=fc, fs_neg=fc, fk_pos=fc, fk_neg=fc)
    plant = plant or Rotor(RotorParams(), {"motor_hinge": law})
    try:
        plant.reset()
        T, n_sub = 1e-3, int(round(1e-3 / plant.dt))
        d = plant.data
        d.qvel[plant._d[0]], d.qvel[plant._d[1]] = w0
        mujoco.mj_forward(plant.model, d)
        obs = ReducedOrder(ReducedOrderParams(L1=L1, L2=L2, fc=fc), plant.constants(), T)
        gain = float(plant.constants().input_gain)
        ts, errs = [], []
        for k in range(int(round(duration / T))):
            s = plant.true_state()
            est = obs.update(k * T, s, {}, {})
            e = np.hypot(s["w1"] - est["w1_hat"], s["w2"] - est["w2_hat"])
            ts.append(k * T)
            errs.append(e)
            uc = np.sin(2 * np.pi * 0.5 * k * T)
            u = uc + est["F_hat"] / gain
            obs.applied({"u": u})
            plant.set_command({"u": u})
            plant.step(n_sub)
            if not np.isfinite(e) or e > 1e6:
                break
        return np.asarray(ts), np.asarray(errs)
    finally:
        if own:
            plant.close()


def plot_region(A, path, title: str, points=()) -> str:
    """The SPR region in the (L1, L2) plane (shaded), its boundary, and ``points`` ``(L1, L2, label, inside)``."""

    from ...analysis.plots import subplots

    L1 = np.linspace(-10.0, 10.0, 241)
    L2 = np.linspace(-6.0, 10.0, 193)
    ok = region(A, L1, L2)
    fig, ax = subplots(figsize=(6.2, 4.6))
    ax.contourf(L1, L2, ok.astype(float), levels=[0.5, 1.5], colors=["#9ecae1"])
    ax.contour(L1, L2, ok.astype(float), levels=[0.5], colors="k", linewidths=1.0)
    shown = [pt for pt in points if L1[0] <= pt[0] <= L1[-1] and L2[0] <= pt[1] <= L2[-1]]
    for inside, style, name in ((True, "go", "simulated: error converges (SPR)"),
                                (False, "rx", "simulated: error grows (not SPR)")):
        pts = [pt for pt in shown if pt[3] == inside]
        if pts:
            ax.plot([pt[0] for pt in pts], [pt[1] for pt in pts], style, ms=7, label=name)
    far = [pt[2] for pt in points if pt not in shown]
    if far:
        ax.text(0.98, 0.02, "off the map, inside: " + ", ".join(far), transform=ax.transAxes, ha="right", fontsize=8)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_xlabel("L1 (1/s)")
    ax.set_ylabel("L2 (1/s)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return str(path)
