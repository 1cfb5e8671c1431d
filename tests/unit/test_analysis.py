"""Generic analysis tools against closed forms: the limit-cycle amplitude and period, the control energy."""

import math

import numpy as np
import pytest

from mjfriction.analysis.limit_cycle import cycle, periodogram


def test_cycle_finds_the_dominant_oscillation_under_ripple_and_drift():
    """A 1.5 s sine of 0.01 plus a 50 ms square ripple of 0.002 and a linear drift: the period within 1 %,
    the amplitude as half the peak-to-peak. Mutation caught: counting mean crossings (the ripple's 50 ms),
    or no detrending (the drift's span)."""
    t = np.arange(0.0, 10.0, 0.008)
    y = 0.01 * np.sin(2 * np.pi * t / 1.5) + 0.002 * np.sign(np.sin(2 * np.pi * t / 0.05)) + 0.001 * t
    amp, period = cycle(t, y)
    assert abs(period / 1.5 - 1) < 0.01
    assert amp == 0.5 * np.ptp(y)


@pytest.mark.parametrize("n", [8, 9, 101, 1000, 4001])
def test_periodogram_is_scipys(n):
    """The periodogram the period is taken from is scipy.signal's (Hann, linear detrend, zero-padded, density,
    one-sided): the frequencies bit for bit, the powers to 1e-13 of the peak and the same highest bin. Catches a
    missing detrend, a symmetric window, the wrong one-sided doubling (DC, Nyquist) or scaling."""
    from scipy.signal import periodogram as scipy_periodogram

    rng = np.random.default_rng(n)
    t = np.arange(n) * 0.01
    y = np.sin(2 * np.pi * 0.7 * t) + 0.4 * t + 0.3 * rng.standard_normal(n) + 2.0
    for nfft in (16 * n, 16 * n + 1):
        f0, p0 = scipy_periodogram(y, fs=100.0, window="hann", detrend="linear", nfft=nfft)
        f1, p1 = periodogram(y, 100.0, nfft)
        assert np.array_equal(f0, f1)
        np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-13 * p0.max())
        assert np.argmax(p1) == np.argmax(p0)
        assert p1[0] == pytest.approx(p0[0], rel=1e-6)
        assert p1[-1] == pytest.approx(p0[-1], rel=1e-6)


def test_cycle_of_a_constant_or_short_record_has_no_period():
    t = np.arange(0.0, 1.0, 0.01)
    assert math.isnan(cycle(t, np.ones_like(t))[1]) and cycle(t, np.ones_like(t))[0] == 0.0
    assert math.isnan(cycle(t[:4], np.arange(4.0))[1])


@pytest.mark.parametrize("period", [0.7, 1.2, 2.17, 3.48, 3.58, 6.0])
def test_a_period_longer_than_half_the_window_is_null_with_the_reason_never_half_the_window(period):
    """Sines of known period in a 3 s window (P0's design-2 tail): periods up to 1.5 s are found within
    2 %, longer ones (P0's cycles of 2.17, 3.48, 3.58 s came back as 1.5005 s) are nan with the reason, for
    any phase. Mutation caught: the band's edge returned as a period (span / 2), the check of the power
    below the band dropped."""
    from mjfriction.analysis.limit_cycle import cycle_period

    t = np.arange(0.0, 3.0, 0.001)
    for phase in (0.0, 0.9, 2.0):
        got, why = cycle_period(t, np.sin(2 * np.pi * t / period + phase) + 1e-4 * t)
        if period <= 1.2:
            assert why == "" and abs(got / period - 1) < 0.02, (phase, got)
        else:
            assert math.isnan(got) and "longer than half the window" in why, (phase, got, why)


