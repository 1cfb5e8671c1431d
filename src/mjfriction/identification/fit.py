"""Fit a model to measured logs: CMA-ES (the ``cma`` package) on the mean position MAE over the logs.

The free parameters are the law's (for BAM's M1-M6, those :data:`~mjfriction.friction.extended.MODELS`
names; for another registered law, every numeric parameter with a search range) and the servo's constants that
its actuator description frees (``[fit] free``: the motor's kt, R, armature and q_offset, as BAM fits them) plus
the firmware constants asked for (``free``, e.g. the STS3215's ``error_gain_ratio`` and ``goal_rate``, which BAM
frees). Each is searched in its range, scaled to [0, 1]: the servo's from the description's ``[search]``, the
law's from :func:`law_ranges` (or its declared bounds) with the description's ``[search.friction]`` in place
(an eRob's friction is N·m, a hobby servo's tenths of one); CMA-ES's own bound handling keeps candidates
inside. A law whose ``ordered`` pairs must stay ordered (Stribeck's ``fk <= fs``) is searched in its low level
and the excess of the high one over it, so that every candidate is a law the law accepts. The start is the
middle of every range, unless ``start`` (a model) is given: then its every constant, fixed or free, is what
the fit starts from (a free value outside its range is refused, not clipped).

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
import typing
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..actuators.description import Description
from ..errors import ConfigError
from ..friction.extended import MODELS, ExtendedFriction
from ..registry import laws
from .bench import Actuator
from .evaluate import Evaluator
from .logs import MeasuredLog
from .model import BenchModel, write_model

__all__ = ["FitSpace", "space_for", "fit", "law_ranges", "SEARCH_NOTE", "RESTARTS"]

RESTARTS = 2
"""CMA-ES runs after the first in a fit (IPOP): a 1000-evaluation run of M6 costs 6-10 s on 2 cores
(benchmarks/fit_speed.py), so the default spends three."""

SEARCH_NOTE = """The default search ranges are declared with each law's parameters (``param(search=...)``,
:func:`law_ranges`), for a hobby servo's output shaft; an actuator description's ``[search.friction]`` replaces
them by name. ``extended``: BAM's (``bam/model.py``: max_friction_base 0.2, max_load_friction 0.5, the Stribeck
loads 1, the quadratic 0.01, max_viscous_friction 1, alpha 1-10) but for the Stribeck velocity's 0.01 floor
(BAM's 0.1; its published STS3215 M5 and M6 hold 0.075) and alpha's 0.5 (its STS3215 M4 holds 0.87). The others
(assumed: N·m levels around BAM's 0.05-0.1, viscous up to 1 N·m·s/rad against BAM's 0.05-0.08, a bristle
stiffness whose 5 ms explicit step stays stable with the bench's 0.03 kg·m², Karnopp's stick band up to 0.1
rad/s). Not fitted: Tustin (P1's, its levels in N of a linear axis), Walrath and the modified Dahl (their
papers' compensator forms)."""


def law_ranges(cls: type) -> dict[str, tuple[float, float]]:
    """The default search ranges a law class declares (``param(search=(low, high))``), by parameter."""
    return {f.name: tuple(f.metadata["mjf"]["search"]) for f in dataclasses.fields(cls)
            if f.metadata.get("mjf", {}).get("search") is not None}


@dataclasses.dataclass(frozen=True)
class FitSpace:
    """What a fit searches: the law class, its fixed settings, and the free names with their bounds."""

    model: str
    law_class: type
    fixed: dict  # the law's parameters held (e.g. directional, the zero terms of a BAM model)
    names: tuple[str, ...]  # "law.<name>" or "plant.<name>"
    lower: np.ndarray
    upper: np.ndarray
    actuator: Actuator  # the servo's constants not searched (all of them, when it is held)
    ordered: tuple[tuple[str, str], ...] = ()  # (low, high) law pairs searched as "law.<high>-<low>", the excess

    def build(self, x: np.ndarray) -> BenchModel:
        """The model at the (unscaled) point ``x``."""
        law_kw, act_kw = dict(self.fixed), {}
        for n, v in zip(self.names, x.tolist(), strict=True):
            kind, name = n.split(".", 1)
            (law_kw if kind == "law" else act_kw)[name] = float(v)
        for lo, hi in self.ordered:
            law_kw[hi] = law_kw[lo] + law_kw.pop(f"{hi}-{lo}")
        return BenchModel(model=self.model, law=self.law_class(**law_kw),
                          actuator=dataclasses.replace(self.actuator, **act_kw))

    def value(self, m: BenchModel, n: str) -> float:
        """The value of the search coordinate ``n`` at the model ``m``."""
        kind, name = n.split(".", 1)
        if kind == "plant":
            return float(getattr(m.actuator, name))
        for lo, hi in self.ordered:
            if name == f"{hi}-{lo}":
                return float(getattr(m.law, hi)) - float(getattr(m.law, lo))
        return float(getattr(m.law, name))

    def point(self, m: BenchModel, key: str = "--start") -> np.ndarray:
        """The (unscaled) point of a model; a value outside its range is refused (ConfigError)."""
        x = np.array([self.value(m, n) for n in self.names], float)
        for n, v, lo, hi in zip(self.names, x.tolist(), self.lower.tolist(), self.upper.tolist(), strict=True):
            if not lo <= v <= hi:
                raise ConfigError(key, f"a start inside the search range of {n}, [{lo:g}, {hi:g}] (widen it in the "
                                  "actuator description's [search], or start elsewhere)", got=v, has_got=True)
        return x


def _fields(cls: type) -> dict[str, tuple[float | None, float | None]]:
    """The float parameters of a law class and their declared ``(min, max)`` (a law's search range where
    :func:`law_ranges` has none)."""
    hints = typing.get_type_hints(cls)
    out = {}
    for f in dataclasses.fields(cls):
        if hints[f.name] is float:
            meta = f.metadata.get("mjf", {})
            out[f.name] = (meta.get("min"), meta.get("max"))
    return out


def space_for(model: str, description: Description, free: tuple[str, ...] = (), actuator: Actuator | None = None,
              hold_plant: bool = False) -> FitSpace:
    """The search space of a BAM model (``m1`` ... ``m6``) or of a registered law by its scenario name, on the
    servo ``description``: its ``[fit] free`` constants and ``free`` searched in its ``[search]`` ranges, the
    others held at ``actuator`` (default the description's values); with ``hold_plant`` only the law is
    searched."""
    if model in MODELS:
        cls, law_free = ExtendedFriction, MODELS[model]
        fixed = {"directional": model in ("m5", "m6")}  # the terms a model lacks keep their defaults (0)
    elif model in laws:
        cls = laws[model]
        fixed = {}
    else:
        raise ConfigError("--model", "m1 ... m6 or a registered law (" + ", ".join(laws) + ")", got=model,
                          has_got=True)
    bounds = {n: b for n, b in _fields(cls).items()}
    bounds.update({n: b for n, b in law_ranges(cls).items() if n in bounds})
    bounds.update({n: b for n, b in description.friction_search.items() if n in bounds})
    if model not in MODELS:
        law_free = tuple(n for n, (lo, hi) in bounds.items() if lo is not None and hi is not None)
        if not law_free:
            raise ConfigError("--model", f"a law with bounded parameters to fit ({model} has none with both a "
                              "min and a max)", got=model, has_got=True)
    for n in free:
        if n not in description.search:
            raise ConfigError("--free", f"constants of {description.name} with a search range "
                              f"({', '.join(description.search)})", got=n, has_got=True)
    plant = () if hold_plant else tuple(dict.fromkeys((*description.free, *free)))
    ordered = tuple((lo, hi) for lo, hi in getattr(cls, "ordered", ()) if lo in law_free and hi in law_free)
    names, lower, upper = [], [], []
    for n in law_free:
        pair = next(((lo, hi) for lo, hi in ordered if hi == n), None)
        lo, hi = bounds[n]
        names.append(f"law.{n}" if pair is None else f"law.{n}-{pair[0]}")
        lower.append(lo if pair is None else 0.0)
        upper.append(hi)
    for n in plant:
        names.append(f"plant.{n}")
        lower.append(description.search[n][0])
        upper.append(description.search[n][1])
    return FitSpace(model, cls, fixed, tuple(names), np.array(lower, float), np.array(upper, float),
                    actuator if actuator is not None else description.actuator(), ordered)


def fit(logs: list[MeasuredLog], model: str, out: str | Path, *, description: Description, budget: int = 1000,
        seed: int = 1, workers: int = 1, popsize: int | None = None, start: BenchModel | None = None,
        free: tuple[str, ...] = (), progress: Callable[[int, int, float], None] | None = None,
        physics_dt: float | None = None, actuator: Actuator | None = None, executor: str = "local",
        address: str | None = None, restarts: int = RESTARTS) -> BenchModel:
    """CMA-ES of ``model`` on ``logs``: writes ``params.json``, ``history.csv`` and the resumable state into
    ``out``; returns the best model (with its training score).

    Parameters
    ----------
    logs
        The measured logs fitted (:func:`.logs.read_logs`).
    model
        The law and its parameters searched: ``m1`` ... ``m6`` (BAM's forms of the extended law), ``lugre``,
        ``stribeck`` (:func:`space_for`).
    out
        The fit's folder; a folder of the same fit resumes it.
    description
        The servo's actuator description (its firmware, the search ranges of its motor constants).
    budget
        Evaluations (candidates) of each CMA-ES run.
    seed
        CMA-ES's seed: the same seed, logs and budget give the same fit.
    workers, executor, address
        :class:`.evaluate.Evaluator`'s: processes or Ray actors, a cluster's address (the result does not
        depend on them).
    popsize
        CMA-ES's population (default: its own rule for the dimension).
    start
        Start from this model (its constants held where not searched); default: the middle of the ranges.
    free
        Firmware constants searched beside the description's ``[fit] free`` (e.g. ``goal_rate``).
    progress
        Called as ``progress(evaluations done, budget, best MAE in rad)`` after each generation.
    physics_dt
        The bench's physics step (s); default: each log's sample period.
    actuator
        Hold the servo at these constants and search the law alone.
    restarts
        CMA-ES runs after the first, from the same start with the population doubled each time (IPOP-CMA-ES,
        Auger and Hansen 2005) and the next seed; the best of all runs is the fit (``budget * (1 + restarts)``
        evaluations in all).
    """
    import cma

    held = actuator is not None
    base = actuator if held else start.actuator if start is not None else None
    if base is not None and base.name != description.name:
        raise ConfigError("--start", f"a model of the actuator {description.name}", got=base.name, has_got=True)
    space = space_for(model, description, free, base, hold_plant=held)
    if start is not None and space.fixed.get("directional") and isinstance(start.law, ExtendedFriction):
        start = dataclasses.replace(start, law=start.law.as_directional())  # M1-M4 written in M5/M6's form
    if start is not None and not isinstance(start.law, space.law_class):
        raise ConfigError("--start", f"a model of the law {space.law_class.name} (to fit {model})",
                          got=start.law.name, has_got=True)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    span = space.upper - space.lower
    x0 = (space.point(start) - space.lower) / span if start is not None else np.full(len(space.names), 0.5)
    settings = {"model": model, "seed": seed, "popsize": popsize, "physics_dt": physics_dt,
                "logs": [log.name for log in logs], "x0": x0.round(12).tolist(), "names": list(space.names),
                "base": dataclasses.asdict(space.actuator), "held": held,
                "lower": space.lower.tolist(), "upper": space.upper.tolist(), "restarts": restarts}
    key = hashlib.sha1(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]
    state_file, hist_file = out / "fit_state.json", out / "history.csv"
    resumed = _read_history(hist_file) if _state_key(state_file) == key and hist_file.is_file() else []
    if not resumed:
        with open(hist_file, "w", newline="", encoding="utf-8") as f:
            csv.writer(f).writerow(["evaluation", "run", "mae_rad", *space.names])
    best, n_done = (math.inf, None), 0
    total, n_rows = budget * (1 + restarts), len(resumed)  # n_rows: the history's rows (a larger budget appends)
    with Evaluator(logs, workers=workers, physics_dt=physics_dt, executor=executor, address=address) as ev:
        if start is not None:  # the start itself is the first candidate: the fit never ends worse
            if resumed:
                _, e, x = resumed.pop(0)
            else:
                x = space.lower + x0 * span
                e = float(np.mean(ev.maes(space.build(x))))
                _append(hist_file, [[1, 0, repr(e), *[repr(float(v)) for v in x]]])
                _write_state(state_file, key, 1)
                n_rows = 1
            n_done, best = 1, (e, x)
        base_pop = None
        for run in range(1 + restarts):
            opts = {"bounds": [0.0, 1.0], "seed": seed + run, "verbose": -9, "CMA_stds": None}
            if popsize or base_pop:
                opts["popsize"] = (popsize or base_pop) * 2 ** run
            # from a given model, a narrower search around it (0.1 of every range) than from the middle (0.25)
            es = cma.CMAEvolutionStrategy(x0.tolist(), 0.1 if start is not None else 0.25, opts)
            base_pop = base_pop or es.popsize
            done_run = 0
            mine = [r for r in resumed if r[0] == run]
            while done_run < budget:
                xs = es.ask()
                points = [space.lower + np.asarray(z) * span for z in xs]
                if mine:  # resume: the optimiser told the recorded generation again, checked to the last bit
                    got, mine = mine[:len(xs)], mine[len(xs):]
                    if len(got) < len(xs) or any(not np.array_equal(x, r[2]) for x, r in zip(points, got,
                                                                                            strict=True)):
                        raise ConfigError("", "a history.csv this fit's optimiser replays (the folder holds "
                                          "another run's points); remove the folder to start over",
                                          file=str(hist_file))
                    scores = [r[1] for r in got]
                    rows = []
                else:
                    scores = [float(np.mean(r)) for r in ev.maes_many([space.build(x) for x in points])]
                    rows = [[n_rows + i + 1, run, repr(e), *[repr(float(v)) for v in x]]
                            for i, (x, e) in enumerate(zip(points, scores, strict=True))]
                    n_rows += len(rows)
                for x, e in zip(points, scores, strict=True):
                    if e < best[0]:
                        best = (e, x)
                n_done += len(xs)
                done_run += len(xs)
                es.tell(xs, scores)
                if rows:
                    _append(hist_file, rows)
                    _write_state(state_file, key, n_done)
                if progress is not None:
                    progress(n_done, total, best[0])
    m = space.build(best[1])
    extra = f" --free {' '.join(free)}" if free else ""
    m = dataclasses.replace(m, source=f"mjfriction identify fit --model {model} --actuator {description.name} --seed "
                                      f"{seed} --budget {budget} --restarts {restarts}{extra}",
                            training={"logs": [log.name for log in logs], "mae": best[0], "evaluations": n_done,
                                      "seed": seed, "restarts": restarts, "physics_dt": physics_dt,
                                      "free": list(space.names)})
    write_model(out / "params.json", m)
    return m


STATE_FORMAT = 2
"""``fit_state.json``'s format: the fit's settings key and its evaluations; the optimiser itself is not stored but
replayed from ``history.csv`` (``evaluation,run,mae_rad,<names>``, a row a candidate; CMA-ES is deterministic in
its seed and the scores it is told), so the folder holds data only: nothing in it is run."""


def _state_key(path: Path) -> str | None:
    """The settings key of a fit folder's state (None where there is none, or it is not this format)."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return doc.get("key") if isinstance(doc, dict) and doc.get("format") == STATE_FORMAT else None


def _write_state(path: Path, key: str, evaluations: int) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"format": STATE_FORMAT, "key": key, "evaluations": evaluations}) + "\n",
                   encoding="utf-8")
    tmp.replace(path)


def _read_history(hist_file: Path) -> list[tuple[int, float, np.ndarray]]:
    """The recorded evaluations of a fit folder, ``(run, score, point)`` in order; a history that is not this
    format's numbers is refused naming the file."""
    with open(hist_file, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))[1:]
    try:
        return [(int(r[1]), float(r[2]), np.array([float(v) for v in r[3:]])) for r in rows]
    except (IndexError, ValueError):
        raise ConfigError("", "a history.csv of this fit (a row is not numbers); remove the folder to start over",
                          file=str(hist_file)) from None


def _append(hist_file: Path, rows: list[list]) -> None:
    with open(hist_file, "a", newline="", encoding="utf-8") as f:
        csv.writer(f).writerows(rows)
