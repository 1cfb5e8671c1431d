"""``mjfriction crosscheck``: the P4 plant against MuJoCo's native ``dcmotor`` + ``lugre`` (registered subcommand)."""

from __future__ import annotations

from pathlib import Path

from ... import registry
from ...errors import ConfigError

__all__ = ["configure", "run"]


def configure(cc) -> None:
    """The arguments of ``mjfriction crosscheck`` (``cc``: its parser)."""
    cc.add_argument("scenario", nargs="?", default=None,
                    help="a P4 scenario with LuGre friction (default scenarios/p4_pid.toml)")
    cc.add_argument("--duration", type=float, help="seconds of input to replay (default: the scenario's duration)")
    cc.add_argument("--out", help="output folder (default runs/<scenario name>_crosscheck)")
    cc.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="override a scenario value; repeatable")


@registry.commands.register(name="crosscheck", help="P4 plant vs MuJoCo's native dcmotor + lugre",
                  description="Replay the same voltages (the PID's closed-loop voltage, a breakaway triangle, "
                  "and the PID voltage without friction) on the P4 plant and on a twin built on MuJoCo's "
                  "native dcmotor actuator with cogging and lugre; write crosscheck.csv/.md/.png.",
                  configure=configure)
def run(args) -> int:
    """Run ``mjfriction crosscheck`` with the parsed ``args``; returns the exit status."""
    from ...paths import scenarios_dir
    from ...run.scenario import load_scenario
    from .crosscheck import crosscheck, write_crosscheck

    sc = load_scenario(args.scenario or scenarios_dir() / "p4_pid.toml", args.set)
    if args.duration is not None and not args.duration > 0:
        raise ConfigError("--duration", "a positive number of seconds", got=args.duration, has_got=True)
    if args.duration is not None and args.duration <= sc.analysis.rms_start:  # was: RMS errors of nan, silently
        raise ConfigError("--duration", f"more than analysis.rms_start = {sc.analysis.rms_start:g} s (the RMS "
                          "window of the tracking errors starts there; --set analysis.rms_start=0 to move it)",
                          got=args.duration, has_got=True)
    checks = crosscheck(sc, duration=args.duration)
    out = Path(args.out) if args.out else Path("runs") / f"{sc.info.name}_crosscheck"
    files = write_crosscheck(checks, out)
    for c in checks:
        s = c.stats()
        print(
            f"{s['case']:16s} max |dtheta| {s['max_abs_dx_rad']:.3g} rad ({100 * s['max_abs_dx_rel']:.2g} % of range), "
            f"max |dTf| {s['max_abs_dTf_Nm']:.3g} N·m"
            + (
                f"; RMS tracking error ours {s['rms_error_ours_rad']:.4g}, native {s['rms_error_native_rad']:.4g} rad"
                if c.rms_error
                else ""
            )
        )
    print(f"wrote {files['md']}, {files['csv']}, {files['png']}")
    return 0


registry.reproductions.register(
    "mjfriction.papers.p4.reproduce", name="p4-report",
    title="P4: the PID benchmark and the cross-check against MuJoCo's native dcmotor",
    description="Run P4's PID benchmark (0.5 Hz, 50 Hz) and the cross-check of the plant against MuJoCo's "
    "native dcmotor + lugre twin; write the figures, crosscheck.md and the shape criteria. P4's tables are "
    "its sweeps (mjfriction sweep p4_table1, ...).",
    quick_help="the same as the full form (its runs take seconds)")


def configure_calibrate(p) -> None:
    """The arguments of ``mjfriction p4-calibrate`` (``p``: its parser)."""
    p.add_argument("--out", help="output folder (default runs/p4_calibration)")
    p.add_argument("--budget", type=int, default=104,
                   help="candidates to evaluate, rounded up to whole generations of 8 (default 104; 19 runs each)")
    p.add_argument("--workers", type=int, default=2, help="parallel candidates (default 2)")
    p.add_argument("--seed", type=int, default=1, help="CMA-ES seed (default 1: the shipped calibration)")


@registry.commands.register(name="p4-calibrate", help="P4: fit the torque ripple and the delay to the PID benchmark",
                  description="CMA-ES over the ripple's amplitude, periods and phase and the computation delay, "
                  "against P4 Table 1's PID column and Table 2's mean and spread (docs/p4-motor.md, "
                  "'Calibration'); write calibration.json/.md/.csv and history.csv.",
                  configure=configure_calibrate)
def run_calibrate(args) -> int:
    """Run ``mjfriction p4-calibrate`` with the parsed ``args``; returns the exit status."""
    import sys

    from .calibration import calibrate

    for key in ("budget", "workers"):
        if getattr(args, key) < 1:
            raise ConfigError(f"--{key}", "a positive whole number", got=getattr(args, key), has_got=True)
    out = Path(args.out) if args.out else Path("runs") / "p4_calibration"
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", "a folder", got=str(out), has_got=True)
    best = calibrate(out, budget=args.budget, workers=args.workers, seed=args.seed,
                     progress=lambda m: print(m, file=sys.stderr, flush=True))
    print(f"best cost {best['cost']:.4f}; wrote {out / 'calibration.md'}, {out / 'calibration.json'}, "
          f"{out / 'history.csv'}")
    return 0
