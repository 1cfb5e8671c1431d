"""Speed of the wagon testbed: simulated seconds per wall-clock second, as ratios.

Measured in one process, one after the other, on the same compiled model:
(1) bare MuJoCo stepping (``mj_step`` with ``nstep``) of the wagon model with
the friction actuator removed and no callbacks; (2) the plant with friction
injected through the Python callbacks (Tustin law); (3) the full scenario
``p1_observer`` through the sampled-data loop, without writing files.
Run: ``python benchmarks/bench_wagon.py``.
"""

from __future__ import annotations

import time
from pathlib import Path

import mujoco

from mjfriction import run_scenario
from mjfriction.friction import Tustin
from mjfriction.paths import model_xml
from mjfriction.plants import Wagon, WagonParams

SIM = 20.0


def bare() -> float:
    spec = mujoco.MjSpec.from_file(str(model_xml("wagon")))
    spec.delete(spec.actuator("wagon_friction"))
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetCallbacks()
    n = int(SIM / m.opt.timestep)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, n)
    return SIM / (time.perf_counter() - t0)


def injected() -> float:
    with Wagon(WagonParams(), {"wagon_slide": Tustin()}) as p:
        n = int(SIM / p.dt)
        t0 = time.perf_counter()
        p.step(n)
        return SIM / (time.perf_counter() - t0)


def scenario() -> float:
    root = Path(__file__).resolve().parents[1]
    t0 = time.perf_counter()
    run_scenario(root / "scenarios" / "p1_observer.toml", [f"run.duration={SIM}"], write=False)
    return SIM / (time.perf_counter() - t0)


def main():
    b = bare()
    i = injected()
    s = scenario()
    print(f"{SIM:g} s simulated at a 1 ms step (wagon model)\n")
    print("| configuration | simulated s / wall s | ratio to bare MuJoCo |")
    print("|---|---|---|")
    for name, v in [("bare MuJoCo, no friction callbacks", b), ("plant with injected Tustin friction", i),
                    ("p1_observer scenario (loop, sensors, observer, in-memory log)", s)]:
        print(f"| {name} | {v:,.0f} | {v / b:.4f} |")


if __name__ == "__main__":
    main()
