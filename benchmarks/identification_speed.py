"""Speed of the identification's evaluator: one evaluation of the 180 STS3215 logs, against bare MuJoCo.

Measured side by side in one process (ratios, never absolute times in tests):

* ``evaluate``: one evaluation of every log (the published m1 and m6) by :class:`Evaluator` with
  ``--workers`` processes, warm (the workers hold the logs, Numba's kernels are loaded);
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


if __name__ == "__main__":
    main()
