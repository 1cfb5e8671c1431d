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

_LAZY = {"ScenarioPhysics": "scenario_env", "ScenarioTask": "scenario_env", "from_scenario": "scenario_env",
         "WagonTracking": "tasks", "load_wagon": "tasks", "PendulumBalance": "tasks", "load_pendulum": "tasks",
         "RotorPositioning": "tasks", "load_rotor": "tasks", "ServoStep": "tasks", "load_servo": "tasks"}
"""Imported on first use: dm_control costs about 0.6 s, and the Gymnasium ids (:mod:`.registration`) need none
of it."""

__all__ = list(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
