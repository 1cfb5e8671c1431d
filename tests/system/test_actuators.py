"""Actuators as data (src/mjfriction/actuators, models/servo_pendulum/actuators, docs/your-own-servo.md): every
description, the bench against BAM's equations and BAM's own simulator, the choice of description from the
logs and parameter files, BAM's files read field by field. Mutations each test catches are in its docstring."""

import dataclasses
import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjfriction.actuators import SETTINGS, find, load_description, shipped
from mjfriction.cli import main
from mjfriction.errors import ConfigError
from mjfriction.identification.bench import bench_params, log_mae, simulate_log, simulate_logs
from mjfriction.identification.logs import read_log, read_logs
from mjfriction.identification.model import read_model, write_model
from mjfriction.identification.reproduction.reproduce import SYNTH_LOG_TOL, SYNTH_MEAN_TOL
from mjfriction.paths import repo_data_dir
from mjfriction.plants.servo_pendulum import ServoPendulum

DATA = repo_data_dir()
SYNTH = DATA / "bam_synthetic"
BAM_PUBLISHED = DATA / "bam_published"
STS_LOGS = DATA / "sts3215" / "logs"
G = 9.80665


def test_every_shipped_description_loads_with_a_source_for_every_value():
    """Each description of models/servo_pendulum/actuators loads (the loader refuses a value without a source,
    a constant the mode does not use, a range low >= high), names itself as its file, and its actuator builds a
    bench that compiles. Mutation caught: a description whose firmware constants are another servo's, a
    source table missing a key."""
    table = shipped()
    assert set(table) >= {"sts3215", "mx64", "mx106", "xl320", "xl330", "erob80_100", "erob80_50", "unitree_go1"}
    lg = read_logs(STS_LOGS)[0]
    for name, d in table.items():
        for k in d.values:
            assert d.source_of(k), (name, k)
            assert d.uses(k) and SETTINGS[k][0]
        for k, (lo, hi) in d.search.items():
            assert lo < hi and d.sources[f"search.{k}"]
        a = d.actuator()
        assert a.name == name and a.mode == d.mode
        with ServoPendulum(bench_params(dataclasses.replace(lg, damping=None), a), {"shaft": None}):
            pass
    assert find("sts3215v12").name == "sts3215"  # the kscalelabs fits' name
    assert find("MX-64").name == "mx64" and find("erob80-100").name == "erob80_100"  # as logs may spell them


def test_xl330_error_gain_is_derived_from_its_counts_divisor_and_pwm_limit(tmp_path):
    """The XL330's error gain is (4096 / 2 pi) / (256 * 885) duty per rad and unit of kp, and the loader holds
    the value to its [derivation]. Mutation caught: a derivation typed but not checked."""
    d = find("xl330")
    assert d.values["error_gain"] == pytest.approx(4096 / (2 * math.pi) / (256 * 885), rel=1e-12)
    text = Path(d.path).read_text().replace("kp_divisor = 256.0", "kp_divisor = 128.0")
    (tmp_path / "xl330.toml").write_text(text)
    with pytest.raises(ConfigError, match="firmware.error_gain"):
        load_description(tmp_path / "xl330.toml")


@pytest.mark.parametrize("arm_mass", [0.0, 0.2])
def test_gravity_sees_q_plus_q_offset_and_the_arm_as_bam_s_pendulum(arm_mass):
    """At q = 0.3 rad with q_offset = +0.1 rad, MuJoCo's gravity torque on the shaft is BAM's
    Pendulum.compute_bias(q + q_offset) = -(m + m_a/2) g l sin(q + q_offset), and the inertia
    (m + m_a/3) l^2 + armature. Mutation caught: the offset's sign reversed (the bench saw q - q_offset), the arm
    mass left out or as a point mass at its tip."""
    lg = dataclasses.replace(read_logs(STS_LOGS)[0], arm_mass=arm_mass)
    a = find("sts3215").actuator(q_offset=0.1, armature=0.01)
    with ServoPendulum(bench_params(lg, a), {"shaft": None}) as plant:
        m, d = plant.model, plant.data
        d.qpos[plant._q], d.qvel[plant._d] = 0.3, 0.0
        mujoco.mj_forward(m, d)
        mass, length = lg.mass, lg.length
        assert -d.qfrc_bias[plant._d] == pytest.approx(-(mass + arm_mass / 2) * G * length * math.sin(0.4),
                                                       rel=1e-9)
        unit, inertia = np.zeros(m.nv), np.zeros(m.nv)
        unit[plant._d] = 1.0
        mujoco.mj_mulM(m, d, inertia, unit)
        assert inertia[plant._d] == pytest.approx((mass + arm_mass / 3) * length ** 2 + 0.01, rel=1e-6)


