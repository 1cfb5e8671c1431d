"""Logs replayed in C: lanes of (candidate model, log) stepped by the plugin library in one call, on every core.

:func:`mjfriction.identification.bench.simulate_logs` is the readable reference: a
:class:`~mjfriction.plants.servo_pendulum.ServoPendulum` per bench, the firmware in Python, ``mj_step``.
:func:`replay` does the same for many models at once: each lane is one model on one log, the firmware
(``firmware.c``), the law and its stick solve (``laws.c``, ``stick.c``) and MuJoCo's Euler step of the 1-dof
bench (``bench.c``), the lanes shared among threads with the GIL released (ctypes). Each lane is computed on its
own, so the doubles depend neither on the number of threads nor on which models share a call.
``tests/system/test_bench.py`` holds it to MuJoCo stepping the bench for every law and firmware mode.
"""

from __future__ import annotations

import ctypes
import dataclasses

import numpy as np

from ..actuators.firmware import MODE_CODES
from ..engine import laws, library
from .conventions import DIVERGED_MAE, damping, delayed_goal, substeps, supply
from .logs import MeasuredLog

__all__ = ["Logs", "replay", "angles", "maes", "lane_law", "kernel_law", "body"]

_GRAVITY = 9.80665  # m/s²: models/servo_pendulum's option gravity
_MASS_INERTIA = 1e-10  # kg·m²: the point mass's own inertia about the shaft (its diaginertia in the model)


def kernel_law(law) -> bool:
    """Whether the C bench runs ``law``: no friction, or a law the plugin library implements (a user's Python law
    runs on the reference, :func:`.bench.simulate_logs` with ``compiled=False``)."""
    return law is None or law.name in laws()


def lane_law(law) -> tuple[int, np.ndarray]:
    """The library's code of ``law`` (0: no friction) and its parameters as the kernel reads them (declaration
    order; a flag 1/0, a choice its index)."""
    width = library().mjfriction_law_width()
    raw = np.zeros(width)
    if law is None:
        return 0, raw
    code, _, names = laws()[law.name]
    fields = {f.name: f for f in dataclasses.fields(law)}
    for j, n in enumerate(names):
        v = getattr(law, n)
        if isinstance(v, str):
            v = fields[n].metadata["mjf"]["choices"].index(v)
        raw[j] = float(v)
    return code, raw


class Logs:
    """Logs as the library reads them: their goals and enables in one array each, their benches' columns.

    ``physics_dt``: the physics step (s; default each log's sample period), a divisor of every log's period."""

    def __init__(self, logs: list[MeasuredLog], physics_dt: float | None = None):
        self.logs = list(logs)
        self.n = np.array([lg.n for lg in self.logs], np.int64)
        self.h = np.array([lg.dt if physics_dt is None else physics_dt for lg in self.logs])
        self.n_sub = np.array([substeps(h, [lg.dt]) for h, lg in zip(self.h, self.logs, strict=True)], np.int32)
        self.start = np.concatenate([[0], np.cumsum(self.n)[:-1]]).astype(np.int64)
        self.enable = np.ascontiguousarray(np.concatenate([lg.enable for lg in self.logs]), float)
        self.mass = np.array([lg.mass for lg in self.logs])
        self.length = np.array([lg.length for lg in self.logs])
        self.arm_mass = np.array([lg.arm_mass for lg in self.logs])
        self.kp = np.array([lg.kp for lg in self.logs])
        self.q0 = np.array([float(lg.position[0]) for lg in self.logs])
        self.dq0 = np.array([float(lg.speed[0]) if lg.speed is not None else 0.0 for lg in self.logs])
        self.measured = np.concatenate([lg.position for lg in self.logs]) if self.logs else np.zeros(0)
        self._goals: dict[float, np.ndarray] = {}

    def goal(self, latency: float) -> np.ndarray:
        """Every log's goals as the loop sees them after ``latency`` s (:func:`.bench.delayed_goal`), one array."""
        if latency not in self._goals:
            self._goals[latency] = np.ascontiguousarray(
                np.concatenate([delayed_goal(lg, latency) for lg in self.logs]), float)
        return self._goals[latency]


def body(logs: Logs, actuator) -> tuple[np.ndarray, np.ndarray]:
    """Per log, the bench's inertia about the shaft ``M`` (kg·m²: the point mass at ``l`` with its own 1e-10, the
    arm a uniform rod, the armature) and its gravity torque's amplitude ``G`` (N·m: ``(m + m_a/2) g l``), as
    ``models/servo_pendulum`` compiles them (plants/servo_pendulum.py's module docstring)."""
    inertia = logs.mass * logs.length ** 2 + _MASS_INERTIA + logs.arm_mass * logs.length ** 2 / 3.0
    return inertia + actuator.armature, (logs.mass + logs.arm_mass / 2.0) * _GRAVITY * logs.length


