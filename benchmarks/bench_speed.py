"""Speed of the friction path, as ratios to bare MuJoCo measured in the same run.

Rows (wagon, 20 s simulated at 1 ms; motor the same):

* bare MuJoCo: the friction actuator removed, no callbacks, ``mj_step(m, d, n)``;
* MuJoCo's own ``frictionloss`` (reference: its soft constraint creeps while it should stick);
* the plant with the injected friction, Python callbacks (``run.injection = "python"``);
* the plant with the compiled callback (``mjfriction.native``), one ``mj_step(m, d, n)`` per period;
* the full ``p1_observer`` scenario (loop, sensors, observer) in memory, and with all its files;
* a SciPy LSODA solution of the same wagon with friction regularised as ``F = tanh(v/eps)*Tustin`` (reference:
  it creeps too, and is slower);

plus the start-up cost of the compiled path: Numba compiling every kernel into an empty cache (one-off, in
a fresh process) and loading them from the cache (every later process).

"Creep" is how far the wagon moves in the first 0.5 s, while the spring pull (1 N preload) is far below
the 8 N static level: 0 for a true stick. Run ``python benchmarks/bench_speed.py`` (prints Markdown tables).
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


def _bare(name: str, actuator: str) -> float:
    spec = mujoco.MjSpec.from_file(str(model_xml(name)))
    spec.delete(spec.actuator(actuator))
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetCallbacks()
    n = int(SIM / m.opt.timestep)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, n)
    return SIM / (time.perf_counter() - t0)


def _frictionloss() -> tuple[float, float]:
    spec = mujoco.MjSpec.from_file(str(model_xml("wagon")))
    spec.delete(spec.actuator("wagon_friction"))
    spec.joint("wagon_slide").frictionloss = Tustin().alpha0
    m = spec.compile()
    d = mujoco.MjData(m)
    d.qpos[0], d.qvel[0] = PRELOAD / WagonParams().stiffness, WagonParams().drive_velocity  # driver; wagon at 0
    mujoco.mj_resetCallbacks()
    mujoco.mj_step(m, d, 500)
    creep = abs(float(d.qpos[1]))
    n = int(SIM / m.opt.timestep)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, n)
    return SIM / (time.perf_counter() - t0), creep


def _plant(cls, params, laws, native: bool, period: int = 10) -> tuple[float, float, float]:
    """(stepping in one mj_step call, the plant's step once per 10-step control period, creep)."""
    with cls(params, laws, native=native) as p:
        p.step(500)
        creep = abs(float(p.true_state()["x"]))  # the wagon starts at x = 0
        p.reset()
        n = int(SIM / p.dt)
        t0 = time.perf_counter()
        mujoco.mj_step(p.model, p.data, n)
        whole = SIM / (time.perf_counter() - t0)
        p.reset()
        t0 = time.perf_counter()
        for _ in range(n // period):  # one call per control period, as the loop does
            p.step(period)
        return whole, SIM / (time.perf_counter() - t0), creep


def _scenario(write: bool) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        run_scenario(ROOT / "scenarios" / "p1_observer.toml", [f"run.duration={SIM}"], write=write,
                     out_dir=out if write else None, progress=False)
        return SIM / (time.perf_counter() - t0)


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
    code = ("import time; t=time.perf_counter(); from mjfriction.native.callback import callback; callback(); "
            "print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout)
    return cold, warm


def main():
    from mjfriction.native.callback import callback

    callback()  # the kernels loaded (or compiled) before anything is timed
    wb = _bare("wagon", "wagon_friction")
    fl, fl_creep = _frictionloss()
    py, py_per, py_creep = _plant(Wagon, WagonParams(preload=PRELOAD), {"wagon_slide": Tustin()}, native=False)
    nat, nat_per, nat_creep = _plant(Wagon, WagonParams(preload=PRELOAD), {"wagon_slide": Tustin()}, native=True)
    mem = _scenario(False)
    files = _scenario(True)
    ls, ls_creep = _lsoda()
    mb = _bare("dcmotor", "rotor_friction")
    mpy, mpy_per, _ = _plant(DCMotor, DCMotorParams(), {"rotor_hinge": LuGre()}, native=False, period=20)
    mnat, mnat_per, _ = _plant(DCMotor, DCMotorParams(), {"rotor_hinge": LuGre()}, native=True, period=20)
    cold, warm = _startup()
    print(f"{SIM:g} s simulated at a 1 ms step; ratios against bare MuJoCo measured in this run\n")
    print("| wagon (Tustin, P1) | simulated s / wall s | ratio to bare | creep in 0.5 s at 1 N (m) |")
    print("|---|---|---|---|")
    for name, v, cr in [("bare MuJoCo, no friction", wb, None),
                        ("MuJoCo frictionloss = 8 N (reference)", fl, fl_creep),
                        ("injected Tustin, Python callbacks", py, py_creep),
                        ("injected Tustin, compiled callback", nat, nat_creep),
                        ("  the same, plant.step once per 10 ms control period", nat_per, None),
                        ("p1_observer scenario, in memory", mem, None),
                        ("p1_observer scenario, with run.mcap, run.rrd, plot, summary", files, None),
                        ("SciPy LSODA, tanh-regularised Tustin (reference)", ls, ls_creep)]:
        print(f"| {name} | {v:,.0f} | {v / wb:.3f} | {'' if cr is None else f'{cr:.2e}'} |")
    print("\n| DC motor (LuGre, P4) | simulated s / wall s | ratio to bare |")
    print("|---|---|---|")
    for name, v in [("bare MuJoCo, no friction", mb), ("injected LuGre + ripple, Python callbacks", mpy),
                    ("injected LuGre + ripple, compiled callback", mnat),
                    ("  the same, plant.step once per 20 ms control period (P4)", mnat_per)]:
        print(f"| {name} | {v:,.0f} | {v / mb:.3f} |")
    print(f"\ncompiled path start-up: {cold:.1f} s compiling into an empty Numba cache (once), "
          f"{warm:.2f} s loading it (every later process)")


if __name__ == "__main__":
    main()
