"""Measured logs in: BAM's JSON (``.json``, ``.json.gz``), a documented CSV, and this project's run folders.

Every reader returns a :class:`MeasuredLog`: the bench's conditions (mass, length, firmware gain, supply)
and the samples (time, measured position, goal, torque enable; velocity and current where logged).

**BAM JSON** (the ``shared/reference/sts3215`` logs; the format of Rhoban/bam's recorders): top-level
``mass`` (kg), ``length`` (m), ``kp``, ``vin`` (V), ``trajectory``, ``dt`` (s), ``motor`` (the actuator's
name), ``arm_mass`` or ``arm-mass`` (kg, the arm's own mass), ``damping`` (a PD firmware's) and ``entries``, a list of
samples with ``timestamp`` (s), ``position`` (rad), ``goal_position`` (rad), ``torque_enable`` (bool) and
optionally ``speed`` (rad/s), ``input_volts`` (V), ``current``.

**CSV**: header lines ``# key: value`` for ``mass``, ``length``, ``kp`` (required), ``vin``, ``trajectory``,
``motor`` (the actuator's name, as BAM's ``motor``), ``arm_mass`` (kg), ``damping`` (optional), then a header
row and one row per sample with the columns ``timestamp`` (s), ``position``
(rad), ``goal_position`` (rad) and optionally ``torque_enable`` (0/1, default 1), ``speed`` (rad/s),
``current`` (A). Samples must be evenly spaced (``dt`` is their spacing).

**Run folder** (or its ``run.mcap``) of a ``servo_pendulum`` scenario: the measured ``q`` (the true one
where no sensor measured it), the ``goal`` and ``enable`` commands, the plant's parameters from the
resolved scenario in the MCAP's metadata.

A bad file raises :class:`~mjfriction.errors.ConfigError` naming the file and the field (the CLI prints
it in one line and exits 2).
"""

from __future__ import annotations

import csv
import gzip
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError

__all__ = ["MeasuredLog", "read_log", "read_logs", "log_name", "finite_number", "LOG_SUFFIXES"]

LOG_SUFFIXES = (".json.gz", ".json", ".csv")
"""The file endings :func:`read_logs` reads in a folder (and run folders, by their ``run.mcap``)."""


@dataclass(frozen=True)
class MeasuredLog:
    """One measured experiment on the pendulum bench."""

    name: str  # the file name without .json, .json.gz or .csv (or the run folder's name)
    path: str
    mass: float  # kg
    length: float  # m
    kp: float  # firmware proportional gain
    vin: float | None  # V, the supply the log declares (None: not logged)
    trajectory: str  # the excitation's name ("" if not logged)
    dt: float  # s, the sample spacing
    t: np.ndarray = field(repr=False)  # s
    position: np.ndarray = field(repr=False)  # rad, measured
    goal: np.ndarray = field(repr=False)  # rad
    enable: np.ndarray = field(repr=False)  # 1.0 torque on, 0.0 off
    speed: np.ndarray | None = field(default=None, repr=False)  # rad/s, where logged
    input_volts: np.ndarray | None = field(default=None, repr=False)  # V, the servo's own reading
    current: np.ndarray | None = field(default=None, repr=False)
    motor: str | None = None  # the actuator the log names (BAM's ``motor`` field; CSV ``# motor:``)
    arm_mass: float = 0.0  # kg: the arm's own mass (BAM's ``arm_mass`` or ``arm-mass``; 0 where not logged)
    damping: float | None = None  # the PD firmwares' damping where the log declares it (BAM's eRob logs)

    @property
    def n(self) -> int:
        """Number of samples."""
        return len(self.t)

    @property
    def duration(self) -> float:
        """Time of the last sample less the first (s)."""
        return float(self.t[-1] - self.t[0]) if self.n else 0.0


def log_name(path: Path) -> str:
    """A log's name: its file name without ``.json``, ``.json.gz`` or ``.csv``."""
    name = path.name
    for suffix in LOG_SUFFIXES:
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return path.stem


def finite_number(value, file: str, key: str, *, positive: bool = False) -> float:
    """``value`` as a finite float (``positive``: above 0), or a ConfigError naming ``file`` and ``key``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(key, "a finite number", got=value, has_got=True, file=file)
    if positive and value <= 0:
        raise ConfigError(key, "a positive number", got=value, has_got=True, file=file)
    return float(value)


def _dt(t: np.ndarray, file: str, key: str, declared=None) -> float:
    """The sample period: the log's declared ``dt`` where it has one (BAM's simulator steps by it), checked
    against the timestamps' spacing (within 1 %)."""
    if len(t) < 2:
        raise ConfigError(key, "at least two samples", got=len(t), has_got=True, file=file)
    steps = np.diff(t)
    dt = float(np.median(steps)) if declared is None else finite_number(declared, file, "dt", positive=True)
    if not dt > 0 or np.max(np.abs(steps - dt)) > 0.01 * dt:
        raise ConfigError(key, f"evenly spaced, increasing times (spacing {dt:g} s within 1 %)", file=file)
    return dt