def _firmware(keys: tuple[str, ...], actuator, logs: Logs) -> np.ndarray:
    """Per log, the firmware constants in the library's order (``period`` and ``latency`` 0: the period is the
    sample's, the latency in the goals)."""
    per_log = {"kp": logs.kp, "vin": np.array([supply(lg, actuator) for lg in logs.logs]),
               "damping": np.array([damping(lg, actuator) for lg in logs.logs])}
    out = np.zeros((len(logs.logs), len(keys)))
    for j, k in enumerate(keys):
        if k in per_log:
            out[:, j] = per_log[k]
        elif k not in ("period", "latency"):
            out[:, j] = float(getattr(actuator, k))
    return out


def replay(models, logs: Logs, threads: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The angles (rad) of every model on every log: ``(angles, simulated)``, ``angles`` one array of
    ``len(models) x sum(n)`` (model ``i``'s log ``j`` from ``i * sum(n) + logs.start[j]``: :func:`angles`),
    ``simulated[i, j]`` the samples simulated (fewer than the log's: it diverged, MuJoCo's bound on a finite state
    passed, the rest NaN). ``models``: objects with ``law`` and ``actuator`` (:class:`.model.BenchModel`)."""
    lib = library()
    keys = tuple(lib.mjfriction_servo_key(k).decode() for k in range(lib.mjfriction_servo_count()))
    nm, nlog, total = len(models), len(logs.logs), int(logs.n.sum())
    latencies = list(dict.fromkeys(m.actuator.latency for m in models))  # each latency's goals: one block
    goal = np.concatenate([logs.goal(x) for x in latencies]) if nm else np.zeros(0)
    lane_int = np.empty((nm, nlog, 6), np.int64)
    lane_law_ = np.empty((nm, nlog, lib.mjfriction_law_width()))
    lane_fw = np.empty((nm, nlog, len(keys)))
    lane_body = np.empty((nm, nlog, 7))
    for i, m in enumerate(models):
        a = m.actuator
        inertia, grav = body(logs, a)
        code, raw = lane_law(m.law)
        lane_int[i] = np.column_stack([np.arange(nlog), np.full(nlog, code), np.full(nlog, MODE_CODES[a.mode]),
                                       logs.n_sub, logs.n, latencies.index(a.latency) * total + logs.start])
        lane_law_[i] = raw
        lane_fw[i] = _firmware(keys, a, logs)
        rest = m.law.initial_state() if m.law is not None else ()
        lane_body[i] = np.column_stack([inertia, grav, np.full(nlog, a.q_offset), logs.q0, logs.dq0,
                                        np.full(nlog, rest[0] if rest else 0.0), logs.h])
    out = np.empty(nm * total)
    nsim = np.zeros(nm * nlog, np.int64)

    def ptr(x, t=ctypes.c_double):
        return np.ascontiguousarray(x).ctypes.data_as(ctypes.POINTER(t))

    lib.mjfriction_bench(ctypes.c_int(nm * nlog), ptr(lane_int, ctypes.c_int64), ptr(lane_law_), ptr(lane_fw),
                         ptr(lane_body), ptr(goal), ptr(logs.enable), ctypes.c_int(nlog),
                         ptr(logs.start, ctypes.c_int64), ptr(out), ptr(nsim, ctypes.c_int64),
                         ctypes.c_int(max(1, int(threads))))
    return out, nsim.reshape(nm, nlog)


def angles(out: np.ndarray, logs: Logs, i: int) -> list[np.ndarray]:
    """Model ``i``'s angles on each log, from :func:`replay`'s ``angles``."""
    total = int(logs.n.sum())
    return [out[i * total + s: i * total + s + n] for s, n in zip(logs.start, logs.n, strict=True)]


def maes(out: np.ndarray, logs: Logs, nm: int) -> np.ndarray:
    """Each model's error on each log (rad, ``nm x len(logs)``): :func:`.conventions.log_mae`'s doubles (NumPy's
    mean of each log's row), :data:`.conventions.DIVERGED_MAE` where it diverged."""
    err = np.abs(out.reshape(nm, -1) - logs.measured)
    scores = np.empty((nm, len(logs.logs)))
    for j, (s, n) in enumerate(zip(logs.start.tolist(), logs.n.tolist(), strict=True)):
        scores[:, j] = np.mean(err[:, s:s + n], axis=1)
    scores[np.isnan(scores)] = DIVERGED_MAE
    return scores

