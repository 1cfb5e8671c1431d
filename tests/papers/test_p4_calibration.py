"""P4's calibration of the unknowns it does not give (papers/p4/calibration.py) and the shipped result."""

import json
import math
from pathlib import Path

import pytest

from mjfriction.papers.p4.calibration import TABLE1_PID, TABLE2_PID, calibrate, evaluate, targets

pytestmark = pytest.mark.slow  # the whole module (see pyproject's markers)

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "models" / "dcmotor" / "calibration"


def _shipped_candidate() -> dict:
    from mjfriction.run.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "p4_pid.toml")
    return {"ripple_amplitude": sc.plant.ripple_amplitude, "ripple_periods": sc.plant.ripple_periods,
            "ripple_phase": sc.plant.ripple_phase, "delay_ms": sc.run.input_delay * sc.run.control_period * 1e3}


def test_the_shipped_plant_is_the_calibration_and_meets_the_pid_targets():
    """p4_pid.toml carries the calibration's best candidate (to the digits written) and, run, puts every PID
    cell of Table 1 within 30 % of P4 (measured -7, +19, +5, -10 %) and Table 2's mean and spread within
    10 % (+3, +9 %); cost 0.058. Mutation caught: the ripple dropped (0.1 Hz: -53 %), the old 10 ms delay
    (the best fit with it costs 0.353: 0.5 Hz +41 %), a target compared with the wrong P4 cell."""
    cand = _shipped_candidate()
    best = json.loads((SHIPPED / "calibration.json").read_text())["best"]["candidate"]
    assert cand["ripple_periods"] == best["ripple_periods"] and cand["delay_ms"] == pytest.approx(best["delay_ms"])
    assert cand["ripple_amplitude"] == pytest.approx(best["ripple_amplitude"], abs=5e-5)
    assert cand["ripple_phase"] == pytest.approx(best["ripple_phase"], abs=5e-4)
    e = evaluate(cand)
    for f, p4 in TABLE1_PID.items():
        assert abs(e["simulated"][f"pid_{f:g}hz"] / p4 - 1) < 0.30, (f, e["simulated"])
    assert abs(e["simulated"]["table2_mean"] / TABLE2_PID[0] - 1) < 0.10, e["simulated"]
    assert abs(e["simulated"]["table2_spread"] / TABLE2_PID[1] - 1) < 0.10, e["simulated"]
    assert e["cost"] < 0.06
    fixed = json.loads((SHIPPED / "fixed_delay_10ms" / "calibration.json").read_text())["best"]
    assert fixed["cost"] > 5 * e["cost"]  # the 10 ms delay of the earlier hand calibration does not fit


def test_calibrate_writes_its_search_and_keeps_the_best(tmp_path):
    """Two candidates (CMA-ES popsize 2, one worker): history.csv holds both, calibration.json the better,
    the cost is the sum of squared log-ratios of the six targets."""
    best = calibrate(tmp_path, budget=2, popsize=2, workers=1, progress=lambda m: None)
    rows = (tmp_path / "history.csv").read_text().strip().splitlines()
    assert len(rows) == 3
    costs = [float(r.split(",")[-1]) for r in rows[1:]]
    assert best["cost"] == pytest.approx(min(costs))
    saved = json.loads((tmp_path / "calibration.json").read_text())
    assert saved["best"]["cost"] == pytest.approx(best["cost"])
    assert best["cost"] == pytest.approx(sum(math.log(best["simulated"][k] / v) ** 2 for k, v in targets().items()))
    assert (tmp_path / "calibration.md").read_text().count("|") > 20
