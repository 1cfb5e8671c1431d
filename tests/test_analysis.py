"""Generic analysis tools against closed forms: the limit-cycle amplitude and period, the control energy."""

import math

import numpy as np
import pytest

from mjfriction.analysis.limit_cycle import cycle


def test_cycle_finds_the_dominant_oscillation_under_ripple_and_drift():
    """A 1.5 s sine of 0.01 plus a 50 ms square ripple of 0.002 and a linear drift: the period within 1 %,
    the amplitude as half the peak-to-peak. Mutation caught: counting mean crossings (the ripple's 50 ms),
    or no detrending (the drift's span)."""
    t = np.arange(0.0, 10.0, 0.008)
    y = 0.01 * np.sin(2 * np.pi * t / 1.5) + 0.002 * np.sign(np.sin(2 * np.pi * t / 0.05)) + 0.001 * t
    amp, period = cycle(t, y)
    assert abs(period / 1.5 - 1) < 0.01
    assert amp == 0.5 * np.ptp(y)


def test_cycle_of_a_constant_or_short_record_has_no_period():
    t = np.arange(0.0, 1.0, 0.01)
    assert math.isnan(cycle(t, np.ones_like(t))[1]) and cycle(t, np.ones_like(t))[0] == 0.0
    assert math.isnan(cycle(t[:4], np.arange(4.0))[1])


def test_control_energy_is_the_integral_of_the_held_command_squared():
    """summarize's control_energy: a command held at 2 V for 1 s then 0 gives 4 V²·s (left Riemann sum of
    the zero-order hold)."""
    from mjfriction.analysis.metrics import summarize
    from mjfriction.sinks.recorder import RunData

    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    u = np.where(t < 1.0 - 1e-9, 2.0, 0.0)
    data = RunData(signals={"/state/true": {"t": t, "x": np.zeros_like(t)}, "/command": {"t": t, "u": u}})
    assert abs(summarize(data)[0]["control_energy"] - 4.0) < 1e-9


def test_relay_cycle_matches_the_closed_forms_of_relay_loops_with_delay():
    """Tsypkin's method (analysis/relay_loop.py) against cycles solved by hand, relay level M:
    integrator with delay L, ideal relay: period 4L, output amplitude M L; with hysteresis h: period
    4L + 4h/M, amplitude h + M L; first-order lag with delay (e^{-sL}/(s+1)): period 2 ln(2 e^L - 1),
    amplitude M (1 - e^{-L}) (integrate y' = -y + u(t - L) over a half period). Periods to 1e-6, amplitudes
    to 1e-3 (the series is truncated). Mutation caught: the 1/k weight dropped (the first-order case's period
    off by 8 %), the hysteresis term's sign flipped (period 4L - 4h/M), the higher-mode root taken (period
    4L/3)."""
    from mjfriction.analysis.relay_loop import relay_cycle

    L, M, h = 0.3, 2.0, 0.1
    integ = lambda s: np.exp(-s * L) / s  # noqa: E731
    c = relay_cycle(integ, M, (0.5, 50.0))
    assert c["period"] == pytest.approx(4 * L, rel=1e-6) and c["amplitude"] == pytest.approx(M * L, rel=1e-3)
    c = relay_cycle(integ, M, (0.5, 50.0), h=h)
    assert c["period"] == pytest.approx(4 * L + 4 * h / M, rel=1e-6)
    assert c["amplitude"] == pytest.approx(h + M * L, rel=1e-3)
    c = relay_cycle(lambda s: np.exp(-s * L) / (s + 1), 1.0, (0.5, 50.0))
    assert c["period"] == pytest.approx(2 * math.log(2 * math.exp(L) - 1), rel=1e-6)
    assert c["amplitude"] == pytest.approx(1 - math.exp(-L), rel=1e-3)


def test_relay_cycle_refuses_a_nonpositive_level_and_reports_no_cycle():
    from mjfriction.analysis.relay_loop import relay_cycle

    with pytest.raises(ValueError, match="positive"):
        relay_cycle(lambda s: 1 / (s + 1) ** 3, 0.0, (0.3, 50.0))
    assert relay_cycle(lambda s: 1 / (s + 1), 1.0, (0.3, 50.0)) is None  # first order: phase never -180 deg
