"""P0 (the Karnopp servo): the compensator's cases, the retuned gains, design 2, the describing-function tool."""

import math

import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.analysis.describing_function import relay, relay_hysteresis, saturation, static_df


def test_compensator_cases_exact_over_under(scenario_path):
    """Design 1 at g = 1 (P0 Fig. 4): exact compensation follows H(s) (final error < 1 mm, no oscillation);
    over-compensation (true friction 30 % below the compensator's) oscillates (measured 0.35 m); under (30 %
    above) stops with a steady-state error (measured 0.035 m). Mutation caught: the stick-phase compensation on
    the sign of the total force (the mass then locks at its overshoot: 0.16 m), the compensator's levels
    swapped."""
    from mjfriction.papers.p0.retune import response

    exact, over, under = response("exact", 1.0), response("over", 1.0), response("under", 1.0)
    assert exact["restored"] and abs(exact["final_error"]) < 1e-3
    assert over["amplitude"] > 0.1
    assert under["amplitude"] < 1e-3 and abs(under["final_error"]) > 0.02


@pytest.mark.slow
def test_retuned_gains_restore_the_response_near_p0s(scenario_path):
    """The gain P0's rule picks (papers/p0/retune.py, 0.01 grid around the answers): 0.67 against
    over-compensation (P0: 0.66) and 1.27 against under-compensation (P0: 1.3), both within 10 %, and at
    them the oscillation (< 1 mm) and the steady error (< 1 % of the step) are gone. The scan that stops at
    the first restoring g (in the rule's order) gives the answer of the whole grid. Mutation caught: a scan
    in the wrong order (upwards against over-compensation stops at 0.62), a rule that takes the first
    restoring g in grid order."""
    from mjfriction.papers.p0.retune import search

    grid = np.round(np.arange(0.62, 0.721, 0.01), 2)
    g_over, rows = search("over", grid)
    assert g_over == pytest.approx(0.66, rel=0.10) and not rows[0]["restored"] and rows[-1]["restored"]
    g_all, rows_all = search("over", grid, stop=False)
    assert g_all == g_over and len(rows) < len(rows_all) == len(grid)
    g_under, rows = search("under", np.round(np.arange(1.22, 1.341, 0.01), 2))
    assert g_under == pytest.approx(1.3, rel=0.10) and not rows[0]["restored"]


def test_design2_follows_h_and_a_larger_k_stops_the_drift(scenario_path):
    """Design 2 (prefilter + derivative action, g = 1): with exact compensation and k = 150 it follows H(s);
    with the compensator 30 % high, the net push drifts the mass at 2 N/(k/wn^2) (k = 180: 0.044 m/s, beyond
    the stick band) while k = 750 holds it in a small stick-slip cycle at the set-point (P0 Figs. 6-7).
    Mutation caught: b not 1/wn^2 (a DC gain off 1), the prefilter started on the reference (no motion)."""
    def tail(ov):
        r = run_scenario(scenario_path("p0_design2"), ov, write=False)
        st = r.data["/state/true"]
        w = st["t"] >= 7.0
        return r, float(np.mean(st["v"][w]))

    exact, _ = tail([])
    assert abs(exact.summary["final_error"]) < 2e-3
    over = ["observer.fc=8.0", "observer.fs=33.3"]
    _r180, v180 = tail(["controller.k=180.0", *over])
    assert v180 == pytest.approx(2.0 / (180.0 / 4.0), rel=0.05)
    r750, v750 = tail(["controller.k=750.0", *over])
    assert abs(v750) < 0.005 and abs(r750.summary["final_error"]) < 0.03


