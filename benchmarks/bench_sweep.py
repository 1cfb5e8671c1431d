"""Sweep throughput (1 vs 2 workers) and per-run overhead of each executor.

    python benchmarks/bench_sweep.py [--runs 16] [--duration 10]

Everything is measured in this one run on this machine:

* throughput: the same sweep of ``--runs`` wagon runs of ``--duration``
  simulated seconds, local executor with 1 and 2 workers, Ray with 2;
  reported as runs/s and as the ratio to local with 1 worker;
* overhead: runs of 0.01 s simulated (so almost all is overhead) on one
  executor with 1 worker: start-up = time to start the executor and return
  the first run, less that run's own time; per-run overhead = wall time of
  N further runs / N - median run time (the worker's own time: validate,
  compile, simulate, summarise), i.e. dispatch and return of one run.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from mjfriction.sweep import load_sweep, run_sweep
from mjfriction.sweep.executors import make_executor

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "scenarios" / "p1_stickslip_pull.toml"

SWEEP = """
[sweep]
scenario = "{base}"
metrics = ["regime", "spring_force_ptp_tail"]
logs = "none"
[set]
"run.duration" = {duration}
"analysis.tail" = {tail}
[[axis]]
key = "plant.stiffness"
range = [1.0, 100.0]
num = {n}
scale = "log"
"""


def sweep_file(folder: Path, n: int, duration: float) -> Path:
    p = folder / f"bench_{n}_{duration:g}.toml"
    p.write_text(SWEEP.format(base=BASE.as_posix(), duration=duration, tail=min(duration, 5.0), n=n))
    return p


def timed(path: Path, out: Path, executor: str, workers: int):
    t0 = time.perf_counter()
    res = run_sweep(load_sweep(path), executor=executor, workers=workers, out_dir=out, progress=False)
    wall = time.perf_counter() - t0
    assert res.status == "complete" and all(r["status"] == "ok" for r in res.rows), res.failed
    return wall, [r["run_wall_s"] for r in res.rows]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--duration", type=float, default=40.0)
    ap.add_argument("--overhead-runs", type=int, default=40)
    args = ap.parse_args()
    try:
        import ray  # noqa: F401
        executors = [("local", 1), ("local", 2), ("ray", 2)]
    except ImportError:
        executors = [("local", 1), ("local", 2)]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        p = sweep_file(tmp, args.runs, args.duration)
        print(f"throughput: {args.runs} runs of {args.duration:g} s simulated")
        print("| executor | workers | wall s (with start-up) | runs/s | ratio to local x1 | mean run s |")
        print("|---|---|---|---|---|---|")
        base = None
        for ex, w in executors:
            wall, runs = timed(p, tmp / f"tp_{ex}_{w}", ex, w)
            rate = args.runs / wall
            base = base or rate
            print(f"| {ex} | {w} | {wall:.2f} | {rate:.2f} | {rate / base:.2f} | {statistics.mean(runs):.3f} |")
        print(f"\noverhead: runs of 0.01 s simulated, 1 worker: 1 run, then {args.overhead_runs} more")
        print("| executor | start-up s | per-run overhead ms | median run ms |")
        print("|---|---|---|---|")
        sw = load_sweep(sweep_file(tmp, args.overhead_runs + 1, 0.01))
        first, rest = sw.tasks[:1], sw.tasks[1:]
        for ex in sorted({e for e, _ in executors}):
            t0 = time.perf_counter()
            executor = make_executor(ex, sw.base_raw, sw.base.path, sw.info.metrics, None, workers=1)
            r1 = list(executor.run(first))
            start = time.perf_counter() - t0 - r1[0]["run_wall_s"]
            t0 = time.perf_counter()
            rn = list(executor.run(rest))
            wn = time.perf_counter() - t0
            executor.finish()
            med = statistics.median(r["run_wall_s"] for r in rn)
            print(f"| {ex} | {start:.2f} | {(wn / len(rest) - med) * 1e3:.1f} | {med * 1e3:.1f} |")


if __name__ == "__main__":
    main()