def _read_bam(path: Path) -> MeasuredLog:
    file = str(path)
    try:
        raw = gzip.decompress(path.read_bytes()) if path.name.endswith(".gz") else path.read_bytes()
        top = json.loads(raw.decode("utf-8"))
    except (OSError, EOFError, gzip.BadGzipFile) as e:
        raise ConfigError("", f"a readable (gzipped) JSON file ({e})", file=file) from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ConfigError("", f"valid JSON ({e})", file=file) from None
    if not isinstance(top, dict):
        raise ConfigError("", "a JSON object with mass, length, kp and entries", file=file)
    for key in ("mass", "length", "kp", "entries"):
        if key not in top:
            raise ConfigError(key, "a BAM log field (mass, length, kp, entries)", file=file)
    entries = top["entries"]
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
        raise ConfigError("entries", "a non-empty list of samples", file=file)

    def column(key: str, required: bool = True, default=None):
        if not all(key in e for e in entries):
            if required:
                i = next(i for i, e in enumerate(entries) if key not in e)
                raise ConfigError(f"entries[{i}].{key}", "a field of every sample", file=file)
            return default
        vals = [e[key] for e in entries]
        if key == "torque_enable":
            if not all(isinstance(v, (bool, int)) for v in vals):
                raise ConfigError(f"entries[].{key}", "true or false in every sample", file=file)
            return np.array([1.0 if v else 0.0 for v in vals])
        for i, v in enumerate(vals):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"entries[{i}].{key}", "a finite number", got=v, has_got=True, file=file)
        return np.array(vals, dtype=float)

    t = column("timestamp")
    vin = top.get("vin")
    motor = top.get("motor")
    if motor is not None and (not isinstance(motor, str) or not motor):
        raise ConfigError("motor", "the actuator's name (a string)", got=motor, has_got=True, file=file)
    arm_key = "arm_mass" if "arm_mass" in top else "arm-mass"  # BAM's recorders write either; its reader takes both
    arm_mass = finite_number(top[arm_key], file, arm_key) if arm_key in top else 0.0
    if arm_mass < 0:
        raise ConfigError(arm_key, "a mass >= 0 (kg)", got=arm_mass, has_got=True, file=file)
    damping = None if top.get("damping") is None else finite_number(top["damping"], file, "damping")
    return MeasuredLog(motor=motor, arm_mass=arm_mass, damping=damping,
        name=log_name(path), path=file, mass=finite_number(top["mass"], file, "mass", positive=True),
        length=finite_number(top["length"], file, "length", positive=True), kp=finite_number(top["kp"], file, "kp"),
        vin=None if vin is None else finite_number(vin, file, "vin", positive=True),
        trajectory=str(top.get("trajectory", "")), dt=_dt(t, file, "entries[].timestamp", top.get("dt")), t=t,
        position=column("position"), goal=column("goal_position"),
        enable=column("torque_enable", required=False, default=np.ones(len(entries))),
        speed=column("speed", required=False), input_volts=column("input_volts", required=False),
        current=column("current", required=False))


_CSV_META = {"mass": True, "length": True, "kp": True, "vin": False, "trajectory": False, "motor": False,
             "arm_mass": False, "damping": False}


def _read_csv(path: Path) -> MeasuredLog:
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError("", f"a readable UTF-8 CSV file ({e})", file=file) from None
    meta, body = {}, []
    for line in text.splitlines():
        if line.startswith("#"):
            key, sep, value = line[1:].partition(":")
            if sep:
                meta[key.strip()] = value.strip()
        elif line.strip():
            body.append(line)
    for key, required in _CSV_META.items():
        if required and key not in meta:
            raise ConfigError(key, "a header line '# key: value' (mass, length and kp are required)", file=file)
    rows = list(csv.reader(io.StringIO("\n".join(body))))
    if not rows:
        raise ConfigError("", "a header row and samples", file=file)
    head = [h.strip() for h in rows[0]]
    for key in ("timestamp", "position", "goal_position"):
        if key not in head:
            raise ConfigError(key, "a column (timestamp, position and goal_position are required)", file=file)
    data = {}
    for j, key in enumerate(head):
        col = []
        for i, r in enumerate(rows[1:], start=2):
            try:
                v = float(r[j])
            except (IndexError, ValueError):
                raise ConfigError(f"{key} (row {i})", "a number", got=r[j] if j < len(r) else "",
                                  has_got=True, file=file) from None
            if not math.isfinite(v):
                raise ConfigError(f"{key} (row {i})", "a finite number", got=r[j], has_got=True, file=file)
            col.append(v)
        data[key] = np.array(col)

    def num(key: str) -> float | None:
        if key not in meta:
            return None
        try:
            return finite_number(float(meta[key]), file, key, positive=key not in ("kp", "arm_mass", "damping"))
        except ValueError:
            raise ConfigError(key, "a number", got=meta[key], has_got=True, file=file) from None

    t = data["timestamp"]
    arm_mass = num("arm_mass") if "arm_mass" in meta else 0.0
    return MeasuredLog(
        motor=meta.get("motor") or None, arm_mass=arm_mass, damping=num("damping"),
        name=log_name(path), path=file, mass=num("mass"), length=num("length"), kp=num("kp"), vin=num("vin"),
        trajectory=meta.get("trajectory", ""), dt=_dt(t, file, "timestamp"), t=t, position=data["position"],
        goal=data["goal_position"], enable=(data["torque_enable"] != 0).astype(float)
        if "torque_enable" in data else np.ones(len(t)), speed=data.get("speed"), current=data.get("current"))


