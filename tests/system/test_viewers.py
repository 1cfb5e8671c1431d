"""What the viewers get: the MCAP as Foxglove reads it, the .rrd's layout and 3-D poses, replay on a headless
machine."""

import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from mjfriction.cli import main
from mjfriction.run.runner import run_scenario
from mjfriction.sinks.mcap_sink import read_mcap

pytestmark = pytest.mark.slow  # the whole module (see pyproject's markers)


def _keys(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield prefix + k
            yield from _keys(v, prefix + k + "/")
    elif isinstance(obj, list):
        for v in obj:
            yield from _keys(v, prefix)


def test_mcap_has_no_dotted_fields_frame_transforms_and_attachments(tmp_path):
    """Read back with the mcap library: no field name of any message has a dot (Foxglove's path separator;
    ``wagon_slide.mode`` and ``driver.x`` are nested objects), ``/tf`` is ``foxglove.FrameTransforms``
    (jsonschema) with one transform per body whose translation is the body's logged position and whose
    rotation is a unit quaternion, the MJCF as compiled and the scenario are attachments, and read_mcap
    joins the nested fields back to the in-memory record exactly. Mutation caught: dotted names written
    flat, the quaternion's w taken from MuJoCo's first slot as x, an attachment left out."""
    res = run_scenario("p1_observer", set={"run.duration": 0.5}, out=tmp_path)
    with open(res.files["mcap"], "rb") as f:
        reader = make_reader(f)
        schemas = {ch.topic: sch.name for sch, ch, _m in reader.iter_messages()}
    assert schemas["/tf"] == "foxglove.FrameTransforms" and schemas["/pose"] == "/pose"
    frames = []
    with open(res.files["mcap"], "rb") as f:
        reader = make_reader(f)
        for sch, ch, m in reader.iter_messages():
            msg = json.loads(m.data)
            assert not [k for k in _keys(msg) if "." in k], (ch.topic, msg)
            if ch.topic == "/tf":
                assert sch.encoding == "jsonschema" and json.loads(sch.data)["title"] == "foxglove.FrameTransforms"
                frames.append(msg)
            if ch.topic == "/friction/mode":
                assert set(msg) == {"t", "wagon_slide"} and set(msg["wagon_slide"]) == {"mode"}
        f.seek(0)
        attachments = {a.name: a for a in make_reader(f).iter_attachments()}
    pose = res.data.signals["/pose"]
    assert len(frames) == len(pose["t"])
    k = len(frames) // 2
    tr = {x["child_frame_id"]: x for x in frames[k]["transforms"]}
    assert set(tr) == {"driver", "wagon"} and all(x["parent_frame_id"] == "world" for x in tr.values())
    assert tr["wagon"]["translation"]["x"] == pose["wagon.x"][k] and tr["wagon"]["rotation"]["w"] == pose["wagon.qw"][k]
    q = tr["driver"]["rotation"]
    assert math.isclose(math.sqrt(sum(q[a] ** 2 for a in "xyzw")), 1.0, rel_tol=1e-9)
    assert frames[k]["transforms"][0]["timestamp"] == {"sec": 0, "nsec": int(round(pose["t"][k] * 1e9))}
    assert set(attachments) == {"model.xml", "scenario.toml", "scenario.resolved.json"}
    assert attachments["model.xml"].data.startswith(b'<mujoco model="wagon"')
    assert b"wagon_slide" in attachments["model.xml"].data  # the friction actuator added at compile time
    assert attachments["scenario.toml"].data == Path(res.scenario.path).read_bytes()
    assert json.loads(attachments["scenario.resolved.json"].data)["scenario"]["name"] == "p1_observer"
    back = read_mcap(res.files["mcap"])
    assert set(back.signals) == set(res.data.signals)
    for topic, sig in res.data.signals.items():
        for name, values in sig.items():
            assert np.array_equal(back.signals[topic][name], values), (topic, name)


def test_the_motor_rotor_turns_in_the_pose_and_the_rrd(tmp_path):
    """The rotor's logged quaternion is its hinge angle about z (``2 atan2(qz, qw)`` equals the state ``x``
    wrapped to (-pi, pi], 1e-9), and the .rrd poses /world/rotor with translation and quaternion, carries
    the scenario as recording properties and a blueprint (rerun CLI). Mutation caught: positions only (the
    rotor never turns), MuJoCo's (w, x, y, z) handed to Rerun unreordered."""
    from mjfriction.sinks.rerun_sink import plot_layout

    res = run_scenario("p4_pid", set={"run.duration": 1.0, "analysis.tail": 1.0, "analysis.rms_start": 0.0,
                                      "analysis.rms_length": 0.0, "reference.amplitude": 3.0, "outputs.plots": False},
                       out=tmp_path)
    pose, x = res.data.signals["/pose"], res.data.signals["/state/true"]["x"]
    assert np.ptp(x) > 1.0
    angle = 2 * np.arctan2(pose["rotor.qz"], pose["rotor.qw"])
    assert np.allclose(np.angle(np.exp(1j * (angle - x))), 0.0, atol=1e-9)
    exe = shutil.which("rerun", path=str(Path(sys.executable).parent))
    assert exe is not None, "rerun-sdk (a core dependency) installs the rerun CLI beside this Python"
    out = subprocess.run([exe, "rrd", "print", str(res.files["rerun"])], capture_output=True, text=True,
                         timeout=120).stdout.splitlines()
    assert any("/world/rotor - data columns: [Transform3D:quaternion Transform3D:translation]" in ln for ln in out)
    assert any("/__properties/scenario - data columns: [file name resolved_json]" in ln for ln in out)
    assert sum("ViewBlueprint" in ln for ln in out) >= 3
    assert ("x", ["reference/x_d", "state/true/x", "state/measured/x"]) in plot_layout(res.data)


def test_blueprint_overlays_reference_true_and_measured_per_coordinate():
    """One plot per coordinate with its reference, true and measured series, one of friction true vs
    estimated, one of the commands (rerun_sink.plot_layout, from the signals a run holds)."""
    from mjfriction.sinks.rerun_sink import blueprint, plot_layout

    res = run_scenario("p1_observer", set={"run.duration": 0.2})
    plots = dict(plot_layout(res.data))
    assert plots["x"] == ["reference/x_d", "state/true/x", "state/measured/x"]
    assert plots["friction: true vs estimated"] == ["friction/true/wagon_slide", "friction/estimate/F_hat",
                                                    "friction/estimate/mu_hat"]
    assert plots["command"] == ["command/U"]
    assert blueprint(res.data) is not None
    from mjfriction.sinks.rerun_sink import body_half_size, series_colors

    colors = series_colors(res.data)  # no two series of a plot alike (was: F_hat and mu_hat the same colour)
    for contents in plots.values():
        assert len({colors[e] for e in contents}) == len(contents), contents
    pose = res.data.signals["/pose"]
    xyz = np.stack([np.stack([pose[f"{b}.{a}"] for a in "xyz"], axis=1)
                    for b in dict.fromkeys(n.rsplit(".", 1)[0] for n in pose if n != "t")], axis=1)
    assert body_half_size(xyz) >= 0.02 * float(np.max(np.ptp(xyz.reshape(-1, 3), axis=0)))
    from mjfriction.sinks.record import RunData
    from mjfriction.sinks.rerun_sink import _eye, legend_corner

    t = np.linspace(0.0, 10.0, 101)  # the legend where the curves are not (was Rerun's corner, over the friction)
    ramp = RunData(signals={"/state/true": {"t": t, "x": t}})
    low = RunData(signals={"/friction/true": {"t": t, "f": np.where(t < 0.5, 8.0, 3.4)}})
    assert legend_corner(ramp, ["state/true/x"]) in ("LeftTop", "RightBottom")
    assert legend_corner(low, ["friction/true/f"]).endswith("Top")

    eye = _eye(pose)  # the camera looks at the middle of where the bodies go, from in front, far enough
    pts = xyz.reshape(-1, 3)
    target = np.asarray(eye.look_target.as_arrow_array().to_pylist()[0])
    position = np.asarray(eye.position.as_arrow_array().to_pylist()[0])
    np.testing.assert_allclose(target, 0.5 * (pts.min(axis=0) + pts.max(axis=0)), atol=1e-6)
    assert np.linalg.norm(position - target) >= np.max(np.ptp(pts, axis=0))


def test_replay_on_a_headless_machine_errors_in_one_line_or_serves_the_web_viewer(tmp_path, monkeypatch, capsys):
    """Without a display: exit 2 and one line naming --save, --serve-web and --connect; --connect to nothing:
    exit 2 in one line; --serve-web serves the viewer over HTTP until SIGTERM, then exits 0, its printed address
    carrying ?url= of the recording's gRPC server, which stays up while it serves (was: the recording dropped,
    the server closed, the page Rerun's empty welcome)."""
    res = run_scenario("p1_pid", set={"run.duration": 0.2, "outputs.rerun": False, "outputs.plots": False},
                       out=tmp_path / "run")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["replay", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--save" in err and "--serve-web" in err and "--connect" in err
    assert main(["replay", str(tmp_path / "run"), "--connect", "rerun+http://127.0.0.1:9/proxy"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "running Rerun viewer" in err
    port = 9300 + os.getpid() % 500
    grpc = port + 500
    proc = subprocess.Popen([sys.executable, "-m", "mjfriction", "replay", str(res.out_dir), "--serve-web",
                             "--web-port", str(port), "--grpc-port", str(grpc)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert f"http://127.0.0.1:{port}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy" in line, (
            line, proc.stderr.read() if proc.poll() is not None else "")  # the page opens on the run
        deadline = time.monotonic() + 30.0  # was: refused for good, the recording dropped before the line printed
        while True:
            try:
                with socket.create_connection(("127.0.0.1", grpc), timeout=5):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        for _ in range(50):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2) as r:
                    assert r.status == 200
                    break
            except OSError:
                time.sleep(0.1)
        else:
            raise AssertionError("the web viewer never answered")
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            proc.kill()


def test_replay_refuses_a_bad_port_or_file(tmp_path, capsys):
    """--web-port outside 1-65535 and --save into a missing folder exit 2 naming the option; a folder
    without run.mcap exits 2 naming RUN."""
    res = run_scenario("p1_pid", set={"run.duration": 0.1, "outputs.rerun": False, "outputs.plots": False},
                       out=tmp_path / "run")
    assert main(["replay", str(res.out_dir), "--serve-web", "--web-port", "99999"]) == 2
    assert "--web-port" in capsys.readouterr().err
    assert main(["replay", str(res.out_dir), "--save", str(tmp_path / "no" / "x.rrd")]) == 2
    assert "--save" in capsys.readouterr().err
    assert main(["replay", str(tmp_path)]) == 2
    assert "RUN" in capsys.readouterr().err


def test_link_strips_are_built_as_rerun_would_build_them():
    """The pendulum's links (one line strip per sample joining its bodies) are handed to Rerun as an Arrow
    array built in one go; it equals what Rerun's own conversion makes of a list of per-sample strips (which
    took 2 s for 100 000 samples). Mutation caught: the offsets off by a body (strips merged), float64 points
    (another Arrow type: Rerun would convert them again, strip by strip)."""
    from rerun.components import LineStrip3DBatch

    from mjfriction.sinks.rerun_sink import _strips

    points = np.random.default_rng(1).standard_normal((50, 3, 3))
    fast = LineStrip3DBatch(_strips(points)).as_arrow_array()
    assert fast.equals(LineStrip3DBatch(list(points)).as_arrow_array()) and len(fast) == 50


@pytest.mark.slow
def test_replay_serve_web_shows_the_run_in_a_real_browser(tmp_path):
    """`replay --serve-web`'s printed address opened in headless Chromium (SwiftShader's WebGL): the page draws
    the run's plots (colored series and legends right of the plant's panel, in a screenshot), where Rerun's
    empty welcome page has none (was: the recording dropped, the page empty; the test checked only an HTTP
    200). Mutation caught: the address without ?url=, the recording not held while serving."""
    import io
    import re

    from PIL import Image
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    chromium, chromedriver = shutil.which("chromium"), shutil.which("chromedriver")
    assert chromium and chromedriver, "needs Debian's chromium and chromium-driver (bash tools/setup.sh --test)"
    res = run_scenario("p1_pid", set={"run.duration": 2.0, "outputs.rerun": False, "outputs.plots": False},
                       out=tmp_path / "run")
    port = 9800 + os.getpid() % 100
    proc = subprocess.Popen([sys.executable, "-m", "mjfriction", "replay", str(res.out_dir), "--serve-web",
                             "--web-port", str(port), "--grpc-port", str(port + 100)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for flag in ("--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--window-size=1400,900", "--disable-dev-shm-usage", "--no-first-run"):
        opts.add_argument(flag)
    driver = None
    try:
        url = re.search(r"(http\S+)", proc.stdout.readline()).group(1)
        driver = webdriver.Chrome(service=Service(chromedriver), options=opts)

        def colored(u: str, wait: float) -> int:
            driver.get(u)
            deadline, best = time.monotonic() + wait, 0
            while time.monotonic() < deadline:
                time.sleep(2.0)
                png = driver.get_screenshot_as_png()
                a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)[60:700, 470:]
                best = max(best, int(((a.max(axis=2) - a.min(axis=2)) > 60).sum()))
                if best > 1000:
                    (tmp_path / "served.png").write_bytes(png)
                    break
            return best
        assert colored(url, 90.0) > 1000  # measured 3059 colored pixels of plot lines and legend dots
        assert colored(url.split("?")[0], 15.0) < 100  # the welcome page: measured 0
    finally:
        if driver is not None:
            driver.quit()
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
