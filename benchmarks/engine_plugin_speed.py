"""Speed of the engine plugin against the Python callbacks and MuJoCo's own friction, as ratios to bare MuJoCo.

A 1 kg slider at a 1 ms step pushed by a slow sine (through stick and slip) with each shipped law, and the
plants of shipped scenarios (P1's wagon, P4's motor) with their own friction, their first control driven by
the same sine; 20 000 ``mj_step`` calls per timing. Every case is timed in turn, ``--repeats`` rounds, and each
case's time is divided by the bare model's time taken right before it (side by side, so a busy machine slows
both alike); the table gives the median ratio of steps per second to bare MuJoCo (1.0: as fast as no friction at
all) and the round-to-round range, for ``mj_step`` called from Python and for the same steps in a C loop (one
``mujoco.rollout`` call: no interpreter between steps; not for the Python callbacks). Also the start-up a
process pays before its first step: ``mjfriction.load_plugin()`` in a fresh interpreter, after one warm-up run
so caches are filled.

Run: ``python benchmarks/engine_plugin_speed.py [--repeats 7] [--csv FILE]`` (prints a Markdown table).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
import time

import mujoco
import numpy as np

from mjfriction.engine import load_plugin
from mjfriction.engine.export import attach_law
from mjfriction.friction import Classical, Dahl, Karnopp, LuGre, ModifiedDahl, Stribeck, Tustin, Walrath
from mjfriction.friction.extended import ExtendedFriction
from mjfriction.injection import FrictionBinding, dispatcher

FS, FK, H, N = 10.0, 8.0, 1e-3, 20_000
BASE = """<mujoco><option timestep="{h}"/>
<worldbody><body name="b"><joint name="x" type="slide" axis="1 0 0" {joint}/>
<geom type="box" size=".1 .1 .1" mass="1" contype="0" conaffinity="0"/></body></worldbody>
<actuator><motor name="push" joint="x"/>{act}</actuator></mujoco>"""
LAWS = {"karnopp": Karnopp(fc=FK, fs=FS, dv=1e-3), "classical": Classical(fs_pos=FS, fs_neg=FS, fk_pos=FK,
                                                                           fk_neg=FK),
        "stribeck": Stribeck(fs=FS, fk=FK, v_stribeck=1e-3), "tustin": Tustin(alpha0=FS, mu=FK),
        "lugre": LuGre(sigma0=1e5, sigma1=316.0, sigma2=0.0, fc=FK, fs=FS, vs=1e-3),
        "dahl": Dahl(sigma=1e5, fc=FK), "modified_dahl": ModifiedDahl(alpha0=FK, alpha1=FS - FK),
        "walrath": Walrath(tc=FK), "extended": ExtendedFriction(friction_base=FK, friction_stribeck=FS - FK)}
PLANTS = ("p1_observer", "p4_pid")
"""Shipped scenarios whose plant is timed with its own friction (the wagon, P4's direct-drive motor)."""


def _callback_model(law):
    """The Python reference path: MuJoCo's user callbacks calling the readable law."""
    dyn = 'dyntype="user" actdim="1"' if law.n_state else ""
    xml = BASE.format(h=H, joint="", act=f'<general name="friction" joint="x" gaintype="fixed" gainprm="0" '
                      f'biastype="user" {dyn}/>')
    with dispatcher.compiling():
        m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    dispatcher.register(m, [FrictionBinding("friction", "x", law)], data=d)
    assert dispatcher.mode == "python"
    return m, d, lambda: dispatcher.unregister(m)


def _plugin_model(law):
    spec = mujoco.MjSpec.from_string(BASE.format(h=H, joint="", act=""))
    attach_law(spec, "x", law, "friction")
    m = spec.compile()
    return m, mujoco.MjData(m), lambda: None


def _plain(joint="", act=""):
    def make():
        m = mujoco.MjModel.from_xml_string(BASE.format(h=H, joint=joint, act=act))
        return m, mujoco.MjData(m), lambda: None
    return make


def _plant_models(name):
    """The bare, callback and plugin models of a shipped scenario's plant (its drives at zero)."""
    from mjfriction.engine.export import attach_law
    from mjfriction.run.scenario import load_scenario

    sc = load_scenario(name)
    with sc.plant_class(sc.plant, sc.friction, physics_dt=sc.run.physics_dt, model=sc.model_file,
                        native=False) as p:
        with dispatcher.compiling():
            spec = p._spec.copy()
        laws = dict(p.friction)
        names = dict(p.attachment.actuators)
        ripples = {j: p.attachment.ripple_of(j) for j in laws}  # the motor's torque ripple, on both friction paths
        periodic = tuple(p._periodic)

    def bare():
        s = spec.copy()
        for a in [a for a in s.actuators if a.name in names.values()]:
            s.delete(a)
        m = s.compile()
        return m, mujoco.MjData(m), lambda: None

    def callback():
        with dispatcher.compiling():
            m = spec.compile()
        d = mujoco.MjData(m)
        dispatcher.register(m, [FrictionBinding(names[j], j, law) for j, law in laws.items()], data=d,
                            periodic=periodic)
        assert dispatcher.mode == "python"
        return m, d, lambda: dispatcher.unregister(m)

    def plugin():
        s = spec.copy()
        for j, law in laws.items():
            attach_law(s, j, law, names[j], ripple=ripples[j])
        m = s.compile()
        return m, mujoco.MjData(m), lambda: None
    return bare, callback, plugin


def cases():
    yield "bare MuJoCo (no friction)", _plain()
    yield "MuJoCo frictionloss", _plain(joint=f'frictionloss="{FS}"')
    yield ("MuJoCo dcmotor LuGre (native, passive)",
           _plain(act=f'<dcmotor name="lugre" joint="x" input="none" motorconst="0 0" resistance="1" '
                      f'lugre="1e5 316 {FK} {FS} 0.001"/>'))
    for name, law in LAWS.items():
        yield f"slide, {name}, Python callbacks", lambda law=law: _callback_model(law)
        yield f"slide, {name}, engine plugin", lambda law=law: _plugin_model(law)


def plant_cases(name):
    bare, callback, plugin = _plant_models(name)
    yield f"{name}: bare MuJoCo (no friction)", bare
    yield f"{name}: Python callbacks", callback
    yield f"{name}: engine plugin", plugin


def _time(make) -> float:
    m, d, close = make()
    h = float(m.opt.timestep)
    push = 1.3 * FS * np.sin(np.arange(N) * (2 * np.pi * 0.5 * h)) if m.nu else np.zeros(N)
    try:
        for i in range(200):  # warm-up
            if m.nu:
                d.ctrl[0] = push[i]
            mujoco.mj_step(m, d)
        t = time.perf_counter()
        for i in range(N):
            if m.nu:
                d.ctrl[0] = push[i]
            mujoco.mj_step(m, d)
        return time.perf_counter() - t
    finally:
        close()


def _time_c(make) -> float:
    """The same steps in a C loop: one ``mujoco.rollout`` call on one thread, the push as its control sequence
    (what a batch of simulations or a fit pays per step, without the interpreter between steps)."""
    from mujoco import rollout

    m, d, close = make()
    h = float(m.opt.timestep)
    ctrl = np.zeros((1, N, m.nu))
    if m.nu:
        ctrl[0, :, 0] = 1.3 * FS * np.sin(np.arange(N) * (2 * np.pi * 0.5 * h))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    init = np.zeros((1, mujoco.mj_stateSize(m, spec)))
    mujoco.mj_getState(m, d, init[0], spec)
    try:
        rollout.rollout(m, d, init, ctrl[:, :200])  # warm-up
        t = time.perf_counter()
        rollout.rollout(m, d, init, ctrl)
        return time.perf_counter() - t
    finally:
        close()


def _startup(code: str, repeats: int) -> float:
    times = []
    for _ in range(repeats + 1):  # the first fills caches
        r = subprocess.run([sys.executable, "-c", f"import time; t = time.perf_counter(); {code}; "
                            "print(time.perf_counter() - t)"], capture_output=True, text=True, check=True)
        times.append(float(r.stdout.split()[-1]))
    return statistics.median(times[1:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--csv")
    args = ap.parse_args()
    load_plugin()
    groups = [list(cases())] + [list(plant_cases(n)) for n in PLANTS]
    ratios = {n: [] for g in groups for n, _ in g}
    c_ratios = {n: [] for g in groups for n, _ in g if "Python callbacks" not in n}
    for _ in range(args.repeats):
        for named in groups:  # each group's first case is its bare model, timed again right before each case
            bare_make = named[0][1]
            for name, make in named:
                bare, t = _time(bare_make), _time(make)
                ratios[name].append(bare / t)
                if name in c_ratios:  # MuJoCo's user callbacks are Python here: no C loop for them
                    bare, t = _time_c(bare_make), _time_c(make)
                    c_ratios[name].append(bare / t)
    plugin_start = _startup("import mjfriction; mjfriction.load_plugin()", 3)
    print(f"1 kg slider and shipped plants, {N} steps per timing, {args.repeats} rounds side by side; steps per "
          "second relative to bare MuJoCo (median, range)\n")
    print("| friction | steps/s vs bare, Python loop | range | C loop (rollout) | range |")
    print("|---|---|---|---|---|")
    rows = []
    for name, r in ratios.items():
        c = c_ratios.get(name)
        cm = (statistics.median(c), min(c), max(c)) if c else ("", "", "")
        rows.append((name, statistics.median(r), min(r), max(r), *cm))
        cs = f"{cm[0]:.2f} | {cm[1]:.2f}-{cm[2]:.2f}" if c else "- | -"
        print(f"| {name} | {statistics.median(r):.2f} | {min(r):.2f}-{max(r):.2f} | {cs} |")
    print(f"\nstart-up before the first step (median of 3, fresh interpreter): load_plugin() {plugin_start:.2f} s")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["friction", "ratio_median", "ratio_min", "ratio_max", "c_loop_median", "c_loop_min",
                        "c_loop_max"])
            w.writerows(rows)
            w.writerow(["startup_s load_plugin", plugin_start, "", "", "", "", ""])


if __name__ == "__main__":
    main()
