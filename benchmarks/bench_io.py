"""The logs' speed (issue 27): a run with its files, in memory and with run.mcap, and reading it back, as
ratios to bare MuJoCo measured in the same run.

Rows (``p1_observer``: the wagon at a 1 ms step, a 10 ms control period, 9 channels logged at 100 Hz):

* bare MuJoCo: the wagon without its friction actuator, ``mj_step(m, d, n)`` in calls of 10 simulated s,
  measured beside each measurement below for as long as it (half just before it, half just after): its rate
  over that window (simulated s over wall s) is the measurement's denominator. This host's speed changes
  from one second to the next (bare MuJoCo alone: 220-690 sim-s/s in twelve calls half a second apart), so
  the run and bare MuJoCo are each averaged over the same stretch of time. The fastest 10 s call in the
  window (the least disturbed moment, what the script used until 2026-12-20) is kept too: its ratio, a
  lower bound, is printed beside;
* the whole run through the CLI (``python -m mjfriction run``, a fresh process: start-up, loop, every file)
  for 1000 s and for its own 100 s, with its file worker and with ``--no-worker``, 3 of each interleaved
  with the baseline's: the median ratio and the range;
* one ``run_scenario`` call (the API, the files in the run's process) of 100 s in a fresh process, with every
  file as the process's first run and as a later one, and in memory: ours and, with ``--baseline``, the
  baseline's, 3 of each interleaved (the issue's 0.059 "with every file" and 0.16 "in memory" were of this
  call; a subprocess each, so that the baseline's code is measured the same way);
* in memory (``run_scenario(..., write=False)``) and with ``run.mcap`` alone, 100 s, with the compiled writer
  (foxglove-sdk), with the ``mcap`` package's (the reference), and with the compiled writer in a file worker
  (the CLI's path): 5 rounds of the four interleaved, the median ratio and the range;
* ``read_run`` of the 100 s run with every channel: from the column sidecar, and from the MCAP alone.

``--baseline SRC``: the CLI rows again with ``PYTHONPATH=SRC`` (another checkout's ``src``: the code before),
interleaved with ours, so both are measured on the same machine at the same time. ``--sweep``: the wall time
of ``mjfriction sweep p4_table1 --workers 2`` (40 runs), ours and, with ``--baseline``, the baseline's.

Run ``python benchmarks/bench_io.py [--baseline ../other/src] [--sweep]`` (prints Markdown tables).
"""

from __future__ import annotations

import argparse
import functools
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco

REPEAT = 5


class Bare:
    """Bare MuJoCo: the wagon without its friction actuator and without callbacks, compiled once."""

    def __init__(self):
        from mjfriction.paths import model_xml

        spec = mujoco.MjSpec.from_file(str(model_xml("wagon")))
        spec.delete(spec.actuator("wagon_friction"))
        self.m = spec.compile()
        self.d = mujoco.MjData(self.m)
        self.n = int(10.0 / self.m.opt.timestep)  # 10 simulated s a call

    def window(self, seconds: float) -> tuple[float, float, float]:
        """``(simulated s, wall s, fastest call's rate)`` of 10 s calls for at least ``seconds`` of wall time
        (3 calls at least)."""
        sim = wall = best = 0.0
        calls = 0
        while wall < seconds or calls < 3:
            mujoco.mj_resetData(self.m, self.d)
            t0 = time.perf_counter()
            mujoco.mj_step(self.m, self.d, self.n)
            dt = time.perf_counter() - t0
            sim, wall, best, calls = sim + 10.0, wall + dt, max(best, 10.0 / dt), calls + 1
        return sim, wall, best


@functools.cache
def _bare() -> Bare:
    return Bare()


def beside(measure, guess: float) -> tuple[float, float, float]:
    """``(rate, bare, bare_best)``: ``measure()``'s rate (simulated s per wall s), bare MuJoCo's rate over a
    window as long as the measurement (``guess`` s before it, the rest after it; see the module docstring)
    and the fastest bare call in that window."""
    s0, w0, b0 = _bare().window(guess / 2)
    t0 = time.perf_counter()
    rate = measure()
    took = time.perf_counter() - t0
    s1, w1, b1 = _bare().window(max(took - w0, 0.0))
    return rate, (s0 + s1) / (w0 + w1), max(b0, b1)


def _env(src: str | None) -> dict[str, str]:
    """This process's environment, with another checkout's ``src`` first on the path where given."""
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    return env


