"""The compensator gain g that removes design 1's oscillation (over-compensation) or steady-state error (under).

P0 section 4: with the compensator at (Fc, Fs) = (6, 25) N and the true friction at (4, 16.7) N the step
response oscillates, at (8, 33.3) N it keeps a steady-state error; "the gain g must be decreased to 0.66
for the first case and increased to 1.3 for the second". Here "restored" means both bounds hold over the
tail window of the step response:

* oscillation: the limit cycle's amplitude (half the position's peak-to-peak) below ``AMPLITUDE_BOUND``;
* steady-state error: ``|x_d - x|`` at the end below ``ERROR_BOUND`` of the step.

:func:`search` scans g on a grid (``scenarios/p0_design1.toml``, the true friction overridden) and returns
the gain P0's rule picks: against over-compensation the largest g (the least reduction) that meets both
bounds, against under-compensation the smallest g above 1 that meets them.
"""

from __future__ import annotations

import numpy as np

from ...paths import scenarios_dir

__all__ = ["CASES", "AMPLITUDE_BOUND", "ERROR_BOUND", "response", "search"]

CASES = {"over": ["friction.fc=4.0", "friction.fs=16.7"], "under": ["friction.fc=8.0", "friction.fs=33.3"],
         "exact": []}
"""P0 section 4's true friction for each case (the compensator stays at 6, 25 N)."""

AMPLITUDE_BOUND = 1e-3  # m: 0.05 % of the 2 m step (assumed: P0 shows no oscillation by eye)
ERROR_BOUND = 0.01  # of the step (assumed: 20 mm on 2 m)


def response(case: str, g: float, overrides=()) -> dict:
    """Tail amplitude, final error (m) and whether both bounds hold, for ``case`` at compensator gain ``g``."""
    from ...run.runner import run_scenario

    res = run_scenario(scenarios_dir() / "p0_design1.toml", [*CASES[case], f"observer.g={g!r}", *overrides],
                       write=False)
    step = res.scenario.reference.by_coordinate[0].amplitude
    amp, err = res.summary["cycle_amplitude_tail"], res.summary["final_error"]
    return {"g": g, "amplitude": amp, "final_error": err,
            "restored": bool(amp < AMPLITUDE_BOUND and abs(err) < ERROR_BOUND * abs(step)), "result": res}


def search(case: str, grid=None, stop: bool = True) -> tuple[float, list[dict]]:
    """``(g, the responses run)``: P0's rule (module docstring) on ``grid`` (default: the 0.01 grid over
    [0.30, 1.00] against over-compensation, [1.00, 2.00] against under).

    The grid is scanned in the rule's order, from the least change of g (downwards against over-compensation,
    upwards against under), and with ``stop`` the scan ends at the first g that restores the response: that g
    is the rule's answer on the whole grid (the largest restoring g against over-compensation, the smallest
    against under), so the scan runs only the gains between g = 1 and the answer. Responses are returned in
    the order run, each with its run's result."""
    if grid is None:
        grid = np.round(np.arange(0.30, 1.001, 0.01), 2) if case == "over" else np.round(np.arange(1.0, 2.001, 0.01), 2)
    order = sorted((float(g) for g in grid), reverse=(case == "over"))
    rows = []
    for g in order:
        rows.append(response(case, g))
        if stop and rows[-1]["restored"]:
            break
    ok = [r["g"] for r in rows if r["restored"]]
    if not ok:
        return float("nan"), rows
    return (max(ok) if case == "over" else min(ok)), rows
