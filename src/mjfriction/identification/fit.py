"""Fit a model to measured logs: CMA-ES (the ``cma`` package) on the mean position MAE over the logs.

The free parameters are the law's (for BAM's M1-M6, those :data:`~mjfriction.friction.extended.MODELS`
names; for another registered law, every numeric parameter with finite bounds) and the servo's ``kt``,
``R``, ``armature`` and ``q_offset``. Each is searched in its documented bounds (:data:`ACTUATOR_BOUNDS`;
the law's ``param`` ranges), scaled to [0, 1]; CMA-ES's own bound handling keeps candidates inside. The
start is the middle of every range, unless ``start`` (a model) is given.

A fit is repeatable (``seed``) and resumable: after every generation the optimiser's state, the best
candidate and one row per evaluation (``history.csv``) are written into the output folder, and a fit
started again with the same settings into the same folder goes on from there.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import math
import pickle
import typing
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..friction import LAWS
from ..friction.extended import MODELS, ExtendedFriction
from .bench import Actuator
from .evaluate import Evaluator
from .logs import MeasuredLog
from .model import BenchModel, write_model

__all__ = ["FitSpace", "space_for", "fit", "ACTUATOR_BOUNDS", "LAW_RANGES"]

ACTUATOR_BOUNDS = {"kt": (0.5, 6.0, "N·m/A"), "R": (1.0, 15.0, "ohm"), "armature": (1e-4, 0.05, "kg·m²"),
                   "q_offset": (-0.1, 0.1, "rad")}
"""The servo's search ranges (assumed: wide around the published STS3215 fits, kt 3.6, R 7-10 ohm, armature
0.028 kg·m², q_offset -0.014 rad; BAM's own q_offset range is ±0.1 rad)."""


LAW_RANGES = {
    "lugre": {"sigma0": (10.0, 2000.0), "sigma1": (0.0, 20.0), "sigma2": (0.0, 1.0), "fc": (0.0, 0.3),
              "fs": (0.0, 0.5), "vs": (0.01, 3.0)},
    "stribeck": {"fs": (0.0, 0.5), "fk": (0.0, 0.3), "viscous": (0.0, 1.0), "v_stribeck": (0.01, 3.0),
                 "shape": (0.5, 10.0)},
    "dahl": {"sigma": (10.0, 2000.0), "fc": (0.0, 0.3), "exponent": (0.5, 3.0)},
    "karnopp": {"fc": (0.0, 0.3), "fs": (0.0, 0.5), "dv": (0.001, 0.1), "viscous": (0.0, 1.0)},
    "classical": {"fs_pos": (0.0, 0.5), "fs_neg": (0.0, 0.5), "fk_pos": (0.0, 0.3), "fk_neg": (0.0, 0.3),
                  "viscous_pos": (0.0, 1.0), "viscous_neg": (0.0, 1.0)},
}
"""Search ranges of laws whose parameters declare no upper bound, on a hobby servo's output shaft (assumed:
N·m levels around BAM's 0.05-0.1, viscous up to 1 N·m·s/rad against BAM's 0.05-0.08, a bristle stiffness
whose 5 ms explicit step stays stable with the bench's 0.03 kg·m², Karnopp's stick band up to 0.1 rad/s).
Not fitted: Tustin (P1's, its levels in N of a linear axis), Walrath and the modified Dahl (their papers'
compensator forms)."""


@dataclasses.dataclass(frozen=True)
class FitSpace:
    """What a fit searches: the law class, its fixed settings, and the free names with their bounds."""

    model: str
    law_class: type
    fixed: dict  # the law's parameters held (e.g. directional, the zero terms of a BAM model)
    names: tuple[str, ...]  # "law.<name>" or "plant.<name>"
    lower: np.ndarray
    upper: np.ndarray
    actuator: Actuator = Actuator()  # the servo's constants not searched (all of them, when it is held)

    def build(self, x: np.ndarray) -> BenchModel:
        """The model at the (unscaled) point ``x``."""
        law_kw, act_kw = dict(self.fixed), {}
        for n, v in zip(self.names, x.tolist(), strict=True):
            kind, name = n.split(".", 1)
            (law_kw if kind == "law" else act_kw)[name] = float(v)
        return BenchModel(model=self.model, law=self.law_class(**law_kw),
                          actuator=dataclasses.replace(self.actuator, **act_kw))

    def point(self, m: BenchModel) -> np.ndarray:
        """The (unscaled) point of a model, clipped into the bounds."""
        x = [getattr(m.law if n.startswith("law.") else m.actuator, n.split(".", 1)[1]) for n in self.names]
        return np.clip(np.array(x, float), self.lower, self.upper)


def _fields(cls: type) -> dict[str, tuple[float | None, float | None]]:
    """The float parameters of a law class and their declared ``(min, max)``."""
    hints = typing.get_type_hints(cls)
    out = {}
    for f in dataclasses.fields(cls):
        if hints[f.name] is float:
            meta = f.metadata.get("mjf", {})
            out[f.name] = (meta.get("min"), meta.get("max"))
    return out