def cli_rate(duration: float, src: str | None = None, extra: tuple[str, ...] = ()) -> float:
    """Simulated s per wall s of ``python -m mjfriction run p1_observer`` with every file, in a fresh process
    (``src``: another checkout's ``src`` first on the path; ``extra``: more arguments)."""
    env = _env(src)
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "mjfriction", "run", "p1_observer", "--set", f"run.duration={duration}",
               "--out", out, "--no-progress", *extra]
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, check=True, capture_output=True)
        return duration / (time.perf_counter() - t0)


_API = """
import sys, tempfile, time
from mjfriction import run_scenario
mode, duration = sys.argv[1], float(sys.argv[2])
if mode != "every file, first call":  # a session that has run before: its libraries imported, the kernels loaded
    with tempfile.TemporaryDirectory() as out:
        run_scenario("p1_observer", ["run.duration=1"], out_dir=out)
with tempfile.TemporaryDirectory() as out:
    t0 = time.perf_counter()
    run_scenario("p1_observer", [f"run.duration={duration}"], out_dir=None if mode == "in memory" else out)
    print(time.perf_counter() - t0)
"""

API_MODES = ("every file, first call", "every file", "in memory")


def api_rate(duration: float, mode: str, src: str | None = None) -> float:
    """Simulated s per wall s of one ``run_scenario("p1_observer", ...)`` call in a fresh process (the API, no
    file worker: the files in the run's process), ``src`` first on the path: ``mode`` "every file, first call"
    (the process's first run: the kernels loaded and the libraries imported inside the call), "every file" or
    "in memory" (a session that has run before). A subprocess, so that a baseline's code is measured the same
    way; the call alone is timed."""
    env = _env(src)
    out = subprocess.run([sys.executable, "-c", _API, mode, str(duration)], env=env, check=True, capture_output=True,
                         text=True).stdout
    return duration / float(out.split()[-1])


def memory_and_mcap(duration: float = 100.0) -> dict[str, list[tuple[float, float, float]]]:
    """Simulated s per wall s of the whole ``run_scenario`` call (build, loop, summary, files) in memory, with
    run.mcap alone by each writer in this process, and with run.mcap written by a file worker (started once
    and warm, as the CLI's is by the time its loop starts): REPEAT rounds of the four, interleaved, each
    measurement with bare MuJoCo beside it (:func:`beside`); ``{row: [(rate, bare, bare_best)]}``."""
    from mjfriction import run_scenario
    from mjfriction.sinks import mcap_sink
    from mjfriction.sinks.file_worker import FileWorker

    names = ["in memory", "+ run.mcap, foxglove-sdk", "+ run.mcap, mcap package",
             "+ run.mcap, foxglove-sdk in the file worker"]
    out: dict[str, list[tuple[float, float, float]]] = {}
    original = mcap_sink.default_writer
    worker = FileWorker.start(min_cores=1)
    if worker is None:
        names.pop()

    def one(name):
        with tempfile.TemporaryDirectory() as folder:
            mcap_sink.default_writer = (lambda w="mcap" if "package" in name else "foxglove": w)
            write = name != "in memory"
            t0 = time.perf_counter()
            run_scenario("p1_observer", [f"run.duration={duration}", "outputs.rerun=false", "outputs.plots=false"],
                         write=write, out_dir=folder if write else None,
                         file_worker=worker if "worker" in name else None)
            return duration / (time.perf_counter() - t0)

    try:
        for _ in range(REPEAT):
            for name in names:
                out.setdefault(name, []).append(beside(lambda n=name: one(n), duration / 100.0))
    finally:
        mcap_sink.default_writer = original
        if worker is not None:
            worker.close()
    return out


def read_back(duration: float = 100.0) -> dict[str, float]:
    """Wall s of read_run of a ``duration`` s p1_observer run (every channel): the sidecar, the MCAP alone."""
    from mjfriction import read_run, run_scenario
    from mjfriction.sinks.mcap_sink import read_mcap

    with tempfile.TemporaryDirectory() as out:
        run_scenario("p1_observer", [f"run.duration={duration}", "outputs.rerun=false", "outputs.plots=false"],
                     out_dir=out)
        t0 = time.perf_counter()
        read_run(out)
        t1 = time.perf_counter()
        read_mcap(Path(out) / "run.mcap")
        t2 = time.perf_counter()
    return {"read_run (run.npz beside run.mcap)": t1 - t0, "read_mcap (run.mcap alone)": t2 - t1}