def _synthetic(actuator: str, model: str):
    logs = [read_log(p) for p in sorted((SYNTH / actuator / "logs").glob(f"{model}_*.json.gz"))]
    return logs, read_model(SYNTH / actuator / "published" / f"{model}.json")


SYNTH_CASES = [(p.parent.parent.name, p.stem) for p in sorted(SYNTH.glob("*/published/m*.json"))]


@pytest.mark.parametrize(("actuator", "model"), SYNTH_CASES)
def test_the_bench_replays_bam_s_own_simulator_for_every_actuator(actuator, model):
    """Logs BAM's simulator wrote from BAM's published parameters (tools/bam_synthetic_logs.py: the five
    trajectories, two gains, an arm mass where BAM's recorders log one), replayed on our bench from the same
    file with no option: the mean |q_ours - q_BAM| within SYNTH_MEAN_TOL, each log within SYNTH_LOG_TOL (the
    tolerance's derivation: SYNTH_MEAN_TOL's docstring). Mutation caught: another servo's firmware (the STS3215's
    rate limiter on a Dynamixel), the arm mass ignored, eRob's damping not read from the log, the PD modes'
    torque bounds left out."""
    logs, m = _synthetic(actuator, model)
    assert len(logs) == 10 and all(lg.motor == actuator for lg in logs)
    e = [log_mae(lg, q) for lg, q in zip(logs, simulate_logs(logs, m.law, m.actuator), strict=True)]
    assert np.mean(e) < SYNTH_MEAN_TOL and max(e) < SYNTH_LOG_TOL, (np.mean(e), max(e))


def test_another_servo_s_firmware_is_measurably_wrong_on_bam_s_logs():
    """The same MX-64 logs through the STS3215's firmware (its error gain, duty limit and goal-rate limiter)
    score far outside the tolerance: the validation can tell firmwares apart. Mutation caught: a tolerance so
    wide that the bench's firmware does not matter."""
    logs, m = _synthetic("mx64", "m1")
    sts = find("sts3215").actuator(kt=m.actuator.kt, R=m.actuator.R, armature=m.actuator.armature)
    e = [log_mae(lg, q) for lg, q in zip(logs, simulate_logs(logs, m.law, sts), strict=True)]
    assert np.mean(e) > 3 * SYNTH_MEAN_TOL


@pytest.mark.parametrize("actuator", ["erob80_50", "mx64"])
def test_the_compiled_replay_equals_the_python_firmware_for_every_mode(actuator):
    """The C bench and the Python reference (Firmware.update, one mj_step loop) give the same angles to round-off
    on the current-PD eRob, the voltage MX-64, the torque-PD Go1 and the voltage mode with a current limit.
    Mutation caught: an operation reordered in the kernel, the PD damping's sqrt(kp) dropped in one path."""
    logs, m = _synthetic(actuator, "m1")
    lg = logs[3]

    def same(actuator):
        np.testing.assert_allclose(simulate_log(lg, m.law, actuator), simulate_log(lg, m.law, actuator,
                                                                                   compiled=False),
                                   rtol=0, atol=1e-12)  # test_identification.ROUND_OFF: the gravity's last bit
    same(m.actuator)
    other = find("unitree_go1").actuator(armature=0.01) if actuator == "mx64" else \
        dataclasses.replace(m.actuator, current_limit=0.0)
    if actuator == "mx64":
        limited = dataclasses.replace(m.actuator, current_limit=0.5)
        same(limited)
        assert np.max(np.abs(simulate_log(lg, m.law, limited) - simulate_log(lg, m.law, m.actuator))) > 1e-6
    same(other)