def space_for(model: str, actuator: Actuator | None = None) -> FitSpace:
    """The search space of a BAM model (``m1`` ... ``m6``) or of a registered law by its scenario name; with
    ``actuator``, the servo's constants are held at it and only the law is searched."""
    if model in MODELS:
        cls, free = ExtendedFriction, MODELS[model]
        fixed = {"directional": model in ("m5", "m6")}  # the terms a model lacks keep their defaults (0)
    elif model in LAWS:
        cls = LAWS[model]
        declared = {n: LAW_RANGES.get(model, {}).get(n, b) for n, b in _fields(cls).items()}
        free = tuple(n for n, (lo, hi) in declared.items() if lo is not None and hi is not None)
        if not free:
            raise ConfigError("--model", f"a law with bounded parameters to fit ({model} has none with both a "
                              "min and a max)", got=model, has_got=True)
        fixed = {}
    else:
        raise ConfigError("--model", "m1 ... m6 or a registered law (" + ", ".join(LAWS) + ")", got=model,
                          has_got=True)
    bounds = {n: LAW_RANGES.get(model, {}).get(n, b) for n, b in _fields(cls).items()}
    plant = ACTUATOR_BOUNDS if actuator is None else {}
    names = [f"law.{n}" for n in free] + [f"plant.{n}" for n in plant]
    lower = [bounds[n][0] for n in free] + [b[0] for b in plant.values()]
    upper = [bounds[n][1] for n in free] + [b[1] for b in plant.values()]
    return FitSpace(model, cls, fixed, tuple(names), np.array(lower, float), np.array(upper, float),
                    actuator if actuator is not None else Actuator())


def fit(logs: list[MeasuredLog], model: str, out: str | Path, *, budget: int = 1000, seed: int = 1,
        workers: int = 1, popsize: int | None = None, start: BenchModel | None = None,
        progress: Callable[[int, int, float], None] | None = None, physics_dt: float | None = None,
        actuator: Actuator | None = None, executor: str = "local", address: str | None = None) -> BenchModel:
    """CMA-ES of ``model`` on ``logs`` for ``budget`` evaluations; writes ``params.json``, ``history.csv``
    and the resumable state into ``out``; returns the best model (with its training score). ``workers``,
    ``executor``, ``address``: :class:`.evaluate.Evaluator`'s (the result does not depend on them)."""
    import cma

    space = space_for(model, actuator)
    if start is not None and space.fixed.get("directional") and isinstance(start.law, ExtendedFriction):
        start = dataclasses.replace(start, law=start.law.as_directional())  # M1-M4 written in M5/M6's form
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    span = space.upper - space.lower
    x0 = (space.point(start) - space.lower) / span if start is not None else np.full(len(space.names), 0.5)
    settings = {"model": model, "seed": seed, "popsize": popsize, "budget": budget, "physics_dt": physics_dt,
                "logs": [log.name for log in logs], "x0": x0.round(12).tolist(), "names": list(space.names),
                "held": dataclasses.asdict(actuator) if actuator is not None else None}
    key = hashlib.sha1(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]
    state_file, hist_file = out / "fit_state.pkl", out / "history.csv"
    es, best, n_done = None, (math.inf, None), 0
    if state_file.is_file():
        saved = pickle.loads(state_file.read_bytes())
        if saved.get("key") == key:
            es, best, n_done = saved["es"], saved["best"], saved["evaluations"]
    fresh = es is None
    if fresh:
        opts = {"bounds": [0.0, 1.0], "seed": seed, "verbose": -9, "CMA_stds": None}
        if popsize:
            opts["popsize"] = popsize
        # from a given model, a narrower search around it (0.1 of every range) than from the middle (0.25)
        es = cma.CMAEvolutionStrategy(x0.tolist(), 0.1 if start is not None else 0.25, opts)
        with open(hist_file, "w", newline="", encoding="utf-8") as f:
            csv.writer(f).writerow(["evaluation", "mae_rad", *space.names])
    with Evaluator(logs, workers=workers, physics_dt=physics_dt, executor=executor, address=address) as ev:
        if fresh and start is not None:  # the start itself is the first candidate: the fit never ends worse
            x = space.lower + x0 * span
            e = float(np.mean(ev.maes(space.build(x))))
            n_done, best = 1, (e, x)
            with open(hist_file, "a", newline="", encoding="utf-8") as f:
                csv.writer(f).writerow([1, repr(e), *[repr(float(v)) for v in x]])
        while n_done < budget:
            xs = es.ask()
            scores, rows = [], []
            for z in xs:
                x = space.lower + np.asarray(z) * span
                e = float(np.mean(ev.maes(space.build(x))))
                scores.append(e)
                n_done += 1
                rows.append([n_done, repr(e), *[repr(float(v)) for v in x]])
                if e < best[0]:
                    best = (e, x)
                if progress is not None:
                    progress(n_done, budget, best[0])
            es.tell(xs, scores)
            with open(hist_file, "a", newline="", encoding="utf-8") as f:
                csv.writer(f).writerows(rows)
            tmp = state_file.with_suffix(".tmp")
            tmp.write_bytes(pickle.dumps({"key": key, "es": es, "best": best, "evaluations": n_done}))
            tmp.replace(state_file)
    m = space.build(best[1])
    m = dataclasses.replace(m, source=f"mjfriction identify fit --model {model} --seed {seed} --budget {budget}",
                            training={"logs": [log.name for log in logs], "mae": best[0], "evaluations": n_done,
                                      "seed": seed, "physics_dt": physics_dt,
                                      "free": list(space.names)})
    write_model(out / "params.json", m)
    return m

