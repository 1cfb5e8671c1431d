"""Run a scenario end to end: build, simulate, log, summarise, plot.

The Python API of the package::

    from mjfriction import run_scenario
    res = run_scenario("scenarios/<name>.toml", overrides=["plant.<param>=2"])
    res.signal("/state/true", "<signal>")     # numpy array
    res.summary["max_abs_error_tail"]
"""

from __future__ import annotations

import contextlib
import functools
import json
import time
from dataclasses import dataclass, field
from importlib import metadata as importlib_metadata
from pathlib import Path

import numpy as np

from . import registry
from .analysis.metrics import rounded, summarize
from .controllers import build_controller
from .disturbance import Disturbance
from .errors import DivergenceError
from .loop import run_loop
from .observers import build_observer
from .paths import check_output_dir, output_lock
from .scenario import Scenario, load_scenario, variant
from .sensors import Sensors
from .sinks.mcap_sink import McapSink
from .sinks.recorder import Recorder, RunData
from .stopping import StopFlag

__all__ = ["RunResult", "run_scenario", "run_study", "read_run", "versions", "RUN_FILES"]

RUN_FILES = ("run.mcap", "run.rrd", "summary.json", "plot.png")
"""The files a run writes into its folder (a reused folder is emptied of them first)."""


@dataclass
class RunResult:
    """What a run leaves: status, logged signals, metrics and the files written."""

    scenario: Scenario
    out_dir: Path | None
    data: RunData
    summary: dict
    status: str  # "ok" | "diverged" | "interrupted"
    message: str = ""
    files: dict[str, Path] = field(default_factory=dict)
    stopped_by: str | None = None  # SIGINT/SIGTERM received during the run or its post-processing (the command stops)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def signal(self, topic: str, name: str) -> np.ndarray:
        """Logged signal ``name`` of group ``topic`` (e.g. ``"/state/true", "x"``)."""
        return self.data.signals[topic][name]

    def to_dataframe(self, topic: str | None = None):
        """The logged signals as a ``pandas.DataFrame`` (:meth:`~mjfriction.sinks.recorder.RunData.to_dataframe`)."""
        return self.data.to_dataframe(topic)

    def plot(self, path: str | Path | None = None):
        """The run's standard plot: a ``matplotlib.figure.Figure`` (no pyplot, no backend touched), or the PNG
        written to ``path``."""
        from .analysis.plots import plot_run

        return plot_run(self.data, path, self.scenario.info.figure or self.scenario.info.name, self.scenario.contract)


def read_run(path: str | Path) -> RunData:
    """A recorded run back as arrays: a run folder (its ``run.mcap``) or an ``.mcap`` file (a truncated one
    too: what was complete). ``data.signals[topic][name]``, ``data.units``, ``data.metadata`` (the resolved
    scenario, versions, status); ``data.to_dataframe()``."""
    from .sinks.mcap_sink import read_mcap

    p = Path(path)
    if p.is_dir():
        p = p / "run.mcap"
    if not p.is_file():
        raise FileNotFoundError(f"{path}: expected a run folder holding run.mcap, or an .mcap file")
    return read_mcap(p)


def versions() -> dict[str, str]:
    """Versions of the package and of the libraries a run depends on (read once per process)."""
    return dict(_versions())


