"""P3 section 1.2 on the compiled rotor: the transfer function ``u -> q1`` (eq. 1.2) and an FRF measured on the
simulated rotor the way the report measured its own.

The report closed the loop with a controller ``C``, added a random signal ``d`` to the plant input, estimated
the sensitivity ``S = u/d`` and computed ``H = (1/S - 1)/C``. :func:`measure` does the same on the MuJoCo
rotor: a discrete PD on ``q1`` at 1 kHz, ``d`` white Gaussian noise (seeded), ``S`` by Welch's averaged
cross/auto spectra (SciPy ``signal.csd``/``welch``, the H1 estimator ``P_du/P_dd``), ``C(e^{jwT})`` the PD's
own frequency response. The Coulomb friction is left out (law ``none``): the report fitted eq. (1.2), the
linear part, and identified the friction separately by constant-velocity runs. The FRF of sampled data is
compared with the ZOH-sampled model (python-control ``c2d``), whose phase carries the hold's ``wT/2`` lag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FRF", "measure", "model_response", "compare"]


@dataclass
class FRF:
    """A measured frequency response: ``f`` (Hz), complex ``H`` (rad/V) and the coherence of ``d`` and ``u``."""

    f: np.ndarray
    H: np.ndarray
    coherence: np.ndarray


def measure(duration: float = 240.0, seed: int = 0, kp: float = 2.0, kd: float = 0.2, noise_v: float = 1.0,
            nperseg: int = 1 << 15, params=None) -> FRF:
    """Run the closed-loop random-input experiment (module docstring) and estimate ``H(f)``.

    Defaults (assumed): a PD of 2 V/rad and 0.2 V·s/rad, 1 V RMS white noise, 240 s in Welch segments of
    32.8 s (0.03 Hz resolution, 13 averages with half overlap): the antiresonance at 1.13 Hz is sharp, and
    shorter segments smear it (1.8 dB off at 16.4 s segments).
    """
    from scipy.signal import coherence, csd, welch

    from ...plants import Rotor, RotorParams

    T = 1e-3
    rng = np.random.default_rng(seed)
    n = int(round(duration / T))
    d = noise_v * rng.standard_normal(n)
    u = np.empty(n)
    with Rotor(params or RotorParams(), {}) as p:
        n_sub = int(round(T / p.dt))
        q_prev = p.true_state()["q1"]
        for k in range(n):
            q = p.true_state()["q1"]
            uc = -kp * q - kd * (q - q_prev) / T  # PD on the encoder, backward difference
            q_prev = q
            u[k] = uc + d[k]
            p.set_command({"u": u[k]})
            p.step(n_sub)
    fs = 1.0 / T
    f, Pdu = csd(d, u, fs=fs, nperseg=nperseg)
    _, Pdd = welch(d, fs=fs, nperseg=nperseg)
    _, coh = coherence(d, u, fs=fs, nperseg=nperseg)
    S = Pdu / Pdd
    z = np.exp(1j * 2 * np.pi * f * T)
    C = kp + kd * (1 - 1 / z) / T  # the PD's own response (backward difference)
    with np.errstate(divide="ignore", invalid="ignore"):
        H = (1.0 / S - 1.0) / C
    return FRF(f=f, H=H, coherence=coh)


def model_response(f: np.ndarray, params=None, T: float = 1e-3, sampled: bool = True) -> np.ndarray:
    """``H(f)`` of eq. (1.2) from the compiled model's linearisation (ZOH-sampled at ``T``, or continuous)."""
    import control

    from ...plants import Rotor, RotorParams

    with Rotor(params or RotorParams(), {}) as p:
        A, B = p.linearization()
    sys = control.ss(A, B.reshape(-1, 1), np.array([[1.0, 0.0, 0.0, 0.0]]), 0.0)
    if sampled:
        sys = control.c2d(sys, T, method="zoh")
    w = 2 * np.pi * np.asarray(f, float)
    return np.asarray(control.frequency_response(sys, w).complex).reshape(-1)


def compare(frf: FRF, band=(0.5, 20.0), params=None) -> dict:
    """Largest magnitude (dB) and phase (degrees) differences of the FRF against the model over ``band`` (Hz)."""
    sel = (frf.f >= band[0]) & (frf.f <= band[1])
    Hm = model_response(frf.f[sel], params)
    dmag = 20 * np.log10(np.abs(frf.H[sel]) / np.abs(Hm))
    dph = np.degrees(np.angle(frf.H[sel] / Hm))
    return {"band_hz": band, "points": int(sel.sum()), "max_abs_db": float(np.max(np.abs(dmag))),
            "max_abs_deg": float(np.max(np.abs(dph))), "min_coherence": float(np.min(frf.coherence[sel]))}
