"""Run a sweep: skip finished runs, execute the rest, record rows as they finish.

::

    from mjfriction.sweep import load_sweep, run_sweep
    res = run_sweep(load_sweep("scenarios/<sweep>.toml"), workers=2)
    res.rows          # one dict per recorded run, sorted by index
    res.status        # "complete" | "interrupted"

The output folder holds ``sweep.json`` (what the sweep is, its fingerprint),
``results.csv`` (the table of record, appended as runs finish),
``results.parquet``, ``summary.csv``/``summary.md`` (per point, over seeds),
the plots, and ``runs/<index>_<run_id>/`` for runs with logs.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from .. import registry
from ..analysis.sweep_plots import plot_line, plot_map
from ..errors import ConfigError
from ..paths import check_output_dir, output_lock
from ..run.stopping import StopFlag
from .executors import check_executor_args, make_executor
from .results import ResultsFile, columns, recorded_rows, write_parquet, write_summary
from .spec import Sweep

__all__ = ["SweepResult", "run_sweep"]


@dataclass
class SweepResult:
    """What :func:`run_sweep` returns: the rows recorded, the status, what this call ran, the files."""

    sweep: Sweep
    out_dir: Path
    status: str  # "complete" | "interrupted"
    rows: list[dict]
    ran: int  # runs executed by this invocation
    skipped: int  # runs found finished (resume)
    wall_s: float
    files: dict[str, Path] = field(default_factory=dict)
    stopped_by: str | None = None  # "SIGINT" or "SIGTERM" when a signal stopped the sweep

    @property
    def failed(self) -> list[dict]:
        """The rows whose run did not end ``"ok"``."""
        return [r for r in self.rows if r["status"] != "ok"]


def _check_folder(sweep: Sweep, out: Path) -> None:
    meta = out / "sweep.json"
    if meta.exists():
        try:
            got = json.loads(meta.read_text(encoding="utf-8"))
            fp = got.get("fingerprint") if isinstance(got, dict) else None
        except (json.JSONDecodeError, UnicodeDecodeError):
            fp = None
        if fp != sweep.fingerprint:
            raise ConfigError("--out", f"a folder of this sweep (it holds results of another sweep, fingerprint {fp}, "
                              f"this one is {sweep.fingerprint}; use another --out or remove it)", file=str(out))
    elif (out / "results.csv").exists():
        raise ConfigError("--out", "a folder of this sweep (results.csv without sweep.json)", file=str(out))


def run_sweep(sweep: Sweep, *, executor: str = "local", workers: int | None = None, address: str | None = None,
              out_dir: str | Path | None = None, progress: bool = True, max_runs: int | None = None) -> SweepResult:
    """Run (or resume) ``sweep``.

    Parameters
    ----------
    sweep
        The sweep (:func:`~mjfriction.sweep.spec.load_sweep`).
    executor
        ``"local"`` (worker processes on this machine) or ``"ray"``.
    workers
        Parallel runs (default: the CPUs of the machine or cluster).
    address
        Ray cluster address (default: start a local Ray instance).
    out_dir
        Output folder (default ``runs/<sweep name>``). Rerunning into the same
        folder resumes: recorded runs are neither lost nor redone.
    max_runs
        Stop after this many new runs (status ``"interrupted"``), as if killed.
    progress
        Show progress on stderr: a bar on a terminal, a line per tenth of the sweep elsewhere.

    A run that fails (diverged, invalid value, error) is recorded with its
    status and message and the sweep goes on. Ctrl-C or SIGTERM stops the
    sweep; every finished run stays recorded.
    """
    check_executor_args(executor, workers, address)
    out = check_output_dir(Path(out_dir) if out_dir is not None else Path("runs") / sweep.name)
    _check_folder(sweep, out)  # before the lock file is written into a folder that is not this sweep's
    with output_lock(out):  # a second sweep into this folder is refused (it would run every point twice)
        return _run_locked(sweep, out, executor, workers, address, progress, max_runs)


def _run_locked(sweep: Sweep, out: Path, executor: str, workers: int | None, address: str | None, progress: bool,
                max_runs: int | None) -> SweepResult:
    from ..run.runner import versions

    cols = columns(sweep)
    done = {r["run_id"] for r in recorded_rows(out / "results.csv", cols)}
    todo = [t for t in sweep.tasks if t.run_id not in done]
    skipped = len(sweep.tasks) - len(todo)
    if max_runs is not None:
        todo = todo[:max_runs]
    files = {"results": out / "results.csv", "sweep": out / "sweep.json"}
    t0 = time.perf_counter()
    status, ran = "complete", 0
    bar = None
    ex = None
    results = None
    # SIGINT/SIGTERM from here to the end set a flag that the executor reads while it waits (every
    # executors.POLL_S): no exception lands inside a write; runs in flight are abandoned (redone on
    # resume); the summary and plots of the recorded runs are still written; a second signal is deferred.
    with StopFlag() as stop:
        try:
            if todo:  # started before anything is written: a cluster that cannot be joined leaves no files
                ex = make_executor(executor, sweep.base_raw, sweep.base.path, sweep.info.metrics,
                                   str(out / "runs"), workers=workers, address=address)
            if not stop:
                (out / "sweep.json").write_text(json.dumps({
                    "name": sweep.name, "file": sweep.path, "fingerprint": sweep.fingerprint,
                    "runs": len(sweep.tasks), "limit": sweep.limit, "axis_overrides": list(sweep.axis_overrides),
                    "columns": cols, "definition": sweep.describe(),
                    "versions": versions()}, indent=2, default=str) + "\n")
                results = ResultsFile(out / "results.csv", cols)
            if todo and results is not None:
                nfail = sum(r["status"] != "ok" for r in results.rows)
                if progress:  # a bar on a terminal, a line per tenth of the sweep elsewhere
                    from ..run.progress import Progress
                    bar = Progress(len(sweep.tasks), sweep.name, unit="runs", initial=skipped)
                for row in ex.run(todo, stop):
                    if row["status"] == "interrupted":
                        status = "interrupted"
                        continue
                    results.append(row)
                    ran += 1
                    nfail += row["status"] != "ok"
                    if bar is not None:
                        bar.update(1, postfix=f"{nfail} failed")
                if not stop:
                    ex.finish()
                    ex = None
            if stop or (max_runs is not None and skipped + ran < len(sweep.tasks)):
                status = "interrupted"
        except KeyboardInterrupt:  # no stop flag outside the main thread: Ctrl-C then raises
            status = "interrupted"
        finally:
            if ex is not None:
                ex.close()
            if bar is not None:
                bar.close()
            if results is not None:
                results.close()
        if results is None:  # stopped while the executor started: nothing was written
            return SweepResult(sweep=sweep, out_dir=out, status="interrupted", rows=[], ran=0, skipped=skipped,
                               wall_s=time.perf_counter() - t0, files={}, stopped_by=stop.signal_name)
        rows = sorted(results.rows, key=lambda r: r["index"])
        pq = write_parquet(rows, cols, out / "results.parquet")
        if pq is not None:
            files["parquet"] = pq
        if rows:
            files["summary_csv"], files["summary_md"] = write_summary(rows, sweep, out)
            files.update(_plots(sweep, rows, out))
            if sweep.info.report:
                files.update(registry.reports.get(sweep.info.report)(rows, sweep, out))
    return SweepResult(sweep=sweep, out_dir=out, status=status, rows=rows, ran=ran, skipped=skipped,
                       wall_s=time.perf_counter() - t0, files=files, stopped_by=stop.signal_name)


def _metric_units(sweep: Sweep) -> dict[str, tuple[str, str]]:
    """Unit and meaning of each collected metric, its coordinate's or joint's unit filled in from the plant."""
    return registry.metric_units(sweep.info.metrics, sweep.base.contract)


def _plots(sweep: Sweep, rows: list[dict], out: Path) -> dict[str, Path]:
    axes = {k: a for a in sweep.axes for k in a.names}
    units = {k: sweep.unit(k) for k in axes}
    files = {}
    metric_units = _metric_units(sweep)
    for i, p in enumerate(sweep.plots):
        title = sweep.info.figure or sweep.name
        path = out / f"plot_{i}_{p.kind}_{p.metric}.png"
        log_x = axes[p.x].scale == "log" or axes[p.x].sample == "loguniform"
        if p.kind == "line":
            files[f"plot_{i}"] = plot_line(rows, p.x, p.metric, path, title, group=p.group, log_x=log_x,
                                             units=units, metric_units=metric_units)
        else:
            log_y = axes[p.y].scale == "log" or axes[p.y].sample == "loguniform"
            files[f"plot_{i}"] = plot_map(rows, p.x, p.y, p.metric, path, title, log_x=log_x, log_y=log_y,
                                          regime=p.regime and "regime" in sweep.info.metrics, units=units,
                                          metric_units=metric_units)
    return files
