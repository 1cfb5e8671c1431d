"""Score models on measured logs: every log replayed on the bench, many models in one call.

:class:`Evaluator` holds its logs (on Ray, each actor its share, sent once), so that a fit evaluates thousands of
candidates without sending a log twice. A law the plugin library implements runs on the C bench
(:mod:`.replay`): a whole CMA-ES generation in one call, its lanes (candidate x log) on ``workers`` threads of this
process, or on Ray actors (one CPU each, this machine or a cluster), each its share of the logs. A user's Python
law runs on the reference (:func:`.bench.simulate_logs`), in ``workers`` processes (``spawn``). Each lane is
computed on its own, so the doubles depend neither on the number of workers nor on the executor.
:func:`write_evaluation` writes what ``mjfriction identify evaluate`` promises: ``<name>.csv`` per log
(``timestamp,measured,simulated``, rad, every sample) and ``summary.json``.
"""

from __future__ import annotations

import csv
import json
import multiprocessing
import signal
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from . import replay
from .bench import DIVERGED_MAE, log_mae, simulate_logs
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["Evaluator", "write_evaluation", "summarize", "SUMMARY_SCHEMA_VERSION"]

SUMMARY_SCHEMA_VERSION = 1

_BATCH = 32
"""Models per C bench call (their angles, models x samples doubles, held at once: 46 MB for the STS3215 set)."""


class _Held:
    """A share of the logs and what replays them: in this process, a worker process or a Ray actor."""

    def __init__(self, logs: list[MeasuredLog], physics_dt: float | None):
        self.logs, self.physics_dt = list(logs), physics_dt
        self._bench: replay.Logs | None = None

    @property
    def bench(self) -> replay.Logs:
        if self._bench is None:
            self._bench = replay.Logs(self.logs, self.physics_dt)
        return self._bench

    def _replayed(self, models: list[BenchModel], threads: int):
        """``(angles, n)`` of the C bench for ``models`` in batches of :data:`_BATCH`."""
        for b in range(0, len(models), _BATCH):
            batch = models[b:b + _BATCH]
            yield replay.replay(batch, self.bench, threads)[0], len(batch)

    def simulate(self, models: list[BenchModel], threads: int = 1) -> list[list[np.ndarray]]:
        """Per model, the simulated angles of every held log."""
        if all(replay.kernel_law(m.law) for m in models):
            return [replay.angles(out, self.bench, i) for out, n in self._replayed(models, threads) for i in range(n)]
        return [simulate_logs(self.logs, m.law, m.actuator, physics_dt=self.physics_dt) for m in models]

    def maes(self, models: list[BenchModel], threads: int = 1) -> np.ndarray:
        """Per model, each held log's error (rad, ``len(models) x len(logs)``; :func:`.bench.log_mae`)."""
        if all(replay.kernel_law(m.law) for m in models):
            return np.concatenate([np.zeros((0, len(self.logs)))]
                                  + [replay.maes(out, self.bench, n) for out, n in self._replayed(models, threads)])
        return np.array([[log_mae(lg, q) for lg, q in zip(self.logs, qs, strict=True)]
                         for qs in self.simulate(models)]).reshape(len(models), len(self.logs))


_WORKER: dict = {}


def _init(logs: list[MeasuredLog], physics_dt: float | None) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the pool; a worker does not print a traceback
    _WORKER.clear()
    _WORKER.update(logs=logs, physics_dt=physics_dt)


def _call(method: str, models: list[BenchModel], chunk: list[int]):
    """A worker process's share: ``_Held.simulate`` or ``_Held.maes`` of the logs of ``chunk``."""
    key = tuple(chunk)
    if key not in _WORKER:
        _WORKER[key] = _Held([_WORKER["logs"][i] for i in chunk], _WORKER["physics_dt"])
    return getattr(_WORKER[key], method)(models)


class _Shard(_Held):
    """A Ray actor's share of the logs (held for the evaluator's life)."""

    def run(self, method: str, models: list[BenchModel]):
        return getattr(self, method)(models)


