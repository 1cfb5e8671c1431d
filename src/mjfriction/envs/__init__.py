"""dm_control environments over the testbeds (same plants, same friction code): any scenario
(:func:`from_scenario`) and the testbeds' own tasks derived from it (:mod:`.tasks`).

The environments render nothing: on a machine without a display (no ``DISPLAY`` or ``WAYLAND_DISPLAY``) and
without ``MUJOCO_GL`` set, ``MUJOCO_GL`` is set to ``disable`` before dm_control is imported, so its
renderer probe does not print GLFW's "DISPLAY environment variable is missing" (set ``MUJOCO_GL=egl`` or
``osmesa`` yourself to render headless)."""

import os
import sys

if (sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ
        and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):
    os.environ["MUJOCO_GL"] = "disable"

from .scenario_env import ScenarioPhysics, ScenarioTask, from_scenario
from .tasks import (
    PendulumBalance,
    RotorPositioning,
    ServoStep,
    WagonTracking,
    load_pendulum,
    load_rotor,
    load_servo,
    load_wagon,
)

__all__ = ["ScenarioPhysics", "ScenarioTask", "from_scenario", "WagonTracking", "load_wagon", "PendulumBalance",
           "load_pendulum", "RotorPositioning", "load_rotor", "ServoStep", "load_servo"]
