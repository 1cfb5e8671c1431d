"""Speed of the identification's evaluator: one evaluation of the 180 STS3215 logs, against bare MuJoCo; and the
same logs as one ``mujoco.rollout`` per log length (identification/rollout.py), against bare MuJoCo rolled out.

Measured side by side in one process (ratios, never absolute times in tests):

* ``evaluate``: one evaluation of every log (the published m1 and m6) by :class:`Evaluator` on the C bench with
  ``--workers`` threads, warm (the library loaded, the goals cached; against BAM's own evaluation:
  ``benchmarks/fit_speed.py``);
* ``bare``: the same model (the bench of each log, no friction actuator, so no callback) stepped the same
  number of physics steps by MuJoCo alone, one ``mj_step(m, d, n)`` call per log, in this process (the
  models compiled and their data made before the clock starts: stepping only);
* ``bam_rate``: simulated log-seconds per wall second, to compare with BAM's evaluator (40-65 here).

Usage: ``python benchmarks/identification_speed.py [--workers 2] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from mjfriction.identification.bench import bench_params
from mjfriction.identification.evaluate import Evaluator
from mjfriction.identification.logs import read_logs
from mjfriction.identification.model import read_model
from mjfriction.identification.rollout import rollout_logs, rollout_models
from mjfriction.paths import repo_data_dir
from mjfriction.plants.servo_pendulum import ServoPendulum


def bare(logs, actuator) -> float:
    """Wall time of MuJoCo alone stepping every log's bench for its samples (one C call per log)."""
    models = []
    for lg in logs:
        with ServoPendulum(bench_params(lg, actuator), {}, physics_dt=lg.dt) as p:
            models.append((p.model, lg.n))
    data = [mujoco.MjData(m) for m, _ in models]
    t0 = time.perf_counter()
    for (m, n), d in zip(models, data, strict=True):
        mujoco.mj_step(m, d, n)
    return time.perf_counter() - t0


def bare_rollout(logs, actuator, nthread: int) -> float:
    """Wall time of ``mujoco.rollout`` stepping every log's bench without friction or firmware on ``nthread``
    threads, one call per log length: the CPU's limit for stepping these models."""
    from mujoco import rollout

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    models = {}
    for lg in logs:
        p = bench_params(lg, actuator)
        key = (p.mass, p.length, p.arm_mass, lg.dt)
        if key not in models:
            with ServoPendulum(p, {}, physics_dt=lg.dt) as plant:
                models[key] = plant.model
    groups = {}
    for lg in logs:
        p = bench_params(lg, actuator)
        groups.setdefault(lg.n, []).append(models[(p.mass, p.length, p.arm_mass, lg.dt)])
    calls = []
    for n, ms in groups.items():
        init = np.zeros((len(ms), mujoco.mj_stateSize(ms[0], spec)))
        for r, m in enumerate(ms):
            mujoco.mj_getState(m, mujoco.MjData(m), init[r], spec)
        calls.append((ms, init, np.zeros((len(ms), max(n - 1, 1), ms[0].nu))))
    with rollout.Rollout(nthread=nthread) as pool:
        t0 = time.perf_counter()
        for ms, init, ctrl in calls:
            pool.rollout(ms, [mujoco.MjData(ms[0]) for _ in range(nthread)], init, ctrl)
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    data = repo_data_dir() / "sts3215"
    logs = read_logs(data / "logs")
    seconds = sum(lg.n * lg.dt for lg in logs)
    steps = sum(lg.n for lg in logs)
    with Evaluator(logs, workers=args.workers) as ev:
        for name in ("m1", "m6"):
            model = read_model(data / "published" / f"{name}.json")
            ev.maes(model)  # warm-up: workers started, kernels loaded
            times, bares = [], []
            for _ in range(args.repeat):  # interleaved, so that a busy machine slows both alike
                t0 = time.perf_counter()
                maes = ev.maes(model)
                times.append(time.perf_counter() - t0)
                bares.append(bare(logs, model.actuator))
            t, b = float(np.median(times)), float(np.median(bares))
            print(f"{name}: {len(logs)} logs, {seconds:.0f} log-s, {steps} physics steps; evaluate "
                  f"{t:.3f} s with {args.workers} workers ({seconds / t:.0f} log-s per s); bare MuJoCo "
                  f"{b:.3f} s in one process; ratio bare/evaluate {b / t:.3f} (per core "
                  f"{b / (t * args.workers):.3f}); MAE {np.mean(maes):.4f} rad")
            t0 = time.perf_counter()
            models = rollout_models(logs, model.law, model.actuator)
            build = time.perf_counter() - t0
            rolls, bare_rolls = [], []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                sim = rollout_logs(logs, model.law, model.actuator, nthread=args.workers, models=models)
                rolls.append(time.perf_counter() - t0)
                bare_rolls.append(bare_rollout(logs, model.actuator, args.workers))
            r, br = float(np.median(rolls)), float(np.median(bare_rolls))
            mae = float(np.mean([np.mean(np.abs(q - lg.position)) for q, lg in zip(sim, logs, strict=True)]))
            nb = len(set(map(id, models)))
            print(f"{name}: one mujoco.rollout per log length on {args.workers} threads {r:.3f} s (the {nb} "
                  f"bench models built once, {build:.2f} s); bare MuJoCo rolled out the same way {br:.3f} s; ratio "
                  f"bare/rollout {br / r:.3f}; MAE {mae:.4f} rad (the evaluator's: {np.mean(maes):.4f})")


if __name__ == "__main__":
    main()
