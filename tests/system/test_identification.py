"""Friction identification from measured logs (src/mjfriction/identification, docs/identification.md).

The measured STS3215 logs are kept in the checkout (data/sts3215, a byte-for-byte copy of the brief's shared
reference). Mutations each test catches are in its docstring.
"""

import dataclasses
import gzip
import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from mjfriction.actuators import find
from mjfriction.cli import main
from mjfriction.errors import ConfigError
from mjfriction.identification.bench import log_mae, simulate_log
from mjfriction.identification.logs import read_log, read_logs
from mjfriction.identification.model import read_model, write_model
from mjfriction.identification.reproduction.reproduce import BAM_SCORES  # BAM's simulator on these logs
from mjfriction.paths import repo_data_dir

DATA = repo_data_dir() / "sts3215"
LOGS = DATA / "logs"
PUBLISHED = DATA / "published"
STS = find("sts3215")


def test_measured_data_is_the_shared_reference_byte_for_byte():
    """Every log and published file matches SHA256SUMS, and the shared original where it is beside the
    checkout. Mutation caught: a log edited or lost in the copy."""
    shared = Path(__file__).resolve().parents[3] / "shared" / "reference" / "sts3215"
    lines = (DATA / "SHA256SUMS").read_text().split("\n")
    entries = [ln.split() for ln in lines if ln.strip()]
    assert len(entries) == 186
    for digest, name in entries:
        assert hashlib.sha256((DATA / name).read_bytes()).hexdigest() == digest, name
        if (shared / name).is_file():
            assert hashlib.sha256((shared / name).read_bytes()).hexdigest() == digest, name


def test_bam_log_reads_with_its_conditions_and_samples():
    """A BAM log: mass, length, kp, vin, trajectory, dt = 5 ms, 1200 samples with goal and enable. Mutation
    caught: the goal read from position, the enable inverted, dt from the sample rate field."""
    logs = read_logs(LOGS)
    assert len(logs) == 180
    lg = read_log(LOGS / "sysid_sts3215_brutal_2025-03-17_164922.json.gz")
    assert (lg.mass, lg.length, lg.kp, lg.vin, lg.trajectory) == (1.1682, 0.1, 4.0, 15.0, "brutal")
    assert lg.dt == 0.005 and lg.n == 701 and lg.name == "sysid_sts3215_brutal_2025-03-17_164922"
    raw = json.loads(gzip.decompress((LOGS / f"{lg.name}.json.gz").read_bytes()))
    assert lg.goal[10] == raw["entries"][10]["goal_position"]
    assert lg.position[10] == raw["entries"][10]["position"]
    drop = next(x for x in logs if x.trajectory == "lift_and_drop")
    assert drop.enable.min() == 0.0 and drop.enable.max() == 1.0


def _as_csv(lg, path: Path) -> Path:
    lines = [f"# mass: {lg.mass!r}", f"# length: {lg.length!r}", f"# kp: {lg.kp!r}", f"# vin: {lg.vin!r}",
             f"# trajectory: {lg.trajectory}", "timestamp,position,goal_position,torque_enable"]
    lines += [f"{t!r},{q!r},{g!r},{int(e)}" for t, q, g, e in
              zip(lg.t.tolist(), lg.position.tolist(), lg.goal.tolist(), lg.enable.tolist(), strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.slow
def test_csv_log_is_the_same_log_and_bad_files_name_file_and_field(tmp_path):
    """The documented CSV carries the same log (bit for bit); a bad file raises one ConfigError naming the
    file and the field, and the CLI exits 2 with one line. Mutation caught: a CSV column read by position,
    a missing field reported as a KeyError traceback."""
    lg = read_log(LOGS / "sysid_sts3215_lift_and_drop_2025-03-17_165628.json.gz") \
        if (LOGS / "sysid_sts3215_lift_and_drop_2025-03-17_165628.json.gz").is_file() \
        else next(x for x in read_logs(LOGS) if x.trajectory == "lift_and_drop")
    back = read_log(_as_csv(lg, tmp_path / f"{lg.name}.csv"))
    for key in ("t", "position", "goal", "enable"):
        np.testing.assert_array_equal(getattr(back, key), getattr(lg, key))
    assert (back.mass, back.length, back.kp, back.vin, back.trajectory, back.name) == \
        (lg.mass, lg.length, lg.kp, lg.vin, lg.trajectory, lg.name)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"mass": 1.0, "length": 0.1, "kp": 8,
                               "entries": [{"timestamp": 0.005 * i, "position": 0.0} for i in range(3)]}))
    with pytest.raises(ConfigError) as e:
        read_log(bad)
    assert e.value.file == str(bad) and "goal_position" in e.value.key
    nokp = tmp_path / "nokp.csv"
    nokp.write_text("# mass: 1\n# length: 0.1\ntimestamp,position,goal_position\n0,0,0\n0.005,0,0\n")
    with pytest.raises(ConfigError) as e:
        read_log(nokp)
    assert e.value.key == "kp"