@functools.lru_cache(maxsize=1)
def _versions() -> dict[str, str]:
    out = {}
    for dist in ("mjfriction", "mujoco", "numpy", "scipy", "mcap", "rerun-sdk", "control", "dm-control"):
        try:
            out[dist] = importlib_metadata.version(dist)
        except importlib_metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def run_scenario(scenario: str | Path | Scenario, overrides=(), *, set=None,  # noqa: A002 - the API's name
                 out: str | Path | None = None, out_dir: str | Path | None = None,
                 write: bool | None = None, progress: bool = False, handle_signals: bool = True,
                 plant=None) -> RunResult:
    """Run a scenario.

    Parameters
    ----------
    scenario
        Name of a shipped scenario (see ``mjfriction list``), path of a TOML scenario, or a
        loaded :class:`~mjfriction.scenario.Scenario`.
    overrides
        ``key.path=value`` strings (as ``mjfriction run --set``).
    set
        ``{"key.path": value}`` overrides with Python values (``{"plant.mass": 2.0}``), after ``overrides``.
    out, out_dir
        Output folder (the same; ``out`` is the short name). Files are written only when one is given or
        ``write=True`` (then to ``runs/<scenario name>`` by default); otherwise everything stays in memory.
    write
        Write the output files (MCAP, Rerun, summary, plots, as the scenario's
        ``[outputs]`` say); default: whether an output folder is given.
    progress
        Show a progress bar on stderr.
    handle_signals
        Turn SIGINT and SIGTERM into a clean stop at the next control period
        (status ``"interrupted"``, logs finished, a second signal deferred
        until the files are written); sweep workers pass ``False`` and leave
        signals to their executor.
    plant
        Run on this plant instead of building the scenario's (it must take
        the same commands and expose the same signals, e.g. a twin of the
        plant built on another MuJoCo actuator); it is
        reset first and closed at the end.

    Returns
    -------
    RunResult
        With ``status`` ``"ok"``, ``"diverged"`` or ``"interrupted"``; the
        signals logged up to the end or the stop are in ``data``.

    Raises
    ------
    ConfigError
        For bad input (nothing is written then).
    """
    if out is not None and out_dir is not None and Path(out) != Path(out_dir):
        raise TypeError("run_scenario: give the output folder as out or as out_dir, not both")
    out_dir = out if out is not None else out_dir
    if write is None:
        write = out_dir is not None
    if isinstance(scenario, Scenario):
        if overrides or set:
            raise TypeError("run_scenario: overrides apply to a scenario file or name, not to a loaded Scenario")
        sc = scenario
    else:
        sc = load_scenario(scenario, overrides, set)
    out = Path(out_dir) if out_dir is not None else Path("runs") / sc.info.name
    if write:
        check_output_dir(out)
    if plant is None:
        plant = sc.build_plant()
    else:
        plant.reset()
    files: dict[str, Path] = {}
    lock = contextlib.ExitStack()
    # From here to the end, SIGINT/SIGTERM only set a flag: the loop stops at the next period boundary and
    # the files are finished; a second signal is deferred (stopping.StopFlag).
    stop = lock.enter_context(StopFlag(handle_signals))
    try:
        T = sc.run.control_period
        available = plant.contract.signal_units
        sensor_params = {n: sc.sensors.get(n) or Sensors.default() for n in available}
        controller = build_controller(sc.controller_type, sc.controller, plant, T,
                                      {n: sp.quantization for n, sp in sensor_params.items()},
                                      sc.run.input_delay)
        observer = build_observer(sc.observer_type, sc.observer, plant, T)
        sensors = Sensors(sensor_params, np.random.default_rng(sc.run.seed))
        sinks = []
        meta = {"scenario": {"file": sc.path, "resolved_json": sc.resolved_json()},
                "versions": versions()}
        built = controller.report()
        if built:  # e.g. gains the controller tuned itself
            meta["controller"] = {k: repr(float(v)) if isinstance(v, float) else str(v) for k, v in built.items()}
        if write:
            lock.enter_context(output_lock(out))  # a second writer of this folder is refused (exit 2)
            for stale in RUN_FILES:  # a reused folder keeps nothing of the previous run
                (out / stale).unlink(missing_ok=True)
            if sc.outputs.mcap:
                files["mcap"] = out / "run.mcap"
                sinks.append(McapSink(files["mcap"], meta, flush_every=sc.outputs.flush_every,
                                      attachments=_attachments(sc, plant)))
        rec = Recorder(plant, sensors, controller, observer, sinks,
                       capacity=sc.run.n_control // sc.run.log_every + 1, batch=sc.outputs.flush_every)
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=sc.run.n_control, unit="step", desc=sc.info.name, mininterval=0.5, leave=False, disable=None)
            step_every = max(1, sc.run.n_control // 200)

            def prog(k):
                if k % step_every == 0 or k == sc.run.n_control:
                    bar.n = k
                    bar.refresh()
        else:
            prog = None
        status, message = "ok", ""
        t0 = time.perf_counter()
        try:
            disturbance = Disturbance(sc.disturbance, plant, T) if sc.disturbance is not None else None
            run_loop(plant, controller, observer, sensors, sc.reference, sc.run, rec, prog, stop, disturbance,
                     sc.limits)
            if stop:
                status, message = "interrupted", f"run interrupted by {stop.signal_name} at t = {plant.time:.6g} s"
        except DivergenceError as e:
            status, message = "diverged", str(e)
        except KeyboardInterrupt:  # signals not handled here (handle_signals=False): the caller's choice
            status, message = "interrupted", f"run interrupted by SIGINT at t = {plant.time:.6g} s"
        finally:
            wall = time.perf_counter() - t0
            if bar is not None:
                bar.close()
            for s in sinks:
                s.add_metadata("run", {"status": status, "message": message, "wall_time_s": f"{wall:.6f}"})
            rec.close()
        data = rec.data(meta)
        metrics, windows = summarize(data, sc.analysis, plant.contract.coordinates)
        summary = {"scenario": sc.info.name, "status": status, "message": message,
                   "simulated_s": plant.time, "wall_time_s": round(wall, 4),
                   "realtime_factor": round(plant.time / wall, 3) if wall > 0 else None,
                   "mujoco_warnings": plant.warnings(), **({"controller": built} if built else {}), **metrics,
                   **rounded(registry.paper_metrics(data, sc.analysis, windows))}
        if write:
            files["summary"] = out / "summary.json"
            files["summary"].write_text(json.dumps(summary, indent=2) + "\n")
            if sc.outputs.rerun:  # rerun and matplotlib are imported where they are used (1.4 s of start-up)
                from .sinks import rerun_sink
                files["rerun"] = out / "run.rrd"
                rerun_sink.write_rerun(data, files["rerun"], application_id="mjfriction")
            if sc.outputs.plots and len(data.signals.get("/state/true", {}).get("t", [])):
                from .analysis.plots import plot_run
                files["plot"] = plot_run(data, out / "plot.png", sc.info.figure or sc.info.name, plant.contract)
        return RunResult(scenario=sc, out_dir=out if write else None, data=data, summary=summary,
                         status=status, message=message, files=files, stopped_by=stop.signal_name)
    finally:
        plant.close()
        lock.close()


def _attachments(sc: Scenario, plant) -> list[tuple[str, str, bytes]]:
    """The MCAP's attachments: the MJCF as compiled, the scenario file as given and as resolved."""
    out = []
    xml = getattr(plant, "mjcf_xml", None)
    if xml is not None:
        out.append(("model.xml", "application/xml", xml().encode()))
    src = Path(sc.path)
    if src.is_file():
        out.append(("scenario.toml", "application/toml", src.read_bytes()))
    out.append(("scenario.resolved.json", "application/json", sc.resolved_json().encode()))
    return out


def run_study(scenario: str | Path | Scenario, overrides=(), *, out_dir: str | Path | None = None,
              write: bool = True, progress: bool = False) -> list[RunResult]:
    """Run every variant of a scenario's ``[study]`` (one sub-folder each) and overlay them; the CLI's ``run``
    (it writes by default, to ``runs/<scenario name>``)."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, overrides)
    if sc.study is None:
        return [run_scenario(sc, out_dir=out_dir, write=write, progress=progress)]
    out = Path(out_dir) if out_dir is not None else Path("runs") / sc.info.name
    results = []
    with contextlib.ExitStack() as lock:
        if write:
            check_output_dir(out)
            lock.enter_context(output_lock(out))
            for stale in ("study.png", "study.json"):
                (out / stale).unlink(missing_ok=True)
        for v in sc.study.values:
            sub = variant(sc, v)
            results.append(run_scenario(sub, out_dir=out / f"{sc.study.key}={v:g}", write=write, progress=progress))
            if results[-1].stopped_by or results[-1].status == "interrupted":  # the first signal stops the study
                return results
        if write and sc.outputs.plots:
            from .analysis.plots import plot_study
            labels = [(sc.study.label or (sc.study.key + " = {}")).replace("{}", f"{v:g}") for v in sc.study.values]
            plot_study([r.data for r in results], labels, out / "study.png", sc.info.figure or sc.info.name,
                       sc.contract)
            (out / "study.json").write_text(json.dumps({f"{sc.study.key}={v:g}": r.summary for v, r in
                                                        zip(sc.study.values, results)}, indent=2) + "\n")
    return results
