"""P1 (Merzouki 2002) closed-loop results: Figs. 5-7 in short, asserted forms."""

import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.analysis.intervals import stick_intervals
from mjfriction.papers.p1.routh import p1_routh

pytestmark = pytest.mark.slow  # P1's reproductions (the Routh check below is one more of the module)


def test_fig5_without_observer_stairs(scenario_path):
    r = run_scenario(scenario_path("p1_pid"), write=False)
    t, x, v = r.signal("/state/true", "t"), r.signal("/state/true", "x"), r.signal("/state/true", "v")
    iv = stick_intervals(t, v, min_duration=1.0)
    assert len(iv) >= 3  # dead zones: velocity zero for > 1 s, repeatedly
    for a, b in iv:  # stair-shaped position: flat on every dead zone
        w = (t >= a) & (t <= b)
        assert np.ptp(x[w]) < 1e-9
    assert np.ptp(x) > 3.0  # ...and it still climbs the ramp


@pytest.mark.xfail(strict=True, reason="P1 Fig. 5's ~5 s dead zones do not follow from P1's printed alpha2 = 12 "
                   "N·s/m under any reading tried (docs/p1-wagon.md, 'Dead zones'): measured median 26.8 s")
def test_fig5_dead_zones_about_5_s_with_the_printed_law(scenario_path):
    """P1: dead zones of about 5 s ("between 30 s and 35 s"); we accept a median of 3-10 s after the first.
    Fails with the printed law: the slides reach 1.5 m/s, where friction has fallen to zero, and jump 1.4 m."""
    from mjfriction.papers.p1.reproduce import stairs

    st = stairs(run_scenario(scenario_path("p1_pid"), write=False))
    assert 3.0 <= st["median_dead_zone_s"] <= 10.0, st


def test_fig5_variant_reading_gives_dead_zones_of_fig5(scenario_path):
    """The documented variant (alpha2 = 2 N·s/m, mu = 6 N; not printed) gives Fig. 5's stairs: a median dead
    zone of 3-10 s (measured 8.6 s), one starting within 30-35 s (31.7 s), jumps under 1 m (0.57 m). Mutation
    caught: the variant file drifting back to the printed alpha2 (26.8 s), the clamp at zero removed."""
    from mjfriction.papers.p1.reproduce import stairs

    st = stairs(run_scenario(scenario_path("p1_pid_weak"), write=False))
    assert 3.0 <= st["median_dead_zone_s"] <= 10.0, st
    assert 30.0 <= st["first_after_30s"] <= 35.0, st
    assert st["largest_jump_m"] < 1.0, st


def test_fig6_with_observer_no_stick_and_converges(scenario_path):
    """P1's claim with the observer: the wagon never stops once it has left rest (the whole run, its start-up
    included: was stuck 17 % of its first 10 s, the estimate jumping between 8 N and -0.22 N every period), the
    estimate has no jump above 4 N, the position error converges and mu_hat reaches the true 4 N; the first
    reading of the observer (mu_hat(0) = 0, l = 20, p = 2) kept as the measured contrast. Mutation caught:
    the initial estimate at 0, the gain vanishing at slow sliding."""
    r = run_scenario(scenario_path("p1_observer"), write=False)
    v = r.signal("/state/true", "v")
    f_hat = r.signal("/friction/estimate", "F_hat")
    assert np.min(v[1:]) > 0.0  # never stops after t = 0 (at rest there, before the first command)
    assert np.max(np.abs(np.diff(f_hat))) < 4.0 and not r.summary["chatter_run"]
    assert np.max(v) < 0.06  # no start-up overshoot (was 0.31 m/s at 6 s)
    assert r.summary["max_abs_error_tail"] < 1e-3  # |position error| over the last 20 s
    assert r.summary["mu_hat_final"] == pytest.approx(4.0, rel=1e-3)  # Fig. 7 left: estimate converges
    first = run_scenario(scenario_path("p1_observer"), ["run.duration=10.0", "observer.mu0=0.0", "observer.gain=20.0",
                                                        "observer.power=2.0"], write=False)
    assert first.summary["stick_fraction_run"] > 0.1  # the first reading sticks at the start (measured 0.17)


def test_routh_conditions_match_closed_loop_poles():
    ok, poles = p1_routh(m=1.0, c=1.0, k=1.0, kp=5.0, kd=2.5, ki=0.5)  # P1 section IV gains
    assert ok and np.all(poles.real < 0)
    ok, poles = p1_routh(m=1.0, c=0.0, k=0.0, kp=0.1, kd=0.1, ki=5.0)  # (c+KD)(k+Kp) < m KI
    assert not ok and np.any(poles.real > 0)
