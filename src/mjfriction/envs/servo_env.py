"""P0's servo mass as a dm_control environment (Physics + Task + ``control.Environment``).

The physics is the compiled model of :class:`~mjfriction.plants.Servo` with its Karnopp friction injected
by the same dispatcher as the scenario runner. The task follows a step of ``amplitude`` metres; the action
is the applied force ``F`` (N).

Observation (float64): ``position`` (m), ``velocity`` (m/s), ``error`` (m, reference minus position).
Reward: ``exp(-(error/0.01)^2)``.
"""

from __future__ import annotations

import collections

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from ..friction import FrictionLaw, Karnopp
from ..plants import Servo, ServoParams
from .episode import PlantPhysics, start_episode

__all__ = ["ServoPhysics", "ServoStep", "load_servo"]


class ServoPhysics(PlantPhysics):
    """dm_control Physics of a :class:`~mjfriction.plants.Servo` plant."""

    plant: Servo | None = None


class ServoStep(base.Task):
    """Follow a step to ``amplitude`` (m) from rest at 0 (P0 Fig. 4)."""

    def __init__(self, amplitude: float = 2.0, random=None):
        self.amplitude = float(amplitude)
        super().__init__(random=random)

    def initialize_episode(self, physics: ServoPhysics) -> None:
        start_episode(physics)
        super().initialize_episode(physics)

    def action_spec(self, physics: ServoPhysics):
        """One action: the applied force F (N); the friction actuator is not an action."""
        return specs.BoundedArray(shape=(1,), dtype=np.float64, minimum=[-1000.0], maximum=[1000.0], name="F")

    def before_step(self, action, physics: ServoPhysics) -> None:
        physics.named.data.ctrl["force"] = float(np.asarray(action).reshape(-1)[0])

    def get_observation(self, physics: ServoPhysics):
        x = float(physics.named.data.qpos["mass_slide"][0])
        v = float(physics.named.data.qvel["mass_slide"][0])
        return collections.OrderedDict(position=np.array([x]), velocity=np.array([v]),
                                       error=np.array([self.amplitude - x]))

    def get_reward(self, physics: ServoPhysics) -> float:
        return float(np.exp(-(self.get_observation(physics)["error"][0] / 0.01) ** 2))


def load_servo(*, params: ServoParams | None = None, friction: FrictionLaw | None = None, amplitude: float = 2.0,
               control_period: float = 0.001, time_limit: float = 10.0, random=None) -> control.Environment:
    """A dm_control ``Environment`` of P0's servo mass (defaults: P0's Karnopp friction, a 2 m step, 1 kHz).
    ``env.physics.plant.close()`` releases the model."""
    plant = Servo(params or ServoParams(), {"mass_slide": friction or Karnopp()})
    physics = ServoPhysics.from_plant(plant)
    return control.Environment(physics, ServoStep(amplitude, random=random), time_limit=time_limit,
                               control_timestep=control_period, n_sub_steps=None)