class Evaluator:
    """Simulate a set of logs for any number of models: threads of this process, worker processes or Ray.

    Parameters
    ----------
    logs
        The logs, held for the evaluator's life (on Ray: sent once, each actor its share).
    workers
        Threads of the C bench (a Python law: processes), or with ``executor="ray"`` Ray actors, one CPU each.
    physics_dt
        The bench's physics step (s); default: each log's sample period.
    executor
        ``"local"`` (this process; processes for a Python law) or ``"ray"``.
    address
        A Ray cluster's address (default: a local Ray instance).
    """

    def __init__(self, logs: list[MeasuredLog], workers: int = 1, physics_dt: float | None = None,
                 executor: str = "local", address: str | None = None):
        if workers < 1:
            raise ValueError("workers must be at least 1")
        if executor not in ("local", "ray"):
            raise ValueError(f"executor must be 'local' or 'ray', not {executor!r}")
        self.logs = list(logs)
        self.physics_dt = physics_dt
        self.workers = min(int(workers), max(1, len(self.logs)))
        self._held = _Held(self.logs, physics_dt)
        self._pool = self._ray = None
        self._chunks = [list(range(w, len(self.logs), self.workers)) for w in range(self.workers)]
        if executor == "ray":
            from ..sweep.executors import RayConnection

            self._ray = RayConnection(self.workers, address)
            shard = self._ray.ray.remote(num_cpus=1)(_Shard)
            self._shards = [shard.remote([self.logs[i] for i in c], physics_dt) for c in self._chunks]

    def simulate(self, model: BenchModel) -> list[np.ndarray]:
        """Simulated angles of every log (in the logs' order)."""
        return self._gather("simulate", [model], lambda per_model, c: per_model[0])

    def maes(self, model: BenchModel) -> np.ndarray:
        """Each log's mean absolute error (rad; :func:`.bench.log_mae`)."""
        return self.maes_many([model])[0]

    def maes_many(self, models: list[BenchModel]) -> np.ndarray:
        """Each model's error on each log (rad, ``len(models) x len(logs)``): a CMA-ES generation in one call."""
        if not models:
            return np.zeros((0, len(self.logs)))
        per_log = self._gather("maes", list(models), lambda rows, c: list(np.asarray(rows).T))
        return np.array(per_log).T.reshape(len(models), len(self.logs))

    def _gather(self, method: str, models: list[BenchModel], per_log) -> list:
        """``method`` of every log in the logs' order; ``per_log(result, chunk)``: a share's result as one item
        per log of its chunk."""
        kernel = all(replay.kernel_law(m.law) for m in models)
        if self._ray is None and (kernel or self.workers == 1):
            return per_log(getattr(self._held, method)(models, self.workers), list(range(len(self.logs))))
        if self._ray is not None:
            results = self._ray.ray.get([s.run.remote(method, models) for s in self._shards])
        else:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                                 initializer=_init, initargs=(self.logs, self.physics_dt))
            futures = [self._pool.submit(_call, method, models, c) for c in self._chunks]
            results = [f.result() for f in futures]
        out: list = [None] * len(self.logs)
        for c, r in zip(self._chunks, results, strict=True):
            for i, value in zip(c, per_log(r, c), strict=True):
                out[i] = value
        return out

    def close(self) -> None:
        """Stop the worker processes or Ray actors."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None
        if self._ray is not None:
            for s in self._shards:
                self._ray.ray.kill(s)
            self._ray.close()
            self._ray = None

    def __enter__(self):
        """The evaluator itself (its workers are closed on exit)."""
        return self

    def __exit__(self, *exc):
        """Close the workers (:meth:`close`)."""
        self.close()


def summarize(logs: list[MeasuredLog], maes: np.ndarray, model: BenchModel) -> dict:
    """``summary.json``'s content: the overall MAE (mean over logs), by trajectory type and by log."""
    by_traj: dict[str, list[float]] = {}
    for log, e in zip(logs, maes.tolist(), strict=True):
        by_traj.setdefault(log.trajectory or "(none)", []).append(e)
    return {
        "schema_version": SUMMARY_SCHEMA_VERSION,
        "model": model.model, "law": model.law.name, "source": model.source,
        "convention": "mean over logs of each log's mean |q_sim - q_log| over all its samples (BAM's)",
        "units": {"mae": "rad", "mae_by_trajectory": "rad", "mae_by_log": "rad"},
        "n_logs": len(logs),
        "mae": float(np.mean(maes)),
        "mae_by_trajectory": {k: float(np.mean(v)) for k, v in sorted(by_traj.items())},
        "logs_by_trajectory": {k: len(v) for k, v in sorted(by_traj.items())},
        "mae_by_log": {log.name: float(e) for log, e in zip(logs, maes.tolist(), strict=True)},
        "diverged": [log.name for log, e in zip(logs, maes.tolist(), strict=True) if e == DIVERGED_MAE],
    }


def write_evaluation(out: str | Path, logs: list[MeasuredLog], sims: list[np.ndarray], model: BenchModel) -> dict:
    """``<name>.csv`` per log and ``summary.json`` (and ``summary.md``) into ``out``; returns the summary. A write
    that fails (a full disk) removes what it had written of them, then raises: nothing half-written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        return _write_evaluation(out, logs, sims, model)
    except OSError:
        for name in [f"{log.name}.csv" for log in logs] + ["summary.json", "summary.md"]:
            (out / name).unlink(missing_ok=True)
        raise


def _write_evaluation(out: Path, logs: list[MeasuredLog], sims: list[np.ndarray], model: BenchModel) -> dict:
    for log, q in zip(logs, sims, strict=True):
        with open(out / f"{log.name}.csv", "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["timestamp", "measured", "simulated"])
            w.writerows(zip(log.t.tolist(), log.position.tolist(), q.tolist(), strict=True))
    maes = np.array([log_mae(log, q) for log, q in zip(logs, sims, strict=True)])
    summary = summarize(logs, maes, model)
    # a log whose simulation diverged (NaN from some sample on) is scored DIVERGED_MAE: named, not hidden in a mean
    summary["diverged"] = [log.name for log, q in zip(logs, sims, strict=True) if np.isnan(q).any()]
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    lines = [f"# {model.model} on {len(logs)} logs", "", f"{model.source}", "",
             "| trajectory | logs | MAE (rad) |", "|---|---|---|"]
    counts = summary["logs_by_trajectory"]
    lines += [f"| {k} | {counts[k]} | {v:.4f} |" for k, v in summary["mae_by_trajectory"].items()]
    lines += [f"| **all** | {len(logs)} | **{summary['mae']:.4f}** |", ""]
    (out / "summary.md").write_text("\n".join(lines), encoding="utf-8")
    return summary
