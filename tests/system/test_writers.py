"""run.mcap by Foxglove's compiled writer (foxglove-sdk) against the mcap package's pure-Python writer (the
independent reference), and the column sidecar run.npz that read_run takes where it matches the MCAP."""

import json
import os

import foxglove  # noqa: E402, F401 - a core dependency: an import that fails fails the tests
import numpy as np
import pytest
from mcap.reader import make_reader

from mjfriction import read_run, run_scenario
from mjfriction.sinks import mcap_sink
from mjfriction.sinks.columns import SIDECAR, read_columns
from mjfriction.sinks.mcap_sink import McapSink, read_mcap

SHORT = ["outputs.rerun=false", "outputs.plots=false"]


def contents(path) -> dict:
    """Everything a reader sees of an MCAP but the writer's library name, the channel and schema ids, the
    message sequence numbers and the payloads' number texts: channels (topic, encoding, metadata, schema name,
    encoding and text), messages in file order (topic, log time, publish time, decoded payload: the doubles
    compare exactly), metadata records, attachments."""
    with open(path, "rb") as f:
        r = make_reader(f)
        s = r.get_summary()
        sch = {k: (v.name, v.encoding, v.data) for k, v in s.schemas.items()}
        ch = {c.id: c for c in s.channels.values()}
        return {
            "channels": sorted((c.topic, c.message_encoding, sorted(c.metadata.items()), sch[c.schema_id])
                               for c in ch.values()),
            "messages": [(ch[m.channel_id].topic, m.log_time, m.publish_time, json.loads(m.data))
                         for _s, _c, m in r.iter_messages(log_time_order=False)],
            "metadata": [(m.name, {k: v for k, v in m.metadata.items() if k != "wall_time_s"})
                         for m in r.iter_metadata()],
            "attachments": [(a.name, a.media_type, a.data, a.log_time, a.create_time) for a in r.iter_attachments()],
        }


def _write(path, writer, rows, units, columns):
    sink = McapSink(path, flush_every=2, writer=writer, attachments=[("model.xml", "application/xml", b"<m/>")])
    sink.open(units, columns, {"scenario": {"name": "x"}})
    for k in range(0, len(rows), 2):
        sink.write_block(rows[k:k + 2])
    sink.finish({"status": "ok", "message": ""})


def test_both_writers_write_the_same_records(tmp_path):
    """The same blocks (a NaN and an infinity among them, nested names, a body's pose for /tf) through both
    writers: the same channels, schemas, payload bytes in the same order, metadata and attachments; a block
    formatted at once reads back as the same doubles (-0.0, subnormals, large and small exponents). Mutation
    caught: a block split at the wrong place (payloads shifted), the JSON schema named otherwise than its
    topic, NaN written as NaN (invalid JSON), the /tf stamp written as a float."""
    units = {"/state/true": {"t": "s", "x": "m", "wagon_slide.mode": "1"},
             "/pose": {"t": "s", **{f"wagon.{a}": "m" for a in "xyz"}, **{f"wagon.q{a}": "1" for a in "wxyz"}}}
    columns = {"/state/true": [0, 1, 2], "/pose": [0, 3, 4, 5, 6, 7, 8, 9]}
    rows = np.column_stack([np.arange(7) * 0.01, np.linspace(-1, 1, 7) / 3, np.ones(7), np.zeros((7, 3)),
                            np.ones(7), np.zeros((7, 3))])
    rows[3, 1], rows[5, 2] = np.nan, np.inf
    _write(tmp_path / "f.mcap", "foxglove", rows, units, columns)
    _write(tmp_path / "m.mcap", "mcap", rows, units, columns)
    a, b = contents(tmp_path / "f.mcap"), contents(tmp_path / "m.mcap")
    assert a == b and len(a["messages"]) == 21 and {c[0] for c in a["channels"]} == {"/state/true", "/pose", "/tf"}
    assert dict((c[0], c[3][0]) for c in a["channels"])["/tf"] == "foxglove.FrameTransforms"
    msgs = [m[3] for m in a["messages"] if m[0] == "/state/true"]
    assert msgs[3]["x"] is None and msgs[5]["wagon_slide"]["mode"] is None and msgs[4]["x"] == rows[4, 1]
    stamp = [m[3]["transforms"][0]["timestamp"] for m in a["messages"] if m[0] == "/tf"][1]
    assert stamp == {"sec": 0, "nsec": 10_000_000} and all(type(v) is int for v in stamp.values())
    odd = np.array([[1e-05, 1e16, -0.0, 5e-324, 0.1 + 0.2, np.nan, -np.inf, 123456789.125]])
    texts = mcap_sink._numbers(odd)  # the compiled formatter: every double back exactly, null for NaN and inf
    assert [json.loads(t) for t in texts[:5]] == odd[0, :5].tolist() and texts[5:7] == [b"null", b"null"]
    assert str(json.loads(texts[2])) == "-0.0" and json.loads(texts[7]) == 123456789.125


