"""The live view: Foxglove's WebSocket server (foxglove-sdk) serving a run's channels as the run logs them,
checked with a plain WebSocket client speaking the Foxglove WebSocket protocol (``foxglove.sdk.v1``)."""

import json
import re
import struct
import subprocess
import sys
import threading

import foxglove  # noqa: E402, F401 - a core dependency: an import that fails fails the tests
import numpy as np
import pytest
import websockets.sync.client as websockets_sync  # noqa: E402 - the test extra's client
from mcap.reader import make_reader

TIMEOUT = 60.0  # s: every wait is for an event, this only bounds a hang


def _json(ws) -> dict:
    while True:
        msg = ws.recv(timeout=TIMEOUT)
        if isinstance(msg, str):
            return json.loads(msg)


def test_live_view_serves_the_channels_and_messages_of_the_file(tmp_path):
    """A client connected to the live view receives the channel list (every topic of the file, with its JSON
    schema) and, once subscribed, every message the sink logs, with the file's bytes and log times. Mutation
    caught: the live view on a context of its own (no channels reach it), payloads that differ from the
    file's, a live hand-over that closes a chunk per block instead of every flush_every samples."""
    import foxglove.websocket as fws

    from mjfriction.sinks.live import LiveView
    from mjfriction.sinks.mcap_sink import McapSink

    subscribed, topics, lock = threading.Event(), set(), threading.Lock()

    class Listener(fws.ServerListener):
        def on_subscribe(self, client, channel):  # once per channel: the event when every one is subscribed
            with lock:
                topics.add(channel.topic)
                if topics == set(units):
                    subscribed.set()

    units = {"/state/true": {"t": "s", "x": "m", "v": "m/s"}, "/command": {"t": "s", "u": "N"}}
    columns = {"/state/true": [0, 1, 2], "/command": [0, 3]}
    rows = np.column_stack([np.arange(6) * 0.01, np.arange(6) * 1.5, -np.arange(6) / 3.0, np.ones(6)])
    with LiveView(port=0, server_listener=Listener()) as live:
        assert live.port > 0 and live.url == f"ws://127.0.0.1:{live.port}"
        with websockets_sync.connect(live.url, subprotocols=["foxglove.sdk.v1"], open_timeout=TIMEOUT) as ws:
            assert _json(ws)["op"] == "serverInfo"
            sink = McapSink(tmp_path / "x.mcap", flush_every=4, server=live)
            sink.open(units, columns, {"scenario": {"name": "x"}})
            channels = {}
            while set(channels) != set(units):
                msg = _json(ws)
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c for c in msg["channels"]})
            assert json.loads(channels["/state/true"]["schema"])["title"] == "/state/true"
            assert channels["/command"]["encoding"] == "json"
            subs = {i: c["topic"] for i, c in enumerate(channels.values(), 1)}
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": i, "channelId": channels[tp]["id"]} for i, tp in subs.items()]}))
            assert subscribed.wait(TIMEOUT)
            for k in range(0, 6, 2):  # live hand-overs of 2 samples; the chunk closes at 4 and at the end
                sink.write_block(rows[k:k + 2])
            got = []
            while len(got) < 12:
                msg = ws.recv(timeout=TIMEOUT)
                if isinstance(msg, bytes) and msg[0] == 1:
                    sub, t = struct.unpack_from("<IQ", msg, 1)
                    got.append((subs[sub], t, msg[13:]))
            sink.finish({"status": "ok"})
    with open(tmp_path / "x.mcap", "rb") as f:
        reader = make_reader(f)
        file_msgs = [(c.topic, m.log_time, m.data) for _s, c, m in reader.iter_messages(log_time_order=False)]
        assert reader.get_summary().statistics.chunk_count == 2  # 4 samples, then the last 2
    assert sorted(got) == sorted(file_msgs) and len(file_msgs) == 12


def _port(line: str) -> int:
    m = re.search(r"live view: ws://127\.0\.0\.1:(\d+)", line)
    assert m, line
    return int(m.group(1))


@pytest.mark.slow
def test_run_live_writes_the_same_file_and_realtime_paces_it(tmp_path):
    """``mjfriction run NAME --live --port 0`` prints the port it took and runs without a client, writing the
    same messages as a run without the live view; ``--realtime`` makes the loop last at least the simulated
    time; ``--realtime`` alone and a port in use are one line each, exit 2. Mutation caught: a live run that
    waits for a client (it would not end), live hand-overs changing the file's messages, a pace that does not
    sleep."""
    def run(*extra):
        return subprocess.run([sys.executable, "-m", "mjfriction", "run", "p1_observer", "--set", "run.duration=1.0",
                               "--set", "analysis.tail=0.5", "--set", "outputs.rerun=false", "--set",
                               "outputs.plots=false", "--no-progress", *extra], capture_output=True, text=True,
                              timeout=300)

    live = run("--live", "--port", "0", "--realtime", "--out", str(tmp_path / "live"))
    assert live.returncode == 0, live.stderr
    assert _port(live.stdout) > 0
    plain = run("--out", str(tmp_path / "plain"))
    assert plain.returncode == 0, plain.stderr

    def messages(folder):
        with open(folder / "run.mcap", "rb") as f:
            return [(c.topic, m.log_time, m.data) for _s, c, m in make_reader(f).iter_messages(log_time_order=False)]
    assert messages(tmp_path / "live") == messages(tmp_path / "plain")
    wall = json.loads((tmp_path / "live" / "summary.json").read_text())["wall_time_s"]
    assert wall >= 0.9  # 1 s simulated, paced from the first 50 ms block
    bad = run("--realtime", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and "--realtime" in bad.stderr and "Traceback" not in bad.stderr
    from mjfriction.sinks.live import LiveView

    with LiveView(port=0) as taken:
        busy = run("--live", "--port", str(taken.port), "--out", str(tmp_path / "y"))
    assert busy.returncode == 2 and "--port" in busy.stderr and "Traceback" not in busy.stderr, busy.stderr
