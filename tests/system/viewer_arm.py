"""Helper of tests/system/test_mujoco_viewer.py, run in its own process on an X display (Xvfb): MuJoCo's own viewer
(``mujoco.viewer.launch_passive``, GLFW) on an exported servo arm, stepped from its ``home`` key while the
viewer draws it; halfway, the timestep is edited as the viewer's Physics panel edits it. Prints one JSON line
(simulated time, the largest deviation from the key's pose, the steps, the frames drawn) and writes a
screenshot of the window.

Usage: ``python viewer_arm.py ARM.xml SCREENSHOT.png``
"""

import json
import os
import sys
import time

import mujoco
import mujoco.viewer
import numpy as np
from PIL import ImageGrab

import mjfriction


def _yellow(image) -> int:
    """The pixels of the arm's links (rgba 0.95 0.75 0.2) in a screenshot."""
    p = np.asarray(image.convert("RGB"), dtype=int)
    return int(((p[..., 0] > 150) & (p[..., 1] > 100) & (p[..., 2] < 90)).sum())


def _drawn(viewer, deadline_s: float = 60.0):
    """A screenshot once the viewer's render thread has drawn the arm (synced and grabbed again until its links
    show, or the deadline passes: the test then fails on the picture)."""
    end = time.monotonic() + deadline_s
    while True:
        viewer.sync()
        image = ImageGrab.grab(xdisplay=None)
        if _yellow(image) > 200 or time.monotonic() > end:
            return image
        time.sleep(0.05)


def main(path: str, shot: str) -> None:
    mjfriction.load_plugin()
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    q0 = d.qpos.copy()
    worst, steps, frames = 0.0, 0, 0
    with mujoco.viewer.launch_passive(m, d, show_left_ui=False, show_right_ui=False) as viewer:
        viewer.cam.azimuth, viewer.cam.elevation, viewer.cam.distance = 120.0, -15.0, 0.9
        viewer.cam.lookat[:] = [0.0, 0.0, 0.15]
        start = time.monotonic()
        while d.time < 2.0 and viewer.is_running() and time.monotonic() - start < 120.0:
            with viewer.lock():
                if steps == 400:
                    m.opt.timestep = 0.00125  # the Physics panel's edit: 4 steps a firmware period
                for _ in range(20):
                    mujoco.mj_step(m, d)
                    steps += 1
                worst = max(worst, float(np.abs(d.qpos - q0).max()))
            viewer.sync()
            frames += 1
        image = _drawn(viewer)
        image.crop(image.getbbox()).save(shot)  # the drawn part of the window (the sky is black)
        print(json.dumps({"time": d.time, "worst": worst, "steps": steps, "frames": frames,
                          "finite": bool(np.all(np.isfinite(d.qpos)))}), flush=True)
        os._exit(0)  # closing GLFW's window on Xvfb can hang in the viewer's thread: the result is out


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