def sweep_wall(src: str | None = None) -> float:
    env = _env(src)
    with tempfile.TemporaryDirectory() as tmp:
        env["MJFRICTION_CACHE_DIR"] = str(Path(tmp) / "cache")
        cmd = [sys.executable, "-m", "mjfriction", "sweep", "p4_table1", "--workers", "2", "--out",
               str(Path(tmp) / "out"), "--no-progress"]
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, check=True, capture_output=True)
        return time.perf_counter() - t0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", help="another checkout's src folder: the code before, measured beside ours")
    ap.add_argument("--sweep", action="store_true", help="also the P4 Table 1 sweep's wall time")
    args = ap.parse_args(argv)
    from mjfriction import load_plugin

    load_plugin()  # the engine plugin loaded before anything is timed
    cli_rate(1.0)  # and each checkout's caches filled
    if args.baseline:
        cli_rate(1.0, args.baseline)
    rows = []  # (name, [(rate, bare, bare_best)], the baseline's [(rate, bare, bare_best)])

    for duration in (1000.0, 100.0):  # interleaved, 3 each: ours, ours in one process, the baseline's
        ours, one, base = [], [], []
        for _ in range(3):
            ours.append(beside(lambda d=duration: cli_rate(d), duration / 80.0))
            one.append(beside(lambda d=duration: cli_rate(d, extra=("--no-worker",)), duration / 80.0))
            if args.baseline:
                base.append(beside(lambda d=duration: cli_rate(d, args.baseline), duration / 40.0))
        rows.append((f"CLI, {duration:g} s, every file", ours, base))
        rows.append((f"CLI, {duration:g} s, every file, --no-worker", one, []))
    for mode in API_MODES:  # one run_scenario call, 100 s, ours and the baseline's interleaved, 3 each
        ours, base = [], []
        for _ in range(3):
            ours.append(beside(lambda m=mode: api_rate(100.0, m), 2.0))
            if args.baseline:
                base.append(beside(lambda m=mode: api_rate(100.0, m, args.baseline), 3.0))
        rows.append((f"run_scenario, 100 s, {mode}", ours, base))
    mem = memory_and_mcap()
    rows += [(f"100 s, {name}", pairs, []) for name, pairs in mem.items()]

    def ratios(meas, best=False):  # sorted; an odd count of measurements (3, REPEAT = 5): the median is the middle
        return sorted(r / (bb if best else b) for r, b, bb in meas)

    def median(meas, best=False):
        rs = ratios(meas, best)
        return rs[len(rs) // 2]

    def cell(meas, best=False):
        rs = ratios(meas, best)
        return f"{median(meas, best):.3f} [{rs[0]:.3f}-{rs[-1]:.3f}]" if rs else ""

    print("Each measurement's ratio is to bare MuJoCo (the wagon without friction) over a window as long as the "
          "measurement, half before and half after it (against the fastest bare call in that window: the "
          "column 'against bare's best'); the median of the measurements, their range in brackets\n")
    print("| p1_observer | simulated s / wall s | bare MuJoCo beside it | ratio to bare | against bare's best "
          "| baseline ratio | baseline against bare's best |")
    print("|---|---|---|---|---|---|---|")
    for name, meas, base in rows:
        rate, bare, _ = sorted(meas, key=lambda p: p[0] / p[1])[len(meas) // 2]  # the median measurement
        print(f"| {name} | {rate:,.0f} | {bare:,.0f} | {cell(meas)} | {cell(meas, True)} | {cell(base)} "
              f"| {cell(base, True)} |")

    m = median(mem["in memory"])
    print("\nwith run.mcap against in memory (medians of the ratios): "
          + ", ".join(f"{median(v) / m:.2f} ({k.split(', ', 1)[1]})" for k, v in mem.items()
                      if k != "in memory"))
    for name, wall in read_back().items():
        print(f"{name}, 100 s run: {wall:.3f} s")
    if args.sweep:
        ours = sweep_wall()
        line = f"P4 Table 1 sweep (40 runs, 2 workers): {ours:.0f} s"
        if args.baseline:
            line += f"; baseline {sweep_wall(args.baseline):.0f} s"
        print(line)


if __name__ == "__main__":
    main()
