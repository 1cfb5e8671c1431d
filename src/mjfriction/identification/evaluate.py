"""Score a model on measured logs: every log replayed on the bench (:mod:`.bench`), in worker processes.

:class:`Evaluator` keeps its logs in its workers (sent once), so that a fit evaluates thousands of
candidates without sending a log twice: local worker processes (``spawn``) or Ray actors, one CPU each, on
this machine or a cluster. Each log is simulated on its own, so the doubles depend neither on the number
of workers nor on the executor. :func:`write_evaluation` writes what ``mjfriction identify evaluate`` promises:
``<name>.csv`` per log (``timestamp,measured,simulated``, rad, every sample) and ``summary.json``.
"""

from __future__ import annotations

import csv
import json
import multiprocessing
import signal
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from .bench import DIVERGED_MAE, log_mae, simulate_logs
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["Evaluator", "write_evaluation", "summarize", "SUMMARY_SCHEMA_VERSION"]

SUMMARY_SCHEMA_VERSION = 1

_LOGS: list[MeasuredLog] = []


def _init(logs: list[MeasuredLog]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the pool; a worker does not print a traceback
    _LOGS[:] = logs


def _run(indices: list[int], model: BenchModel, physics_dt: float | None) -> list[tuple[int, np.ndarray]]:
    qs = simulate_logs([_LOGS[i] for i in indices], model.law, model.actuator, physics_dt=physics_dt)
    return list(zip(indices, qs, strict=True))


def _run_maes(indices: list[int], model: BenchModel, physics_dt: float | None) -> list[tuple[int, float]]:
    """:func:`_run` scored in the worker: only the errors travel back (a fit's evaluations)."""
    return [(i, log_mae(_LOGS[i], q)) for i, q in _run(indices, model, physics_dt)]


class _Shard:
    """A Ray actor's share of the logs (held for the evaluator's life)."""

    def __init__(self, logs: list[MeasuredLog]):
        _init(logs)

    def run(self, fn, indices: list[int], model: BenchModel, physics_dt: float | None) -> list:
        return fn(indices, model, physics_dt)


class Evaluator:
    """Simulate a set of logs for any number of models, in worker processes or on Ray.

    Parameters
    ----------
    logs
        The logs, sent once to the workers and held there.
    workers
        Processes (1: in this process), or with ``executor="ray"`` Ray actors, one CPU each.
    physics_dt
        The bench's physics step (s); default: each log's sample period.
    executor
        ``"local"`` (worker processes, ``spawn``) or ``"ray"``.
    address
        A Ray cluster's address (default: a local Ray instance).
    """

    def __init__(self, logs: list[MeasuredLog], workers: int = 1, physics_dt: float | None = None,
                 executor: str = "local", address: str | None = None):
        if workers < 1:
            raise ValueError("workers must be at least 1")
        self.logs = list(logs)
        self.physics_dt = physics_dt
        self.workers = min(int(workers), max(1, len(self.logs)))
        self._pool = self._ray = None
        self._chunks = [list(range(w, len(self.logs), self.workers)) for w in range(self.workers)]
        if executor == "ray":
            from ..sweep.executors import RayConnection

            self._ray = RayConnection(self.workers, address)
            ray = self._ray.ray
            shard = ray.remote(num_cpus=1)(_Shard)
            self._shards = [shard.remote([self.logs[i] for i in c]) for c in self._chunks]
            # each actor holds its chunk's logs: its indices are positions in that chunk
        elif executor != "local":
            raise ValueError(f"executor must be 'local' or 'ray', not {executor!r}")
        elif self.workers > 1:
            self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_init, initargs=(self.logs,))

    def simulate(self, model: BenchModel) -> list[np.ndarray]:
        """Simulated angles of every log (in the logs' order)."""
        if self._pool is None and self._ray is None:
            return simulate_logs(self.logs, model.law, model.actuator, physics_dt=self.physics_dt)
        return self._gather(_run, model)

    def maes(self, model: BenchModel) -> np.ndarray:
        """Each log's mean absolute error (rad; :func:`.bench.log_mae`)."""
        if self._pool is None and self._ray is None:
            return np.array([log_mae(log, q) for log, q in zip(self.logs, self.simulate(model), strict=True)])
        return np.array(self._gather(_run_maes, model), float)

    def _gather(self, fn, model: BenchModel) -> list:
        out: list = [None] * len(self.logs)
        if self._ray is not None:
            ray = self._ray.ray
            refs = [s.run.remote(fn, list(range(len(c))), model, self.physics_dt)
                    for s, c in zip(self._shards, self._chunks, strict=True)]
            for c, rows in zip(self._chunks, ray.get(refs), strict=True):
                for j, value in rows:
                    out[c[j]] = value
            return out
        futures = [self._pool.submit(fn, c, model, self.physics_dt) for c in self._chunks if c]
        for f in futures:
            for i, value in f.result():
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
    """``<name>.csv`` per log and ``summary.json`` (and ``summary.md``) into ``out``; returns the summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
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
