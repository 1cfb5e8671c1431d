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

from .. import registry
from ..analysis.metrics import rounded, summarize
from ..controllers import build_controller
from ..errors import ConfigError, DivergenceError, RunFailed, disk_full, where_raised
from ..observers import build_observer
from ..paths import OutputFolder
from ..sinks.mcap_sink import McapSink
from ..sinks.record import RunData
from .disturbance import Disturbance
from .loop import LoopParts, run_loop
from .recorder import Recorder
from .scenario import Scenario, load_scenario, validate_raw, variant
from .sensors import Sensors
from .stopping import StopFlag

__all__ = ["RunResult", "run_scenario", "run_study", "read_run", "run_contract", "versions", "RUN_FILES",
           "SUMMARY_SCHEMA_VERSION", "plant_constants"]

SUMMARY_SCHEMA_VERSION = 1
"""Version of ``summary.json``'s layout (docs/logging.md lists its keys and units)."""

RUN_FILES = ("run.mcap", "run.npz", "run.rrd", "summary.json", "plot.png")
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
        """Whether the run ended with status ``"ok"``."""
        return self.status == "ok"

    def signal(self, topic: str, name: str) -> np.ndarray:
        """Logged signal ``name`` of group ``topic`` (e.g. ``"/state/true", "x"``)."""
        return self.data.signals[topic][name]

    def to_dataframe(self, topic: str | None = None):
        """The logged signals as a ``pandas.DataFrame`` (:meth:`~mjfriction.sinks.record.RunData.to_dataframe`)."""
        return self.data.to_dataframe(topic)

    def plot(self, path: str | Path | None = None):
        """The run's standard plot: a ``matplotlib.figure.Figure`` (no pyplot, no backend touched), or the PNG
        written to ``path``."""
        from ..analysis.plots import plot_run

        return plot_run(self.data, path, self.scenario.info.figure or self.scenario.info.name, self.scenario.contract)


def read_run(path: str | Path) -> RunData:
    """A recorded run back as arrays: ``data.signals[topic][name]``, ``data.units``, ``data.metadata`` (the
    resolved scenario, versions, status); ``data.to_dataframe()``.

    Parameters
    ----------
    path
        A run folder (its ``run.mcap``) or an ``.mcap`` file (a truncated one too: what was complete). Where
        the run's column sidecar ``run.npz`` lies beside the MCAP and matches it, it is read instead
        (milliseconds against seconds; :mod:`mjfriction.sinks.columns`).
    """
    from ..sinks.columns import read_columns
    from ..sinks.mcap_sink import read_mcap

    p = Path(path)
    if p.is_dir():
        p = p / "run.mcap"
    if not p.is_file():
        raise FileNotFoundError(f"{path}: expected a run folder holding run.mcap, or an .mcap file")
    fast = read_columns(p)  # the column sidecar run.npz, where it matches this MCAP (sinks/columns.py)
    return fast if fast is not None else read_mcap(p)


def run_contract(data: RunData):
    """The plant contract of a recorded run, rebuilt from the resolved scenario in its metadata (what
    :func:`mjfriction.analysis.plots.plot_run` labels its coordinates by); None where the log has none, or
    one this version cannot validate (an older or foreign log)."""
    resolved = data.metadata.get("scenario", {}).get("resolved_json")
    if not resolved:
        return None
    try:
        return validate_raw(_without_nulls(json.loads(resolved)), "run metadata").contract
    except (ConfigError, ValueError):
        return None


def _without_nulls(d: dict) -> dict:
    """The resolved scenario without the keys a scenario file does not take (``null`` values)."""
    return {k: (_without_nulls(v) if isinstance(v, dict) else v) for k, v in d.items() if v is not None}


def versions() -> dict[str, str]:
    """Versions of the package and of the libraries a run depends on (read once per process)."""
    return dict(_versions())


