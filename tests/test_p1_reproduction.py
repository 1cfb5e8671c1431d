"""P1 (Merzouki 2002) closed-loop results: Figs. 5-7 in short, asserted forms."""

import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.analysis.intervals import stick_intervals
from mjfriction.papers.p1.routh import p1_routh


def test_fig5_without_observer_stairs(scenario_path):
    r = run_scenario(scenario_path("p1_pid"), write=False)
    t, x, v = r.signal("/state/true", "t"), r.signal("/state/true", "x"), r.signal("/state/true", "v")
    iv = stick_intervals(t, v, min_duration=1.0)
    assert len(iv) >= 3  # dead zones: velocity zero for > 1 s, repeatedly
    for a, b in iv:  # stair-shaped position: flat on every dead zone
        w = (t >= a) & (t <= b)
        assert np.ptp(x[w]) < 1e-9
    assert np.ptp(x) > 3.0  # ...and it still climbs the ramp


def test_fig6_with_observer_no_stick_and_converges(scenario_path):
    r = run_scenario(scenario_path("p1_observer"), write=False)
    t, v = r.signal("/state/true", "t"), r.signal("/state/true", "v")
    late = t > 20.0  # after the transient
    assert stick_intervals(t[late], v[late], min_duration=1.0) == []
    assert np.min(v[late]) > 0.0  # the wagon never stops
    assert r.summary["max_abs_error_tail"] < 1e-3  # |position error| over the last 20 s
    assert r.summary["mu_hat_final"] == pytest.approx(4.0, rel=1e-3)  # Fig. 7 left: estimate converges


def test_routh_conditions_match_closed_loop_poles():
    ok, poles = p1_routh(m=1.0, c=1.0, k=1.0, kp=5.0, kd=2.5, ki=0.5)  # P1 section IV gains
    assert ok and np.all(poles.real < 0)
    ok, poles = p1_routh(m=1.0, c=0.0, k=0.0, kp=0.1, kd=0.1, ki=5.0)  # (c+KD)(k+Kp) < m KI
    assert not ok and np.any(poles.real > 0)