def _read_run(path: Path) -> MeasuredLog:
    from ..run.runner import read_run

    folder = path if path.is_dir() else path.parent
    mcap = path / "run.mcap" if path.is_dir() else path
    file = str(mcap)
    try:
        data = read_run(mcap)
    except FileNotFoundError:
        raise ConfigError("", "a run folder holding run.mcap", file=str(path)) from None
    try:
        resolved = json.loads(data.metadata["scenario"]["resolved_json"])
    except (KeyError, json.JSONDecodeError):
        raise ConfigError("scenario", "the run's resolved scenario in the MCAP's metadata", file=file) from None
    if resolved.get("scenario", {}).get("model") != "servo_pendulum":
        raise ConfigError("scenario.model", "a run of the servo_pendulum plant",
                          got=resolved.get("scenario", {}).get("model"), has_got=True, file=file)
    plant = resolved.get("plant", {})
    meas = data.signals.get("/state/measured", {})
    true = data.signals["/state/true"]
    q = meas["q"] if "q" in meas else true["q"]
    cmd = data.signals["/command"]
    t = true["t"]
    return MeasuredLog(
        motor=None, arm_mass=float(plant.get("arm_mass", 0.0)),  # a scenario names no actuator: a params file must
        damping=float(plant["damping"]) if plant.get("damping") else None,
        name=folder.name, path=file, mass=float(plant["mass"]), length=float(plant["length"]),
        kp=float(plant["kp"]), vin=float(plant["vin"]), trajectory=resolved.get("scenario", {}).get("name", ""),
        dt=_dt(t, file, "/state/true.t"), t=t, position=np.asarray(q, float), goal=np.asarray(cmd["goal"], float),
        enable=np.asarray(cmd["enable"], float), speed=np.asarray(true["dq"], float))


def read_log(path: str | Path) -> MeasuredLog:
    """One log: a BAM ``.json``/``.json.gz``, a ``.csv``, or a run folder (or its ``run.mcap``)."""
    p = Path(path)
    if p.is_dir() or p.suffix == ".mcap":
        return _read_run(p)
    if not p.is_file():
        raise ConfigError("", "an existing log file (.json, .json.gz, .csv) or run folder", file=str(p))
    if p.name.endswith((".json", ".json.gz")):
        return _read_bam(p)
    if p.suffix == ".csv":
        return _read_csv(p)
    raise ConfigError("", "a log file ending .json, .json.gz or .csv, or a run folder", file=str(p))


def read_logs(where: str | Path) -> list[MeasuredLog]:
    """The measured logs of a folder, by name, or one log.

    Parameters
    ----------
    where
        A folder (its ``.json``, ``.json.gz`` and ``.csv`` files and run folders) or one log file or run folder.
    """
    p = Path(where)
    if not p.is_dir() or (p / "run.mcap").is_file():
        return [read_log(p)]
    paths = sorted(q for q in p.iterdir() if (q.is_file() and q.name.endswith(LOG_SUFFIXES))
                   or (q.is_dir() and (q / "run.mcap").is_file()))
    if not paths:
        raise ConfigError("--logs", "a folder of logs (.json, .json.gz, .csv or run folders)", got=str(p),
                          has_got=True)
    seen: dict[str, Path] = {}
    for q in paths:  # log.json beside log.json.gz: one log's name twice, one of them would be lost
        name = log_name(q) if q.is_file() else q.name
        if name in seen:
            raise ConfigError("--logs", f"one file per log name: '{seen[name].name}' and '{q.name}' are both "
                              f"log '{name}'", got=str(p), has_got=True)
        seen[name] = q
    return [read_log(q) for q in paths]
