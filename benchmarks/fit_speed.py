"""Speed of the identification's evaluation against BAM's batched NumPy evaluation, side by side, and the time of
a whole M6 fit.

* ``bam``: BAM's evaluation of one candidate as BAM's own fit runs it (``bam/fit.py``: every log in one batch,
  ``Logs.make_batch``), written here from BAM's equations: ``Simulator.step`` (the stopping torque, the friction
  budget clipped to it, ``dq += a dt``, ``q += dq dt + a dt^2/2``), the STS3215's firmware
  (``bam/feetech/actuator.py``: the goal-rate limiter from 0, the duty cycle, ``max_pwm``), the DC motor with
  back-EMF (``bam/actuator.py``), the pendulum (``bam/testbench.py``) and the extended friction budget
  (``Model.compute_frictions``, M1-M6), one NumPy operation over all logs per sample (the shorter logs padded and
  their padding left out of the score); one core;
* ``ours``: :meth:`Evaluator.maes_many` of a CMA-ES generation (12 candidates around the published model, as a
  fit asks them) on the C bench, per candidate, on 1 thread and on ``--threads``;
* ``fit``: ``identify fit --model m6`` of the STS3215 description with ``--budget 1000`` on ``--threads``
  (wall time, the logs read before the clock starts).

Both evaluations score the same logs with the same published parameters; their MAEs differ by the integrator
(BAM's position update against MuJoCo's) and the friction step (BAM's clip against the stick solve). The timings
are interleaved, repeated, and the median taken, so that a busy machine slows both alike; the figures are ratios.
Writes ``--out`` (CSV) and prints the Markdown table.

Usage: ``python benchmarks/fit_speed.py [--threads 2] [--repeat 5] [--out docs/fit_speed.csv] [--no-fit]``.
"""

from __future__ import annotations

import argparse
import csv
import math
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from mjfriction.actuators.description import shipped
from mjfriction.identification.bench import supply
from mjfriction.identification.evaluate import Evaluator
from mjfriction.identification.fit import fit
from mjfriction.identification.logs import read_logs
from mjfriction.identification.model import read_model
from mjfriction.paths import repo_data_dir

G = -9.80665  # m/s²: bam/testbench.py Pendulum.compute_bias


def bam_batch(logs, model) -> SimpleNamespace:
    """The logs as BAM's ``Logs.make_batch`` batches them: one column per log, padded to the longest."""
    n = max(lg.n for lg in logs)

    def pad(xs, fill):
        out = np.full((n, len(logs)), fill, float)
        for j, x in enumerate(xs):
            out[: len(x), j] = x
        return out
    a = model.actuator
    return SimpleNamespace(
        n=n, dt=logs[0].dt, lengths=np.array([lg.n for lg in logs]),
        goal=pad([lg.goal for lg in logs], 0.0), enable=pad([lg.enable for lg in logs], 0.0),
        measured=pad([lg.position for lg in logs], 0.0), valid=pad([np.ones(lg.n) for lg in logs], 0.0) > 0,
        q0=np.array([lg.position[0] for lg in logs]),
        dq0=np.array([lg.speed[0] if lg.speed is not None else 0.0 for lg in logs]),
        kp=np.array([lg.kp for lg in logs]), vin=np.array([supply(lg, a) for lg in logs]),
        mass=np.array([lg.mass for lg in logs]), arm_mass=np.array([lg.arm_mass for lg in logs]),
        length=np.array([lg.length for lg in logs]))


def bam_frictions(f, motor, external, dq):
    """``bam/model.py`` ``Model.compute_frictions``: (frictionloss, damping) of the extended budget."""
    if f.directional:
        gear = np.abs(external * f.load_friction_external - motor * f.load_friction_motor)
        gear_s = np.abs(external * f.load_friction_external_stribeck - motor * f.load_friction_motor_stribeck)
    else:
        gear = np.abs(external - motor)
    stribeck = f.friction_stribeck != 0.0 or f.load_friction_stribeck != 0.0 or f.directional
    loss = f.friction_base + (gear if f.directional else f.load_friction_base * gear)
    if stribeck:
        coeff = np.exp(-(np.abs(dq / f.dtheta_stribeck) ** f.alpha))
        loss = loss + coeff * f.friction_stribeck
        if f.directional:
            loss = loss + gear_s * coeff
            if f.load_friction_external_quad or f.load_friction_motor_quad:
                quad = np.sign(external) != np.sign(motor)
                ext_side = np.abs(external) > np.abs(motor)
                mot_side = np.abs(external) < np.abs(motor)
                loss = loss + coeff * quad * (ext_side * f.load_friction_external_quad * np.abs(external) ** 2
                                              + mot_side * f.load_friction_motor_quad * np.abs(motor) ** 2)
        else:
            loss = loss + f.load_friction_stribeck * gear * coeff
    return loss, f.friction_viscous


