"""P3 (Kamalizadeh 2004): the rotor's transfer function and FRF, the observer's SPR region, compensation, chattering."""

import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.analysis.spr import is_spr, spr_2x2
from mjfriction.papers.p3.observer_region import boundary_L1, error_matrix, error_run, region
from mjfriction.plants import Rotor, RotorParams
from mjfriction.plants.rotor import transfer_function


@pytest.fixture(scope="module")
def linearization():
    with Rotor(RotorParams(), {}) as p:
        return p.linearization()


def test_transfer_function_of_the_compiled_model_is_eq_1_2(linearization):
    """The compiled model's linearisation (the coupling a MuJoCo tendon) has P3 eq. (1.2) as its u -> q1 transfer
    function, coefficient by coefficient (monic, 1e-9). Mutation caught: the tendon's coefficients of one sign
    (q1 + q2: a spring to the ground), b1 left out of b1f or b2f."""
    import control

    A, B = linearization
    tf = control.ss2tf(control.ss(A, B.reshape(-1, 1), np.array([[1.0, 0, 0, 0]]), 0.0))
    num, den = transfer_function(RotorParams())
    mn, md = np.asarray(tf.num[0][0], float), np.asarray(tf.den[0][0], float)
    np.testing.assert_allclose(md / md[0], den / den[0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.concatenate([np.zeros(len(md) - len(mn)), mn]) / md[0],
                               np.concatenate([np.zeros(len(den) - len(num)), num]) / den[0], rtol=1e-9, atol=1e-9)


@pytest.mark.slow
def test_simulated_frf_matches_the_transfer_function():
    """The FRF measured on the simulated rotor as P3 measured its own (closed loop with a PD, a random input,
    S = u/d, H = (1/S - 1)/C; 240 s, Welch segments of 32.8 s) against the ZOH-sampled model over 0.5-20 Hz:
    magnitude within 1 dB and phase within 5 degrees (measured 0.35 dB, 3.3 degrees; coherence >= 0.98).
    Mutation caught: H = 1/(S C) (the loop's "1 -" lost), the controller's response evaluated as
    continuous (its derivative's phase)."""
    from mjfriction.papers.p3.frf import compare, measure

    c = compare(measure())
    assert c["max_abs_db"] < 1.0 and c["max_abs_deg"] < 5.0 and c["min_coherence"] > 0.95


@pytest.mark.slow
def test_spr_closed_form_equals_the_numeric_test(linearization):
    """The Hurwitz conditions of P3 (3.11)-(3.12) give the same region as python-control's numerical SPR test
    (Re G(jw) > 0 on a grid, the limit at infinity) on a grid of gains around the boundary."""
    A, _ = linearization
    L1 = np.linspace(-6, 4, 11)
    L2 = np.linspace(-3, 5, 9)
    np.testing.assert_array_equal(region(A, L1, L2), region(A, L1, L2, numeric=True))
    assert region(A, L1, L2).any() and not region(A, L1, L2).all()
    assert not is_spr(np.array([[1.0, 0.0], [0.0, -1.0]]), [1, 0], [1, 0])  # not Hurwitz


@pytest.mark.parametrize("L2", [0.0, 2.0])
def test_observer_error_converges_inside_and_grows_outside_the_spr_region(linearization, L2):
    """At 0.5 1/s on either side of the boundary ad - bc = 0: inside, the simulated error dynamics converge (the
    linear part alone, and with the Coulomb friction and its compensation on the estimate from a large initial
    error); outside, they grow. Mutation caught: the observer's gains entering with the wrong sign
    (A22 + L), the z-form's L x_m term left out (the estimate is then z alone)."""
    A, _ = linearization
    b = boundary_L1(A, L2)
    for L1, inside in ((b + 0.5, True), (b - 0.5, False)):
        assert spr_2x2(*error_matrix(A, L1, L2).ravel()) == inside
        _t, lin = error_run(L1, L2, duration=8.0, fc=0.0)
        _t, nl = error_run(L1, L2, duration=8.0, w0=(60.0, -30.0))
        if inside:
            assert lin[-1] < 0.05 * lin[0] and nl[-1] < 0.05 * nl[0]
        else:
            assert lin[-1] > 2 * lin[0] and nl[-1] > 2 * nl[0]


def test_compensation_reduces_the_set_point_error_at_least_five_times(scenario_path):
    """P3 Fig. 4.2: from 0.5 rad, without compensation the Coulomb friction (0.01 N·m) stops the rotor short of
    0 rad (measured 0.034 rad: the loop's static stiffness 0.4 N·m/rad); with compensation on the observer's
    velocity the error falls below 1e-6 rad. Asserted: at least 5x (measured 1e7x). Mutation caught: the
    compensation's sign, or the observer fed the total input instead of the linear part."""
    a = run_scenario(scenario_path("p3_position"), ["observer.fc=0.0"], write=False)
    b = run_scenario(scenario_path("p3_position"), write=False)
    assert a.status == b.status == "ok"
    ea, eb = a.summary["max_abs_error_tail.q1"], b.summary["max_abs_error_tail.q1"]
    assert 0.02 < ea < 0.03 + 0.005 and ea / eb >= 5.0


def test_pole_placement_against_the_printed_gain(linearization):
    """All four poles at -10 on the chosen plant (Ackermann, the poles repeat): the closed loop's eigenvalues are
    at -10 (to 1e-2: a fourfold root is ill-conditioned); K1 + K2 = 10^4 J1 J2/(Km k1) = 4 V/rad; the printed K
    (whose first entries cancel) leaves a pole at 0 and an unstable one on this plant."""
    from mjfriction.controllers.state_feedback import place_poles
    from mjfriction.papers.p3.reproduce import K_PRINTED

    A, B = linearization
    K = place_poles(A, B, [-10.0] * 4)
    np.testing.assert_allclose(np.linalg.eigvals(A - np.outer(B, K)), -10.0, atol=1e-2)
    p = RotorParams()
    assert K[0] + K[1] == pytest.approx(1e4 * p.J1 * p.J2 / (p.Km * p.k1), rel=1e-6)
    eig = np.linalg.eigvals(A - np.outer(B, K_PRINTED))
    assert np.min(np.abs(eig)) < 1e-9 and np.max(eig.real) > 1.0


@pytest.mark.slow
def test_chattering_at_rest_and_the_fix_at_least_halves_it(scenario_path):
    """P3 Fig. 4.3: after the smooth move, with 8000-count encoders and 0.5 count of noise, the reduced-order
    observer's velocity estimate flips the compensation's sign (measured 433 per second); the fix (full-order
    observer + a 0.02 rad/s band) at least halves it (measured 0) and the RMS of the control at rest (0.083 ->
    0.042 V); the full-order observer alone cuts the sign changes 8x but not the RMS (0.100 V). Mutation
    caught: the band ignored (the sign function everywhere), the full-order observer's gain on the wrong
    output."""
    from mjfriction.papers.p3.reproduce import chattering_metrics

    red = chattering_metrics(run_scenario(scenario_path("p3_move"), write=False))
    fix = chattering_metrics(run_scenario(scenario_path("p3_move_full"), write=False))
    alone = chattering_metrics(run_scenario(scenario_path("p3_move_full"), ["observer.band=0.0"], write=False))
    assert red["sign_changes_per_s"] > 100
    assert fix["sign_changes_per_s"] <= 0.5 * red["sign_changes_per_s"] and fix["u_rms"] <= 0.6 * red["u_rms"]
    assert alone["sign_changes_per_s"] <= 0.5 * red["sign_changes_per_s"]
    assert max(fix["error_q1"], red["error_q1"]) < 0.02


def test_observer_velocities_need_an_observer(scenario_path, tmp_path, capsys):
    """controller.velocities = 'observer' without an observer is refused when the scenario loads (exit 2)."""
    from mjfriction.cli import main

    text = scenario_path("p3_position").read_text()
    f = tmp_path / "no_observer.toml"
    f.write_text(text[:text.index("[observer]")] + text[text.index("[analysis]"):])
    code = main(["run", str(f), "--out", str(tmp_path / "o"), "--no-progress"])
    assert code == 2 and "controller.velocities" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_dm_control_rotor_environment_positions_with_the_loop():
    """The rotor as a dm_control environment (same plant, tendon and friction): pole placement with the true
    velocities brings both inertias towards 0 rad from 0.5 rad, stopping short by the friction."""
    from mjfriction.controllers.state_feedback import place_poles
    from mjfriction.envs import load_rotor

    env = load_rotor(time_limit=2.0)
    try:
        A, B = env.physics.plant.linearization()
        K = place_poles(A, B, [-10.0] * 4)
        ts, n = env.reset(), 0
        assert set(ts.observation) == {"position", "velocity", "error"}
        while not ts.last():
            x = np.concatenate([ts.observation["position"], ts.observation["velocity"]])
            ts = env.step(np.array([-K @ x]))
            n += 1
        assert n == 2000 and np.all(np.abs(ts.observation["position"]) < 0.05)
    finally:
        env.physics.plant.close()


@pytest.mark.slow
def test_p3_report_quick_writes_every_table_and_figure(tmp_path):
    from mjfriction.cli import main

    assert main(["p3-report", "--quick", "--out", str(tmp_path)]) == 0
    for f in ("transfer_function.md", "frf.md", "frf.csv", "frf.png", "gains.md", "spr.md", "spr_region.png",
              "positioning.md", "fig4_2.png", "chattering.md", "chattering.csv", "fig4_3.png", "p3_report.json"):
        assert (tmp_path / f).stat().st_size > 0, f
