"""Identification of the pendulum's parameters from P2's printed linearisation (its appendix values are lost).

P2 eq. (1) linearised at the upright (``q = 0``, ``qd = 0``, Coulomb terms left out as in P2 III.B):

.. math:: F_0 \\ddot q + D \\dot q - G_0 q = b\\,u

with the lumped parameters of eq. (1)

====== ============================== ====== ==============================
``M0`` ``M + m1 + m2``                ``fc`` cart viscous ``c0``
``a1`` ``m1 l1 + m2 L1``              ``f1`` hinge 1 viscous ``c1``
``a2`` ``m2 l2``                      ``f2`` hinge 2 viscous ``c2``
``b1`` ``I1 + m1 l1^2 + m2 L1^2``     ``Ka`` input gain (N/V)
``b2`` ``I2 + m2 l2^2``               ``c``  ``m2 l2 L1``
====== ============================== ====== ==============================

``F0 = [[M0, a1, a2], [a1, b1, c], [a2, c, b2]]``, ``G0 = diag(0, a1 g, a2 g)``,
``D = [[fc, 0, 0], [0, f1 + f2, -f2], [0, -f2, f2]]`` (P2's ``G`` at rest), ``b = (Ka, 0, 0)``;
``A21 = F0^-1 G0``, ``A22 = -F0^-1 D``, ``B2 = F0^-1 b``.

Every term scales with the lumped parameters together, so P2's A and B fix them up to one common
factor: ``M0`` is chosen (2 kg, assumed: see :class:`~mjfriction.plants.PendulumParams`) and the other nine are
fitted by least squares of the
relative errors of the 18 nonzero printed entries (:func:`fit`, SciPy ``least_squares`` on the
logarithms, which keeps every parameter positive). The individual masses and lengths follow from
two more choices (:func:`physical`): ``m1`` and a uniform rod for link 2.

Run ``python -m mjfriction.papers.p2.identification [--out DIR]``: the fit, the compiled model's own
linearisation (:meth:`mjfriction.plants.Pendulum.linearization`) entry by entry beside the printed
A and B, and the eigenvalues beside P2's and beside ``eig(printed A)`` (Markdown on stdout; CSV and
Markdown files in ``DIR``).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...paths import models_dir

__all__ = ["Printed", "printed", "LUMPED", "lumped_linearization", "fit", "physical", "comparison", "main"]

LUMPED = ("M0", "a1", "a2", "b1", "b2", "c", "fc", "f1", "f2", "Ka")
"""The ten lumped parameters of P2 eq. (1) (see the module docstring)."""
LUMPED_UNITS = {"M0": "kg", "a1": "kg·m", "a2": "kg·m", "b1": "kg·m²", "b2": "kg·m²", "c": "kg·m²",
                "fc": "N·s/m", "f1": "N·m·s/rad", "f2": "N·m·s/rad", "Ka": "N/V"}
"""Their units (from the module docstring's definitions)."""

G = 9.81  # m/s^2, as PendulumParams.gravity


@dataclass(frozen=True)
class Printed:
    """P2's printed numbers (``models/pendulum/paper/fang_linearization.toml``, a copy of the shared reference)."""

    A: np.ndarray  # 6 x 6, state [x, th1, th2, x_d, th1_d, th2_d]
    B: np.ndarray  # 6
    eigenvalues: np.ndarray
    Q: np.ndarray  # diagonal of Q
    R: float
    K: np.ndarray
    T: float
    x0: np.ndarray
    md: dict


def printed(path: str | Path | None = None) -> Printed:
    """The printed linearisation, LQR weights, gain and compensator tuning of P2."""
    path = Path(path) if path is not None else models_dir() / "pendulum" / "paper" / "fang_linearization.toml"
    raw = tomllib.loads(path.read_text())
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:] = np.asarray(raw["A_rows_4_to_6"], float)
    return Printed(A=A, B=np.asarray(raw["B"], float), eigenvalues=np.asarray(raw["printed_eigenvalues"], float),
                   Q=np.asarray(raw["Q_diag"], float), R=float(raw["R"]), K=np.asarray(raw["K_printed"], float),
                   T=float(raw["sample_period_s"]), x0=np.asarray(raw["initial_state"], float),
                   md=dict(raw["md_compensator"]))


