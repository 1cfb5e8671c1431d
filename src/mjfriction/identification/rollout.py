"""The logs replayed as MuJoCo rollouts: the servo's firmware and friction as engine plugins, no Python per step.

Each log's bench (:func:`.bench.bench_params`: mass, arm, gain, supply) becomes a model whose firmware is the
``mjfriction.servo`` plugin (updated once per sample, :func:`mjfriction.engine.export.servo_spec`) and whose
friction is the ``mjfriction.friction`` plugin; the logs' goals and torque enables (the goal delayed by the
fit's latency) are the controls, and ``mujoco.rollout`` steps all of them on a thread pool, the logs of one
length in one call. The angles are recorded as :func:`.bench.simulate_log` records them (the first sample's,
then the state after each step), so the result is the same doubles as the replay (tested, log by log).

The Evaluator (:mod:`.evaluate`) stays the fit's path: a candidate changes the firmware's and the friction's
configuration, which a plugin reads from the model, so every candidate would compile its benches again
(36 for the STS3215's 180 logs); ``benchmarks/identification_speed.py`` measures both.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..friction import FrictionLaw
from ..plants.servo_pendulum import ServoPendulum
from .bench import Actuator, bench_params, delayed_goal
from .logs import MeasuredLog

__all__ = ["rollout_models", "rollout_logs"]


def rollout_models(logs: list[MeasuredLog], law: FrictionLaw, actuator: Actuator) -> list[mujoco.MjModel]:
    """One plugin model per log (the logs of one bench, gain and supply share it), one physics step a sample."""
    from ..engine.export import servo_spec

    built: dict[tuple, mujoco.MjModel] = {}
    out = []
    for lg in logs:
        p = bench_params(lg, actuator)
        key = (p.mass, p.length, p.arm_mass, p.kp, p.vin, p.damping, lg.dt)
        if key not in built:
            with ServoPendulum(p, {"shaft": law}, physics_dt=lg.dt) as plant:
                built[key] = servo_spec(plant, period=lg.dt).compile()
        out.append(built[key])
    return out


def rollout_logs(logs: list[MeasuredLog], law: FrictionLaw, actuator: Actuator, *, nthread: int = 2,
                 models: list[mujoco.MjModel] | None = None) -> list[np.ndarray]:
    """Simulated angles (rad) at every sample of each log, by ``mujoco.rollout`` on ``nthread`` threads
    (``models``: :func:`rollout_models`' of these logs, built once for several calls)."""
    from mujoco import rollout

    models = rollout_models(logs, law, actuator) if models is None else models
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    out: list[np.ndarray | None] = [None] * len(logs)
    with rollout.Rollout(nthread=nthread) as pool:
        for n in sorted({lg.n for lg in logs}):  # one call per length: no padded steps
            idx = [i for i, lg in enumerate(logs) if lg.n == n]
            m0 = models[idx[0]]
            size = mujoco.mj_stateSize(m0, spec)
            init = np.zeros((len(idx), size))
            ctrl = np.zeros((len(idx), max(n - 1, 1), m0.nu))
            goal, enable = m0.actuator("motor").id, m0.actuator("emf").id
            for r, i in enumerate(idx):
                lg, m = logs[i], models[i]
                d = mujoco.MjData(m)
                d.qpos[0] = lg.position[0]
                d.qvel[0] = lg.speed[0] if lg.speed is not None else 0.0
                d.act[:] = law.initial_state()
                mujoco.mj_getState(m, d, init[r], spec)
                ctrl[r, :, m.actuator_ctrladr[goal]] = delayed_goal(lg, actuator.latency)[: ctrl.shape[1]]
                ctrl[r, :, m.actuator_ctrladr[enable]] = lg.enable[: ctrl.shape[1]]
            datas = [mujoco.MjData(m0) for _ in range(nthread)]
            state, _ = pool.rollout([models[i] for i in idx], datas, init, ctrl)
            for r, i in enumerate(idx):  # qpos is the state's second entry, after the time
                out[i] = np.concatenate([[logs[i].position[0]], state[r, : n - 1, 1]])[:n]
    return out
