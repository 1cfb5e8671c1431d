"""Cross-validation of identified models: fit on all logs but one group, score on the group held out.

With one repetition of each condition (the STS3215 logs), logs cannot be held out by repetition; the folds
are the values of one condition instead: ``by="mass"`` holds out every log of one mass (extrapolation to a
mass the fit never saw, or interpolation between two it did), ``by="trajectory"`` every log of one
excitation type, ``by="kp"`` every log of one firmware gain (BAM's ``--validation_kp``: a model must hold at a
gain it was not fitted at). With ``folds = n``, the sorted values are dealt into ``n`` groups in turn
(``--by kp --folds 2`` on gains 4 8 12 16 24 32: fits on 4 12 24 scored on 8 16 32, and the reverse), so a fold
holds out several values at once: a model fitted on half the gains, scored on the other half. In each fold,
each model is fitted (:func:`.fit.fit`, its own resumable folder
``<out>/<model>/<fold>/``) on the other logs and scored on the held-out ones, beside each ``baseline``
(fixed parameter files, e.g. BAM's published fits, scored on the same held-out logs). With ``chain``, a
model after the first starts from the model before it in the same fold where their laws share parameters
(BAM's M1 -> M3 -> M6: the simpler fit is a point of the richer model's space).

Writes ``crossval.csv``/``.md`` (one row per fold: the held-out logs, each model's training and held-out
MAE, each baseline's held-out MAE; a last row: the mean over the held-out logs of all folds) and
``crossval.json`` (the same numbers, rad).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..actuators.description import Description
from ..reporting.tables import write_table
from .evaluate import Evaluator
from .fit import RESTARTS, fit, space_for
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["crossvalidate", "fold_key", "FOLD_KEYS"]

FOLD_KEYS = {"mass": lambda lg: f"{lg.mass:g}", "trajectory": lambda lg: lg.trajectory or "(none)",
             "kp": lambda lg: f"{lg.kp:g}"}
"""How a log's fold is named for each ``by``."""


