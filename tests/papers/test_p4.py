"""P4 DC motor: plant against eq. 5, benchmark tuning, and the shape of Table 1 (short forms)."""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from mjfriction.design.pid_tuning import gains_from_poles, sampled_radius
from mjfriction.friction import Classical
from mjfriction.plants import DCMotor, DCMotorParams

PAPER = Path(__file__).resolve().parents[2] / "models" / "dcmotor" / "paper"  # copies of ../shared/reference


def test_plant_matches_eq5_closed_form():
    """Constant input, no friction, no ripple: thd(t) = (c3 u/c1)(1 - exp(-c1 t)) (P4 eq. 5)."""
    p = DCMotor(DCMotorParams(ripple_amplitude=0.0), {"rotor_hinge": Classical(fs_pos=0, fs_neg=0, fk_pos=0, fk_neg=0)})
    try:
        c = p.constants()
        assert c.c2 == pytest.approx(1 / 0.008) and c.c1 == pytest.approx(0.015 / 0.008)
        p.set_command({"u": 2.0})
        p.step(2000)
        t = p.time
        v_exact = c.c3 * 2.0 / c.c1 * (1 - math.exp(-c.c1 * t))
        assert p.true_state()["v"] == pytest.approx(v_exact, rel=2e-3)
    finally:
        p.close()


def test_ripple_is_position_dependent_torque():
    p = DCMotor(DCMotorParams(initial_position=0.3, ripple_amplitude=0.008, ripple_periods=4.0, ripple_phase=0.5),
                {"rotor_hinge": Classical()})
    try:
        assert p.true_state()["x"] == pytest.approx(0.3)
        assert p.true_state()["ripple"] == pytest.approx(0.008 * math.sin(4 * 0.3 + 0.5))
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


class _Constant:
    """A controller that commands a constant voltage (for the loop-delay check)."""

    command_units = {"u": "V"}

    def __init__(self, u):
        self.u = u

    def step(self, t, y, r, est):
        return {"u": self.u}


class _Trace:
    def __init__(self):
        self.rows = []

    def sample(self, t, plant, true, y, r, u, est):
        self.rows.append((t, true["v"]))


@pytest.mark.parametrize("delay", [0.0, 0.5, 1.0])
def test_computation_delay_shifts_the_command_by_d_periods(delay):
    """A constant command with computation delay d*T acts from d*T: thd(t) = (c3 u/c1)(1 - exp(-c1 (t - d T)))."""
    from mjfriction.run.loop import LoopParts, LoopSettings, run_loop
    from mjfriction.run.sensors import Sensors

    p = DCMotor(DCMotorParams(ripple_amplitude=0.0), {"rotor_hinge": Classical(fs_pos=0, fs_neg=0, fk_pos=0, fk_neg=0)})
    try:
        c = p.constants()
        T = 0.02
        st = LoopSettings(duration=0.2, physics_dt=0.001, control_period=T, log_period=T, input_delay=delay)
        rec = _Trace()
        run_loop(LoopParts(p, _Constant(2.0), None, Sensors({}, np.random.default_rng(0)), lambda t: {}, st), rec)
        for t, v in rec.rows[1:]:
            exact = c.c3 * 2.0 / c.c1 * (1 - math.exp(-c.c1 * max(0.0, t - delay * T)))
            assert v == pytest.approx(exact, rel=3e-3, abs=1e-9), (t, v, exact)
    finally:
        p.close()


def test_input_delay_must_be_whole_physics_steps():
    from mjfriction.errors import ConfigError
    from mjfriction.run.loop import LoopSettings

    with pytest.raises(ConfigError, match="input_delay"):
        LoopSettings(physics_dt=0.001, control_period=0.02, log_period=0.02, duration=1.0,
                     input_delay=0.33).validate("run")


