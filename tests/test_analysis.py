"""Generic analysis tools against closed forms: the limit-cycle amplitude and period, the control energy."""

import math

import numpy as np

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