def test_describing_functions_against_closed_forms_and_python_control():
    """The numerical harmonic balance against the closed forms: ideal relay 4M/(pi a), relay with hysteresis,
    unit saturation; and against python-control's describing_function for the same nonlinearities (1e-3).
    Mutation caught: the sine and cosine coefficients swapped (the hysteresis' lag sign), a factor 2/P lost."""
    import control

    assert static_df(lambda x: 2.0 * math.copysign(1.0, x) if x else 0.0, 1.5) == pytest.approx(relay(2.0, 1.5),
                                                                                              rel=1e-3)

    class Hysteresis:
        def __init__(self):
            self.y = -1.0

        def __call__(self, x):
            if x > 0.3:
                self.y = 1.0
            elif x < -0.3:
                self.y = -1.0
            return 2.0 * self.y
    n = static_df(Hysteresis(), 1.0)
    assert abs(n - relay_hysteresis(2.0, 0.3, 1.0)) < 5e-3 and n.imag < 0
    py = complex(np.asarray(control.describing_function(control.relay_hysteresis_nonlinearity(2.0, 0.3), [1.0]))[0])
    assert abs(py - relay_hysteresis(2.0, 0.3, 1.0)) < 1e-3
    for a in (0.6, 1.0, 3.0):
        s = static_df(lambda x: max(-0.5, min(0.5, x)), a)
        assert s.real == pytest.approx(saturation(0.5, a), rel=1e-4) and abs(s.imag) < 1e-9
        py = complex(np.asarray(control.describing_function(control.saturation_nonlinearity(0.5), [a]))[0])
        assert py.real == pytest.approx(saturation(0.5, a), rel=1e-3)


def test_dm_control_servo_environment_sticks_and_breaks_away():
    """P0's servo as a dm_control environment (same plant, same Karnopp friction): 20 N (below Fs = 25 N)
    leaves the mass stuck; 30 N breaks it away."""
    from mjfriction.envs import load_servo

    env = load_servo(time_limit=0.5)
    try:
        ts = env.reset()
        assert set(ts.observation) == {"position", "velocity", "error"}
        while not ts.last():
            ts = env.step(np.array([20.0]))
        assert abs(ts.observation["position"][0]) < 1e-9
        ts = env.reset()
        while not ts.last():
            ts = env.step(np.array([30.0]))
        assert ts.observation["position"][0] > 0.1
    finally:
        env.physics.plant.close()


def test_block_describing_function_of_a_bare_mass_is_one_over_jwm():
    """The simulated block's harmonic balance (papers/p0/df.py) without friction or compensation is the mass's
    1/(j w m) (1e-3). Mutation caught: the first harmonic over a window that is not whole periods."""
    from mjfriction.papers.p0.df import block_df

    N = block_df(5.0, 2.0, (0.0, 0.0), (0.0, 0.0), 0.0)
    assert abs(N - 1 / (1j * 2.0 * 2.0)) < 1e-3


def test_block_describing_function_against_the_appendix_closed_form():
    """P0 appendix eqs. (16)-(18) (papers/p0/df.py block_df_closed_form: break-away, slip on eq. 17, stick
    from y = 0) against the simulated block's harmonic balance with a thin band (dv = 2e-4 m/s), where the
    block has a stick-slip cycle: no compensation (6/8 N, a = 9 N), Coulomb under- and static
    under-compensation (true 6/25 N, compensator 2/20 N and 0/16.7 N, g = 1), all at w = 0.5 rad/s: within
    1.5 % (measured 1.03, 0.36, 0.65 %; 11.2, 3.6, 6.8 % at P0's dv = 0.02, which the closed form leaves out).
    Where the block never breaks away N = 0; where it drifts (over-compensation, or the force exceeding the
    break-away level when it stops) there is no cycle (None). Mutation caught: the half-wave factor (2 w/pi)
    halved, the break-away at Fs instead of Fs - g Fs_hat (t1 wrong: 62 % off), eq. (17)'s friction term
    with the wrong sign (the mass never stops: None)."""
    from mjfriction.papers.p0.df import block_df, block_df_closed_form

    for a, friction, comp in [(9.0, (6.0, 8.0), (0.0, 0.0)), (7.0, (6.0, 25.0), (2.0, 20.0)),
                              (10.0, (6.0, 25.0), (0.0, 16.7))]:
        g = 1.0 if comp[0] or comp[1] else 0.0
        closed = block_df_closed_form(a, 0.5, friction, comp, g)
        sim = block_df(a, 0.5, friction, comp, g, dv=2e-4)
        assert closed is not None and abs(closed - sim) / abs(sim) < 0.015, (a, friction, comp, closed, sim)
    assert block_df_closed_form(20.0, 1.0, (6.0, 25.0), (0.0, 0.0), 0.0) == 0j  # 20 N never breaks 25 N
    assert block_df_closed_form(30.0, 1.0, (6.0, 25.0), (4.0, 16.7), 1.0) is None  # slides through
    assert block_df_closed_form(9.0, 0.5, (4.0, 16.7), (6.0, 25.0), 1.0) is None  # over-compensated: drifts