@functools.lru_cache(maxsize=1)
def _versions() -> dict[str, str]:
    out = {}
    for dist in ("mjfriction", "mujoco", "numpy", "scipy", "mcap", "foxglove-sdk", "rerun-sdk", "control",
                 "dm-control"):
        try:
            out[dist] = importlib_metadata.version(dist)
        except importlib_metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def run_scenario(scenario: str | Path | Scenario, overrides=(), *, set=None,  # noqa: A002 - the API's name
                 out: str | Path | OutputFolder | None = None, out_dir: str | Path | OutputFolder | None = None,
                 write: bool | None = None, progress: bool = False, handle_signals: bool = True,
                 plant=None, live=None, file_worker=None) -> RunResult:
    """Run a scenario: build its parts, simulate, write the files.

    Parameters
    ----------
    scenario
        Name of a shipped scenario (see ``mjfriction list``), path of a TOML scenario, or a
        loaded :class:`~mjfriction.run.scenario.Scenario`.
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
    live
        A :class:`~mjfriction.sinks.live.LiveView` (Foxglove's WebSocket server) that gets the same channels
        and messages as ``run.mcap`` while the run goes (paced to the wall clock if it is ``realtime``).
    file_worker
        A :class:`~mjfriction.sinks.file_worker.FileWorker` (a second process) that writes ``run.mcap``
        beside the loop (but with ``live``), then the Rerun recording and the plot while this process
        writes the summary: the same files (the CLI's ``run`` uses one where the machine has two cores).
    handle_signals
        Turn SIGINT and SIGTERM into a clean stop at the next control period
        (status ``"interrupted"``, logs finished, a second signal deferred
        until the files are written); sweep workers pass ``False`` and leave
        signals to their executor.
    plant
        Run on this plant instead of building the scenario's: the one ``load_scenario(..., with_plant=True)``
        returns (the model compiled once), or a twin that takes the same commands and exposes the same
        signals (e.g. built on another MuJoCo actuator). It is opened (served, reset) first and closed at the
        end.

    Returns
    -------
    RunResult
        With ``status`` ``"ok"``, ``"diverged"`` or ``"interrupted"``; the
        signals logged up to the end or the stop are in ``data``.

    Raises
    ------
    ConfigError
        For bad input (nothing is written then).
    RunFailed
        A part raised (or called ``sys.exit``) during the run: the log, ``summary.json`` (status ``"error"``, the
        exception, its ``file:line`` and traceback) and the files were finished first; ``.result`` and
        ``.log_dir`` give them, the part's exception is the ``__cause__``.
    """
    sc, folder, compiled = _load(scenario, overrides, set, out, out_dir, write)
    plant = plant if plant is not None else compiled if compiled is not None else sc.build_plant()
    plant.open()  # served and reset (a plant the validation compiled and closed, or one given)
    with contextlib.ExitStack() as stack:
        stack.callback(plant.close)
        # From here to the end, SIGINT/SIGTERM only set a flag: the loop stops at the next period boundary and
        # the files are finished; a second signal is deferred (stopping.StopFlag).
        stop = stack.enter_context(StopFlag(handle_signals))
        run = _build(sc, plant)
        rec, files = _record(run, folder, stack, live, file_worker)
        try:
            status, message, wall = _simulate(run, rec, stop, progress)
        except ConfigError:  # bad input seen at the first sample (a controller's commands): nothing is kept
            for name in files.values():
                Path(name).unlink(missing_ok=True)
            raise
        try:
            result = _finish(run, rec, status, message, wall, folder, files, file_worker, stop)
        except OSError as e:
            _drop_if_disk_full(e, folder)
            raise
        if status == "error":  # every part of the failure path done: the log, the summary, then the raise
            _drop_if_disk_full(run.error, folder)
            raise RunFailed(message, result) from run.error
        return result


def _drop_if_disk_full(e: BaseException | None, folder) -> None:
    """A full disk while the run wrote its files: remove them (nothing half-written), then raise its OSError."""
    full = disk_full(e)
    if full is None:
        return
    if folder is not None:
        for name in RUN_FILES:
            (folder.path / name).unlink(missing_ok=True)
    raise full


def _load(scenario, overrides, set, out, out_dir, write):  # noqa: A002 - the API's name
    """The validated scenario, its output folder (None when nothing is written) and the plant its validation
    compiled (None for a loaded Scenario)."""
    if (
        out is not None
        and out_dir is not None
        and Path(getattr(out, "path", out)) != Path(getattr(out_dir, "path", out_dir))
    ):
        raise TypeError("run_scenario: give the output folder as out or as out_dir, not both")
    out = out if out is not None else out_dir
    if write is None:
        write = out is not None
    if isinstance(scenario, Scenario):
        if overrides or set:
            raise TypeError("run_scenario: overrides apply to a scenario file or name, not to a loaded Scenario")
        sc, plant = scenario, None
    else:
        sc, plant = load_scenario(scenario, overrides, set, with_plant=True)
    folder = OutputFolder.of(out if out is not None else Path("runs") / sc.info.name) if write else None
    return sc, folder, plant