def test_sampled_radius_with_delay_matches_a_simulation_of_the_linear_loop():
    """The modified-ZOH loop of the tuner against a brute-force simulation of the same linear loop."""
    kp, kd, ki = gains_from_poles(20.0, 0.8, 0.5)  # radius 0.76, 0.79, 0.90, 1.02 at d = 0, 0.5, 0.75, 1
    c1, T = 1.875, 0.02
    for d in (0.0, 0.5, 0.75, 1.0):
        rad = sampled_radius(kp, kd, ki, c1, T, d)
        # simulate: fine Euler steps, u_k computed at t_k acts from t_k + d*T
        n_sub, h = 200, T / 200
        th, w, integ, u_old = 1.0, 0.0, 0.0, 0.0
        norms = []
        for _ in range(400):
            u = -kp * th - kd * w + ki * integ + c1 * w
            integ += T * (-th)
            for i in range(n_sub):
                a = (u_old if i < round(d * n_sub) else u) - c1 * w
                w += h * a
                th += h * w
            u_old = u
            norms.append(math.hypot(th, w / 10))
        decay = (norms[-1] / norms[199]) ** (1 / 200)  # per-sample decay over the last 200 samples
        assert decay == pytest.approx(rad, abs=0.005), (d, decay, rad)
    # the delay-free limit of the delayed model is the plain ZOH model
    assert sampled_radius(kp, kd, ki, c1, T, 1e-9) == pytest.approx(sampled_radius(kp, kd, ki, c1, T), abs=1e-7)


ALL_F = (1.0, 0.5, 0.25, 0.1)


class _Table(dict):
    """Rows keyed by (controller, f, rate), with the report's files as ``files``."""

    files: dict


@pytest.fixture(scope="module")
def table1_short(tmp_path_factory):
    """Short form of Tables 1 and 3 (each run: its settle time + the 16 s window, as the full sweep).

    At 50 Hz: PID, dither, AEC II, AEC III at all four frequencies; AEC I
    (416 s) at 0.25 Hz, the lowest frequency P4 ran it at. At 100 Hz: PID
    and AEC II at all four (Table 3).
    """
    from mjfriction.sweep import load_sweep, run_sweep

    root = Path(__file__).resolve().parents[2]
    sw = load_sweep(root / "scenarios" / "p4_table1.toml")

    def wanted(o):
        f, obs = o["reference.frequency"], o["observer.type"]
        if o["run.control_period"] != 0.02:
            return obs in ("none", "aec2") and not o["controller.dither"]
        if obs == "aec1":
            return f == 0.25
        return True

    keep = [dataclasses.replace(t, log=False) for t in sw.tasks if wanted(dict(t.overrides))]
    sw = dataclasses.replace(sw, tasks=tuple(keep))
    res = run_sweep(sw, workers=2, out_dir=tmp_path_factory.mktemp("t1"), progress=False)
    assert res.status == "complete" and not res.failed, res.failed
    out = _Table()
    out.files = res.files
    for r in res.rows:
        name = {("none", False): "PID", ("none", True): "Dither", ("aec1", False): "AEC I", ("aec2", False): "AEC II",
                ("aec3", False): "AEC III"}[(r["observer.type"], r["controller.dither"])]
        out[(name, r["reference.frequency"], round(1 / r["run.control_period"]))] = r
    return out


def _rms(t, name, f, rate=50):
    return t[(name, f, rate)]["rms_error_window"]


def _gain(t, name, f, rate=50):
    return 1 - _rms(t, name, f, rate) / _rms(t, "PID", f, rate)


@pytest.mark.slow
def test_every_estimator_beats_pid_at_every_frequency(table1_short):
    for (name, f, rate) in table1_short:
        if name.startswith("AEC"):
            assert _rms(table1_short, name, f, rate) < _rms(table1_short, "PID", f, rate), (name, f, rate)


@pytest.mark.xfail(strict=True, reason="P4: AEC III beats AEC II at every frequency at 50 Hz; on the calibrated plant "
                   "AEC III reduces the error 63/47/23/5 % against AEC II's 55/43/31/35 % (1, 0.5, 0.25, 0.1 Hz): "
                   "below 0.5 Hz the fitted ripple, which no friction predictor removes, is most of the PID's "
                   "error (the best fixed-omega AEC III gains 4 % at 0.1 Hz, Fig. 5 sweep; docs/p4-motor.md)")
@pytest.mark.slow
def test_aec3_at_least_as_good_as_aec2_at_50hz(table1_short):
    for f in ALL_F:
        assert _rms(table1_short, "AEC III", f) <= _rms(table1_short, "AEC II", f), f


