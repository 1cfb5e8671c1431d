"""P2 (Fang, Chen & Cheang 2001): identification, LQR design, the MD compensator, the pendulum's reproductions."""

import math
import subprocess
import sys

import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.papers.p2 import identification
from mjfriction.papers.p2.design import input_factor, spectral_radius
from mjfriction.plants import Pendulum, PendulumParams

REF = identification.printed()


@pytest.fixture(scope="module")
def linearization():
    with Pendulum(PendulumParams(), {}) as p:
        return p.linearization()


def test_paper_copy_matches_its_checksum():
    """The packaged copy of P2's numbers is byte for byte the one recorded in SHA256SUMS (taken from
    ../shared/reference), so an edit of a printed number fails in any clone; beside ../shared the digest is
    also the shared original's."""
    import hashlib
    from pathlib import Path

    from mjfriction.paths import models_dir

    paper = models_dir() / "pendulum" / "paper"
    digest, name = (paper / "SHA256SUMS").read_text().split()
    assert name == "fang_linearization.toml"
    assert hashlib.sha256((paper / name).read_bytes()).hexdigest() == digest
    shared = Path(__file__).resolve().parents[3] / "shared" / "reference" / name
    if shared.is_file():
        assert hashlib.sha256(shared.read_bytes()).hexdigest() == digest


def test_fit_reproduces_every_printed_entry_within_one_percent():
    """The least-squares fit of the lumped parameters of eq. (1): every nonzero printed entry of A and B
    within 1 % (measured: 0.587 % at most, on A[th1_d, th2_d] = -0.0018, printed to 2 digits). Mutation
    caught: the hinge-2 damping on the absolute rate (P2's G couples it to th1_d): 65 %."""
    _p, res = identification.fit()
    assert len(res) == 18 and np.abs(res).max() < 0.01


@pytest.mark.xfail(strict=True, reason="the issue's note: a fit of the ten lumped parameters reproduces every printed "
                   "entry within 0.1 %; with eq. (1)'s structure the best relative least squares leaves 0.587 % "
                   "(A[th1_d, th2_d] = -0.0018, whose printing alone is +-2.8 %)")
def test_fit_within_a_tenth_of_a_percent():
    _p, res = identification.fit()
    assert np.abs(res).max() < 0.001


