"""Logs written by BAM's own simulator, for every actuator of its table with published fits: the reference the
bench's replay is validated against (tests/system/test_actuators.py; docs/your-own-servo.md, "Validation").

Runs *inside BAM's source* (Rhoban/bam, Apache-2.0; not vendored here): fetch it, then, with a Python that has
numpy and colorama (BAM runs on Python 3.12)::

    python tools/bam_synthetic_logs.py --bam PATH/TO/bam-checkout --out data/bam_synthetic
    python tools/bam_synthetic_logs.py --bam PATH/TO/bam-checkout --out data/bam_synthetic_euler --integrator mujoco

For each actuator folder of ``bam/params`` (its M1 and M6 files), on BAM's five trajectories (lift_and_drop,
sin_time_square, up_and_down, sin_sin, steps), at the conditions of :data:`CONDITIONS`, it builds the goal
sequence from ``bam.trajectory`` (every ``dt``), rolls it out with ``bam.simulate.Simulator.rollout_log`` and
``simulate_control=True`` (the firmware loop closed on the simulated angle, as BAM scores a log) and writes a BAM
log (``<actuator>/logs/<model>_<trajectory>_kp<kp>.json.gz``: the conditions, ``motor``, and per sample ``timestamp``,
``position`` = BAM's simulated angle, ``goal_position``, ``torque_enable``), plus BAM's parameter file beside it
(``<actuator>/published/<model>.json``, as published). The positions are BAM's doubles, not quantised: the
bench replaying the same goals from the same parameters should give the same angles but for what the two simulators do
differently by construction.

``--integrator mujoco``: BAM's ``Simulator.step`` as it is (its firmware, motor, friction budget clipped to the
stopping torque, ``dq += a dt``, the clip of ``dq`` at 100 rad/s), then the position advanced as MuJoCo's
semi-implicit Euler advances it, ``q = q_before + dq_new dt`` (BAM: ``+ a dt^2 / 2`` too). On these logs the only
difference left by construction is the stick solve's (tests/system/test_bam_euler.py).
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
import shutil
import sys
from pathlib import Path

CONDITIONS = {
    # actuator: (mass kg, arm_mass kg, length m, (kp, ...), vin V or None, damping or None)
    "mx64": (0.6, 0.05, 0.15, (8, 32), 15.0, None),
    "mx106": (1.0, 0.05, 0.15, (8, 32), 15.0, None),
    "xl320": (0.15, 0.0, 0.1, (16, 32), 7.5, None),
    "xl330": (0.2, 0.02, 0.1, (200, 800), 7.5, None),
    "erob80_100": (5.0, 1.0, 0.5, (20, 60), None, 2.0),
    "erob80_50": (5.0, 1.0, 0.5, (20, 60), None, 1.0),
    "sts3215": (0.5, 0.0, 0.15, (8, 32), 7.4, None),
}
"""The bench of each actuator's synthetic logs (assumed: masses and lengths of the order BAM's benches use, two
gains a decade apart, an arm mass where the recorders log one)."""

FOLDERS = {"sts3215": "feetech_sts3215_7_4V"}
TRAJECTORIES = ("lift_and_drop", "sin_time_square", "up_and_down", "sin_sin", "steps")
DT = 0.005


def _mujoco_position_update(sim) -> None:
    """``sim.step`` as BAM's, but for the position: ``q_before + dq_new dt`` (MuJoCo's semi-implicit Euler)."""
    bam_step = type(sim).step

    def step(control, torque_enable, dt):
        q = sim.q
        bam_step(sim, control, torque_enable, dt)
        sim.q = q + sim.dq * dt
    sim.step = step


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bam", required=True, help="a checkout of Rhoban/bam (its folder holding bam/)")
    ap.add_argument("--out", required=True, help="output folder (data/bam_synthetic)")
    ap.add_argument("--integrator", choices=("bam", "mujoco"), default="bam",
                    help="the position update: BAM's own, or MuJoCo's semi-implicit Euler (q += dq_new dt)")
    ap.add_argument("--models", default="m1,m6", help="the published files rolled out (comma-separated)")
    args = ap.parse_args()
    sys.path.insert(0, str(Path(args.bam).resolve()))
    from bam.model import load_model_from_dict
    from bam.simulate import Simulator
    from bam.trajectory import trajectories

    out = Path(args.out)
    for actuator, (mass, arm_mass, length, gains, vin, damping) in CONDITIONS.items():
        folder = Path(args.bam) / "bam" / "params" / FOLDERS.get(actuator, actuator)
        for model in args.models.split(","):
            src = folder / f"{model}.json"
            if not src.is_file():
                continue
            params = json.loads(src.read_text())
            (out / actuator / "logs").mkdir(parents=True, exist_ok=True)
            (out / actuator / "published").mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, out / actuator / "published" / f"{model}.json")
            for name in TRAJECTORIES:
                traj = trajectories[name]
                for kp in gains:
                    entries = []
                    for k in range(int(round(traj.duration / DT))):
                        t = k * DT
                        goal, enable = traj(t)
                        entries.append({"timestamp": t, "goal_position": float(goal), "torque_enable": bool(enable),
                                        "position": 0.0})
                    log = {"mass": mass, "arm_mass": arm_mass, "length": length, "kp": kp, "motor": actuator,
                           "trajectory": name, "dt": DT, "entries": entries}
                    if vin is not None:
                        log["vin"] = vin
                    if damping is not None:
                        log["damping"] = damping
                    sim = Simulator(load_model_from_dict(dict(params)))
                    if args.integrator == "mujoco":
                        _mujoco_position_update(sim)
                    positions, _, _ = sim.rollout_log(log, simulate_control=True)
                    for e, q in zip(entries, positions, strict=True):
                        e["position"] = float(q)
                        if not math.isfinite(e["position"]):
                            raise SystemExit(f"{actuator} {model} {name}: BAM's simulation diverged")
                    folder_name = FOLDERS.get(actuator, actuator)
                    update = ", MuJoCo's position update" if args.integrator == "mujoco" else ""
                    log["source"] = (f"BAM's Simulator (Rhoban/bam) from {folder_name}/{model}.json{update}, "
                                     "tools/bam_synthetic_logs.py")
                    path = out / actuator / "logs" / f"{model}_{name}_kp{kp}.json.gz"
                    path.write_bytes(gzip.compress((json.dumps(log) + "\n").encode(), mtime=0))
            print(f"{actuator} {model}: {len(TRAJECTORIES) * len(gains)} logs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