def test_design1_cycle_satisfies_harmonic_balance_with_its_own_harmonics(scenario_path):
    """Over-compensated design 1 (g = 1) settles into a limit cycle (measured 0.35 m, 3.51 s); its force and
    velocity first harmonics satisfy G(jw) N = -1 to 1 % (G = 2 zeta m wn + m wn^2/(jw)), as any cycle of a
    linear part around the block must; the sinusoidal-input DF of the block at that amplitude does not
    (docs/p0-servo.md)."""
    from mjfriction.analysis.describing_function import first_harmonic
    from mjfriction.analysis.limit_cycle import cycle
    from mjfriction.papers.p0.df import G_design1

    r = run_scenario(scenario_path("p0_design1"), ["friction.fc=4.0", "friction.fs=16.7", "run.duration=40.0"],
                     write=False)
    st, u = r.data["/state/true"], r.data["/command"]["F"]
    f = u - r.data["/friction/estimate"]["F_hat"]
    t = st["t"]
    amp, period = cycle(t[t >= 15], st["x"][t >= 15])
    assert 0.3 < amp < 0.4 and 3.3 < period < 3.7
    w = 2 * math.pi / period
    sel = t >= t[-1] - 3 * period
    N = first_harmonic(t[sel], st["v"][sel], w, 1.0) / first_harmonic(t[sel], f[sel], w, 1.0)
    assert abs(G_design1(w) * N + 1) < 0.01


@pytest.fixture(scope="module")
def design1_cycles():
    from mjfriction.analysis.limit_cycle import cycle

    out = {}
    for g in (1.0, 0.9, 0.8):
        r = run_scenario(__import__("pathlib").Path(__file__).resolve().parents[2] / "scenarios" / "p0_design1.toml",
                         ["friction.fc=4.0", "friction.fs=16.7", f"observer.g={g}", "run.duration=40.0"],
                         write=False)
        st = r.data["/state/true"]
        w = st["t"] >= 15.0
        out[g] = cycle(st["t"][w], st["x"][w])
    return out


@pytest.mark.slow
def test_describing_function_predicts_design1_amplitudes_and_the_retuned_gain(design1_cycles):
    """The velocity-form DF (papers/p0/df.py) predicts the over-compensated design-1 cycles' position amplitudes
    within 20 % (measured -8 %: 0.318/0.347, 0.223/0.242, 0.127/0.138 m) and no cycle below g = 0.688 (Fc/Fc_hat
    = 0.667 plus the stick band; the search found 0.67, P0 0.66). Mutation caught: the compensator's level not
    scaled by g, the DF of the sign taken as 2/(pi A) instead of 4/(pi A) (amplitudes halved), the smaller
    (unstable) crossing taken for the cycle."""
    from mjfriction.papers.p0.df import predict_design1

    for g, (amp, _period) in design1_cycles.items():
        pred = predict_design1(4.0, 6.0, g)
        assert pred is not None and abs(pred["x_amplitude"] / amp - 1) < 0.20, (g, pred, amp)
    assert predict_design1(4.0, 6.0, 0.68) is None and predict_design1(4.0, 6.0, 0.70) is not None
    assert predict_design1(8.0, 6.0, 1.0) is None  # under-compensation: no cycle, a steady-state error


