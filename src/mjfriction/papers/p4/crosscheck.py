"""Cross-check of the P4 plant against MuJoCo's native ``dcmotor`` + ``lugre``.

Our plant (friction through a user actuator, ripple through ``qfrc_applied``)
and its twin on MuJoCo's native ``dcmotor`` actuator
(:mod:`mjfriction.plants.dcmotor_native`) get the same inputs:

* ``closed_loop_pid``: the scenario's closed loop (same reference, same PID
  benchmark, same sensors and noise seed) run on each plant;
* ``triangle``: open loop, a slow triangle of +-1.5 x the breakaway voltage
  ``Fs/K`` (4 s period), which sticks, breaks away and reverses, the ripple off (see the code);
* ``no_friction``: open loop, the PID's closed-loop voltage replayed with
  friction and ripple off, which isolates the motor and back-EMF mapping.

A closed-loop voltage replayed open loop on a plant with friction drifts
away from any small difference (the position is an integrator nobody
closes), so the friction cases compare closed loop or self-limiting inputs.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np  # noqa: E402

from ...analysis.plots import subplots
from ...errors import ConfigError  # noqa: E402
from ...friction import Classical, LuGre  # noqa: E402
from ...plants.dcmotor import DCMotor  # noqa: E402
from .dcmotor_native import NativeDCMotor  # noqa: E402

__all__ = ["CrossCheck", "replay", "crosscheck", "write_crosscheck"]


@dataclass
class CrossCheck:
    """One input case: both trajectories and their agreement."""

    case: str
    ours: dict[str, np.ndarray]
    native: dict[str, np.ndarray]
    rms_error: tuple[float, float] | None = None  # closed loop: (ours, native) RMS tracking error in the window (rad)

    def stats(self) -> dict[str, float]:
        o, n = self.ours, self.native
        dx, dv, df = n["x"] - o["x"], n["v"] - o["v"], n["friction"] - o["friction"]
        x_range = float(np.ptp(o["x"])) or 1.0
        f_range = float(np.ptp(o["friction"])) or 1.0
        return {"case": self.case, "samples": len(dx), "x_range_rad": float(np.ptp(o["x"])),
                "max_abs_dx_rad": float(np.max(np.abs(dx))), "rms_dx_rad": float(np.sqrt(np.mean(dx ** 2))),
                "max_abs_dx_rel": float(np.max(np.abs(dx))) / x_range,
                "max_abs_dv_rad_s": float(np.max(np.abs(dv))), "rms_dv_rad_s": float(np.sqrt(np.mean(dv ** 2))),
                "max_abs_dTf_Nm": float(np.max(np.abs(df))), "rms_dTf_Nm": float(np.sqrt(np.mean(df ** 2))),
                "max_abs_dTf_rel": float(np.max(np.abs(df))) / f_range if np.ptp(o["friction"]) > 0 else 0.0,
                "rms_error_ours_rad": self.rms_error[0] if self.rms_error else math.nan,
                "rms_error_native_rad": self.rms_error[1] if self.rms_error else math.nan}


def replay(plant, u: np.ndarray, substeps: int) -> dict[str, np.ndarray]:
    """Apply ``u[k]`` to a P4 plant for ``substeps`` physics steps each, open loop (plant reset first)."""
    plant.reset()
    n = len(u)
    out = {k: np.empty(n) for k in ("t", "x", "v", "friction")}
    for k in range(n):
        s = plant.true_state()
        out["t"][k], out["x"][k], out["v"][k] = plant.time, s["x"], s["v"]
        out["friction"][k] = plant.friction_signals()["force"].get("rotor_hinge", 0.0)
        plant.set_command({"u": float(u[k])})
        plant.step(substeps)
    return out


def _open_loop(name: str, params, law, u, substeps, physics_dt) -> CrossCheck:
    ours_law = law if law is not None else Classical(fs_pos=0.0, fs_neg=0.0, fk_pos=0.0, fk_neg=0.0)
    out = []
    for plant in (DCMotor(params, {"rotor_hinge": ours_law}, physics_dt=physics_dt),
                  NativeDCMotor(params, {"rotor_hinge": law} if law is not None else {}, physics_dt=physics_dt)):
        try:
            out.append(replay(plant, u, substeps))
        finally:
            plant.close()
    return CrossCheck(name, *out)


def _closed_loop(name: str, sc) -> CrossCheck:
    from ...run.runner import run_scenario  # the runner loads the paper packages: import it late
    out, rms = [], []
    for plant in (None, NativeDCMotor(sc.plant, sc.friction, physics_dt=sc.run.physics_dt)):
        res = run_scenario(sc, write=False, handle_signals=False, plant=plant)
        if not res.ok:
            raise RuntimeError(
                f"cross-check run {name} on {'native' if plant else 'our'} plant: {res.status}: {res.message}"
            )
        out.append({"t": res.signal("/state/true", "t"), "x": res.signal("/state/true", "x"),
                    "v": res.signal("/state/true", "v"), "friction": res.signal("/friction/true", "rotor_hinge"),
                    "u": res.signal("/command", "u")})
        rms.append(float(res.summary.get("rms_error_window", math.nan)))
    return CrossCheck(name, *out, rms_error=(rms[0], rms[1]))


def crosscheck(scenario="scenarios/p4_pid.toml", overrides=(), *, duration: float | None = None) -> list[CrossCheck]:
    """Run the three cases of the module docstring for a P4 scenario with LuGre friction.

    ``duration`` shortens the runs; the log period is set to the control
    period so that every applied voltage is kept.
    """
    from ...run.scenario import Scenario, load_scenario
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, overrides)
    law = sc.friction.get("rotor_hinge")
    if sc.info.model == "dcmotor" and not isinstance(law, LuGre):
        raise ConfigError("friction.law", "\"lugre\" (the only law MuJoCo's dcmotor has natively)",
                          got=getattr(law, "name", "none"), has_got=True, file=sc.path)
    sc = dataclasses.replace(sc, run=dataclasses.replace(sc.run, duration=duration or sc.run.duration,
                                                         log_period=sc.run.control_period))
    if sc.info.model != "dcmotor":
        raise ConfigError("scenario.model", "\"dcmotor\" (the cross-check is of the P4 motor)",
                          got=sc.info.model, has_got=True, file=sc.path)
    closed = _closed_loop("closed_loop_pid", sc)
    u = np.asarray(closed.ours["u"])
    T, h = sc.run.control_period, sc.run.physics_dt
    substeps = sc.run.substeps
    p = sc.plant
    # Triangle: +-1.5 x the breakaway voltage Fs/K, period 4 s, without the ripple: with the calibrated ripple
    # (0.073 N·m at 60/rev, 0.9 x the kinetic level) the open loop sticks and slips against the ripple, and
    # those events amplify the plants' O(h) gaps (0.09 % at 1 ms, 0.14 % at 0.5 ms: not first order); the
    # ripple's mapping is checked term by term (tests) and in the closed loop.
    tt = np.arange(len(u)) * T
    amp = 1.5 * law.fs / p.motor_constant
    tri = amp * (2 / math.pi) * np.arcsin(np.sin(2 * math.pi * tt / 4.0))
    bare = dataclasses.replace(p, ripple_amplitude=0.0)
    return [closed, _open_loop("triangle", bare, law, tri, substeps, h),
            _open_loop("no_friction", bare, None, u, substeps, h)]


def write_crosscheck(checks: list[CrossCheck], out: Path) -> dict[str, Path]:
    """``crosscheck.csv``/``.md`` (agreement per case) and ``crosscheck.png`` (overlays)."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [c.stats() for c in checks]
    keys = list(rows[0])
    with open(out / "crosscheck.csv", "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(
            {k: ("" if math.isnan(v) else repr(v)) if isinstance(v, float) else v for k, v in r.items()} for r in rows
        )
    md = ["# P4 plant vs MuJoCo's native dcmotor + lugre (same inputs)", "",
          "Differences are native minus ours; `_rel` divides by our trajectory's peak-to-peak range.", "",
          "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        md.append("| " + " | ".join(("-" if math.isnan(v) else format(v, ".3g")) if isinstance(v, float) else str(v)
                                    for v in r.values()) + " |")
    (out / "crosscheck.md").write_text("\n".join(md) + "\n")
    fig, axes = subplots(3, len(checks), figsize=(4.2 * len(checks), 7.5), sharex="col", squeeze=False)
    for j, c in enumerate(checks):
        t = c.ours["t"]
        axes[0, j].plot(t, c.ours["x"], label="ours (user actuator)")
        axes[0, j].plot(t, c.native["x"], "--", label="native dcmotor")
        axes[0, j].set_title(c.case)
        axes[1, j].plot(t, c.ours["friction"], label="ours")
        axes[1, j].plot(t, c.native["friction"], "--", label="native")
        axes[2, j].plot(t, c.native["x"] - c.ours["x"])
        axes[2, j].set_xlabel("t (s)")
    axes[0, 0].set_ylabel("θ (rad)")
    axes[1, 0].set_ylabel("T_f (N·m)")
    axes[2, 0].set_ylabel("Δθ native − ours (rad)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("P4 motor: our LuGre plant vs MuJoCo dcmotor + lugre")
    fig.tight_layout()
    fig.savefig(out / "crosscheck.png", dpi=110)
    return {"csv": out / "crosscheck.csv", "md": out / "crosscheck.md", "png": out / "crosscheck.png"}