def lumped_linearization(p: dict[str, float], g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of P2 eq. (1) at the upright from the lumped parameters (module docstring)."""
    F0 = np.array([[p["M0"], p["a1"], p["a2"]], [p["a1"], p["b1"], p["c"]], [p["a2"], p["c"], p["b2"]]])
    D = np.array([[p["fc"], 0.0, 0.0], [0.0, p["f1"] + p["f2"], -p["f2"]], [0.0, -p["f2"], p["f2"]]])
    G0 = np.diag([0.0, p["a1"] * g, p["a2"] * g])
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = np.linalg.solve(F0, G0)
    A[3:, 3:] = -np.linalg.solve(F0, D)
    B = np.zeros(6)
    B[3:] = np.linalg.solve(F0, [p["Ka"], 0.0, 0.0])
    return A, B


def _entries(A: np.ndarray, B: np.ndarray, mask: np.ndarray) -> np.ndarray:
    return np.concatenate([A[3:][mask[0]], B[3:][mask[1]]])


def fit(ref: Printed | None = None, M0: float = 2.0) -> tuple[dict[str, float], np.ndarray]:
    """Least-squares fit of the lumped parameters to the printed A, B (``M0`` fixed: the common scale).

    Returns the parameters and the relative error of every nonzero printed entry (rows 4-6 of A,
    row by row, then rows 4-6 of B).
    """
    from scipy.optimize import least_squares

    ref = ref or printed()
    mask = (ref.A[3:] != 0.0, ref.B[3:] != 0.0)
    target = _entries(ref.A, ref.B, mask)
    # start: the algebraic solution (F0 A21 = G0, F0 A22 = -D, F0 B2 = b are linear in the parameters)
    start = _algebraic(ref)
    start = {k: v * M0 / start["M0"] for k, v in start.items()}

    def unpack(logs):
        return {"M0": M0, **{k: math.exp(v) for k, v in zip(LUMPED[1:], logs, strict=True)}}

    def residual(logs):
        return _entries(*lumped_linearization(unpack(logs)), mask) / target - 1.0

    sol = least_squares(residual, np.log([start[k] for k in LUMPED[1:]]), xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return unpack(sol.x), residual(sol.x)


def _algebraic(ref: Printed) -> dict[str, float]:
    """The null vector of the linear equations in the lumped parameters (an exact fit would satisfy them)."""
    rows = []
    basis = np.eye(len(LUMPED))
    for r in range(3):
        for col in range(6):
            rows.append([_equation(dict(zip(LUMPED, e, strict=True)), ref, r, col) for e in basis])
        rows.append([_equation(dict(zip(LUMPED, e, strict=True)), ref, r, 6) for e in basis])
    v = np.linalg.svd(np.asarray(rows))[2][-1]
    v = v / v[0]
    return dict(zip(LUMPED, np.abs(v), strict=True))


def _equation(p, ref, r, col):
    F0 = np.array([[p["M0"], p["a1"], p["a2"]], [p["a1"], p["b1"], p["c"]], [p["a2"], p["c"], p["b2"]]])
    D = np.array([[p["fc"], 0.0, 0.0], [0.0, p["f1"] + p["f2"], -p["f2"]], [0.0, -p["f2"], p["f2"]]])
    G0 = np.diag([0.0, p["a1"] * G, p["a2"] * G])
    if col < 3:
        return (F0 @ ref.A[3:, :3])[r, col] - G0[r, col]
    if col < 6:
        return (F0 @ ref.A[3:, 3:])[r, col - 3] + D[r, col - 3]
    return (F0 @ ref.B[3:])[r] - (p["Ka"] if r == 0 else 0.0)


def physical(p: dict[str, float], m1: float = 0.3) -> dict[str, float]:
    """:class:`~mjfriction.plants.PendulumParams` fields realising the lumped ``p``.

    ``L1 = c/a2``; link 2 a uniform rod of length ``l`` (assumed): ``l2 = l/2``, ``I2 = m2 l^2/12``,
    so ``b2/a2 = 2l/3`` gives ``l`` and ``m2 = 2 a2/l``; with ``m1`` chosen, ``l1 = (a1 - m2 L1)/m1``
    and ``I1 = b1 - m1 l1^2 - m2 L1^2``; ``M = M0 - m1 - m2``.
    """
    L1 = p["c"] / p["a2"]
    rod = 1.5 * p["b2"] / p["a2"]
    m2 = 2.0 * p["a2"] / rod
    l2 = rod / 2.0
    l1 = (p["a1"] - m2 * L1) / m1
    out = {"cart_mass": p["M0"] - m1 - m2, "link1_mass": m1, "link1_length": L1, "link1_com": l1,
           "link1_inertia": p["b1"] - m1 * l1 ** 2 - m2 * L1 ** 2, "link2_mass": m2, "link2_length": rod,
           "link2_com": l2, "link2_inertia": p["b2"] - m2 * l2 ** 2, "cart_damping": p["fc"],
           "hinge1_damping": p["f1"], "hinge2_damping": p["f2"], "input_gain": p["Ka"]}
    bad = [k for k, v in out.items() if not v > 0]
    if bad:
        raise ValueError(f"the lumped parameters give non-positive {', '.join(bad)} with m1 = {m1} kg")
    return out


NAMES = ("x", "th1", "th2", "x_d", "th1_d", "th2_d")


def comparison(A_model: np.ndarray, B_model: np.ndarray, ref: Printed | None = None) -> list[dict]:
    """One row per nonzero printed entry of A (rows 4-6) and B: printed, model, relative error (%)."""
    ref = ref or printed()
    rows = []
    for i in range(3, 6):
        for j in range(6):
            if ref.A[i, j] != 0.0:
                rows.append({"entry": f"A[{NAMES[i]}, {NAMES[j]}]", "printed": ref.A[i, j], "model": A_model[i, j],
                             "error_pct": 100.0 * (A_model[i, j] / ref.A[i, j] - 1.0)})
        rows.append({"entry": f"B[{NAMES[i]}]", "printed": ref.B[i], "model": B_model[i],
                     "error_pct": 100.0 * (B_model[i] / ref.B[i] - 1.0)})
    return rows


def _sorted_eig(A):
    return np.sort_complex(np.linalg.eigvals(A))


def main(argv=None) -> int:
    """``python -m mjfriction.papers.p2.identification``: fit the pendulum's parameters to P2's printed A and B
    (``argv``: the arguments); returns the exit status."""
    ap = argparse.ArgumentParser(prog="python -m mjfriction.papers.p2.identification",
                                 description="Fit the pendulum's parameters to P2's printed A and B and compare "
                                 "the compiled model's linearisation with them.")
    ap.add_argument("--out", type=Path, help="also write identification.csv/.md and eigenvalues.csv here")
    ap.add_argument("--quiet", action="store_true", help="write the files only (the report's form: no tables "
                    "on the terminal)")
    args = ap.parse_args(argv)
    from ...plants import Pendulum, PendulumParams

    ref = printed()
    lumped, res = fit(ref)
    phys = physical(lumped)
    with Pendulum(PendulumParams(**phys), {}) as p:  # closed: a plant left open keeps its callbacks installed
        A, B = p.linearization()
    rows = comparison(A, B, ref)
    units = {f.name: f.metadata.get("mjf", {}).get("unit", "") for f in dataclasses.fields(PendulumParams)}
    lines = ["| lumped parameter | value | unit |", "|---|---|---|"] + [
        f"| {k} | {v:.4g} | {LUMPED_UNITS[k]} |" for k, v in lumped.items()]
    lines += ["", f"fit: largest relative error {100 * np.abs(res).max():.3f} % (18 nonzero printed entries); "
              "values to 4 significant digits (fit() returns them in full)", "",
              "| physical parameter (PendulumParams) | value | unit |", "|---|---|---|"]
    lines += [f"| {k} | {v:.4g} | {units.get(k, '')} |" for k, v in phys.items()]
    lines += ["", "| entry | P2 printed | compiled model | error (%) |", "|---|---|---|---|"]
    lines += [f"| {r['entry']} | {r['printed']:.4f} | {r['model']:.5f} | {r['error_pct']:+.3f} |" for r in rows]
    eig_model, eig_ref = _sorted_eig(A), _sorted_eig(ref.A)
    lines += ["", "| eigenvalue | P2 printed | eig(printed A) | compiled model |", "|---|---|---|---|"]
    for i, (pe, er, em) in enumerate(zip(np.sort(ref.eigenvalues), eig_ref, eig_model, strict=True)):
        lines.append(f"| {i + 1} | {pe:.4f} | {er.real:.4f} | {em.real:.4f} |")
    text = "\n".join(lines) + "\n"
    if not args.quiet:
        print(text, end="")
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "identification.md").write_text(text)
        with open(args.out / "identification.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        with open(args.out / "eigenvalues.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["printed", "eig_printed_A", "model"])
            for pe, er, em in zip(np.sort(ref.eigenvalues), eig_ref, eig_model, strict=True):
                w.writerow([pe, er.real, em.real])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