@pytest.mark.xfail(strict=True, reason="the DF predicts w = wn = 2 rad/s for every over-compensated design-1 cycle; "
                   "simulated 1.79, 1.81, 1.87 rad/s (g = 1, 0.9, 0.8): 11.8 %, 10.7 % and 7.1 % off, two of three "
                   "beyond 10 % (the first-harmonic approximation: the exact relay method below is within 7 %)")
@pytest.mark.slow
def test_describing_function_frequency_within_ten_percent(design1_cycles):
    from mjfriction.papers.p0.df import predict_design1

    for g, (_amp, period) in design1_cycles.items():
        w_sim = 2 * math.pi / period
        assert abs(predict_design1(4.0, 6.0, g)["w"] / w_sim - 1) < 0.10, g


@pytest.mark.slow
def test_exact_relay_method_predicts_design1_cycles_within_ten_percent(design1_cycles, scenario_path):
    """Tsypkin's exact switching condition on the same velocity-form loop (papers/p0/df.py
    predict_design1_exact, the band left out) predicts w = 1.732 rad/s and position amplitudes 0.3474, 0.2432,
    0.1390 m; simulated 1.785/1.808/1.863 rad/s (3.0, 4.2, 7.0 % off: within the issue's 10 %, which the DF's
    wn = 2 is not) and 0.347/0.242/0.138 m (within 2 %, measured 0.2-1.0 %). What is left is the stick band:
    with dv = 0.002 m/s in the plant and the compensator the simulated cycle is at 1.737 rad/s, within 1 %
    (measured 0.3 %). Mutation caught: the first harmonic only (w = wn, 11-12 % off), the relay level not
    scaled by g (one amplitude for all three), the band's effect misattributed (the dv = 0.002 run off)."""
    from mjfriction.analysis.limit_cycle import cycle
    from mjfriction.papers.p0.df import predict_design1_exact

    for g, (amp, period) in design1_cycles.items():
        pred = predict_design1_exact(4.0, 6.0, g)
        assert abs(pred["w"] / (2 * math.pi / period) - 1) < 0.10, (g, pred["w"], period)
        assert abs(pred["x_amplitude"] / amp - 1) < 0.02, (g, pred["x_amplitude"], amp)
    assert predict_design1_exact(4.0, 6.0, 0.6) is None and predict_design1_exact(6.0, 6.0, 1.0) is None
    r = run_scenario(scenario_path("p0_design1"), ["friction.fc=4.0", "friction.fs=16.7", "friction.dv=0.002",
                                                   "observer.dv=0.002", "run.duration=40.0"], write=False)
    st = r.data["/state/true"]
    _amp, period = cycle(st["t"][st["t"] >= 15], st["x"][st["t"] >= 15])
    assert abs(predict_design1_exact(4.0, 6.0, 1.0)["w"] / (2 * math.pi / period) - 1) < 0.01, period


def test_describing_function_predicts_design2_drift(scenario_path):
    """Design 2's real G: the DF predicts no cycle (w = 0) but a drift at (g Fc_hat - Fc)/(k/wn^2) outside the
    band: 0.0444 m/s at k = 180, 0.032 at k = 250, matched by the simulation within 5 %; at k = 750 the predicted
    drift falls inside the band (none predicted; simulated < 0.002 m/s)."""
    from mjfriction.papers.p0.df import predict_design2

    for k in (180.0, 250.0, 750.0):
        r = run_scenario(scenario_path("p0_design2"), [f"controller.k={k}", "observer.fc=8.0", "observer.fs=33.3"],
                         write=False)
        st = r.data["/state/true"]
        sim = float(np.mean(st["v"][st["t"] >= 7.0]))
        pred = predict_design2(6.0, 8.0, 1.0, k)["drift"]
        if pred:
            assert sim == pytest.approx(pred, rel=0.05)
        else:
            assert abs(sim) < 0.002