def _record(run: _Run, folder, stack: contextlib.ExitStack, live, file_worker) -> tuple[Recorder, dict[str, Path]]:
    """The run's recorder and its sinks: the folder locked and emptied of a previous run's files, the MCAP
    written in the file worker (beside the loop), or here with a live view or where the worker did not start."""
    sc, plant = run.sc, run.plant
    files: dict[str, Path] = {}
    sinks = []
    if folder is not None:
        stack.enter_context(folder.lock())  # a second writer of this folder is refused (exit 2)
        for stale in RUN_FILES:  # a reused folder keeps nothing of the previous run
            (folder.path / stale).unlink(missing_ok=True)
        if sc.outputs.mcap:
            files["mcap"] = folder.path / "run.mcap"
    batch = sc.outputs.flush_every
    if "mcap" in files or live is not None:  # the file and the live view share the writer's channels
        attachments = _attachments(sc, plant)
        sink = (file_worker.mcap_sink(files["mcap"], flush_every=sc.outputs.flush_every, attachments=attachments)
                if file_worker is not None and live is None else None)
        sinks.append(sink or McapSink(files.get("mcap"), flush_every=sc.outputs.flush_every,
                                      attachments=attachments, server=live))
        if live is not None:
            from ..sinks.live import live_batch

            batch = live_batch(sc.outputs.flush_every, sc.run.control_period * sc.run.log_every)
    rec = Recorder(plant, run.sensors, run.controller, run.observer, sinks, metadata=run.metadata,
                   capacity=sc.run.n_control // sc.run.log_every + 1, batch=batch)
    return rec, files


def _finish(run: _Run, rec: Recorder, status: str, message: str, wall: float, folder, files: dict[str, Path],
            file_worker, stop: StopFlag) -> RunResult:
    """The run's summary and files, written (the Rerun file and the plot by the worker where it can take
    them while this process writes the summary), and the result."""
    sc, plant = run.sc, run.plant
    data = rec.data()
    jobs = _file_jobs(sc, folder.path, data, plant.contract, files) if folder is not None else {}
    # written there while this process goes on; here where this process has the libraries already (the
    # worker's import would be waited for) or where it cannot take them
    handed = (file_worker is not None and bool(jobs) and not file_worker.libraries_here()
              and file_worker.submit(data, jobs))
    summary = with_units(_summarize(run, data, status, message, wall), plant.contract)
    if folder is not None:
        files.update(_write(folder.path, data, summary, jobs, file_worker if handed else None))
    return RunResult(scenario=sc, out_dir=folder.path if folder is not None else None, data=data,
                     summary=summary, status=status, message=message, files=files, stopped_by=stop.signal_name)


@dataclass
class _Run:
    """A scenario's parts, built for one run on a compiled plant."""

    sc: Scenario
    plant: object
    controller: object
    observer: object
    sensors: Sensors
    disturbance: Disturbance | None
    built: dict  # what the controller designed itself (gains), for the summary
    metadata: dict  # the MCAP's metadata records
    error: BaseException | None = None  # the part's exception of a run that ended in "error"


def _build(sc: Scenario, plant) -> _Run:
    """Controller, observer, sensors and disturbance of ``sc`` on ``plant``, and the run's metadata."""
    T = sc.run.control_period
    sensor_params = {n: sc.sensors.get(n) or Sensors.default() for n in plant.contract.signal_units}
    controller = build_controller(sc.controller_type, sc.controller, plant, T,
                                  {n: sp.quantization for n, sp in sensor_params.items()}, sc.run.input_delay)
    observer = build_observer(sc.observer_type, sc.observer, plant, T)
    sensors = Sensors(sensor_params, np.random.default_rng(sc.run.seed))
    metadata = {"scenario": {"file": Path(sc.path).name, "resolved_json": sc.resolved_json()}, "versions": versions(),
                "plant": {"constants_json": json.dumps(plant_constants(plant))}}
    if plant.model_friction_removed:  # [friction] replace_model_friction: what the model had
        metadata["plant"]["model_friction_removed_json"] = json.dumps(plant.model_friction_removed)
    built = controller.report()
    if built:  # e.g. gains the controller tuned itself
        metadata["controller"] = {k: repr(float(v)) if isinstance(v, float) else str(v) for k, v in built.items()}
    disturbance = Disturbance(sc.disturbance, plant, T) if sc.disturbance is not None else None
    return _Run(sc, plant, controller, observer, sensors, disturbance, built, metadata)


def _simulate(run: _Run, rec: Recorder, stop: StopFlag, progress: bool) -> tuple[str, str, float]:
    """Run the sampled-data loop into ``rec`` and finish it: ``(status, message, wall time of the loop in s)``."""
    sc, plant = run.sc, run.plant
    bar = prog = None
    if progress:  # a bar on a terminal, a line per tenth of the run elsewhere (mjfriction.run.progress)
        from .progress import Progress
        bar = Progress(sc.run.n_control, sc.info.name, unit="s simulated", scale=sc.run.control_period)
        step_every = max(1, sc.run.n_control // 200)

        def prog(k):
            if k % step_every == 0 or k == sc.run.n_control:
                bar.set(k)
    status, message = "ok", ""
    t0 = time.perf_counter()
    try:
        run_loop(LoopParts(plant, run.controller, run.observer, run.sensors, sc.reference, sc.run, run.disturbance,
                           sc.limits), rec, prog, stop)
        if stop:
            status, message = "interrupted", f"run interrupted by {stop.signal_name} at t = {plant.time:.6g} s"
    except DivergenceError as e:
        status, message = "diverged", str(e)
    except KeyboardInterrupt:  # signals not handled here (handle_signals=False): the caller's choice
        status, message = "interrupted", f"run interrupted by SIGINT at t = {plant.time:.6g} s"
    except ConfigError:  # bad input seen at the first sample (a controller's commands): refused, nothing kept
        status, message = "invalid", ""
        raise
    except (Exception, SystemExit) as e:  # noqa: BLE001 - a part's defect (its sys.exit too): logged, then raised
        run.error = e
        status, message = "error", f"{type(e).__name__}: {e} ({where_raised(e)}) at t = {plant.time:.6g} s"
    finally:
        wall = time.perf_counter() - t0
        if bar is not None:
            bar.close()
        rec.finish(status, message, wall)
    return status, message, wall


def _error_record(e: BaseException) -> dict:
    """``summary.json``'s ``error`` of a run that ended in one: the exception, where it was raised, its traceback."""
    import traceback

    return {"type": type(e).__name__, "message": str(e), "where": where_raised(e),
            "traceback": "".join(traceback.format_exception(type(e), e, e.__traceback__))}


def _summarize(run: _Run, data: RunData, status: str, message: str, wall: float) -> dict:
    """The run's ``summary.json``: status, timing, MuJoCo's warnings, what the controller built, the metrics."""
    sc, plant = run.sc, run.plant
    metrics, windows = summarize(data, sc.analysis, plant.contract.coordinates)
    resolved = sc.resolved()
    return {"schema_version": SUMMARY_SCHEMA_VERSION, "scenario": sc.info.name, "status": status, "message": message,
            "simulated_s": plant.time, "wall_time_s": round(wall, 4),
            "realtime_factor": round(plant.time / wall, 3) if wall > 0 else None,
            "mujoco_warnings": plant.warnings(), "friction_path": plant.friction_path,
            **({"friction_path_reason": plant.python_path_reason} if plant.python_path_reason else {}),
            **({"controller": run.built} if run.built else {}),
            **({"error": _error_record(run.error)} if run.error is not None else {}),
            "plant": resolved["plant"], "friction": resolved["friction"], "plant_constants": plant_constants(plant),
            **({"model_friction_removed": plant.model_friction_removed} if plant.model_friction_removed else {}),
            **metrics, **rounded(registry.paper_metrics(data, sc.analysis, windows))}


def with_units(summary: dict, contract) -> dict:
    """``summary`` with ``units``: the unit of every metric it holds (the keys of
    :func:`mjfriction.registry.all_metrics`, per coordinate, joint or command), the plant's filled in."""
    names = [k for k in summary if k.partition(".")[0] in registry.all_metrics()]
    return {**summary, "units": {k: u for k, (u, _) in registry.metric_units(names, contract).items()}}


def plant_constants(plant) -> dict:
    """The plant's constants read from its compiled model (its contract's ``Constants``), JSON-ready."""
    import dataclasses

    out = {}
    for k, v in dataclasses.asdict(plant.constants()).items():
        v = np.asarray(v).tolist() if not isinstance(v, (int, float, str, bool)) else v
        out[k] = v
    return out


def _file_jobs(sc: Scenario, out: Path, data: RunData, contract, files: dict[str, Path]) -> dict[str, tuple]:
    """The files drawn from the record alone (sinks/file_worker.py's ``JOBS``, each ``kind: args`` after the
    record): the column sidecar beside the MCAP (for a fast read_run: sinks/columns.py), the Rerun recording
    and the plot."""
    jobs = {}
    if "mcap" in files:
        jobs["columns"] = (files["mcap"],)
    if sc.outputs.rerun:
        jobs["rerun"] = (out / "run.rrd",)
    if sc.outputs.plots and len(data.signals.get("/state/true", {}).get("t", [])):
        jobs["plot"] = (out / "plot.png", sc.info.figure or sc.info.name, contract)
    return jobs


def _write(out: Path, data: RunData, summary: dict, jobs: dict[str, tuple], worker=None) -> dict[str, Path]:
    """The files after the loop (the MCAP is written during it): the summary, and ``jobs`` (:func:`_file_jobs`):
    collected from ``worker`` where it was handed them, else written here side by side in threads (the
    worker's :func:`~mjfriction.sinks.file_worker.run_jobs`); any not done is done again here, one after the
    other, so that its error is raised. Rerun and Matplotlib are imported only where they are used (0.7 s of
    start-up)."""
    from ..sinks.file_worker import JOBS, run_jobs

    files = {"summary": out / "summary.json"}
    files["summary"].write_text(json.dumps(summary, indent=2) + "\n")
    done = worker.results() if worker is not None else run_jobs(data, jobs)
    for kind, args in jobs.items():
        path = done[kind] if kind in done else JOBS[kind](data, *args)
        if path is not None:  # the sidecar is left out where the MCAP has no statistics to check it with
            files[kind] = path
    return files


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


def run_study(scenario: str | Path | Scenario, overrides=(), *, out_dir: str | Path | OutputFolder | None = None,
              write: bool = True, progress: bool = False, live=None, file_worker=None, plant=None) -> list[RunResult]:
    """Run every variant of a scenario's ``[study]`` (one sub-folder each) and overlay them; the CLI's ``run``
    (it writes by default, to ``runs/<scenario name>``; ``live``, ``file_worker``, ``plant`` of a scenario
    without a study: as :func:`run_scenario`)."""
    if isinstance(scenario, Scenario):
        sc = scenario
    else:
        sc, plant = load_scenario(scenario, overrides, with_plant=True)
    if sc.study is None:
        return [run_scenario(sc, out_dir=out_dir, write=write, progress=progress, live=live,
                             file_worker=file_worker, plant=plant)]
    folder = OutputFolder.of(out_dir if out_dir is not None else Path("runs") / sc.info.name) if write else None
    results = []
    with contextlib.ExitStack() as lock:
        if folder is not None:
            lock.enter_context(folder.lock())
            for stale in ("study.png", "study.json"):
                (folder.path / stale).unlink(missing_ok=True)
        for v in sc.study.values:
            sub = variant(sc, v)
            results.append(run_scenario(sub, out_dir=folder.child(f"{sc.study.key}={v:g}") if folder else None,
                                        write=write, progress=progress, live=live, file_worker=file_worker))
            if results[-1].stopped_by or results[-1].status == "interrupted":  # the first signal stops the study
                return results
        if folder is not None and sc.outputs.plots:
            from ..analysis.plots import plot_study
            labels = [(sc.study.label or (sc.study.key + " = {}")).replace("{}", f"{v:g}") for v in sc.study.values]
            plot_study([r.data for r in results], labels, folder.path / "study.png", sc.info.figure or sc.info.name,
                       sc.contract)
            (folder.path / "study.json").write_text(
                json.dumps({f"{sc.study.key}={v:g}": r.summary for v, r in zip(sc.study.values, results, strict=True)},
                           indent=2)
                + "\n"
            )
    return results
