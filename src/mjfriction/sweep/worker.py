"""One run of a sweep, as executed in a worker process (local pool or Ray).

The worker gets the base scenario as a parsed dict (not a path), so a remote
Ray node needs only the installed package, not the sweep's files. It never
raises for a bad run: the row it returns says what happened.
"""

from __future__ import annotations

import copy
import time
import traceback
from pathlib import Path

from ..errors import ConfigError, RunFailed, where_raised
from ..run.scenario import apply_override, validate_raw
from .spec import Task

__all__ = ["STATUSES", "execute", "task_row", "worker_versions"]

STATUSES = ("ok", "diverged", "invalid", "error", "interrupted")
"""Row status: ok; diverged (the run stopped, message says when); invalid (a
swept value out of range for the model); error (an unexpected exception,
message has it); interrupted (not recorded: redone on resume)."""


def task_row(task: Task, status: str = "ok", message: str = "") -> dict:
    """The identifying columns of a task's row (index, run_id, axis values, seed) with a status."""
    return {"index": task.index, "run_id": task.run_id, **dict(task.overrides), "seed": task.seed,
            "status": status, "message": message, "run_wall_s": 0.0, "log_dir": ""}


def execute(task: Task, base_raw: dict, base_path: str, metrics: tuple[str, ...], log_root: str | None) -> dict:
    """Run ``task`` and return its result row (metrics missing from the run are ``None``)."""
    t0 = time.perf_counter()
    row = task_row(task)
    values = {m: None for m in metrics}
    try:
        raw = copy.deepcopy(base_raw)
        for k, v in task.overrides:
            apply_override(raw, k, v)
        apply_override(raw, "run.seed", task.seed)
        try:
            sc = validate_raw(raw, base_path)
        except ConfigError as e:
            row.update(status="invalid", message=f"{task.label()}: {e}")
        else:
            from ..run.runner import run_scenario

            out = Path(log_root) / f"{task.index:06d}_{task.run_id}" if (task.log and log_root) else None
            try:
                res = run_scenario(sc, out_dir=out, write=out is not None, progress=False, handle_signals=False)
            except ConfigError as e:  # refused when built (e.g. parameters MuJoCo cannot compile)
                row.update(status="invalid", message=f"{task.label()}: {e}")
            except RunFailed as e:  # a part raised: its message has the file:line, the log is kept
                res = e.result
                row.update(status=res.status, message=f"{task.label()}: {res.message}",
                           log_dir=str(out) if out is not None else "")
                for m in metrics:
                    values[m] = _scalar(res.summary.get(m))
            else:
                row.update(status=res.status, message=res.message, log_dir=str(out) if out is not None else "")
                for m in metrics:
                    values[m] = _scalar(res.summary.get(m))
    except KeyboardInterrupt:
        row.update(status="interrupted", message="interrupted")
    except Exception as e:  # noqa: BLE001 - a sweep records every failure and goes on
        tb = traceback.format_exception_only(type(e), e)[-1].strip()
        row.update(status="error", message=f"{task.label()}: {tb} ({where_raised(e)})")
    row["run_wall_s"] = round(time.perf_counter() - t0, 6)
    row.update(values)
    return row


def _scalar(v):
    """A metric as one table cell: counts of a dict are summed (``mujoco_warnings``), others kept."""
    if isinstance(v, dict):
        return int(sum(v.values()))
    return v


def worker_versions() -> dict[str, str]:
    """Versions seen by a worker (the driver refuses a cluster whose versions differ)."""
    from ..run.runner import versions

    return versions()