def test_compiled_model_linearization_is_eq1_and_within_one_percent_of_print(linearization):
    """MuJoCo's own linearisation (finite differences of qacc from mj_forward, coordinates mapped to P2's
    absolute angles) equals the closed form of eq. (1) for the fitted lumped parameters to 1e-6, and every
    nonzero printed entry of A and B within 1 %. Mutations caught: link 2's hinge frame at the wrong height
    (L1), the relative-angle map left out (th2 = phi), a damping on the wrong joint."""
    A, B = linearization
    p, _ = identification.fit()
    A_eq1, B_eq1 = identification.lumped_linearization(p)
    np.testing.assert_allclose(A, A_eq1, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(B, B_eq1, rtol=1e-6, atol=1e-9)
    rows = identification.comparison(A, B)
    assert len(rows) == 18 and max(abs(r["error_pct"]) for r in rows) < 1.0
    assert np.all(A[3:, 0] == 0.0)  # the cart's position does not enter the dynamics


def test_eigenvalues_beside_the_printed_ones(linearization):
    """The model's eigenvalues are those of the printed A within 0.2 % (measured 0.05 %); P2's printed
    eigenvalues are themselves up to 5 % off eig(printed A) (PAPERS.md's check, reproduced here)."""
    A, _ = linearization
    ours = np.sort(np.linalg.eigvals(A).real)
    theirs = np.sort(np.linalg.eigvals(REF.A).real)
    nz = theirs != 0
    assert np.abs(ours[nz] / theirs[nz] - 1).max() < 2e-3
    printed = np.sort(REF.eigenvalues)
    off = np.abs(printed[nz] / theirs[nz] - 1)
    assert 0.03 < off.max() < 0.06


def test_shipped_parameters_are_the_fit():
    """PendulumParams' defaults are what the identification computes (to the 10 digits written), not numbers
    typed in by hand. Mutation caught: a default edited without rerunning the fit."""
    phys = identification.physical(identification.fit()[0])
    defaults = PendulumParams()
    for k, v in phys.items():
        assert getattr(defaults, k) == pytest.approx(v, rel=1e-8), k


def test_printed_k_is_unstable_and_the_input_factor_reconciles_it(linearization):
    """The printed K on the printed (A, B) at 8 ms: spectral radius 1.35 (PAPERS.md); dlqr of P2's Q, R on the
    model: K ~ [4.1 -171 226 4.8 -2.6 25], stable; the factor gamma for which dlqr(A, gamma B) is closest to
    the printed K is about 1/3 and makes the printed K stable. Mutation caught: dlqr on the continuous
    (A, B) or a forward-Euler discretisation instead of the zero-order hold (K 10-30 % off)."""
    from mjfriction.design.linear import discrete_lqr

    A, B = linearization
    assert spectral_radius(REF.A, REF.B, REF.K, REF.T) == pytest.approx(1.347, abs=2e-3)
    K = discrete_lqr(A, B, REF.T, REF.Q, REF.R)
    np.testing.assert_allclose(K, [4.137, -171.4, 225.9, 4.792, -2.636, 25.21], rtol=3e-3)
    assert spectral_radius(A, B, K, REF.T) < 1.0
    gamma, K_gamma, _err = input_factor(A, B, REF.T, REF.Q, REF.R, REF.K)
    assert 0.30 < gamma < 0.36
    close = np.abs(K_gamma / REF.K - 1)
    assert np.sort(close)[-2] < 0.10  # five of six within 10 % (measured 1.1-8.8 %; K_x_d is 36 % off)
    assert spectral_radius(A, B, REF.K, REF.T, gamma) < 1.0


def test_md_recursion_diverges_above_the_derived_threshold():
    """Eq. (9)'s pole is 1 - T|v|/eps: the recursion converges below v* = 2 eps/T (0.25 m/s at P2's tuning)
    and diverges above it; the compensator switches to the steady value alpha0*sgn(v) exactly above v*.
    Mutation caught: the threshold eps/T (a switch at 0.125 m/s), or no switch."""
    from mjfriction.friction import ModifiedDahl
    from mjfriction.observers.md_dahl import MdDahl, MdDahlParams, divergence_velocity

    T, eps = REF.T, REF.md["eps"]
    v_star = divergence_velocity(eps, T)
    assert v_star == pytest.approx(0.25)
    raw = ModifiedDahl(alpha0=1.5, alpha1=1.5, eps=eps, v0=0.04, discretisation="paper", switch_ratio=1e9)
    for v, grows in ((0.95 * v_star, False), (1.05 * v_star, True)):
        z = (0.0,)
        mags = []
        for _ in range(200):
            _f, z = raw.step(v, z, None, T)
            mags.append(abs(z[0] - raw.f(v)))
        assert (mags[-1] > 1e3 * mags[0]) == grows
    obs = MdDahl(MdDahlParams(prefilter_hz=0.0), None, T)
    assert obs.v_switch == pytest.approx(v_star)
    for v, switched in ((0.99 * v_star, 0.0), (1.01 * v_star, 1.0)):
        obs.reset()
        obs.update(0.0, {"x": 0.0}, {}, {})
        est = obs.update(T, {"x": v * T}, {}, {})
        assert est["switched"] == switched and est["v_hat"] == pytest.approx(v)
        nxt = obs.update(2 * T, {"x": 2 * v * T}, {}, {})
        if switched:
            assert nxt["F_hat"] == pytest.approx(1.5)  # alpha0*sgn(v(k-1))


def test_designed_lqr_is_stable_on_the_nonlinear_plant_and_friction_makes_a_limit_cycle(scenario_path):
    """From P2's x(0) = [0.15 0 0 0 0 0], dlqr of the model keeps the nonlinear, frictional pendulum up for
    20 s; without compensation, with ideal sensors, the friction leaves a limit cycle (P2 Fig. 2): measured
    amplitudes 0.0199 m, 0.0220 rad, 0.0152 rad and a common period of 1.10 s (cart break-away 3.25 N). Mutation
    caught: the hinge
    friction left out (the angles then settle: amplitude < 1e-3 rad)."""
    from mjfriction.papers.p2.reproduce import IDEAL, regulation_metrics

    m = regulation_metrics(run_scenario(scenario_path("p2_lqr"), IDEAL, write=False))
    assert m["status"] == "ok"
    assert 0.01 < m["amplitude_x"] < 0.03 and 0.01 < m["amplitude_th1"] < 0.04 and 0.007 < m["amplitude_th2"] < 0.03
    assert all(0.8 < m[f"period_{c}"] < 1.5 for c in ("x", "th1", "th2"))
    assert m["max_error_th1"] < 0.05


def test_md_compensation_reduces_the_limit_cycle(scenario_path):
    """With ideal sensors the MD compensator shrinks every coordinate's limit cycle (measured 2.03x, 1.39x,
    1.66x with the cart's break-away at 3.25 N) and the control energy a little (1.10x). Mutation caught: F_hat added
    with the wrong sign or
    without the input gain (in volts as newtons): the cycle grows."""
    from mjfriction.papers.p2.reproduce import IDEAL, regulation_metrics

    a = regulation_metrics(run_scenario(scenario_path("p2_lqr"), IDEAL, write=False))
    b = regulation_metrics(run_scenario(scenario_path("p2_md"), IDEAL, write=False))
    for c in ("x", "th1", "th2"):
        assert a[f"amplitude_{c}"] / b[f"amplitude_{c}"] > 1.2, c
    assert a["control_energy"] > b["control_energy"]


@pytest.mark.xfail(strict=True, reason="P2: the MD compensator halves the maximum steady-state error and cuts the "
                   "control energy four times; measured (none/MD, x th1 th2 energy; cart break-away 3.25 N): 12-bit "
                   "+ noise, mean of 10 seeds 0.41 1.14 1.00 1.17 (std 0.06 0.19 0.21 0.12); 12-bit 0.43 1.15 1.36 "
                   "0.90; ideal 2.40 1.44 1.78 1.10 (docs/p2-pendulum.md)")
@pytest.mark.slow
@pytest.mark.parametrize("sensors", ["12-bit + noise", "12-bit, no noise", "ideal"])
def test_paper_claim_error_halves_and_energy_quarters(scenario_path, sensors):
    """P2's two claims, judged with 10 % slack on each coordinate; with the noisy sensors on the mean over the
    report's 10 seeds (one seed is an anecdote: the ratios' spread over seeds is 0.14-0.19)."""
    from mjfriction.papers.p2.reproduce import CLAIMS, SEEDS, SENSORS, ratio_metrics, regulation_metrics, seed_stats

    extra = dict(SENSORS)[sensors]
    seeds = SEEDS if sensors == "12-bit + noise" else (0,)
    ratios = [ratio_metrics(regulation_metrics(run_scenario(scenario_path("p2_lqr"), [*extra, f"run.seed={k}"],
                                                            write=False)),
                            regulation_metrics(run_scenario(scenario_path("p2_md"), [*extra, f"run.seed={k}"],
                                                            write=False)))
              for k in seeds]
    mean, _std = seed_stats(ratios)
    assert all(mean[f"max_error_{c}"] >= 0.9 * CLAIMS["error_ratio"] for c in ("x", "th1", "th2")), mean
    assert mean["control_energy"] >= 0.9 * CLAIMS["energy_ratio"], mean


@pytest.mark.slow
def test_noisy_regulation_ratios_are_stable_over_seeds(scenario_path):
    """The noisy rows' spread is what the docs' tolerance rests on: over seeds 0-4 the energy ratio none/MD
    stays within 0.9-1.6 and the compensator never halves the cart's error (mean of 10 seeds 0.41). Mutation
    caught: the seed not reaching the sensors' noise (every seed the same run: std 0)."""
    from mjfriction.papers.p2.reproduce import ratio_metrics, regulation_metrics, seed_stats

    ratios = [ratio_metrics(regulation_metrics(run_scenario(scenario_path("p2_lqr"), [f"run.seed={k}"], write=False)),
                            regulation_metrics(run_scenario(scenario_path("p2_md"), [f"run.seed={k}"], write=False)))
              for k in range(5)]
    mean, std = seed_stats(ratios)
    assert all(0.9 < r["control_energy"] < 1.6 for r in ratios), ratios
    assert mean["max_error_x"] < 1.0 and std["control_energy"] > 0.0


@pytest.mark.slow
def test_printed_k_diverges_with_a_clear_status_and_keeps_its_log(tmp_path, scenario_path):
    """The printed K as printed: the CLI reports 'diverged' naming the limit, exits 1, and the MCAP holds the
    samples up to the loss (about 0.22 s); scaled by gamma it stays up. Mutation caught: a limit checked on the
    measured (quantised) signal, or the log discarded on divergence."""
    from mjfriction.sinks.mcap_sink import read_mcap

    p = subprocess.run([sys.executable, "-m", "mjfriction", "run", str(scenario_path("p2_printed_k")), "--out",
                        str(tmp_path / "pk"), "--no-progress"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 1 and "diverged" in p.stderr and "limits.th1" in p.stderr and "Traceback" not in p.stderr
    d = read_mcap(tmp_path / "pk" / "run.mcap")
    assert d.metadata["run"]["status"] == "diverged" and 10 < len(d["/state/true"]["t"]) < 100
    ok = run_scenario(scenario_path("p2_printed_k_scaled"), ["run.duration=5.0", "analysis.tail=5.0"], write=False)
    assert ok.status == "ok" and ok.summary["max_abs_error_tail.th2"] < 0.05


def test_impulse_changes_the_momentum_by_exactly_its_size():
    """Closed form: a horizontal impulse J on a body changes the system's horizontal momentum by J when no
    other horizontal force acts (no damping, no friction, no motor). Mutation caught: the force applied one
    period too long or short (J*(1 +- 1/n)), or at the world frame origin instead of the centre of mass
    (then a torque only)."""
    import mujoco

    from mjfriction.run.disturbance import Disturbance, DisturbanceParams

    params = PendulumParams(cart_damping=0.0, hinge1_damping=0.0, hinge2_damping=0.0)
    with Pendulum(params, {}) as p:
        T, n_sub = 0.008, 8
        dist = Disturbance(DisturbanceParams(body="link2", start=0.016, duration=0.016, impulse=0.05), p, T)
        m, d = p.model, p.data

        def momentum():
            mujoco.mj_subtreeVel(m, d)
            return float(d.subtree_linvel[0, 0] * sum(m.body_mass))
        before = momentum()
        for k in range(6):
            dist.apply(k)
            p.step(n_sub)
        assert momentum() - before == pytest.approx(0.05, rel=2e-3)
        assert not d.xfrc_applied.any()  # cleared after the window


@pytest.mark.slow
def test_disturbance_tolerance_sweep_short_form(tmp_path, scenario_path):
    """The tolerance sweep's short form: 3 impulses x 2 compensations; both loops survive 0.02 N·s and lose
    0.1 N·s (the full sweep: largest survived 0.03 N·s without, 0.0325 N·s with compensation). The report
    writes its table and plot. Mutation caught: the impulse not applied (everything survives)."""
    import shutil
    import tomllib

    from mjfriction.cli import main

    raw = (scenario_path("p2_tolerance")).read_text().replace(
        "values = [0.0, 0.005, 0.01, 0.015, 0.02, 0.0225, 0.025, 0.0275, 0.03, 0.0325, 0.035, 0.0375, 0.04, 0.045,\n"
        "          0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.12]", "values = [0.0, 0.02, 0.1]")
    assert tomllib.loads(raw)["axis"][0]["values"] == [0.0, 0.02, 0.1]
    for f in ("p2_disturbance.toml", "p2_md.toml"):
        shutil.copy(scenario_path(f[:-5]), tmp_path / f)
    (tmp_path / "sweep.toml").write_text(raw)
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path / "out"), "--workers", "2",
                 "--no-progress"]) == 0
    import csv

    from mjfriction.papers.p2.reports import tolerance

    with open(tmp_path / "out" / "results.csv") as f:
        rows = list(csv.DictReader(f))
    tol = tolerance(rows)
    for kind in ("none", "md_dahl"):
        assert tol[kind]["largest_survived_below_first_loss"] == 0.02 and tol[kind]["smallest_lost"] == 0.1
    assert (tmp_path / "out" / "tolerance.md").exists() and (tmp_path / "out" / "tolerance.png").exists()


