"""Creep of a stuck body: mjfriction's true stick against MuJoCo's own friction models.

A 1 kg slider at a 1 ms step, at rest, is pushed from t = 0 by a constant
force of 25 % and of 90 % of the static level (8 N static, 4 N kinetic) for
5 s; the table gives the mean velocity over the last second and the distance
moved.  Run:
``python benchmarks/creep.py`` (prints a Markdown table; ``--csv FILE`` also
writes CSV).
"""

from __future__ import annotations

import argparse
import csv

import mujoco
import numpy as np

from mjfriction.friction import Classical, Karnopp, LuGre, Stribeck, Tustin
from mjfriction.injection import FrictionBinding, dispatcher

FS, FK, H, T = 8.0, 4.0, 1e-3, 5.0
PUSHES = (0.25 * FS, 0.9 * FS)

BASE = """<mujoco><option timestep="{h}" {opt}/>
<worldbody><body name="b"><joint name="x" type="slide" axis="1 0 0" {joint}/>
<geom name="g" type="box" size=".1 .1 .1" mass="1" contype="0" conaffinity="0"/></body></worldbody>
<actuator>{act}</actuator></mujoco>"""


def _run(xml: str, law, push: float) -> tuple[float, float]:
    with dispatcher.compiling():
        m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    if law is not None:
        dispatcher.register(m, [FrictionBinding("friction", "x", law)])
        d.act[:] = law.initial_state()
    d.qfrc_applied[0] = push
    n = int(T / H)
    v_last = []
    for i in range(n):
        mujoco.mj_step(m, d)
        if i >= n - int(1.0 / H):
            v_last.append(d.qvel[0])
    if law is not None:
        dispatcher.unregister(m)
    return float(np.mean(v_last)), float(d.qpos[0])


def cases():
    user = '<general name="friction" joint="x" gaintype="fixed" gainprm="0" biastype="user" {dyn}/>'
    yield ("mjfriction classical (true stick)",
           BASE.format(h=H, opt="", joint="", act=user.format(dyn='dyntype="user" actdim="1"')),
           Classical(fs_pos=FS, fs_neg=FS, fk_pos=FK, fk_neg=FK))
    yield ("mjfriction stribeck (true stick)",
           BASE.format(h=H, opt="", joint="", act=user.format(dyn='dyntype="user" actdim="1"')),
           Stribeck(fs=FS, fk=FK, v_stribeck=0.005))
    yield ("mjfriction tustin (true stick)",
           BASE.format(h=H, opt="", joint="", act=user.format(dyn='dyntype="user" actdim="1"')),
           Tustin(alpha0=FS, mu=FK))
    yield ("mjfriction karnopp, dv = 1 mm/s", BASE.format(h=H, opt="", joint="", act=user.format(dyn="")),
           Karnopp(fc=FK, fs=FS, dv=1e-3))
    yield ("mjfriction lugre (sigma0 1e5, exact z step)",
           BASE.format(h=H, opt="", joint="", act=user.format(dyn='dyntype="user" actdim="1"')),
           LuGre(sigma0=1e5, sigma1=316.0, sigma2=0.0, fc=FK, fs=FS, vs=0.005))
    yield ("MuJoCo frictionloss, default solreffriction",
           BASE.format(h=H, opt="", joint=f'frictionloss="{FS}"', act=""), None)
    yield ("MuJoCo frictionloss, solreffriction 0.002 1",
           BASE.format(h=H, opt="", joint=f'frictionloss="{FS}" solreffriction="0.002 1"', act=""), None)
    yield ("MuJoCo frictionloss + noslip_iterations=20",
           BASE.format(h=H, opt='noslip_iterations="20"', joint=f'frictionloss="{FS}"', act=""), None)
    yield (
        "MuJoCo dcmotor LuGre (sigma0 1e5)",
        BASE.format(
            h=H,
            opt="",
            joint="",
            act=f'<dcmotor name="lugre" joint="x" input="none" motorconst="0 0" resistance="1" '
            f'lugre="1e5 316 {FK} {FS} 0.005"/>',
        ),
        None,
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv")
    args = ap.parse_args()
    rows = []
    for name, xml, law in cases():
        rows.append((name, *[x for push in PUSHES for x in _run(xml, law, push)]))
    print(f"1 kg slider, static level {FS:g} N, kinetic {FK:g} N, step {H*1e3:g} ms, {T:g} s; "
          f"push {PUSHES[0]:g} N (25 %) and {PUSHES[1]:g} N (90 %)\n")
    print("| friction model | v, last 1 s, 25 % (m/s) | moved, 25 % (m) | v, last 1 s, 90 % (m/s) | moved, 90 % (m) |")
    print("|---|---|---|---|---|")
    for name, v1, x1, v2, x2 in rows:
        print(f"| {name} | {v1:.2e} | {x1:.2e} | {v2:.2e} | {x2:.2e} |")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["model", "v_25pct", "moved_25pct", "v_90pct", "moved_90pct"])
            w.writerows(rows)


if __name__ == "__main__":
    main()