def test_cli_bad_log_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "logs"
    bad.mkdir()
    (bad / "x.json").write_text("{not json")
    code = main(["identify", "evaluate", "--logs", str(bad), "--params", str(PUBLISHED / "m1.json"),
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "x.json" in err[0] and "JSON" in err[0]
    assert not (tmp_path / "o").exists()


def test_published_files_read_as_our_laws_and_roundtrip_through_params_json(tmp_path):
    """BAM's m6.json becomes the directional extended law with its eleven terms and the servo's kt, R,
    armature, q_offset; params.json written and read back is the same model. Mutation caught: a term dropped
    (left at its default), M5/M6 read in the plain form."""
    m = read_model(PUBLISHED / "m6.json")
    raw = json.loads((PUBLISHED / "m6.json").read_text())
    assert m.law.directional and m.law.load_friction_motor_quad == raw["load_friction_motor_quad"]
    assert (m.actuator.kt, m.actuator.R, m.actuator.armature, m.actuator.q_offset) == \
        (raw["kt"], raw["R"], raw["armature"], raw["q_offset"])
    back = read_model(write_model(tmp_path / "params.json", m))
    assert back.law == m.law and back.actuator == m.actuator
    doc = json.loads((tmp_path / "params.json").read_text())
    assert doc["friction"]["law"] == "extended" and doc["units"]["plant.kt"] == "N·m/A"


def test_compiled_friction_equals_the_python_law_bit_for_bit():
    """The load-dependent law through the engine plugin and through the Python law, both stepped by MuJoCo (the
    reference loop): the same simulated angles on measured logs of every trajectory type. Mutation caught: the
    drive and external torques swapped or taken after the friction in either path."""
    logs = {lg.trajectory: lg for lg in read_logs(LOGS)}
    m = read_model(PUBLISHED / "m6.json")
    for lg in logs.values():
        a = simulate_log(lg, m.law, m.actuator, native=True, compiled=False)
        b = simulate_log(lg, m.law, m.actuator, native=False)
        np.testing.assert_array_equal(a, b)


ROUND_OFF = 1e-12
"""rad: how far the C bench may be from MuJoCo stepping the bench. Only the gravity torque differs: MuJoCo's
RNE gives it through the body's rotation and the subtree's centre of mass, the bench as G sin(q + q_offset), one
ulp apart at about two probes in three (tests/system/test_bench.py measures it); over a log that stays near
1e-16 rad unless a stick or slip decision flips, which this bound would catch."""


def test_the_c_bench_equals_the_reference_loop():
    """The C bench (identification/replay.py: firmware, friction and MuJoCo's Euler step of the 1-dof bench in
    one library call) against simulate_log's loop over mj_step: every trajectory type, to round-off; with the
    compensator's feed-forward and four physics steps per sample; on a diverging candidate (NaN from the same
    sample); and through simulate_logs, whose logs of one bench share a compiled model in the reference. Mutations
    caught: the limiter's min/max swapped, the enable not applied to the motor, the feed-forward's sign, the
    voltage held for one sub-step only, the law's state at rest not the law's (M1 starting in slip), a stale
    limiter or friction state left from the previous log."""
    from mjfriction.identification.bench import simulate_logs

    logs = list({lg.trajectory: lg for lg in read_logs(LOGS)}.values())
    for name in ("m1", "m6"):
        m = read_model(PUBLISHED / f"{name}.json")
        got = simulate_logs(logs + logs[::-1], m.law, m.actuator)
        ref = simulate_logs(logs + logs[::-1], m.law, m.actuator, compiled=False)
        for lg, a, b in zip(logs + logs[::-1], got, ref, strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=ROUND_OFF, err_msg=f"{name} {lg.name}")
    ff = dataclasses.replace(m.actuator, ff_coulomb=0.12, ff_viscous=0.03)
    for lg in logs[:2]:
        np.testing.assert_allclose(simulate_log(lg, m.law, ff, physics_dt=lg.dt / 4),
                                   simulate_log(lg, m.law, ff, physics_dt=lg.dt / 4, compiled=False),
                                   rtol=0, atol=ROUND_OFF)
    unstable = find("sts3215").actuator(kt=6.0, R=1.0, armature=1e-4)
    a = simulate_log(logs[0], m.law, unstable)
    b = simulate_log(logs[0], m.law, unstable, compiled=False)
    assert np.isnan(a).any() and not np.isnan(a[0])
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=ROUND_OFF)  # growing 8x a sample: the last bit grows too


@pytest.mark.slow
def test_the_evaluator_gives_the_same_errors_on_any_executor():
    """Six logs scored in this process, by two worker processes and by two Ray actors (a local instance):
    the same doubles. Mutations caught: a shard's results written to the wrong logs (the actors hold their
    chunk, indexed from 0), the logs interleaved differently in one backend."""
    import ray  # noqa: F401 - installed with the tests (.[test,ray]): an import that fails fails the test

    from mjfriction.identification.evaluate import Evaluator

    logs = read_logs(LOGS)[:6]
    m = read_model(PUBLISHED / "m3.json")
    with Evaluator(logs) as ev:
        alone = ev.maes(m)
    with Evaluator(logs, workers=2) as ev:
        local = ev.maes(m)
    with Evaluator(logs, workers=2, executor="ray") as ev:
        ray = ev.maes(m)
    assert len(set(alone.tolist())) == 6
    np.testing.assert_array_equal(alone, local)
    np.testing.assert_array_equal(alone, ray)


@pytest.mark.slow
def test_retune_refuses_a_compiled_parameter():
    """ServoPendulum.retune changes the firmware and the initial state only. Mutation caught: a new mass
    taken silently on a model compiled for the old one."""
    from mjfriction.identification.bench import bench_params
    from mjfriction.plants.servo_pendulum import ServoPendulum

    lg = read_logs(LOGS)[0]
    p = bench_params(lg, find("sts3215").actuator())
    with ServoPendulum(p, {}) as plant:
        plant.retune(dataclasses.replace(p, kp=p.kp + 1.0, q0=0.3))
        assert plant.data.qpos[plant._q] == 0.3
        with pytest.raises(ValueError, match="mass"):
            plant.retune(dataclasses.replace(p, mass=p.mass + 0.1))


@pytest.mark.slow
def test_a_diverging_candidate_scores_half_a_turn_quietly(capfd):
    """Constants that make the explicit step unstable (kt^2/R far above the bench's inertia over dt): the log's
    error is DIVERGED_MAE, and MuJoCo prints nothing. Mutation caught: divergence scored as a small error
    (MuJoCo resets the state to q = 0), a warning line per candidate."""
    from mjfriction.identification.bench import DIVERGED_MAE
    from mjfriction.identification.model import BenchModel

    lg = read_logs(LOGS)[0]
    m = BenchModel("m1", read_model(PUBLISHED / "m1.json").law, find("sts3215").actuator(kt=6.0, R=1.0, armature=1e-4))
    q = simulate_log(lg, m.law, m.actuator)
    assert np.isnan(q).any() and log_mae(lg, q) == DIVERGED_MAE
    assert "QACC" not in capfd.readouterr().err


@pytest.mark.slow
def test_evaluate_writes_per_log_csv_and_summary(tmp_path):
    """`identify evaluate` on three logs: <name>.csv with timestamp,measured,simulated at every sample (the
    measured column the log's position) and summary.json's mae, mae_by_trajectory, mae_by_log; the same
    numbers with 1 and 2 workers. Mutation caught: the simulated column shifted by a sample, a worker count
    that changes the doubles."""
    sub = tmp_path / "logs"
    sub.mkdir()
    for lg in [x for x in read_logs(LOGS) if x.kp == 32.0][:3]:
        shutil.copy(lg.path, sub)
    for w in (1, 2):
        assert main(["identify", "evaluate", "--logs", str(sub), "--params", str(PUBLISHED / "m2.json"),
                     "--out", str(tmp_path / f"w{w}"), "--workers", str(w)]) == 0
    s1 = json.loads((tmp_path / "w1" / "summary.json").read_text())
    s2 = json.loads((tmp_path / "w2" / "summary.json").read_text())
    assert s1["mae_by_log"] == s2["mae_by_log"] and s1["schema_version"] == 1 and len(s1["mae_by_log"]) == 3
    name = next(iter(s1["mae_by_log"]))
    rows = np.genfromtxt(tmp_path / "w1" / f"{name}.csv", delimiter=",", names=True)
    lg = read_log(sub / f"{name}.json.gz")
    np.testing.assert_array_equal(rows["measured"], lg.position)
    assert rows["simulated"][0] == lg.position[0]  # the simulation starts on the first sample
    assert s1["mae_by_log"][name] == pytest.approx(np.mean(np.abs(rows["simulated"] - rows["measured"])), rel=1e-12)
    assert (tmp_path / "w1" / "summary.md").is_file()


@pytest.mark.slow
def test_bench_reproduces_bams_scores_of_the_published_files_within_5_percent():
    """Before anything is fitted: BAM's published m1..m6, evaluated on our bench over the 180 logs, score
    within 5 % of BAM's own simulator (0.0342 ... 0.0313 rad; measured 0.0336, 0.0326, 0.0321, 0.0311,
    0.0308, 0.0306, with gravity at q + q_offset as BAM's). Mutation caught: the goal-rate limiter left out or
    started at the first position, the supply from input_volts, the back-EMF kept while the torque is off,
    gravity without q_offset."""
    from mjfriction.identification.evaluate import Evaluator

    logs = read_logs(LOGS)
    with Evaluator(logs, workers=2) as ev:
        got = {m: float(np.mean(ev.maes(read_model(PUBLISHED / f"{m}.json")))) for m in BAM_SCORES}
    for m, ref in BAM_SCORES.items():
        assert got[m] == pytest.approx(ref, rel=0.05), (m, got[m], ref)
    assert got["m6"] < got["m4"] < got["m2"] < got["m1"]  # each extension helps, as in BAM's table


@pytest.mark.slow
def test_synthetic_logs_identify_back_within_two_percent(tmp_path):
    """Logs our simulator writes from BAM's published M1 (the real logs' conditions, goals, torque enables;
    the encoder's 2*pi/4096 quantisation at the source's 100 Hz, interpolated to 200 Hz) are identified back
    from the middle of the search ranges: every free parameter within 2 % (measured with 10 logs and 3 x 1500
    evaluations: 0.9 % at most). Mutation caught: a fit that scores a different log than it simulates, bounds
    scaled wrongly, the best candidate not the one written. (Not free, and not identifiable from these logs:
    the supply apart from kt/R, the product being what the motor torque sees; error_gain_ratio is fixed at 1
    as in the published files.)"""
    from mjfriction.identification.bench import synthesize
    from mjfriction.identification.fit import fit, space_for

    truth = read_model(PUBLISHED / "m1.json")
    pick = {}
    for lg in read_logs(LOGS):
        if lg.kp in (8.0, 32.0) and lg.length == 0.1:
            pick.setdefault((lg.trajectory, lg.mass, lg.kp), lg)
    logs = [synthesize(lg, truth.law, truth.actuator) for lg in list(pick.values())[::3]]
    got = fit(logs, "m1", description=STS, out=tmp_path, budget=1500, seed=1, workers=2)
    space = space_for("m1", STS)
    err = (space.point(got) - space.point(truth)) / space.point(truth)
    assert np.all(np.abs(err) < 0.02), dict(zip(space.names, err.round(4).tolist(), strict=True))
    again = json.loads((tmp_path / "params.json").read_text())
    assert again["training"]["mae"] == got.training["mae"] < 0.001


@pytest.mark.slow
def test_fit_resumes_and_repeats_with_its_seed(tmp_path):
    """A fit of two CMA-ES runs (one restart, the population doubled) stopped and started again with a larger
    budget goes on in each run (the history numbers continue, each run's generations replayed to the last bit);
    the same seed from scratch gives the same best model. Mutation caught: a resume that restarts the optimiser,
    a restart replayed with the first run's population or seed, a fit whose result depends on anything but its
    seed and logs."""
    from mjfriction.identification.fit import fit

    logs = [lg for lg in read_logs(LOGS) if lg.kp == 32.0 and lg.length == 0.1][:2]
    a = fit(logs, "m1", description=STS, out=tmp_path / "a", budget=16, seed=3, popsize=8, restarts=1)
    done = []
    b = fit(logs, "m1", description=STS, out=tmp_path / "a", budget=24, seed=3, popsize=8, restarts=1,
            progress=lambda n, total, best: done.append((n, total)))
    assert done[-1] == (56, 48)  # run 0: 16 replayed + 8; run 1 (16 a generation): 16 replayed + 16
    rows = [r.split(",") for r in (tmp_path / "a" / "history.csv").read_text().strip().splitlines()[1:]]
    assert [int(r[0]) for r in rows] == list(range(1, 57))
    assert [int(r[1]) for r in rows] == [0] * 16 + [1] * 16 + [0] * 8 + [1] * 16
    assert b.training["mae"] <= a.training["mae"]
    c = fit(logs, "m1", description=STS, out=tmp_path / "c", budget=24, seed=3, popsize=8, restarts=1)
    assert c.law == b.law and c.actuator == b.actuator


@pytest.mark.slow
def test_a_fit_folder_holds_data_only(tmp_path):
    """The resume state is JSON (the settings key and the evaluations) and the optimiser is replayed from
    history.csv: a crafted ``fit_state.pkl`` in the folder is never unpickled, and a history edited by hand is
    refused in one line naming it. Mutation caught: the state unpickled from --out (a crafted file ran code)."""
    import pickle

    from mjfriction.errors import ConfigError
    from mjfriction.identification.fit import fit

    class Boom:
        def __reduce__(self):
            return (exec, ("raise SystemExit('unpickled')",))

    logs = [lg for lg in read_logs(LOGS) if lg.kp == 32.0 and lg.length == 0.1][:1]
    out = tmp_path / "f"
    out.mkdir()
    (out / "fit_state.pkl").write_bytes(pickle.dumps(Boom()))
    fit(logs, "m1", description=STS, out=out, budget=8, seed=3, popsize=4, restarts=0)
    state = json.loads((out / "fit_state.json").read_text())
    assert state["evaluations"] == 8 and set(state) == {"format", "key", "evaluations"}
    lines = (out / "history.csv").read_text().splitlines()
    cells = lines[3].split(",")
    cells[3] = repr(float(cells[3]) * 1.001)  # a point moved
    (out / "history.csv").write_text("\n".join(lines[:3] + [",".join(cells)] + lines[4:]) + "\n")
    with pytest.raises(ConfigError, match="history.csv"):
        fit(logs, "m1", description=STS, out=out, budget=12, seed=3, popsize=4, restarts=0)


@pytest.mark.slow
def test_friction_feed_forward_in_the_loop_cuts_the_tracking_error():
    """On the bench of the published M1, the identified Coulomb-viscous friction fed forward on the voltage
    cuts the tracking error of the logs' goals against the firmware's P loop alone, on every trajectory type
    (180 logs with our fitted M1: 0.2341 -> 0.2252 rad, docs/identification.md). Mutation caught: the
    feed-forward's sign reversed (it then adds error), its R/kt scaling inverted."""
    from mjfriction.identification.compensate import tracking_error

    m = read_model(PUBLISHED / "m1.json")
    logs = {}
    for lg in read_logs(LOGS):
        if lg.kp == 8.0:
            logs.setdefault(lg.trajectory, lg)
    for lg in logs.values():
        assert tracking_error(lg, m, 1.0) < tracking_error(lg, m, 0.0), lg.trajectory


@pytest.mark.slow
def test_a_wrong_law_scores_clearly_worse_on_held_out_logs(tmp_path):
    """Synthetic logs from LuGre friction with a strong Stribeck peak (fs = 3 fc) on the published M1's servo:
    Coulomb-viscous (M1) fitted on two masses scores clearly worse on the third mass than LuGre fitted on the
    same logs (budgets 150 and 1200 a run, two restarts each: measured held-out 0.00263 rad against 0.00042,
    6.2x; asserted at least 2x). Both fits hold the servo's constants at the truth. Mutation caught: a
    held-out score computed on the training logs, a LuGre kernel whose Stribeck peak is lost."""
    from mjfriction.friction import LuGre
    from mjfriction.identification.bench import synthesize
    from mjfriction.identification.fit import fit

    act = read_model(PUBLISHED / "m1.json").actuator
    truth = LuGre(sigma0=300.0, sigma1=2.0, sigma2=0.05, fc=0.05, fs=0.15, vs=0.1)
    pick = {}
    for lg in read_logs(LOGS):
        if lg.kp in (8.0, 32.0) and lg.length == 0.1:
            pick.setdefault((lg.trajectory, lg.mass, lg.kp), lg)
    logs = [synthesize(lg, truth, act) for lg in pick.values()]
    train = [lg for lg in logs if lg.mass != 0.969][::2]
    held = [lg for lg in logs if lg.mass == 0.969][::2]
    assert train and held and not {lg.name for lg in train} & {lg.name for lg in held}
    scores = {}
    for model, budget in (("m1", 150), ("lugre", 1200)):
        m = fit(train, model, description=STS, out=tmp_path / model, budget=budget, workers=2, actuator=act)
        scores[model] = float(np.mean([log_mae(lg, simulate_log(lg, m.law, m.actuator)) for lg in held]))
    assert scores["m1"] > 2.0 * scores["lugre"], scores


@pytest.mark.slow
def test_a_fit_from_a_start_never_ends_worse_than_it(tmp_path):
    """With --start, the start itself is the first candidate, so the written model scores at most what the
    start scores on the training logs. Mutation caught: the start used only as CMA-ES's mean (never
    evaluated), so a short fit of a larger model could end worse than the model it began from."""
    from mjfriction.identification.evaluate import Evaluator
    from mjfriction.identification.fit import fit

    logs = [lg for lg in read_logs(LOGS) if lg.kp == 32.0 and lg.length == 0.15][:2]
    start = read_model(PUBLISHED / "m1.json")
    with Evaluator(logs) as ev:
        before = float(np.mean(ev.maes(start)))
    got = fit(logs, "m6", description=STS, out=tmp_path, budget=6, seed=2, popsize=5, start=start)
    assert got.training["mae"] <= before
    first = (tmp_path / "history.csv").read_text().splitlines()[1].split(",")
    assert first[0] == "1" and first[1] == "0" and float(first[2]) == before  # evaluation 1 of run 0


def test_a_run_of_the_identified_bench_is_a_log_identify_reads(tmp_path):
    """The shipped scenario sts3215_m1_sine (the identified params.json's tables pasted as they are, the
    setpoint controller) runs; its run folder reads back as a measured log, and evaluating the same model on
    it leaves only the encoder's quantisation (MAE below half a count, 0.00077 rad; measured 0.0004).
    Mutation caught: the run's plant table not in the MCAP (the log then has no mass), the goal not the
    command logged, the firmware's limiter state not reset between the run and the replay."""
    from mjfriction import run_scenario

    res = run_scenario("sts3215_m1_sine", out=tmp_path / "run")
    assert res.ok
    lg = read_log(tmp_path / "run")
    assert (lg.mass, lg.length, lg.kp, lg.vin) == (0.969, 0.15, 16.0, 15.0) and lg.n == 1201
    m = read_model(repo_data_dir().parent / "models" / "servo_pendulum" / "identified" / "m1.json")
    assert log_mae(lg, simulate_log(lg, m.law, m.actuator)) < 0.5 * 2 * np.pi / 4096


@pytest.mark.slow
def test_crossval_holds_each_mass_out_and_scores_on_it_only(tmp_path, capsys):
    """`identify crossval` on four logs of two masses, M1 then M3 chained, BAM's M1 as the baseline: one fold
    per mass; each fold's fits name only the other mass's logs; the baseline's held-out MAE is its error on
    exactly the held-out logs; M3 starts from the M1 of its fold (its first evaluation is M1's training
    score). Mutations caught: scoring on the training logs, fitting on all, a chain that starts M3 from the
    middle, folds keyed by the wrong condition."""
    from mjfriction.identification.evaluate import Evaluator

    logs = read_logs(LOGS)
    pick = [lg for lg in logs if lg.kp in (16.0, 32.0) and lg.length == 0.1 and lg.trajectory == "sin_sin"]
    masses = sorted({lg.mass for lg in pick})[:2]
    pick = [lg for m in masses for lg in [x for x in pick if x.mass == m][:2]]
    assert len(pick) == 4
    src = tmp_path / "logs"
    src.mkdir()
    for lg in pick:
        shutil.copy(lg.path, src / Path(lg.path).name)
    out = tmp_path / "cv"
    code = main(["identify", "crossval", "--logs", str(src), "--model", "m1", "m3", "--chain", "--budget", "9",
                 "--baseline", str(PUBLISHED / "m1.json"), "--out", str(out), "--no-progress"])
    assert code == 0, capsys.readouterr().err
    doc = json.loads((out / "crossval.json").read_text())
    assert [r["fold"] for r in doc["folds"]] == [f"{m:g}" for m in masses]
    published = read_model(PUBLISHED / "m1.json")
    for r in doc["folds"]:
        held = [lg for lg in read_logs(src) if f"{lg.mass:g}" == r["fold"]]
        with Evaluator(held) as ev:
            assert r["held_mae"]["published/m1"] == float(np.mean(ev.maes(published)))
        assert r["held_mae"]["m1"] != r["held_mae"]["published/m1"]
        for model in ("m1", "m3"):
            trained = json.loads((out / model / r["fold"] / "params.json").read_text())["training"]["logs"]
            assert trained and not set(trained) & {lg.name for lg in held}
        first = (out / "m3" / r["fold"] / "history.csv").read_text().splitlines()[1].split(",")
        assert float(first[2]) == r["train_mae"]["m1"]
    assert "held out" in (out / "crossval.md").read_text()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["m1", "m6"])
def test_the_logs_as_one_rollout_are_the_replay_s_doubles(name):
    """The logs replayed by mujoco.rollout on two threads, the firmware and the friction as engine plugins
    (identification/rollout.py), give the replay's angles exactly, log by log, for BAM's published M1 and M6
    (the load-dependent law), on logs of every length, gain, mass and the torque-off trajectory. Mutation
    caught: the firmware updated at the end of a sample, a log run with another log's gain (a plugin's
    configuration cached per MjData across models)."""
    from mjfriction.identification.bench import simulate_logs
    from mjfriction.identification.rollout import rollout_logs

    logs = read_logs(LOGS)
    pick = [lg for lg in logs if lg.mass == 0.535 and lg.length == 0.15] + [logs[0], logs[-1]]
    assert len({lg.n for lg in pick}) >= 3 and len({lg.kp for lg in pick}) >= 4 and len(pick) >= 30
    model = read_model(PUBLISHED / f"{name}.json")
    ref = simulate_logs(pick, model.law, model.actuator, compiled=False)
    got = rollout_logs(pick, model.law, model.actuator, nthread=2)
    for lg, a, b in zip(pick, ref, got, strict=True):
        np.testing.assert_array_equal(b, a, err_msg=lg.name)