def test_every_file_bam_publishes_reads_field_by_field():
    """Every one of BAM's published files (data/bam_published, 37 files, 7 actuators) reads within the laws'
    limits (the XL330's Stribeck velocities 4.17 and 3.19 rad/s, the eRob's N·m levels) onto its description;
    a file's max_velocity is the goal rate; a field that is no BAM field is refused naming it. Mutation
    caught: limits that refuse BAM's own values, max_velocity ignored, an unknown field silently dropped."""
    files = sorted(BAM_PUBLISHED.glob("*/m*.json"))
    assert len(files) == 37
    for f in files:
        m = read_model(f)
        assert m.actuator.name == json.loads(f.read_text())["actuator"]
    sts = json.loads((DATA / "sts3215" / "published" / "m1.json").read_text())
    assert read_model(DATA / "sts3215" / "published" / "m1.json").actuator.goal_rate == \
        find("sts3215").values["goal_rate"]
    tmp = Path(f"{BAM_PUBLISHED}/../_tmp_bam_test.json")
    try:
        tmp.write_text(json.dumps({**sts, "max_velocity": 4.0, "error_gain_ratio": 1.3}))
        m = read_model(tmp)
        assert (m.actuator.goal_rate, m.actuator.error_gain_ratio) == (4.0, 1.3)
        tmp.write_text(json.dumps({**sts, "max_velocty": 4.0}))
        with pytest.raises(ConfigError, match="max_velocty"):
            read_model(tmp)
        tmp.write_text(json.dumps({**sts, "kt": 1.0, "actuator": "unitree_go1"}))
        with pytest.raises(ConfigError, match="'kt'"):  # the Go1 firmware has no kt
            read_model(tmp)
    finally:
        tmp.unlink(missing_ok=True)


def test_a_params_file_holds_every_firmware_constant_and_reads_back(tmp_path):
    """write_model then read_model gives the same actuator for every shipped description (the goal rate, the
    error-gain ratio, the PD damping and limits included); a plant key the firmware does not use is refused
    naming it; the shipped fits all read (schema 2, the sign fix applied). Mutation caught: plant.goal_rate
    ignored on reading (the issue's), a key dropped on writing."""
    law = read_model(BAM_PUBLISHED / "mx64" / "m6.json").law
    from mjfriction.identification.model import BenchModel

    for d in shipped().values():
        a = d.actuator(**{k: v * 1.1 + 0.01 for k, v in d.values.items()
                          if k not in ("kp", "encoder_counts", "vin", "damping", "max_duty")})
        m = BenchModel("m6", law, a)
        back = read_model(write_model(tmp_path / f"{d.name}.json", m))
        assert back.actuator == a and back.law == law
    doc = json.loads((tmp_path / "mx64.json").read_text())
    doc["plant"]["damping"] = 1.0
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(ConfigError, match="plant.damping"):
        read_model(tmp_path / "bad.json")
    for f in sorted((repo_data_dir().parent / "models" / "servo_pendulum" / "identified").glob("*.json")):
        assert json.loads(f.read_text())["schema_version"] == 2 and read_model(f).actuator.name == "sts3215"


def _logs_named(tmp_path, motor, n=2):
    src = tmp_path / f"logs_{motor}"
    src.mkdir()
    for lg in read_logs(STS_LOGS)[:n]:
        doc = json.loads(__import__("gzip").decompress(Path(lg.path).read_bytes()))
        if motor is None:
            doc.pop("motor")
        else:
            doc["motor"] = motor
        (src / f"{lg.name}.json").write_text(json.dumps(doc))
    return src