@pytest.mark.slow
def test_dither_gain_is_small(table1_short):
    """P4: dither "does not significantly improve" on PID (4, 13, 25 % at 0.5, 0.25, 0.1 Hz): below 30 %
    everywhere and below AEC II at every frequency (measured 5, 13, 23, 13 % against AEC II's 55, 43, 31,
    35 %). Mutation caught: a dither of the static level's size (amplitude ratio 22) that swamps the loop."""
    for f in ALL_F:
        g = _gain(table1_short, "Dither", f)
        assert g < 0.3, (f, g)
        assert g < _gain(table1_short, "AEC II", f), f


@pytest.mark.xfail(strict=True, reason="P4: dither gains 4 % at 0.5 Hz and less than every AEC; on the calibrated "
                   "plant 13 % at 0.5 Hz, and 13 % at 0.1 Hz against AEC III's 5 % (docs/p4-motor.md)")
@pytest.mark.slow
def test_dither_below_every_aec_and_under_5_percent_at_half_a_hertz(table1_short):
    for f in ALL_F:
        assert _gain(table1_short, "Dither", f) < _gain(table1_short, "AEC III", f), f
    assert max(_gain(table1_short, "Dither", f) for f in (1.0, 0.5)) < 0.05  # P4: 4 % at 0.5 Hz


@pytest.mark.xfail(strict=True, reason="P4 Table 3: AEC II gains from 100 Hz at every frequency (39/19/4/8 points); "
                   "on the calibrated plant, whose fitted computation delay is 0 ms, it does not: 55 -> 51, 43 -> 43, "
                   "31 -> 28, 35 -> 33 % (the 10 ms delay of the earlier hand calibration made the 50 Hz loop "
                   "sample-rate limited, but fits the PID benchmark 6x worse: docs/p4-motor.md, 'Calibration')")
@pytest.mark.slow
def test_aec2_improves_from_50_to_100hz(table1_short):
    """The weak form of P4 Table 3's claim: AEC II gains something from 100 Hz at every frequency (more than
    1 point; 4 on average)."""
    for f in ALL_F:
        assert _gain(table1_short, "AEC II", f, 100) > _gain(table1_short, "AEC II", f, 50) + 0.01, f
    assert np.mean([_gain(table1_short, "AEC II", f, 100) - _gain(table1_short, "AEC II", f, 50) for f in ALL_F]) > 0.04


@pytest.mark.xfail(strict=True, reason="P4 Table 3 gains 39/19/4/8 points from 100 Hz; we measure -5/0/-3/-2 "
                   "(short form; no computation delay in the calibrated loop), so the 10-point claim fails")
@pytest.mark.slow
def test_aec2_gains_ten_points_from_100hz_as_p4(table1_short):
    """P4 Table 3 (25 -> 64, 41 -> 60 % at 1 and 0.5 Hz): at least 10 points more at 100 Hz at 1, 0.5, 0.25 Hz."""
    for f in (1.0, 0.5, 0.25):
        assert _gain(table1_short, "AEC II", f, 100) > _gain(table1_short, "AEC II", f, 50) + 0.10, f


def _benchmark_gains():
    from mjfriction.controllers import build_controller
    from mjfriction.run.scenario import load_scenario

    sc = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "p4_pid.toml", [])
    plant = sc.build_plant()
    try:
        c = build_controller(sc.controller_type, sc.controller, plant, sc.run.control_period,
                             {n: sc.sensors[n].quantization for n in ("x", "v")}, sc.run.input_delay)
    finally:
        plant.close()
    return c.kp, c.kd, c.ki