def crossvalidate(logs: list[MeasuredLog], models: list[str], out: str | Path, *, description: Description,
                  by: str = "mass", folds: int | None = None, free: tuple[str, ...] = (),
                  baselines: dict[str, BenchModel] | None = None, budget: int = 1000, seed: int = 1,
                  chain: bool = False, workers: int = 1, executor: str = "local", address: str | None = None,
                  progress: Callable[[str, int, int, float], None] | None = None,
                  restarts: int | None = None) -> dict:
    """Fit ``models`` in every fold of ``by`` and score them held out (see the module docstring); returns
    the ``crossval.json`` document (also written into ``out``).

    Parameters
    ----------
    logs
        Every log; each fold holds out the logs of one group and fits on the others.
    models
        The models fitted in each fold (``m1`` ... ``m6``, ``lugre``, ``stribeck``), in order.
    out
        The folder of the folds' fits and ``crossval.json``.
    description
        The servo's actuator description.
    by
        What a fold holds out: ``mass``, ``trajectory`` or ``kp`` (a firmware gain).
    folds
        With ``by = "kp"``: deal the gains into this many groups (default: one fold per gain).
    free
        Firmware constants searched beside the description's ``[fit] free``.
    baselines
        Models scored on every held-out fold beside the fitted ones (e.g. BAM's published files), by name.
    budget, seed, restarts
        :func:`.fit.fit`'s, for every fit (``restarts``: its default where None).
    chain
        Start each model's fit from the previous model's fit of the same fold where they share a law.
    workers, executor, address
        :class:`.evaluate.Evaluator`'s.
    progress
        Called as ``progress(what, evaluations done, budget, best MAE in rad)``.
    """
    key = fold_key(logs, by, folds)
    folds_ = sorted({key(lg) for lg in logs}, key=lambda f: (_number(f.split("+")[0]), f))
    if len(folds_) < 2:
        raise ValueError(f"cross-validation by {by} needs logs of at least two {by} values (got {folds_})")
    baselines = dict(baselines or {})
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"by": by, "groups": folds, "models": list(models), "baselines": list(baselines), "budget": budget,
           "seed": seed, "chain": chain, "folds": []}
    held_all: dict[str, list[float]] = {n: [] for n in [*models, *baselines]}
    for fold in folds_:
        train = [lg for lg in logs if key(lg) != fold]
        held = [lg for lg in logs if key(lg) == fold]
        row = {"fold": fold, "train_logs": len(train), "held_logs": len(held), "train_mae": {}, "held_mae": {}}
        previous: BenchModel | None = None
        fitted = {}
        for name in models:
            start = previous if chain and previous is not None and _shares(previous, name, description) else None
            cb = None if progress is None else (lambda n, t, b, _d=f"{name} without {fold}": progress(_d, n, t, b))
            m = fit(train, name, out / name / _safe(fold), description=description, budget=budget, seed=seed,
                    start=start, free=free, workers=workers, executor=executor, address=address, progress=cb,
                    **({} if restarts is None else {"restarts": restarts}))
            fitted[name] = previous = m
            row["train_mae"][name] = m.training["mae"]
        with Evaluator(held, workers=workers, executor=executor, address=address) as ev:
            for name, m in [*fitted.items(), *baselines.items()]:
                e = ev.maes(m)
                row["held_mae"][name] = float(np.mean(e))
                held_all[name].extend(e.tolist())
        doc["folds"].append(row)
    doc["held_mae_all"] = {n: float(np.mean(v)) for n, v in held_all.items()}
    (out / "crossval.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    names = [*models, *baselines]
    runs = 1 + (RESTARTS if restarts is None else restarts)
    header = ["held out", "logs", *[f"{n} train (rad)" for n in models], *[f"{n} held out (rad)" for n in names]]
    rows = [[f"{by} {r['fold']}", r["held_logs"], *[f"{r['train_mae'][n]:.4f}" for n in models],
             *[f"{r['held_mae'][n]:.4f}" for n in names]] for r in doc["folds"]]
    rows.append(["all folds", len(logs), *[""] * len(models), *[f"{doc['held_mae_all'][n]:.4f}" for n in names]])
    write_table(out, "crossval", header, rows,
                title=f"Cross-validation by {by}: each model fitted without the fold, scored on it",
                notes=f"MAE in BAM's convention (each log's mean |q_sim - q_log|, averaged over logs). Fits: CMA-ES, "
                      f"{budget} evaluations a run, {runs} run{'s' if runs > 1 else ''} (IPOP), seed {seed}"
                      f"{', chained' if chain else ''}. Baselines ("
                      f"{', '.join(baselines) or 'none'}) are fixed files scored on the same held-out logs. The "
                      "last row averages over every held-out log of every fold.")
    return doc


def fold_key(logs: list[MeasuredLog], by: str, folds: int | None = None) -> Callable[[MeasuredLog], str]:
    """The fold name of a log: its ``by`` value, or with ``folds = n`` the values dealt into ``n`` groups in
    sorted order (value ``i`` to group ``i mod n``), named by their values joined with ``+`` (``4+12+24``)."""
    key = FOLD_KEYS[by]
    if folds is None:
        return key
    values = sorted({key(lg) for lg in logs}, key=lambda f: (_number(f), f))
    if not 2 <= folds <= len(values):
        raise ValueError(f"{folds} folds by {by} need at least {folds} {by} values (got {values})")
    names = {v: "+".join(values[g::folds]) for g in range(folds) for v in values[g::folds]}
    return lambda lg: names[key(lg)]


def _shares(previous: BenchModel, model: str, description: Description) -> bool:
    """Whether ``model``'s search space can start at ``previous`` (the same law class)."""
    try:
        return space_for(model, description).law_class is type(previous.law)
    except Exception:  # noqa: BLE001 - an unknown model fails later, in fit, with its own message
        return False


def _number(s: str) -> float:
    try:
        return float(s)
    except ValueError:
        return float("inf")


def _safe(fold: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in fold)
