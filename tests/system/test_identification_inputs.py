"""Nothing silent in the identification's inputs: each case one line naming the file or option and the key, exit
2 (a diverged replay: named per log, exit 1), where it used to run on or end in a traceback.

Each test names the mutation it catches.
"""

import gzip
import json
import shutil
from pathlib import Path

import pytest

from mjfriction.cli import main
from mjfriction.paths import models_dir

ROOT = Path(__file__).resolve().parents[2]
LOGS = ROOT / "data" / "sts3215" / "logs"
M1 = models_dir() / "servo_pendulum" / "identified" / "m1.json"
BAM_M1 = ROOT / "data" / "sts3215" / "published" / "m1.json"


@pytest.fixture()
def one_log(tmp_path):
    folder = tmp_path / "logs"
    folder.mkdir()
    first = sorted(LOGS.iterdir())[0]
    shutil.copy(first, folder / first.name)
    return folder


def _evaluate(capsys, logs, params, *extra):
    code = main(["identify", "evaluate", "--logs", str(logs), "--params", str(params), "--out",
                 str(logs.parent / "out"), *extra])
    return code, capsys.readouterr()


@pytest.mark.parametrize("dt", ["nan", "0", "-0.005", "0.0033", "inf"])
def test_a_physics_step_that_does_not_divide_the_logs_is_one_line(capsys, one_log, dt):
    """``--physics-dt nan|0|0.0033``: one line naming the option and the logs' period. Mutation caught: the
    tracebacks (cannot convert NaN to integer, division by zero, a ValueError from the replay)."""
    code, out = _evaluate(capsys, one_log, M1, "--physics-dt", dt)
    assert code == 2 and len(out.err.strip().splitlines()) == 1 and "'--physics-dt'" in out.err
    assert "0.005 s" in out.err and "Traceback" not in out.err


def test_a_log_in_two_files_is_refused(capsys, one_log):
    """``x.json`` beside ``x.json.gz``: both are log ``x``; refused naming both files. Mutation caught: one of
    them silently lost."""
    first = next(one_log.iterdir())
    (one_log / first.name.replace(".json.gz", ".json")).write_bytes(gzip.decompress(first.read_bytes()))
    code, out = _evaluate(capsys, one_log, M1)
    assert code == 2 and "'--logs'" in out.err and first.name in out.err
    assert first.name.replace(".json.gz", ".json") in out.err


def test_a_misspelt_key_is_named_as_written(capsys, one_log, tmp_path):
    """BAM's m1.json with ``kt`` written ``kt_``: the error names ``kt_`` and suggests ``kt``. Mutation caught:
    only the missing ``kt`` named (the misspelling hidden)."""
    doc = json.loads(BAM_M1.read_text())
    doc["kt_"] = doc.pop("kt")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    code, out = _evaluate(capsys, one_log, bad)
    assert code == 2 and "key 'kt_'" in out.err and "did you mean 'kt'" in out.err


@pytest.mark.parametrize("edit,key", [(("R", 0.0), "plant.R"), (("armature", -0.01), "plant.armature"),
                                      (("max_duty", 1.5), "plant.max_duty")])
def test_a_fit_out_of_the_bench_s_ranges_is_one_line(capsys, one_log, tmp_path, edit, key):
    """A params file with ``R = 0`` (a traceback: division by zero), ``armature < 0`` (a diverged replay scored
    3.1416 rad, exit 0) or ``max_duty > 1``: one line naming the key. Mutation caught: the constants of a
    params file read without the bench's declared ranges."""
    doc = json.loads(M1.read_text())
    doc["plant"][edit[0]] = edit[1]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    code, out = _evaluate(capsys, one_log, bad)
    assert code == 2 and f"key '{key}'" in out.err and len(out.err.strip().splitlines()) == 1


def test_a_diverged_replay_is_named_and_exits_non_zero(capsys, one_log):
    """A log whose first sample moves at 1e308 rad/s: its replay diverges; ``evaluate`` names the log, says it
    was scored pi rad, writes ``diverged`` in summary.json and exits 1. Mutation caught: "MAE 3.1416 rad",
    exit 0."""
    first = next(one_log.iterdir())
    doc = json.loads(gzip.decompress(first.read_bytes()))
    doc["entries"][0]["speed"] = 1e308
    first.write_bytes(gzip.compress(json.dumps(doc).encode()))
    code, out = _evaluate(capsys, one_log, M1)
    assert code == 1 and "diverged on 1 of 1 logs" in out.err and first.name.removesuffix(".json.gz") in out.err
    summary = json.loads((one_log.parent / "out" / "summary.json").read_text())
    assert summary["diverged"] == [first.name.removesuffix(".json.gz")]


def test_a_log_without_its_supply_is_refused_or_takes_the_file_s_and_says_so(capsys, one_log, tmp_path):
    """An STS3215 log without ``vin``: refused naming the log and the key (it ran at the description's 12 V,
    0.065 rad off on average where BAM's STS3215 is 7.4 V, exit 0); with ``plant.vin`` in the params file it
    runs at that supply and says so. Mutation caught: another servo's default supply used silently."""
    first = next(one_log.iterdir())
    doc = json.loads(gzip.decompress(first.read_bytes()))
    del doc["vin"]
    first.write_bytes(gzip.compress(json.dumps(doc).encode()))
    code, out = _evaluate(capsys, one_log, M1)
    assert code == 2 and "key 'vin'" in out.err and first.name in out.err and "12 V" in out.err
    fit = json.loads(M1.read_text())
    fit["plant"]["vin"] = 7.4
    with_vin = tmp_path / "with_vin.json"
    with_vin.write_text(json.dumps(fit))
    code, out = _evaluate(capsys, one_log, with_vin)
    assert code == 0 and "1 of 1 logs give no supply" in out.err and "7.4 V" in out.err


@pytest.mark.parametrize("field", ["error_gain_ratio", "max_velocity"])
def test_a_bam_field_bam_ignores_for_that_actuator_is_refused(capsys, one_log, tmp_path, field):
    """BAM's published MX-64 M1 with ``error_gain_ratio`` or ``max_velocity`` added: BAM's loader skips a field
    its MXActuator has no parameter for, so the file's model in BAM has none; ours refuses it in one line
    naming the field and what BAM's MX-64 reads (it applied it: 0.164 rad mean off BAM). Every published file
    of BAM's table still reads. Mutation caught: a field applied that BAM ignores."""
    from mjfriction.identification.model import read_model

    doc = json.loads((ROOT / "data" / "bam_published" / "mx64" / "m1.json").read_text())
    doc[field] = 2.0
    bad = tmp_path / "mx64_m1.json"
    bad.write_text(json.dumps(doc))
    code, out = _evaluate(capsys, one_log, bad)
    assert code == 2 and f"key '{field}'" in out.err and "kt, R, armature, q_offset" in out.err
    for published in sorted((ROOT / "data" / "bam_published").glob("*/m*.json")):
        read_model(published)
