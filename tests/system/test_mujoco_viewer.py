"""MuJoCo's own viewer on an exported robot, for real: ``mujoco.viewer`` (GLFW, Mesa's OpenGL) on Xvfb.

The 6-joint arm of ``examples/arm6`` with an identified STS3215 servo on every joint, opened in
``mujoco.viewer.launch_passive`` on a virtual screen (Debian's ``xvfb``, installed by ``tools/setup.sh --test``),
stepped 2 s of simulated time from its ``home`` key while the viewer draws it, the timestep edited halfway (the
Physics panel's edit: 2.5 ms to 1.25 ms, four steps a firmware period). The physics ran (every step, the time
they make), the pose held within the servo loop's sag, and the window drew the arm (the screenshot is not
blank; docs/engine_plugin_viewer.png is one).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from mjfriction.export.robot import export_robot
from mjfriction.paths import models_dir

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper")


@pytest.fixture()
def display():
    """A virtual X screen: Xvfb picks a free display number and writes it to a pipe (-displayfd)."""
    exe = shutil.which("Xvfb")
    assert exe, "Xvfb is not installed (tools/setup.sh --test installs Debian's xvfb)"
    r, w = os.pipe()
    proc = subprocess.Popen([exe, "-displayfd", str(w), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    assert number, "Xvfb did not start"
    yield f":{number}"
    proc.terminate()
    proc.wait(timeout=30)


def test_the_viewer_steps_an_exported_arm_and_the_pose_holds(tmp_path, display):
    """Mutation caught: a plugin that does not load in the viewer's process, a timestep cached at init (the
    firmware would run at half its rate after the edit and the pose would not be the same), a lurch at the key
    reset (the deviation would be 0.6 rad)."""
    arm = tmp_path / "arm6_servo.xml"
    params = models_dir() / "servo_pendulum" / "identified" / "m6.json"
    export_robot(ROOT / "examples" / "arm6" / "arm6.xml", dict.fromkeys(JOINTS, str(params)), kp=32.0,
                 period=0.005, replace=True, out=arm)
    shot = tmp_path / "viewer.png"
    env = {**os.environ, "DISPLAY": display, "MUJOCO_GL": "glfw"}
    r = subprocess.run([sys.executable, str(Path(__file__).with_name("viewer_arm.py")), str(arm), str(shot)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["steps"] == 1220 and abs(out["time"] - (400 * 0.0025 + 820 * 0.00125)) < 1e-9
    assert out["finite"] and out["worst"] < 0.03, out
    assert out["frames"] >= 10
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert pixels.shape[0] > 100 and pixels.std() > 10.0  # a drawn scene, not a blank window
    yellow = (pixels[..., 0] > 150) & (pixels[..., 1] > 100) & (pixels[..., 2] < 90)
    assert yellow.sum() > 200  # the arm's links (rgba 0.95 0.75 0.2) are in the picture
