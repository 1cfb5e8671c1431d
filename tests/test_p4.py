"""P4 DC motor: plant against eq. 5, benchmark tuning, and the shape of Table 1 (short forms)."""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from mjfriction.controllers.tuning import gains_from_poles, sampled_radius
from mjfriction.friction import Classical
from mjfriction.plants import DCMotor, DCMotorParams

PAPER = Path(__file__).resolve().parents[1] / "models" / "dcmotor" / "paper"  # copies of ../shared/reference


def test_plant_matches_eq5_closed_form():
    """Constant input, no friction, no ripple: thd(t) = (c3 u/c1)(1 - exp(-c1 t)) (P4 eq. 5)."""
    p = DCMotor(DCMotorParams(ripple_amplitude=0.0), {"rotor_hinge": Classical(fs_pos=0, fs_neg=0, fk_pos=0, fk_neg=0)})
    try:
        c = p.constants()
        assert c["c2"] == pytest.approx(1 / 0.008) and c["c1"] == pytest.approx(0.015 / 0.008)
        p.set_command({"u": 2.0})
        p.step(2000)
        t = p.time
        v_exact = c["c3"] * 2.0 / c["c1"] * (1 - math.exp(-c["c1"] * t))
        assert p.true_state()["v"] == pytest.approx(v_exact, rel=2e-3)
    finally:
        p.close()


def test_ripple_is_position_dependent_torque():
    p = DCMotor(DCMotorParams(initial_position=0.3), {"rotor_hinge": Classical()})
    try:
        assert p.true_state()["x"] == pytest.approx(0.3)
        assert p.true_state()["ripple"] == pytest.approx(0.008 * math.sin(4 * 0.3))
    finally:
        p.close()


def test_gains_from_poles_and_sampled_radius():
    kp, kd, ki = gains_from_poles(10.0, 0.7, 0.5)
    roots = np.roots([1, kd, kp, ki])
    assert sorted(np.round(np.abs(roots), 9)) == pytest.approx([5.0, 10.0, 10.0])
    # the sampled loop of a slow design is stable, a design beyond Nyquist is not
    assert sampled_radius(kp, kd, ki, 0.5, 0.02) < 1.0
    kp, kd, ki = gains_from_poles(400.0, 0.7, 0.5)
    assert sampled_radius(kp, kd, ki, 0.5, 0.02) > 1.0


@pytest.fixture(scope="module")
def table1_short(tmp_path_factory):
    """PID, dither, AEC II, AEC III at 0.5 and 1 Hz, 50 Hz (Table 1's 12 s + 16 s window)."""
    from mjfriction.sweep import load_sweep, run_sweep

    root = Path(__file__).resolve().parents[1]
    sw = load_sweep(root / "scenarios" / "p4_table1.toml")
    keep = [t for t in sw.tasks if dict(t.overrides)["reference.frequency"] in (1.0, 0.5)
            and dict(t.overrides)["observer.type"] != "aec1" and dict(t.overrides)["run.control_period"] == 0.02]
    sw = dataclasses.replace(sw, tasks=tuple(keep))
    res = run_sweep(sw, workers=2, out_dir=tmp_path_factory.mktemp("t1"), progress=False)
    assert res.status == "complete" and not res.failed, res.failed
    out = {}
    for r in res.rows:
        name = {("none", False): "PID", ("none", True): "Dither", ("aec2", False): "AEC II",
                ("aec3", False): "AEC III"}[(r["observer.type"], r["controller.dither"])]
        out[(name, r["reference.frequency"])] = r
    return out


def test_every_estimator_beats_pid_and_aec3_beats_aec2(table1_short):
    for f in (1.0, 0.5):
        pid = table1_short[("PID", f)]["rms_error_window"]
        for name in ("AEC II", "AEC III"):
            assert table1_short[(name, f)]["rms_error_window"] < pid, (name, f)
        assert table1_short[("AEC III", f)]["rms_error_window"] <= table1_short[("AEC II", f)]["rms_error_window"]


def test_dither_gain_is_small_at_the_higher_frequencies(table1_short):
    for f in (1.0, 0.5):
        pid = table1_short[("PID", f)]["rms_error_window"]
        gain = 1 - table1_short[("Dither", f)]["rms_error_window"] / pid
        assert gain < 0.15, (f, gain)  # P4: 4 % at 0.5 Hz, no result at 1 Hz


def test_aec2_kinetic_estimate_near_true(table1_short):
    for f in (1.0, 0.5):
        fk = table1_short[("AEC II", f)]["fk_hat_final"]
        assert abs(fk - 0.0813) / 0.0813 < 0.2, (f, fk)


def test_pid_benchmark_near_table1(table1_short):
    """Calibration check: the simulated PID benchmark is within a factor 2 of Table 1's PID column."""
    with open(PAPER / "leonard_table1.csv") as f:
        paper = {float(r["frequency_hz"]): float(r["rms_error_rad"]) for r in csv.DictReader(f) if r["controller"] == "PID"}
    for fr in (1.0, 0.5):
        sim = table1_short[("PID", fr)]["rms_error_window"]
        assert 0.5 < sim / paper[fr] < 2.0, (fr, sim, paper[fr])



def test_paper_copies_equal_shared_reference():
    """The package's copies of P4's tables are those of ../shared/reference (when that folder is present)."""
    shared = Path(__file__).resolve().parents[2] / "shared" / "reference"
    if not shared.is_dir():
        pytest.skip("../shared/reference is not beside this checkout")
    for name in ("leonard_table1.csv", "leonard_table2.csv", "leonard_table3.csv"):
        assert (PAPER / name).read_bytes() == (shared / name).read_bytes(), name
