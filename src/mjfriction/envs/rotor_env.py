"""The P3 two-inertia rotor as a dm_control environment (Physics + Task + ``control.Environment``).

The physics is the compiled model of :class:`~mjfriction.plants.Rotor` (the belt/axle a MuJoCo tendon,
the motor's Coulomb friction injected by the same dispatcher as the scenario runner). The task brings
both inertias to a set-point; the action is the motor input ``u`` (V).

Observation (float64): ``position`` ``[q1, q2]`` (rad, the two encoders), ``velocity`` ``[w1, w2]``
(rad/s), ``error`` ``[q_d - q1, q_d - q2]`` (rad). Reward: ``exp(-((q_d - q1)^2 + (q_d - q2)^2)/0.01^2)``.
"""

from __future__ import annotations

import collections

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from ..friction import Classical, FrictionLaw
from ..plants import Rotor, RotorParams
from .episode import PlantPhysics, start_episode

__all__ = ["RotorPhysics", "RotorPositioning", "load_rotor"]


class RotorPhysics(PlantPhysics):
    """dm_control Physics of a :class:`~mjfriction.plants.Rotor` plant."""

    plant: Rotor | None = None


class RotorPositioning(base.Task):
    """Bring both inertias to ``target`` (rad) from the plant's initial angles (P3 Fig. 4.2: to 0 rad)."""

    def __init__(self, target: float = 0.0, random=None):
        self.target = float(target)
        super().__init__(random=random)

    def initialize_episode(self, physics: RotorPhysics) -> None:
        start_episode(physics)
        super().initialize_episode(physics)

    def action_spec(self, physics: RotorPhysics):
        """One action: the motor input u (V); the friction actuator is not an action."""
        u = float(physics.plant.params.u_max)
        return specs.BoundedArray(shape=(1,), dtype=np.float64, minimum=[-u], maximum=[u], name="u")

    def before_step(self, action, physics: RotorPhysics) -> None:
        physics.named.data.ctrl["motor"] = float(np.asarray(action).reshape(-1)[0])

    def get_observation(self, physics: RotorPhysics):
        q, v = physics.named.data.qpos, physics.named.data.qvel
        pos = np.array([float(q["motor_hinge"][0]), float(q["load_hinge"][0])])
        return collections.OrderedDict(position=pos, velocity=np.array([float(v["motor_hinge"][0]),
                                                                        float(v["load_hinge"][0])]),
                                       error=self.target - pos)

    def get_reward(self, physics: RotorPhysics) -> float:
        e = self.get_observation(physics)["error"]
        return float(np.exp(-float(e @ e) / 0.01 ** 2))


def load_rotor(*, params: RotorParams | None = None, friction: FrictionLaw | None = None, target: float = 0.0,
               control_period: float = 0.001, time_limit: float = 4.0, random=None) -> control.Environment:
    """A dm_control ``Environment`` of the rotor (defaults: the assumed plant, 0.01 N·m Coulomb friction on the
    motor as in the P3 scenarios, a 1 kHz control period). ``env.physics.plant.close()`` releases the model."""
    law = friction or Classical(fs_pos=0.01, fs_neg=0.01, fk_pos=0.01, fk_neg=0.01)
    plant = Rotor(params or RotorParams(q1_0=0.5, q2_0=0.5), {"motor_hinge": law})
    physics = RotorPhysics.from_plant(plant)
    return control.Environment(physics, RotorPositioning(target, random=random), time_limit=time_limit,
                               control_timestep=control_period, n_sub_steps=None)
