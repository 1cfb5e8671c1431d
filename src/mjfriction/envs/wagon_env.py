"""The P1 wagon as a dm_control environment (Physics + Task + ``control.Environment``).

The physics is the compiled model of :class:`~mjfriction.plants.Wagon`, with
the true friction injected by the same dispatcher as the scenario runner;
:class:`WagonPhysics` imposes the driver's kinematic input before every
physics step.  The task asks the wagon to follow a ramp (P1 section IV);
the action is the force ``U`` (N) on the wagon.

Observation (all float64):

=============== ======= ===========================================
key             unit    meaning
=============== ======= ===========================================
``position``    m       wagon position x
``velocity``    m/s     wagon velocity v
``driver``      m       driver position x1
``error``       m       x_d - x (reference minus position)
=============== ======= ===========================================

Reward: ``exp(-(error/0.01)^2)`` (1 on the reference, 0.37 at 1 cm).
"""

from __future__ import annotations

import collections

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from ..friction import FrictionLaw, Tustin
from ..plants import Wagon, WagonParams
from ..references import Ramp
from .episode import PlantPhysics, start_episode

__all__ = ["WagonPhysics", "WagonTracking", "load_wagon"]


class WagonPhysics(PlantPhysics):
    """dm_control Physics of a :class:`~mjfriction.plants.Wagon` plant."""

    plant: Wagon | None = None

    def _prescribe(self) -> None:
        x1, v1 = self.plant.driver(float(self.data.time))
        self.named.data.qpos["driver_slide"] = x1
        self.named.data.qvel["driver_slide"] = v1

    def step(self, nstep: int = 1) -> None:
        for _ in range(nstep):
            self._prescribe()
            super().step(1)

    def after_reset(self):
        if getattr(self, "plant", None) is not None:
            self._prescribe()
        super().after_reset()


class WagonTracking(base.Task):
    """Follow the ramp ``x_d(t) = slope*t`` with the force on the wagon."""

    def __init__(self, reference: Ramp | None = None, random=None):
        self.reference = reference or Ramp()
        super().__init__(random=random)

    def initialize_episode(self, physics: WagonPhysics) -> None:
        start_episode(physics)
        super().initialize_episode(physics)

    def action_spec(self, physics: WagonPhysics):
        """One action: the force U (N) on the wagon (the friction actuator is not an action)."""
        return specs.BoundedArray(shape=(1,), dtype=np.float64, minimum=[-1e4], maximum=[1e4], name="U")

    def before_step(self, action, physics: WagonPhysics) -> None:
        physics.named.data.ctrl["wagon_force"] = float(np.asarray(action).reshape(-1)[0])

    def get_observation(self, physics: WagonPhysics):
        s = _state(physics)
        x_d, _v_d, _a_d = self.reference(float(physics.data.time))
        return collections.OrderedDict(position=np.array([s["x"]]), velocity=np.array([s["v"]]),
                                       driver=np.array([s["x1"]]), error=np.array([x_d - s["x"]]))

    def get_reward(self, physics: WagonPhysics) -> float:
        s = _state(physics)
        e = self.reference(float(physics.data.time))[0] - s["x"]
        return float(np.exp(-(e / 0.01) ** 2))


def _state(physics: WagonPhysics) -> dict[str, float]:
    q = physics.named.data.qpos
    v = physics.named.data.qvel
    return {"x": float(q["wagon_slide"][0]), "v": float(v["wagon_slide"][0]), "x1": float(q["driver_slide"][0])}


def load_wagon(*, params: WagonParams | None = None, friction: FrictionLaw | None = None,
               control_period: float = 0.01, time_limit: float = 100.0, random=None) -> control.Environment:
    """A dm_control ``Environment`` of the wagon (defaults: P1 section IV, Tustin friction).

    The caller owns the returned environment; ``env.physics.plant.close()``
    releases the model from the friction dispatcher.
    """
    plant = Wagon(params or WagonParams(), {"wagon_slide": friction or Tustin()})
    physics = WagonPhysics.from_plant(plant)
    return control.Environment(physics, WagonTracking(random=random), time_limit=time_limit,
                               control_timestep=control_period, n_sub_steps=None)