def test_aec2_filtered_error_is_positive_real_with_the_benchmark_gains():
    """The map from friction mismatch to Craig's e1 (observers/adaptive_regressor.py) is positive real
    with the default filter (psi = kp/kd, psi_integral = ki/kd of the tuned 50 Hz gains);
    Craig's own e1 = ė + psi*e is not once the loop integrates (Re < 0 at low frequency)."""
    from mjfriction.observers import AdaptiveRegressorParams

    kp, kd, ki = _benchmark_gains()
    p = AdaptiveRegressorParams()
    assert p.psi == pytest.approx(kp / kd, rel=1e-3) and p.psi_integral == pytest.approx(ki / kd, rel=1e-3)
    s = 1j * np.logspace(-3, 4, 2000)
    den = s ** 3 + kd * s ** 2 + kp * s + ki

    def re_h(psi, psi_i):  # e1 = (s + psi + psi_i/s) e,  e = s/den * mismatch
        return ((s ** 2 + psi * s + psi_i) / den).real

    assert re_h(p.psi, p.psi_integral).min() > 0
    assert re_h(3.0, 0.0).min() < 0


@pytest.mark.parametrize("rate", [50, 100])
def test_aec2_estimate_converges_to_the_best_coulomb_fit(rate):
    """Without the ripple (the one disturbance the regressors do not model), AEC II's window-mean estimate
    equals, within 5 %, the least-squares Coulomb level of the true friction along the same run
    (fk_fit_window), at all four frequencies.

    The fit comes from the same run, so this checks the adaptation law, not the plant: mutation caught,
    Craig's filtered error without the integral term (psi_integral = 0), whose estimate fell to 0.045 and
    0.012 N·m at 0.25 and 0.1 Hz against fits of ~0.06 N·m. With the calibrated ripple (0.073 N·m at
    60/rev) the estimate absorbs part of it and sits 6-18 % above the fit (estimates.md)."""
    from mjfriction.run.runner import run_scenario

    root = Path(__file__).resolve().parents[2]
    for f in ALL_F:
        s = run_scenario(root / "scenarios" / "p4_pid.toml",
                         ["observer.type=aec2", f"reference.frequency={f}", "plant.ripple_amplitude=0.0",
                          f"run.control_period={1 / rate}", "controller.tuning_period=0.02"],
                         write=False, handle_signals=False).summary
        assert s["fk_hat_mean_window"] == pytest.approx(s["fk_fit_window"], rel=0.05), (f, rate,
                                                                                        s["fk_hat_mean_window"],
                                                                                        s["fk_fit_window"])


@pytest.mark.slow
def test_aec2_estimate_within_20_percent_of_true_fc(table1_short):
    """P4 section 4: AEC II's estimate of the kinetic level is close to the true one (P4: 0.094 N·m against
    0.0813, 15 % high). The true value is the plant's own Fc (an independent reference). Measured -11 to
    -18 % at 1-0.25 Hz; before the ripple was calibrated -23 to -28 % (a strict expected failure then): the
    soft pre-sliding puts the best Coulomb fit 24-29 % below Fc, and the ripple the estimator absorbs now
    lifts it 6-18 % above that fit (docs/p4-motor.md, 'Why the estimate misses Fc')."""
    for f in (1.0, 0.5, 0.25):
        for rate in (50, 100):
            assert table1_short[("AEC II", f, rate)]["fk_hat_mean_window"] == pytest.approx(0.0813, rel=0.2), (f, rate)


@pytest.mark.slow
def test_estimates_report_sets_the_estimate_beside_fit_and_fc(table1_short):
    """The Table 1 report writes estimates.csv/.md/.png: AEC II's estimate vs its fit and vs Fc."""
    files = table1_short.files
    assert {"estimates_csv", "estimates_md", "estimates_png"} <= set(files), sorted(files)
    with open(files["estimates_csv"]) as f:
        rows = [r for r in csv.DictReader(f) if r["controller"] == "AEC II"]
    assert len(rows) == 8
    for r in rows:
        fit = table1_short[("AEC II", float(r["f (Hz)"]), int(r["rate (Hz)"]))]["fk_fit_window"]
        fk = table1_short[("AEC II", float(r["f (Hz)"]), int(r["rate (Hz)"]))]["fk_hat_mean_window"]
        assert float(r["estimate vs Fc (%)"]) == pytest.approx((fk / 0.0813 - 1) * 100, abs=1e-6)
        assert float(r["estimate vs fit (%)"]) == pytest.approx((fk / fit - 1) * 100, abs=1e-6)