def bam_evaluate(b, model) -> float:
    """BAM's score of one candidate on the batch: the mean over logs of each log's mean |q_sim - q_log|."""
    a, f = model.actuator, model.law
    q, dq = b.q0.copy(), b.dq0.copy()
    smooth = np.zeros_like(q)
    inertia = b.mass * b.length ** 2 + b.arm_mass / 3 * b.length ** 2 + a.armature
    grav = (b.mass + b.arm_mass / 2) * G * b.length
    duty_gain = b.kp * a.error_gain * a.error_gain_ratio
    dt = b.dt
    err = np.zeros_like(q)
    for k in range(b.n):
        err += np.where(b.valid[k], np.abs(q - b.measured[k]), 0.0)
        smooth = np.clip(b.goal[k], smooth - a.goal_rate * dt, smooth + a.goal_rate * dt)
        volts = b.vin * np.clip((smooth - q) * duty_gain, -a.max_duty, a.max_duty)
        motor = b.enable[k] * (a.kt * volts / a.R - a.kt ** 2 * dq / a.R)
        bias = grav * np.sin(q + a.q_offset)
        loss, damping = bam_frictions(f, motor, bias, dq)
        net = motor + bias
        stop = (inertia / dt) * dq + net
        net = net - np.sign(stop) * np.minimum(np.abs(stop), loss + damping * np.abs(dq))
        acc = net / inertia
        dq = np.clip(dq + acc * dt, -100.0, 100.0)
        q = q + dq * dt + 0.5 * acc * dt ** 2
    return float(np.mean(err / b.lengths))


def generation(model, n: int, seed: int = 0) -> list:
    """``n`` candidates around ``model``: its friction coefficients scaled by up to ±20 %, as a CMA-ES generation."""
    rng = np.random.default_rng(seed)
    import dataclasses
    names = [f.name for f in dataclasses.fields(model.law) if isinstance(getattr(model.law, f.name), float)
             and getattr(model.law, f.name) > 0 and f.name.startswith(("friction", "load"))]
    return [dataclasses.replace(model, law=dataclasses.replace(
        model.law, **{k: getattr(model.law, k) * (1 + 0.2 * (2 * rng.random() - 1)) for k in names}))
        for _ in range(n)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--popsize", type=int, default=12)
    ap.add_argument("--out", type=Path, default=None, help="CSV of the table (default: none written)")
    ap.add_argument("--no-fit", action="store_true", help="leave out the 1000-evaluation M6 fit")
    args = ap.parse_args()
    data = repo_data_dir() / "sts3215"
    logs = read_logs(data / "logs")
    steps = sum(lg.n for lg in logs)
    rows = []
    with Evaluator(logs, workers=1) as one, Evaluator(logs, workers=args.threads) as many:
        for name in ("m1", "m6"):
            model = read_model(data / "published" / f"{name}.json")
            batch = bam_batch(logs, model)
            cands = generation(model, args.popsize)
            many.maes_many(cands)  # warm-up: the library loaded, the goals cached
            bam_t, one_t, many_t = [], [], []
            for _ in range(args.repeat):  # interleaved
                t0 = time.perf_counter()
                bam_mae = bam_evaluate(batch, model)
                bam_t.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                one.maes_many(cands)
                one_t.append((time.perf_counter() - t0) / len(cands))
                t0 = time.perf_counter()
                many.maes_many(cands)
                many_t.append((time.perf_counter() - t0) / len(cands))
            ours = float(np.mean(many.maes(model)))
            b, o1, on = (float(np.median(x)) for x in (bam_t, one_t, many_t))
            rows.append({"model": name, "logs": len(logs), "samples": steps, "bam_ms": 1e3 * b, "ours_1_ms": 1e3 * o1,
                         f"ours_{args.threads}_ms": 1e3 * on, "ratio_1": o1 / b, f"ratio_{args.threads}": on / b,
                         "bam_mae_rad": bam_mae, "ours_mae_rad": ours})
            print(f"{name}: BAM batched NumPy {1e3 * b:.1f} ms per candidate (1 core); ours {1e3 * o1:.2f} ms "
                  f"(1 thread, ratio {o1 / b:.3f}), {1e3 * on:.2f} ms ({args.threads} threads, ratio {on / b:.3f}); "
                  f"MAE BAM's step {bam_mae:.4f} rad, ours {ours:.4f} rad", flush=True)
    if not args.no_fit:
        description = shipped()["sts3215"]
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            m = fit(logs, "m6", tmp, description=description, budget=1000, seed=1, workers=args.threads, restarts=0)
            wall = time.perf_counter() - t0
        print(f"fit m6, budget 1000 ({m.training['evaluations']} evaluations), {args.threads} threads: {wall:.1f} s, "
              f"training MAE {m.training['mae']:.4f} rad", flush=True)
        for r in rows:
            r["fit_m6_1000_s"] = wall if r["model"] == "m6" else math.nan
    keys = list(rows[0])
    if args.out is not None:
        with open(args.out, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, keys)
            w.writeheader()
            w.writerows(rows)
    print("\n| " + " | ".join(keys) + " |\n|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r.values()) + " |")


if __name__ == "__main__":
    main()