def test_rerun_recording_draws_the_cart_and_links_in_3d(tmp_path, scenario_path):
    """The .rrd has the bodies' translations and the chain of links (line strips, one per sample), read back
    by the rerun CLI. Mutation caught: the chain left out or logged once (static)."""
    import shutil

    res = run_scenario(scenario_path("p2_md"), ["run.duration=0.4", "analysis.tail=0.4", "outputs.plots=false"],
                       out_dir=tmp_path)
    exe = shutil.which("rerun", path=str(__import__("pathlib").Path(sys.executable).parent))
    assert exe is not None, "rerun-sdk (a core dependency) installs the rerun CLI beside this Python"
    out = subprocess.run([exe, "rrd", "print", str(res.files["rerun"])], capture_output=True, text=True, timeout=120)
    lines = out.stdout.splitlines()
    for entity in ("/world/cart", "/world/link1", "/world/link2", "/world/link2_tip"):
        assert any(
            f"- {entity} - data columns: [Transform3D:quaternion Transform3D:translation]" in ln for ln in lines
        ), entity
    assert any("with 51 rows" in ln and "/world/links" in ln and "LineStrips3D:strips" in ln for ln in lines)


def test_dm_control_environment_balances_with_the_lqr_and_ends_when_fallen():
    """The pendulum as a dm_control environment (same plant, same friction): dlqr of its linearisation holds it
    up for the whole episode from P2's x(0); without control, from a 0.05 rad tilt, it falls and the episode
    ends early with discount 0."""
    from mjfriction.design.linear import discrete_lqr
    from mjfriction.envs import load_pendulum

    env = load_pendulum(time_limit=3.0)
    try:
        A, B = env.physics.plant.linearization()
        K = discrete_lqr(A, B, 0.008, REF.Q, REF.R)
        ts, n = env.reset(), 0
        assert set(ts.observation) == {"position", "velocity", "state"} and env.action_spec().shape == (1,)
        while not ts.last():
            ts = env.step(np.array([-K @ ts.observation["state"]]))
            n += 1
        assert n == 375 and ts.discount == 1.0 and abs(ts.observation["state"][2]) < 0.05
    finally:
        env.physics.plant.close()
    env = load_pendulum(params=PendulumParams(th1_0=0.05, th2_0=0.05), time_limit=3.0)
    try:
        ts, n = env.reset(), 0
        while not ts.last():
            ts = env.step(np.array([0.0]))
            n += 1
        assert n < 375 and ts.discount == 0.0
    finally:
        env.physics.plant.close()


