"""dm_control environments over the testbeds (same plants, same friction code): any scenario
(:func:`from_scenario`) and the testbeds' own tasks derived from it (:mod:`.tasks`)."""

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
