"""A measured log replayed on the simulated bench: the same goals and torque enables, the firmware's loop closed
on the *simulated* angle, the positions scored against the measured ones.

The convention is BAM's, so that the numbers compare (``shared/reference/sts3215/README.md``, "How BAM
scores a log"): the simulation starts on the first sample (its position and, where logged, its speed);
at every sample the simulated angle is recorded, then the firmware turns that sample's goal into a
voltage from the simulated angle and the physics advances one sample; the error of a log is the mean of
``|q_sim - q_log|`` over all its samples (the first one and the torque-off ones included) and a set's
score is the mean over its logs.
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import mujoco
import numpy as np

from ..actuators.actuator import Actuator
from ..friction import FrictionLaw
from ..plants.servo_pendulum import ServoPendulum, ServoPendulumParams
from . import replay
from .conventions import DIVERGED_MAE, damping, delayed_goal, log_mae, substeps, supply
from .logs import MeasuredLog

__all__ = ["Actuator", "bench_params", "supply", "damping", "delayed_goal", "substeps", "simulate_log", "simulate_logs",
           "log_mae", "DIVERGED_MAE", "synthesize", "ENCODER_QUANTUM"]


def bench_params(log: MeasuredLog, actuator: Actuator) -> ServoPendulumParams:
    """The bench of ``log`` (mass, arm mass, length, kp, supply, damping, first sample) with ``actuator``."""
    return ServoPendulumParams(
        mass=log.mass, length=log.length, arm_mass=log.arm_mass, kp=log.kp, vin=supply(log, actuator),
        mode=actuator.mode, error_gain=actuator.error_gain, error_gain_ratio=actuator.error_gain_ratio,
        max_duty=actuator.max_duty, kt=actuator.kt, R=actuator.R, armature=actuator.armature,
        q_offset=actuator.q_offset, goal_rate=actuator.goal_rate, current_limit=actuator.current_limit,
        damping=damping(log, actuator), max_current=actuator.max_current, max_torque=actuator.max_torque,
        torque_ratio=actuator.torque_ratio, ff_coulomb=actuator.ff_coulomb, ff_viscous=actuator.ff_viscous,
        q0=float(log.position[0]), dq0=float(log.speed[0]) if log.speed is not None else 0.0)


def simulate_log(log: MeasuredLog, law: FrictionLaw | None, actuator: Actuator, *,
                 physics_dt: float | None = None, native: bool = True, compiled: bool = True) -> np.ndarray:
    """Simulated angles (rad) at every sample of ``log`` (see the module docstring); NaN from the sample where
    the simulation diverged on. ``physics_dt``: the physics step (default the log's ``dt``: one step per
    sample, as BAM integrates); it must divide ``dt``. ``native``: the compiled friction callback;
    ``compiled``: the C bench (:mod:`.replay`; the reference's angles to round-off, see
    ``tests/system/test_bench.py``), else this module's loop over ``mj_step``, the reference."""
    return simulate_logs([log], law, actuator, physics_dt=physics_dt, native=native, compiled=compiled)[0]


def simulate_logs(logs: list[MeasuredLog], law: FrictionLaw | None, actuator: Actuator, *,
                  physics_dt: float | None = None, native: bool = True, compiled: bool = True) -> list[np.ndarray]:
    """:func:`simulate_log` of each log. ``compiled`` (a law the plugin library knows, or none): the C bench
    (:func:`.replay.replay`); else the reference, in which the logs of one bench (mass, length, step) share one
    compiled model (:meth:`ServoPendulum.retune` between them: the same doubles as a plant built for each)."""
    if compiled and native and replay.kernel_law(law):
        bench = replay.Logs(logs, physics_dt)
        out, _ = replay.replay([SimpleNamespace(law=law, actuator=actuator)], bench)
        return replay.angles(out, bench, 0)
    plants: dict[tuple, ServoPendulum] = {}
    try:
        out = []
        for log in logs:
            h = log.dt if physics_dt is None else physics_dt
            n_sub = substeps(h, [log.dt])
            params = bench_params(log, actuator)
            key = (h, *(getattr(params, f) for f in ServoPendulum.COMPILED_FIELDS))
            plant = plants.get(key)
            if plant is None:
                plant = plants[key] = ServoPendulum(params, {"shaft": law}, physics_dt=h, native=native)
            else:
                plant.retune(params)
            out.append(_replay(plant, log, delayed_goal(log, actuator.latency), n_sub))
        return out
    finally:
        for plant in plants.values():
            plant.close()


def _replay(plant: ServoPendulum, log: MeasuredLog, goal: np.ndarray, n_sub: int) -> np.ndarray:
    """The angles of ``log`` replayed on ``plant`` (open and reset for it), the loop seeing ``goal``."""
    out = np.full(log.n, np.nan)
    qadr = plant._q
    m, d = plant.model, plant.data
    qpos = d.qpos
    bad = [d.warning[int(w)] for w in _DIVERGED]
    goal, enable = goal.tolist(), log.enable.tolist()
    step = mujoco.mj_step
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_quiet)  # a diverging candidate is scored, not printed
    try:
        for k in range(log.n):
            out[k] = qpos[qadr]
            plant.set_command({"goal": goal[k], "enable": enable[k]})
            plant.drive(n_sub)
            step(m, d, n_sub)  # Plant.step without its sensor pass: nothing here reads the sensors
            if any(w.number for w in bad):  # MuJoCo found a non-finite state and reset it: the rest is NaN
                break
    finally:
        mujoco.set_mju_user_warning(previous)
    return out


_DIVERGED = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQACC)
"""The warnings MuJoCo gives (then resetting the data) when a state is non-finite or beyond ``mjMAXVAL``."""


def _quiet(message: str) -> None:
    """MuJoCo's warning handler while a log is replayed (divergence shows as NaN samples instead)."""


ENCODER_QUANTUM = 2 * math.pi / 4096
"""rad: the STS3215's position resolution (a 12-bit magnetic encoder; the logs' positions are multiples of it)."""


def synthesize(log: MeasuredLog, law: FrictionLaw | None, actuator: Actuator, *, quantum: float | None = None,
               recorded_every: int = 2, phase: float = 0.5, physics_dt: float | None = None) -> MeasuredLog:
    """A log our simulator writes from known parameters, sampled as the real ones were: the same conditions,
    goals and torque enables as ``log``; the simulated angle read by the encoder (quantised to ``quantum``, by
    default one count of the actuator's ``encoder_counts``; 0: not quantised) every ``recorded_every`` samples,
    ``phase`` of a sample after the grid (the source recorded at 100 Hz, off the 200 Hz grid), and interpolated
    linearly back onto the log's times (as the source resampled its logs). The speed is left out (the simulation
    then starts at rest from the first position)."""
    if quantum is None:
        quantum = 2 * math.pi / actuator.encoder_counts if actuator.encoder_counts > 0 else 0.0
    start = dataclasses.replace(log, speed=None)
    q = simulate_log(start, law, actuator, physics_dt=physics_dt)
    t = log.t
    t_rec = t[0] + (np.arange(0, log.n - 1, recorded_every) + phase) * log.dt
    q_rec = np.interp(t_rec, t, q)
    if quantum > 0:
        q_rec = np.round(q_rec / quantum) * quantum
    q_out = np.interp(t, t_rec, q_rec)
    q_out[0] = q[0]  # the first sample is where the simulation starts
    return dataclasses.replace(log, name=log.name + "_synthetic", position=q_out, speed=None)
