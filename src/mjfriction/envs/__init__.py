"""dm_control environments over the testbeds (same plants, same friction code)."""

from .pendulum_env import PendulumBalance, PendulumPhysics, load_pendulum
from .rotor_env import RotorPhysics, RotorPositioning, load_rotor
from .scenario_env import ScenarioPhysics, ScenarioTask, from_scenario
from .servo_env import ServoPhysics, ServoStep, load_servo
from .wagon_env import WagonPhysics, WagonTracking, load_wagon

__all__ = ["WagonPhysics", "WagonTracking", "load_wagon", "PendulumPhysics", "PendulumBalance", "load_pendulum",
           "RotorPhysics", "RotorPositioning", "load_rotor", "ScenarioPhysics", "ScenarioTask", "from_scenario", "ServoPhysics", "ServoStep", "load_servo"]
