"""The same scenario and seed give bit-identical logs and results in any process, with any worker count.

Two fresh processes with different hash seeds and thread counts run every shipped scenario and must agree
on every logged double and every summary value (tests/system/determinism_digest.py); one sweep run with 1 and with
2 workers must write the same results. Mutation caught: anything that depends on the process (set or dict
order under PYTHONHASHSEED, a random generator without the scenario's seed, a threaded reduction, a worker's
own state leaking into its runs).
"""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # the whole module (see pyproject's markers)

HERE = Path(__file__).resolve().parent


def _digests(hash_seed: int, threads: int) -> dict:
    env = {**os.environ, "PYTHONHASHSEED": str(hash_seed), "OMP_NUM_THREADS": str(threads),
           "OPENBLAS_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads), "NUMBA_NUM_THREADS": str(threads)}
    r = subprocess.run([sys.executable, str(HERE / "determinism_digest.py")], capture_output=True, text=True,
                       env=env, timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_every_shipped_scenario_is_bit_identical_in_two_fresh_processes():
    a, b = _digests(1, 1), _digests(2, 2)
    assert len(a) >= 15, sorted(a)  # every shipped scenario that is not a sweep
    assert a == b, sorted(k for k in a if a[k] != b.get(k))


def _rows(folder: Path) -> list[dict]:
    with open(folder / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r.pop("run_wall_s", None)  # wall-clock time: the one column that may differ
    # results.csv is appended as runs finish (crash-safe, resumable): its order is the completion order by
    # design; the run index orders it (results.parquet and summary.csv are written sorted)
    return sorted(rows, key=lambda r: int(r["index"]))


def test_a_sweep_gives_the_same_results_with_one_and_two_workers(tmp_path):
    outs = []
    for workers in (1, 2):
        out = tmp_path / f"w{workers}"
        r = subprocess.run([sys.executable, "-m", "mjfriction.cli", "sweep", "p2_tolerance", "--workers",
                            str(workers), "--no-progress", "--out", str(out)], capture_output=True, text=True,
                           timeout=1800)
        assert r.returncode in (0, 1), r.stderr[-3000:]  # 1: some runs lost (the sweep's point: impulses)
        outs.append(out)
    a, b = _rows(outs[0]), _rows(outs[1])
    assert len(a) == 42 and a == b
    for name in ("tolerance.md", "summary.csv"):
        assert (outs[0] / name).read_text() == (outs[1] / name).read_text(), name


def test_runs_in_threads_give_the_same_logs_as_one_after_another():
    """Four runs at once on a thread pool, on the engine plugin (every shipped law's path), give every logged
    double of the same runs one after another: what docs/injection.md says is supported (the Python path, MuJoCo's
    process-wide callbacks, is for one thread at a time: processes). Mutation caught: a plugin instance's state
    shared between models (a thread's friction computed with another's law or state)."""
    from concurrent.futures import ThreadPoolExecutor

    import numpy as np

    from mjfriction import run_scenario

    cases = [("p1_pid", []), ("p1_observer", []), ("p2_lqr", []),
             ("p4_pid", ["analysis.rms_start=0.0", "analysis.rms_length=0.0"])]

    def one(case):
        name, extra = case
        return run_scenario(name, ["run.duration=3.0", "analysis.tail=1.0", *extra], write=False).data

    serial = [one(c) for c in cases]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(one, cases))
    for a, b in zip(serial, threaded, strict=True):
        for topic, sig in a.signals.items():
            for name, v in sig.items():
                np.testing.assert_array_equal(v, b.signals[topic][name], err_msg=f"{topic}.{name}")