def test_read_run_takes_the_sidecar_only_where_it_matches_the_mcap(tmp_path, scenario_path):
    """A run that wrote run.mcap leaves run.npz beside it; read_run gives from it what read_mcap gives from the
    MCAP (every signal, NaN for null, the units, the metadata). A sidecar that no longer matches its MCAP (the
    MCAP cut short, or another run's MCAP put beside it) or that cannot be read is not used. Mutation caught:
    the sidecar read without the check, infinities kept (the MCAP reads them back as NaN), a half-written
    sidecar (it is renamed into place)."""
    res = run_scenario(scenario_path("p1_pid"), ["run.duration=2.0", "analysis.tail=1.0", *SHORT],
                       out_dir=tmp_path / "a")
    sidecar = tmp_path / "a" / SIDECAR
    assert res.files["columns"] == sidecar and sidecar.is_file()
    assert not list((tmp_path / "a").glob(".*tmp*"))
    fast, slow = read_run(tmp_path / "a"), read_mcap(tmp_path / "a" / "run.mcap")
    assert read_columns(tmp_path / "a" / "run.mcap") is not None
    assert fast.units == slow.units and fast.metadata == slow.metadata and list(fast.signals) == list(slow.signals)
    for tp, sig in slow.signals.items():
        assert list(fast.signals[tp]) == list(sig)
        for n, v in sig.items():
            np.testing.assert_array_equal(fast.signals[tp][n], v, err_msg=f"{tp}.{n}")
    other = run_scenario(scenario_path("p1_pid"), ["run.duration=1.0", "analysis.tail=0.5", *SHORT],
                         out_dir=tmp_path / "b")
    os.replace(other.files["mcap"], tmp_path / "a" / "run.mcap")  # another run's MCAP beside this sidecar
    assert read_columns(tmp_path / "a" / "run.mcap") is None
    assert len(read_run(tmp_path / "a")["/state/true"]["t"]) == len(other.data["/state/true"]["t"])
    mcap = tmp_path / "a" / "run.mcap"
    mcap.write_bytes(mcap.read_bytes()[:-200])  # no footer: no statistics to match
    assert read_columns(mcap) is None
    sidecar.write_bytes(b"not an npz")
    assert read_columns(mcap) is None and len(read_run(tmp_path / "a")["/state/true"]["t"]) > 0


@pytest.mark.slow
def test_every_shipped_scenario_writes_the_reference_writers_records(tmp_path, monkeypatch):
    """Every shipped scenario, 0.4 s of it, written by the compiled writer and by the mcap package's: the same
    topics, schemas, units, log times, payload bytes in the same order, metadata (the wall time aside) and
    attachments. Mutation caught: any difference of the compiled path in what a reader sees (a topic or a
    schema renamed, a message dropped or reordered, a payload formatted otherwise)."""
    from mjfriction.paths import scenarios_dir

    names = sorted(p.stem for p in scenarios_dir().glob("*.toml") if "[sweep]" not in p.read_text())
    assert len(names) >= 20
    for name in names:
        over = ["run.duration=0.4", "analysis.tail=0.4", "analysis.rms_start=0.0", "analysis.rms_length=0.0", *SHORT]
        got = {}
        for writer in ("mcap", "foxglove"):
            monkeypatch.setattr(mcap_sink, "default_writer", lambda w=writer: w)
            res = run_scenario(name, over, out_dir=tmp_path / writer / name)
            got[writer] = contents(res.files["mcap"])
        assert got["mcap"] == got["foxglove"], name
        assert len(got["mcap"]["messages"]) > 0, name


def test_plants_write_their_friction_and_poses_into_the_row_as_they_report_them():
    """The recorder's row gets the friction and the poses from the plant in place (write_friction,
    write_body_poses): on every shipped scenario's plant, after 50 steps, the same values as friction_signals
    (in friction_units' order) and body_poses. Mutation caught: the indexes taken before the bindings are
    registered (-1: the last actuator's force for every joint), states and modes interleaved, a pose's
    quaternion order changed."""
    from mjfriction.paths import scenarios_dir
    from mjfriction.run.scenario import load_scenario

    names = sorted(p.stem for p in scenarios_dir().glob("*.toml") if "[sweep]" not in p.read_text())
    multi = 0
    for name in names:
        plant = load_scenario(name).build_plant()
        try:
            plant.step(50)
            sig, units = plant.friction_signals(), plant.friction_units()
            ref = [sig[g][k] for g in ("force", "state", "mode") for k in units[g]]
            out = np.full(len(ref), np.nan)
            plant.write_friction(out)
            assert out.tolist() == ref, name
            poses = np.full((len(plant.bodies), 7), np.nan)
            plant.write_body_poses(poses)
            ids = plant._body_ids
            assert np.array_equal(poses, np.hstack([plant.data.xpos[ids], plant.data.xquat[ids]])), name
            multi += len(units["force"]) > 1
        finally:
            plant.close()
    assert multi >= 2  # plants with several frictional joints among them (the arm, the pendulum)
