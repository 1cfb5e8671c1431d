"""P4's one-call reproduction for ``mjfriction report`` (``mjfriction p4-report [--quick] [--out DIR]``).

* The PID benchmark at 0.5 Hz, 50 Hz (``p4_pid``, P4 Fig. 7's PID trace) with its RMS tracking error;
* the cross-check of the plant against MuJoCo's native ``dcmotor`` + ``lugre`` twin (``crosscheck``: the
  PID's closed-loop voltage, a break-away triangle and the voltage without friction replayed on both).

``quick`` is the full form (the 28 s cross-check takes about 2 s; over 6 s its closed-loop difference was
0.00073 rad against 0.00092: a different number, not a quicker one). The tables of P4
(Tables 1-3, Figs. 5, 7-9) are its sweeps: ``mjfriction sweep p4_table1`` and its siblings (docs/p4-motor.md).
"""

from __future__ import annotations

from pathlib import Path

from ...paths import scenarios_dir
from ...reporting.reproduction import Context, Part, run_stages
from ...run.runner import run_scenario

__all__ = ["reproduce", "STAGES"]


def _pid(ctx: Context) -> Part:
    """The PID benchmark, 0.5 Hz at 50 Hz (P4 Fig. 7's PID trace)."""
    from ...analysis.plots import plot_run

    ctx.progress("P4: the PID benchmark, 0.5 Hz at 50 Hz")
    res = run_scenario(scenarios_dir() / "p4_pid.toml")
    return Part(files={"pid": plot_run(res.data, ctx.out / "p4_pid.png", "P4 Fig. 7: PID benchmark, 0.5 Hz sine "
                                       "at 50 Hz", res.scenario.contract)},
                checks=[("PID benchmark runs to the end", res.status, "ok", res.ok)])


def _crosscheck(ctx: Context) -> Part:
    """The plant against MuJoCo's native dcmotor + lugre twin, on three voltages."""
    from .crosscheck import crosscheck, write_crosscheck

    ctx.progress("P4: the plant against MuJoCo's native dcmotor + lugre")
    checks = crosscheck(scenarios_dir() / "p4_pid.toml", [])
    files = {f"crosscheck_{k}": v for k, v in write_crosscheck(checks, ctx.out).items() if k != "csv"}
    st = {c.case: c.stats() for c in checks}
    cl = st["closed_loop_pid"]
    return Part(files=files, checks=[
        ("cross-check, closed loop: largest angle difference (rad)", cl["max_abs_dx_rad"],
         "< 1 encoder count (0.00154 rad)", cl["max_abs_dx_rad"] < 0.00154),
        ("cross-check, closed loop: RMS tracking error native / ours",
         cl["rms_error_native_rad"] / cl["rms_error_ours_rad"], "within 2 %",
         abs(cl["rms_error_native_rad"] / cl["rms_error_ours_rad"] - 1) < 0.02),
        *[(f"cross-check, {case}: largest angle difference / range", st[case]["max_abs_dx_rel"], "< 1e-3",
           st[case]["max_abs_dx_rel"] < 1e-3) for case in ("triangle", "no_friction")]])


STAGES = (_pid, _crosscheck)
"""P4's reproduction, stage by stage (:mod:`mjfriction.reporting.reproduction`)."""


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    """Run P4's reproduction into ``out`` (module docstring; ``quick`` is the full form)."""
    return run_stages(out, STAGES, quick=quick, progress=progress)