@pytest.mark.slow
def test_limit_cycle_map_sweep_short_form(tmp_path, scenario_path):
    """The map sweep's short form (2 friction levels x 2 gains, 30 s runs): the report classifies every point and
    the DF and the simulation agree on each (the full 40-point map agrees on 40 of 40). Mutation caught: the
    report reading the compensator's level as the true one (every point 'neither')."""
    rows = _short_sweep(tmp_path, scenario_path, "p0_map", "p0_design1", "map.csv",
                        [("values = [[4.0, 16.7], [5.0, 20.8], [6.0, 25.0], [7.0, 29.2], [8.0, 33.3]]",
                          "values = [[4.0, 16.7], [8.0, 33.3]]"),
                         ("values = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2]", "values = [0.6, 1.0]")])
    verdicts = {(float(r["true Fc (N)"]), float(r["g"])): r["limit cycle"] for r in rows}
    assert verdicts == {(4.0, 0.6): "neither", (4.0, 1.0): "both", (8.0, 0.6): "neither", (8.0, 1.0): "neither"}
    assert (tmp_path / "out" / "map.png").exists()


@pytest.mark.slow
def test_design2_map_over_k_short_form(tmp_path, scenario_path):
    """Design 2's map over k and the over-compensation, short form: exact compensation rests as predicted, 30 %
    over-compensation drifts as predicted at k = 150 and chatters (the sampled loop's, no DF cycle) at k = 750."""
    rows = _short_sweep(tmp_path, scenario_path, "p0_map_k", "p0_design2", "map_k.csv",
                        [("values = [[6.0, 25.0], [6.9, 28.75], [8.0, 33.3], [9.6, 40.0]]",
                          "values = [[6.0, 25.0], [8.0, 33.3]]"),
                         ("values = [150.0, 180.0, 250.0, 750.0, 1500.0]", "values = [150.0, 750.0]")])
    v = {(float(r["k"]), round(float(r["over-compensation (%)"]))): r["verdict"] for r in rows}
    assert v[(150.0, 0)] == v[(750.0, 0)] == "at rest, as predicted"
    assert v[(150.0, 33)] == "drift, as predicted" and v[(750.0, 33)].startswith("chatter")


def _short_sweep(tmp_path, scenario_path, sweep: str, base: str, table: str, replacements) -> list[dict]:
    """Run a shipped sweep with its axes cut down (``replacements`` of the file's text); its report's rows."""
    import csv
    import shutil

    from mjfriction.cli import main

    raw = scenario_path(sweep).read_text()
    for old, new in replacements:
        assert old in raw
        raw = raw.replace(old, new)
    shutil.copy(scenario_path(base), tmp_path / f"{base}.toml")
    (tmp_path / "sweep.toml").write_text(raw)
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path / "out"), "--workers", "2",
                 "--no-progress"]) == 0
    with open(tmp_path / "out" / table) as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_design2_high_k_chatter_is_the_sampled_loops(scenario_path):
    """Design 2 at k = 750 with 30 % over-compensation: the velocity's peak-to-peak at the set-point shrinks with
    the control period (measured 0.0176 m/s at 1 kHz, 0.0065 at 4 kHz, 0.0047 at 10 kHz) towards the rest the
    describing function predicts: the chatter is the sampled loop's, not a continuous limit cycle."""
    def ptp(T):
        r = run_scenario(scenario_path("p0_design2"), ["controller.k=750.0", "observer.fc=8.0", "observer.fs=33.3",
                                                       f"run.control_period={T}", f"run.physics_dt={T}",
                                                       f"run.log_period={T}"], write=False)
        st = r.data["/state/true"]
        return float(np.ptp(st["v"][st["t"] >= 7.0]))
    fast, slow = ptp(2.5e-4), ptp(1e-3)
    assert slow > 0.01 and fast < 0.5 * slow
