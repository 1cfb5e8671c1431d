"""Speed of the friction path, as ratios to bare MuJoCo measured in the same run.

Rows (wagon, 20 s simulated at 1 ms; motor the same; each stepping row the best of 5 runs):

* bare MuJoCo: the friction actuator removed, no callbacks, ``mj_step(m, d, n)``;
* MuJoCo's own ``frictionloss`` (reference: its soft constraint creeps while it should stick);
* the plant with the injected friction, Python callbacks (``run.injection = "python"``);
* the plant on the engine plugin (``mjfriction.engine``, the default path), one ``mj_step(m, d, n)`` per period;
* the whole ``p1_observer`` run (build, loop, sensors, observer, files) at 20 s and at its own 100 s: in
  memory, then adding run.mcap, run.rrd and plot.png one by one (each stage's cost is the difference);
* a SciPy LSODA solution of the same wagon with friction regularised as ``F = tanh(v/eps)*Tustin`` (reference:
  it creeps too, and is slower);

plus the start-up cost of the engine plugin (``mjfriction.load_plugin()`` in a fresh process, the first and a
later one: the library is built at install, so both only load it); the start of a P4 run (its PID
tuning, gains cache off) in two processes at once, as in a 2-worker sweep; and with ``--sweep`` the wall time
of the P4 Table 1 sweep before (Python callbacks, no gains cache) and after.

"Creep" is how far the wagon moves in the first 0.5 s, while the spring pull (1 N preload) is far below
the 8 N static level: 0 for a true stick. Run ``python benchmarks/bench_speed.py [--sweep]`` (prints
Markdown tables).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from mjfriction import run_scenario
from mjfriction.friction import LuGre, Tustin
from mjfriction.paths import model_xml
from mjfriction.plants import DCMotor, DCMotorParams, Wagon, WagonParams

SIM = 20.0
PRELOAD = 1.0  # N: the string's pull at t = 0, far below the 8 N static level
ROOT = Path(__file__).resolve().parents[1]


REPEAT = 5  # every stepping row is the best of this many runs (timeit's rule: the others were disturbed)


def _best(run) -> float:
    """Simulated s per wall s of ``run()`` (which simulates SIM seconds), best of REPEAT."""
    best = 0.0
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        run()
        best = max(best, SIM / (time.perf_counter() - t0))
    return best


def _bare(name: str, actuator: str) -> float:
    spec = mujoco.MjSpec.from_file(str(model_xml(name)))
    spec.delete(spec.actuator(actuator))
    m = spec.compile()
    d = mujoco.MjData(m)
    n = int(SIM / m.opt.timestep)

    def run():
        mujoco.mj_resetData(m, d)
        mujoco.mj_step(m, d, n)
    return _best(run)


def _frictionloss() -> tuple[float, float]:
    spec = mujoco.MjSpec.from_file(str(model_xml("wagon")))
    spec.delete(spec.actuator("wagon_friction"))
    spec.joint("wagon_slide").frictionloss = Tustin().alpha0
    m = spec.compile()
    d = mujoco.MjData(m)

    def start():
        mujoco.mj_resetData(m, d)
        d.qpos[0], d.qvel[0] = PRELOAD / WagonParams().stiffness, WagonParams().drive_velocity  # driver; wagon at 0
    start()
    mujoco.mj_step(m, d, 500)
    creep = abs(float(d.qpos[1]))
    n = int(SIM / m.opt.timestep)

    def run():
        start()
        mujoco.mj_step(m, d, n)
    return _best(run), creep


def _plant(cls, params, laws, native: bool, period: int = 10) -> tuple[float, float, float]:
    """(stepping in one mj_step call, the plant's step once per 10-step control period, creep)."""
    with cls(params, laws, native=native) as p:
        p.step(500)
        creep = abs(float(p.true_state()["x"]))  # the wagon starts at x = 0
        n = int(SIM / p.dt)

        def whole():
            p.reset()
            mujoco.mj_step(p.model, p.data, n)

        def per_period():  # one call per control period, as the loop does
            p.reset()
            for _ in range(n // period):
                p.step(period)
        return _best(whole), _best(per_period), creep


SCENARIO_STAGES = (("in memory", [], False),
                   ("+ run.mcap", ["outputs.rerun=false", "outputs.plots=false"], True),
                   ("+ run.rrd", ["outputs.plots=false"], True),
                   ("+ plot.png: every file", [], True))


def _scenario(duration: float, extra=(), write: bool = True) -> float:
    """Simulated s per wall s of the whole ``p1_observer`` run (build, loop, files), best of two."""
    best = 0.0
    for _ in range(2):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            run_scenario(ROOT / "scenarios" / "p1_observer.toml", [f"run.duration={duration}", *extra], write=write,
                         out_dir=out if write else None, progress=False)
            best = max(best, duration / (time.perf_counter() - t0))
    return best


def _lsoda(eps: float = 1e-4) -> tuple[float, float]:
    from scipy.integrate import solve_ivp

    law, wp = Tustin(), WagonParams(preload=PRELOAD)
    k, c, m, v1 = wp.stiffness, wp.damping, wp.mass, wp.drive_velocity
    x10, x0 = wp.preload / wp.stiffness, 0.0

    def rhs(t, y):
        x, v = y
        spring = k * (x10 + v1 * t - x) + c * (v1 - v)
        f = np.tanh(v / eps) * law.slip_force(abs(v), 1.0)
        return [v, (spring - f) / m]

    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, SIM), [x0, 0.0], method="LSODA", rtol=1e-8, atol=1e-10, dense_output=True)
    wall = time.perf_counter() - t0
    creep = abs(float(sol.sol(0.5)[0]) - x0)
    return SIM / wall, creep