@pytest.mark.parametrize("f,rate", [(1.0, 50), (0.5, 50), (0.25, 50), (0.1, 100)])
def test_aec2_estimate_near_true_kinetic_friction_with_stiff_bristles(f, rate):
    """Within 20 % of the true 0.0813 N·m when the plant friction is close to the Coulomb law
    the regressor (model a) assumes: LuGre with stiff bristles (sigma0 = 50 N·m/rad; pre-sliding
    1.6 mrad). On the calibrated plant (sigma0 = 2.5, 33 mrad) the best Coulomb fit itself is
    24-29 % lower (test above; docs/p4-motor.md). At 0.1 Hz and 50 Hz the fit
    (and the estimate) is 19 % low even with stiff bristles: the error oscillation of the
    50 Hz loop flips the velocity sign near the slow reversals."""
    from mjfriction.run.runner import run_scenario

    root = Path(__file__).resolve().parents[2]
    r = run_scenario(root / "scenarios" / "p4_pid.toml", ["observer.type=aec2", "friction.sigma0=50",
                     f"reference.frequency={f}", f"run.control_period={1 / rate}",
                     "controller.tuning_period=0.02"], write=False, handle_signals=False)
    fk = r.summary["fk_hat_mean_window"]
    assert abs(fk - 0.0813) / 0.0813 < 0.2, fk


@pytest.mark.slow
def test_pid_benchmark_near_table1(table1_short):
    """Calibration check: the simulated PID benchmark is within 40 % of Table 1's PID column (1-0.25 Hz)."""
    with open(PAPER / "leonard_table1.csv") as f:
        paper = {
            float(r["frequency_hz"]): float(r["rms_error_rad"]) for r in csv.DictReader(f) if r["controller"] == "PID"
        }
    for fr in (1.0, 0.5, 0.25):
        sim = _rms(table1_short, "PID", fr)
        assert 0.7 < sim / paper[fr] < 1.4, (fr, sim, paper[fr])


@pytest.mark.slow
def test_fig5b_omega_opt_grows_linearly_with_rms_velocity(tmp_path):
    """Short Fig. 5: 8 fixed omegas x 3 frequencies, 40 s runs; positive slope, R² > 0.95, P4's point within 30 %."""
    from mjfriction.sweep import load_sweep, run_sweep

    root = Path(__file__).resolve().parents[2]
    sw = load_sweep(root / "scenarios" / "p4_fig5.toml",
                    ["run.duration=40.0", "analysis.rms_start=20.0", "analysis.rms_length=20.0"])
    omegas = sorted({dict(t.overrides)["observer.omega"] for t in sw.tasks})[1::2]
    keep = [t for t in sw.tasks if dict(t.overrides)["reference.frequency"] in (0.1, 0.25, 1.0)
            and dict(t.overrides)["observer.omega"] in omegas]
    sw = dataclasses.replace(sw, tasks=tuple(keep))
    res = run_sweep(sw, workers=2, out_dir=tmp_path, progress=False)
    assert res.status == "complete" and not res.failed
    fit = dict(line.split() for line in (tmp_path / "fig5_fit.txt").read_text().splitlines())
    slope, intercept, r2 = float(fit["slope"]), float(fit["intercept"]), float(fit["r2"])
    assert slope > 0 and r2 > 0.95, (slope, r2)
    assert slope * 0.3 + intercept == pytest.approx(3.5, rel=0.3)  # P4 Fig. 5b: 3.5 1/s at 0.3 rad/s


def test_paper_copies_match_their_checksums():
    """The packaged copies of P4's tables are byte for byte those recorded in SHA256SUMS (taken from
    ../shared/reference), so an edit of a paper number fails in any clone; beside ../shared the recorded
    digests are also those of the shared originals."""
    import hashlib

    names = ("leonard_table1.csv", "leonard_table2.csv", "leonard_table3.csv")
    sums = dict(reversed(line.split()) for line in (PAPER / "SHA256SUMS").read_text().splitlines())
    assert sorted(sums) == sorted(names)
    shared = Path(__file__).resolve().parents[3] / "shared" / "reference"
    for name in names:
        assert hashlib.sha256((PAPER / name).read_bytes()).hexdigest() == sums[name], name
        if (shared / name).is_file():
            assert hashlib.sha256((shared / name).read_bytes()).hexdigest() == sums[name], name