def test_summary_period_is_null_with_the_reason_and_regime_at_rest_is_not_stick_slip():
    """summarize: an unresolved period is null in summary.json with cycle_period_tail_unresolved beside it;
    a joint creeping at 1e-8 m/s (p3_position's rotor: velocity ptp 2.3e-8) is 'at rest', not 'stick-slip'
    (it touches the 1e-9 stick tolerance now and then). Mutation caught: rest_tol ignored, the reason
    dropped."""
    from mjfriction.analysis.metrics import AnalysisSettings, regime

    s = AnalysisSettings()
    v = 1e-8 * np.sin(np.arange(0.0, 10.0, 0.01))
    assert regime(v, s) == "at rest"
    stick_slip = np.where(np.arange(1000) % 200 < 100, 0.0, 0.05)
    assert regime(stick_slip, s) == "stick-slip"
    from mjfriction import run_scenario

    summary = run_scenario("p3_position", write=False).summary
    assert summary["regime.q1"] == "at rest"
    assert summary["cycle_period_tail.q1"] is None and "half the window" in summary["cycle_period_tail_unresolved.q1"]


def test_control_energy_is_the_integral_of_the_held_command_squared():
    """summarize's control_energy: a command held at 2 V for 1 s then 0 gives 4 V²·s (left Riemann sum of
    the zero-order hold)."""
    from mjfriction.analysis.metrics import summarize
    from mjfriction.sinks.record import RunData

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


def test_a_long_lines_envelope_draws_as_the_whole_line():
    """plot_run draws a record longer than 4 x 4096 samples as its min/max envelope: every chunk's extremes
    (so the overall ones), the first and last samples, times in order, and the figure as the whole line draws
    it (of a noisy line's pixels, fewer than 0.05 % differ by more than half their range, 0.5 % by more than
    a tenth: the antialiased edges of the noise band). A short record is drawn as it is. Mutation caught: the
    envelope's samples out of time order (a line drawn back and forth), a chunk's extreme dropped (a spike
    missing from the plot), the last chunk's padding drawn."""
    import io

    import matplotlib.image as mpimg

    from mjfriction.analysis.plots import envelope, subplots

    rng = np.random.default_rng(3)
    n = 100_003
    t = np.arange(n) * 0.01
    y = np.sin(t / 7) + 0.05 * rng.standard_normal(n)
    y[54_321] = 4.0  # a spike
    te, ye = envelope(t, y)
    assert len(te) <= 2 * 4096 + 2 and np.all(np.diff(te) > 0)
    assert te[0] == t[0] and te[-1] == t[-1] and ye.max() == 4.0 and ye.min() == y.min()
    assert np.all(np.isin(te, t)) and np.array_equal(ye, y[np.searchsorted(t, te)])
    short_t, short_y = envelope(t[:16000], y[:16000])
    assert np.array_equal(short_t, t[:16000]) and np.array_equal(short_y, y[:16000])

    def png(xs, ys):
        fig, ax = subplots(1, 1, figsize=(9, 3))
        ax.plot(xs, ys, lw=1.0)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
        buf.seek(0)
        return mpimg.imread(buf, format="png")

    a, b = png(t, y), png(te, ye)
    assert a.shape == b.shape
    diff = np.abs(a - b).max(axis=2)
    assert (diff > 0.5).mean() < 5e-4 and (diff > 0.1).mean() < 5e-3


def test_whole_run_metrics_see_the_start_up_and_a_ramp_is_no_cycle():
    """The README's minimal servo (a 2 m step, 10 s, tail 5 s): the largest error over the run is the step
    (max_abs_error_run 2.0 m) while the tail's is the cycle's; the run's stick fraction and chatter are over
    the whole run. On p1_observer (a 0.05 m/s ramp tracked) the tail's cycle amplitude is taken about the
    moving reference, not the ramp's travel (was 0.49996 m, half the peak-to-peak position). Mutations caught:
    the whole-run error computed on the tail, the amplitude of the position under a moving reference."""
    from mjfriction import run_scenario

    s = run_scenario("p0_design1", ["run.duration=10.0", "analysis.tail=5.0", "reference.amplitude=2.0"],
                     write=False).summary
    assert s["max_abs_error_run"] == pytest.approx(2.0, abs=1e-9) and s["max_abs_error_tail"] < 1.0
    assert 0.0 <= s["stick_fraction_run"] <= 1.0 and isinstance(s["chatter_run"], bool)
    p1 = run_scenario("p1_observer", ["run.duration=40.0", "analysis.tail=20.0"], write=False).summary
    assert p1["cycle_amplitude_tail"] < 0.05, p1["cycle_amplitude_tail"]  # the ramp travels 0.5 m in 20 s