@pytest.mark.slow
def test_the_actuator_comes_from_the_logs_and_files_never_a_default(tmp_path, capsys):
    """identify evaluate: logs naming mx64 with an STS3215 params file is refused in one line naming both (exit
    2); an unknown motor lists the known ones and how to add one; logs naming none with no file naming one are
    refused; --actuator runs them anyway and says what it overrode. Mutation caught: the STS3215's firmware
    taken without a word (the issue's 0.43 rad against 0.08)."""
    pub = str(DATA / "sts3215" / "published" / "m1.json")
    out = str(tmp_path / "out")
    code = main(["identify", "evaluate", "--logs", str(_logs_named(tmp_path, "mx64")), "--params", pub, "--out", out])
    err = capsys.readouterr().err
    assert code == 2 and "mx64" in err and "sts3215" in err and len(err.strip().splitlines()) == 1
    code = main(["identify", "evaluate", "--logs", str(_logs_named(tmp_path, "xm430")), "--params", pub, "--out", out])
    err = capsys.readouterr().err
    assert code == 2 and "xm430" in err and "mx64" in err and "FILE.toml" in err
    none = _logs_named(tmp_path, None)
    code = main(["identify", "fit", "--logs", str(none), "--model", "m1", "--budget", "2", "--out", out,
                 "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and "--actuator" in err and "sts3215" in err
    code = main(["identify", "evaluate", "--logs", str(_logs_named(tmp_path, "mx106")), "--params", pub,
                 "--actuator", "sts3215", "--out", out])
    o = capsys.readouterr().out
    assert code == 0 and "overrides mx106" in o and "on sts3215" in o


@pytest.mark.slow
def test_a_user_s_own_servo_is_a_description_file(tmp_path, capsys):
    """The worked example of docs/your-own-servo.md: a copy of the MX-64's description renamed myservo, logs
    that name myservo, `--actuator myservo.toml`: the fit runs on it and its params.json names the file, which
    evaluate then reads without the option. Mutation caught: a user's description accepted but the shipped
    firmware run, a params file that names a description it cannot find again."""
    text = Path(find("mx64").path).read_text().replace('name = "mx64"', 'name = "myservo"')
    desc = tmp_path / "myservo.toml"
    desc.write_text(text)
    logs = _logs_named(tmp_path, "myservo")
    out = tmp_path / "fit"
    code = main(["identify", "fit", "--logs", str(logs), "--model", "m1", "--budget", "3", "--actuator", str(desc),
                 "--out", str(out), "--no-progress"])
    assert code == 0, capsys.readouterr().err
    doc = json.loads((out / "params.json").read_text())
    assert doc["actuator"] == str(desc.resolve()) and "goal_rate" in doc["plant"]
    assert main(["identify", "evaluate", "--logs", str(logs), "--params", str(out / "params.json"), "--out",
                 str(tmp_path / "ev")]) == 0


@pytest.mark.slow
def test_a_fit_starts_from_every_constant_of_its_start(tmp_path):
    """The start's firmware constants (goal rate 3 rad/s, error-gain ratio 1.2: not free) are the fit's, and a
    start outside a free range is refused rather than clipped. Mutation caught: --start resetting the firmware
    to the description's values (the issue's), kt clipped into the search range."""
    from mjfriction.identification.fit import fit

    d = find("sts3215")
    start = read_model(DATA / "sts3215" / "published" / "m1.json")
    start = dataclasses.replace(start, actuator=dataclasses.replace(start.actuator, goal_rate=3.0,
                                                                    error_gain_ratio=1.2))
    logs = read_logs(STS_LOGS)[:1]
    got = fit(logs, "m1", tmp_path / "a", description=d, budget=3, popsize=2, start=start)
    assert (got.actuator.goal_rate, got.actuator.error_gain_ratio) == (3.0, 1.2)
    outside = dataclasses.replace(start, actuator=dataclasses.replace(start.actuator, kt=7.0))
    with pytest.raises(ConfigError, match="plant.kt"):
        fit(logs, "m1", tmp_path / "b", description=d, budget=3, start=outside)
    freed = fit(logs, "m1", tmp_path / "c", description=d, budget=6, popsize=3, start=start,
                free=("goal_rate", "error_gain_ratio"))
    assert "plant.goal_rate" in freed.training["free"]


def test_every_candidate_of_an_ordered_law_is_one_the_law_accepts():
    """The Stribeck, LuGre, Karnopp and classical searches hold fk <= fs (fc <= fs) at every corner of their
    space: the high level is searched as the excess over the low one. Mutation caught: fs and fk searched
    independently (the shipped stribeck.json had fk 0.292 above fs 0.136, which the tool refused to read)."""
    from mjfriction.identification.fit import space_for

    rng = np.random.default_rng(0)
    for model in ("stribeck", "lugre", "karnopp", "classical"):
        space = space_for(model, find("sts3215"))
        for u in [np.zeros(len(space.names)), np.ones(len(space.names)), *rng.random((20, len(space.names)))]:
            m = space.build(space.lower + u * (space.upper - space.lower))
            m.law.validate("friction")


@pytest.mark.slow
def test_crossval_by_kp_holds_each_gain_out(tmp_path, capsys):
    """crossval --by kp: one fold per firmware gain, each fit's logs of the other gains only. Mutation caught:
    folds keyed by another condition."""
    src = tmp_path / "logs"
    src.mkdir()
    import shutil

    pick = [lg for lg in read_logs(STS_LOGS) if lg.trajectory == "sin_sin" and lg.length == 0.1
            and lg.mass == 0.535 and lg.kp in (8.0, 32.0)]
    for lg in pick:
        shutil.copy(lg.path, src / Path(lg.path).name)
    out = tmp_path / "cv"
    assert main(["identify", "crossval", "--logs", str(src), "--model", "m1", "--by", "kp", "--budget", "3",
                 "--out", str(out), "--no-progress"]) == 0, capsys.readouterr().err
    doc = json.loads((out / "crossval.json").read_text())
    assert [r["fold"] for r in doc["folds"]] == ["8", "32"]
    for r in doc["folds"]:
        trained = json.loads((out / "m1" / r["fold"] / "params.json").read_text())["training"]["logs"]
        assert {read_log(src / f"{n}.json.gz").kp for n in trained} == ({8.0, 32.0} - {float(r["fold"])})


@pytest.mark.slow
def test_crossval_folds_deal_the_gains_into_halves(tmp_path, capsys):
    """crossval --by kp --folds 2: the sorted gains dealt in turn into two folds (8 and 32 against 16), each fit
    on the other fold's logs only; more folds than gains is one line. Mutation caught: folds of one value each,
    or a fold's logs in its own training set."""
    src = tmp_path / "logs"
    src.mkdir()
    import shutil

    pick = [lg for lg in read_logs(STS_LOGS) if lg.trajectory == "sin_sin" and lg.length == 0.1
            and lg.mass == 0.535 and lg.kp in (8.0, 16.0, 32.0)]
    for lg in pick:
        shutil.copy(lg.path, src / Path(lg.path).name)
    out = tmp_path / "cv"
    assert main(["identify", "crossval", "--logs", str(src), "--model", "m1", "--by", "kp", "--folds", "2",
                 "--budget", "3", "--out", str(out), "--no-progress"]) == 0, capsys.readouterr().err
    doc = json.loads((out / "crossval.json").read_text())
    assert [(r["fold"], r["held_logs"], r["train_logs"]) for r in doc["folds"]] == [("8+32", 2, 1), ("16", 1, 2)]
    trained = json.loads((out / "m1" / "8_32" / "params.json").read_text())["training"]["logs"]
    assert {read_log(src / f"{n}.json.gz").kp for n in trained} == {16.0}
    capsys.readouterr()
    assert main(["identify", "crossval", "--logs", str(src), "--model", "m1", "--by", "kp", "--folds", "4",
                 "--out", str(tmp_path / "cv4"), "--no-progress"]) == 2
    assert "'--folds'" in capsys.readouterr().err


def test_identify_actuators_lists_every_description_with_its_sources(capsys):
    """`mjfriction identify actuators` prints every shipped description with its constants and sources.
    Mutation caught: a description missing from the table."""
    assert main(["identify", "actuators"]) == 0
    text = capsys.readouterr().out
    for name, d in shipped().items():
        assert f"## {name}:" in text and d.sources["firmware.mode"] in text


def test_our_models_convert_to_bam_s_format_and_back(tmp_path):
    """to_bam: the shipped STS3215 fits and BAM's MX-64 file written in BAM's format read back as the same model
    (the STS3215's max_velocity and error_gain_ratio carried, the MX-64's not: BAM's MX model has neither); a
    model whose constant BAM holds fixed differs (an error gain) or whose law BAM lacks is refused. Mutation
    caught: a fitted goal rate lost on the way to BAM, a constant BAM cannot set silently dropped."""
    from mjfriction.identification.bam_format import to_bam, write_bam

    for f in (repo_data_dir().parent / "models" / "servo_pendulum" / "identified" / "m6.json",
              BAM_PUBLISHED / "mx64" / "m6.json"):
        m = read_model(f)
        m = dataclasses.replace(m, actuator=dataclasses.replace(m.actuator, goal_rate=4.0)) \
            if m.actuator.name == "sts3215" else m
        back = read_model(write_bam(tmp_path / "bam.json", m))
        assert back.law == m.law and back.actuator == m.actuator
    doc = to_bam(read_model(BAM_PUBLISHED / "mx64" / "m1.json"))
    assert "max_velocity" not in doc and "error_gain_ratio" not in doc and doc["actuator"] == "mx64"
    sts = read_model(DATA / "sts3215" / "published" / "m1.json")
    with pytest.raises(ConfigError, match="plant.error_gain"):
        to_bam(dataclasses.replace(sts, actuator=dataclasses.replace(sts.actuator, error_gain=0.2)))
    with pytest.raises(ConfigError, match="m1 ... m6"):
        to_bam(read_model(repo_data_dir().parent / "models" / "servo_pendulum" / "identified" / "lugre.json"))