def _startup() -> tuple[float, float]:
    code = (
        "import time; t=time.perf_counter(); import mjfriction; mjfriction.load_plugin(); "
        "print(time.perf_counter()-t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "XDG_CACHE_HOME": cache}
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout)
    return cold, warm


_BUILD = """
import time; t = time.perf_counter()
from mjfriction import run_scenario
run_scenario({path!r}, ["run.duration=0.02", "analysis.tail=0.02", "analysis.rms_start=0.0",
                        "analysis.rms_length=0.02"], write=False)
print(time.perf_counter() - t)
"""


def _p4_build(workers: int = 2) -> list[float]:
    """Wall time of a P4 run's start (plant, PID tuning, observer; 1 control period) in ``workers`` processes
    started together, the gains cache off: what each worker of a sweep pays before its first run."""
    env = {**os.environ, "MJFRICTION_CACHE_DIR": "off"}
    code = _BUILD.format(path=str(ROOT / "scenarios" / "p4_pid.toml"))
    procs = [subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(workers)]
    return [float(p.communicate()[0]) for p in procs]


def _sweep(before: bool) -> float:
    """Wall time of ``mjfriction sweep scenarios/p4_table1.toml --workers 2`` (40 runs, 5.9e3 s simulated).
    Before: the Python callbacks and no gains cache; after: the engine plugin with an empty gains cache (the
    cache fills during the sweep)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "MJFRICTION_CACHE_DIR": "off" if before else str(Path(tmp) / "cache")}
        cmd = [sys.executable, "-m", "mjfriction", "sweep", str(ROOT / "scenarios" / "p4_table1.toml"), "--workers",
               "2", "--out", str(Path(tmp) / "out"), "--no-progress"] + (["--set", "run.injection=python"] if before
                                                                         else [])
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, check=True, capture_output=True)
        return time.perf_counter() - t0


def main():
    from mjfriction import load_plugin

    load_plugin()  # the engine plugin loaded (or built) before anything is timed
    # every row against a bare timing of its model taken right before it (side by side: this host's speed
    # changes from one second to the next)
    wb = _bare("wagon", "wagon_friction")
    b_fl, (fl, fl_creep) = _bare("wagon", "wagon_friction"), _frictionloss()
    b_py, (py, _, py_creep) = _bare("wagon", "wagon_friction"), _plant(
        Wagon, WagonParams(preload=PRELOAD), {"wagon_slide": Tustin()}, native=False)
    b_nat, (nat, nat_per, nat_creep) = _bare("wagon", "wagon_friction"), _plant(
        Wagon, WagonParams(preload=PRELOAD), {"wagon_slide": Tustin()}, native=True)
    stages = {d: [(name, _bare("wagon", "wagon_friction"), _scenario(d, extra, write))
                  for name, extra, write in SCENARIO_STAGES] for d in (SIM, 100.0)}
    b_ls, (ls, ls_creep) = _bare("wagon", "wagon_friction"), _lsoda()
    mb = _bare("dcmotor", "rotor_friction")
    b_mpy, (mpy, _, _) = _bare("dcmotor", "rotor_friction"), _plant(
        DCMotor, DCMotorParams(), {"rotor_hinge": LuGre()}, native=False, period=20)
    b_mnat, (mnat, mnat_per, _) = _bare("dcmotor", "rotor_friction"), _plant(
        DCMotor, DCMotorParams(), {"rotor_hinge": LuGre()}, native=True, period=20)
    cold, warm = _startup()
    print(f"{SIM:g} s simulated at a 1 ms step; each ratio against bare MuJoCo (the same model without its friction "
          "actuator) timed right before it\n")
    print("| wagon (Tustin, P1) | simulated s / wall s | ratio to bare | creep in 0.5 s at 1 N (m) |")
    print("|---|---|---|---|")
    for name, v, b, cr in [("bare MuJoCo, no friction", wb, wb, None),
                           ("MuJoCo frictionloss = 8 N (reference)", fl, b_fl, fl_creep),
                           ("injected Tustin, Python callbacks", py, b_py, py_creep),
                           ("injected Tustin, engine plugin", nat, b_nat, nat_creep),
                           ("  the same, plant.step once per 10 ms control period", nat_per, b_nat, None),
                           ("SciPy LSODA, tanh-regularised Tustin (reference)", ls, b_ls, ls_creep)]:
        print(f"| {name} | {v:,.0f} | {v / b:.3f} | {'' if cr is None else f'{cr:.2e}'} |")
    print("\n| DC motor (LuGre, P4) | simulated s / wall s | ratio to bare |")
    print("|---|---|---|")
    for name, v, b in [("bare MuJoCo, no friction", mb, mb),
                       ("injected LuGre + ripple, Python callbacks", mpy, b_mpy),
                       ("injected LuGre + ripple, engine plugin", mnat, b_mnat),
                       ("  the same, plant.step once per 20 ms control period (P4)", mnat_per, b_mnat)]:
        print(f"| {name} | {v:,.0f} | {v / b:.3f} |")
    print("\n| p1_observer scenario (whole run: build, loop, files) | simulated s / wall s | ratio to bare |")
    print("|---|---|---|")
    for d, rows in stages.items():
        for name, b, v in rows:
            print(f"| {d:g} s simulated, {name} | {v:,.0f} | {v / b:.3f} |")
    print(f"\nengine plugin start-up: {cold:.2f} s in a first process, {warm:.2f} s in a later one")
    builds = _p4_build()
    print("P4 run start (PID tuning, gains cache off) in 2 processes at once: "
          + ", ".join(f"{b:.1f} s" for b in builds))
    if "--sweep" in sys.argv:
        before, after = _sweep(True), _sweep(False)
        print(f"P4 Table 1 sweep (40 runs, 2 workers): {before:.0f} s on the Python callbacks without a gains "
              f"cache, {after:.0f} s on the engine plugin with an empty one: {before / after:.2f}x")


if __name__ == "__main__":
    main()