@pytest.mark.slow
def test_p2_report_quick_writes_every_table_and_figure(tmp_path):
    """`mjfriction p2-report --quick`: every table (Markdown beside P2's numbers, CSV) and figure is written and
    each figure is titled with the figure it stands for."""
    from mjfriction.cli import main

    assert main(["p2-report", "--quick", "--out", str(tmp_path)]) == 0
    for f in ("identification.md", "identification.csv", "eigenvalues.csv", "gains.md", "gains.csv",
              "regulation.md", "regulation.csv", "printed_k.md", "fig2.png", "fig4.png", "fig5.png", "fig6_7.png",
              "p2_report.json"):
        assert (tmp_path / f).stat().st_size > 0, f
    assert "| P2 printed (eq. 5) |" in (tmp_path / "gains.md").read_text()
    assert "| P2 claim | none / MD |" in (tmp_path / "regulation.md").read_text()
    assert math.isclose(float(__import__("json").loads((tmp_path / "p2_report.json").read_text())["gamma"]), 0.3315,
                        rel_tol=2e-3)


def test_a_switching_signal_is_drawn_as_a_band_not_a_block_of_ink():
    """P2's friction and command panels: a signal switching every sample (10,000 samples) is drawn as its mean
    per bin (400 points) and a min-max band, so the figure shows its level and its spread (was: 10,000 vertical
    strokes, a solid block). Mutation caught: the raw samples plotted."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
    from matplotlib.collections import PolyCollection

    from mjfriction.papers.p2.reproduce import _banded

    t = np.arange(10_000) * 1e-3
    y = 2.5 * np.where(np.arange(10_000) % 2, 1.0, -1.0) + 0.5
    fig, ax = plt.subplots()
    _banded(ax, t, y, "friction")
    (line,) = ax.get_lines()
    assert len(line.get_xdata()) == 400 and np.allclose(line.get_ydata(), 0.5, atol=0.11)  # 25 samples a bin
    band = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(band) == 1 and np.isclose(band[0].get_paths()[0].vertices[:, 1].max(), 3.0)
    plt.close(fig)
