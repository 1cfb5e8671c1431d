"""The P2 double inverted pendulum as a dm_control environment (Physics + Task + ``control.Environment``).

The physics is the compiled model of :class:`~mjfriction.plants.Pendulum` with the true friction of
every joint injected by the same dispatcher as the scenario runner (the compiled callback serves
dm_control's ``MjData``). The task balances both links upright with the cart near the rail's centre;
the action is the amplifier input ``u`` (V, limited to the plant's ``u_max`` by the actuator).

Observation (float64):

=============== ======= ===============================================================
key             unit    meaning
=============== ======= ===============================================================
``position``    m, rad  ``[x, th1, phi]`` as the potentiometers measure (phi relative)
``velocity``    m/s,    ``[v, w1, phi_v]``
                rad/s
``state``       SI      P2's state ``[x, th1, th2, v, w1, w2]`` (absolute angles)
=============== ======= ===============================================================

Reward: ``exp(-(th1^2 + th2^2)/0.05^2 - (x/0.2)^2)`` (1 upright at the centre). The episode ends
early when a link passes 0.5 rad from the upright (fallen), as the scenarios' ``[limits]``.
"""

from __future__ import annotations

import collections

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from ..friction import Classical, FrictionLaw
from ..plants import Pendulum, PendulumParams
from .episode import PlantPhysics, start_episode

__all__ = ["PendulumPhysics", "PendulumBalance", "load_pendulum", "FALLEN"]

FALLEN = 0.5  # rad from the upright (as the P2 scenarios' [limits])


class PendulumPhysics(PlantPhysics):
    """dm_control Physics of a :class:`~mjfriction.plants.Pendulum` plant."""

    plant: Pendulum | None = None

    def state_vector(self) -> np.ndarray:
        """P2's state ``[x, th1, th2, v, w1, w2]``."""
        q, v = self.named.data.qpos, self.named.data.qvel
        x, th1, phi = float(q["cart_slide"][0]), float(q["hinge1"][0]), float(q["hinge2"][0])
        vx, w1, phv = float(v["cart_slide"][0]), float(v["hinge1"][0]), float(v["hinge2"][0])
        return np.array([x, th1, th1 + phi, vx, w1, w1 + phv])


class PendulumBalance(base.Task):
    """Keep both links upright, the cart near the centre, from P2's initial state."""

    def initialize_episode(self, physics: PendulumPhysics) -> None:
        start_episode(physics)
        super().initialize_episode(physics)

    def action_spec(self, physics: PendulumPhysics):
        """One action: the amplifier input u (V); the friction actuators are not actions."""
        u = float(physics.plant.params.u_max)
        return specs.BoundedArray(shape=(1,), dtype=np.float64, minimum=[-u], maximum=[u], name="u")

    def before_step(self, action, physics: PendulumPhysics) -> None:
        physics.named.data.ctrl["cart_motor"] = float(np.asarray(action).reshape(-1)[0])

    def get_observation(self, physics: PendulumPhysics):
        q, v = physics.named.data.qpos, physics.named.data.qvel
        joints = ("cart_slide", "hinge1", "hinge2")
        return collections.OrderedDict(position=np.array([float(q[j][0]) for j in joints]),
                                       velocity=np.array([float(v[j][0]) for j in joints]),
                                       state=physics.state_vector())

    def get_reward(self, physics: PendulumPhysics) -> float:
        x, th1, th2 = physics.state_vector()[:3]
        return float(np.exp(-(th1 ** 2 + th2 ** 2) / 0.05 ** 2 - (x / 0.2) ** 2))

    def get_termination(self, physics: PendulumPhysics):
        s = physics.state_vector()
        return 0.0 if max(abs(s[1]), abs(s[2])) > FALLEN else None


def load_pendulum(*, params: PendulumParams | None = None, friction: dict[str, FrictionLaw] | None = None,
                  control_period: float = 0.008, time_limit: float = 10.0, random=None) -> control.Environment:
    """A dm_control ``Environment`` of the pendulum (defaults: the identified plant and the P2 scenarios'
    Coulomb levels, 2.5 N on the cart and 0.5 mN·m on each hinge; P2's 8 ms period).

    The caller owns the environment; ``env.physics.plant.close()`` releases the model from the dispatcher.
    """
    if friction is None:
        cart, pin = Classical(fs_pos=2.5, fs_neg=2.5, fk_pos=2.5, fk_neg=2.5), Classical(
            fs_pos=5e-4, fs_neg=5e-4, fk_pos=5e-4, fk_neg=5e-4)
        friction = {"cart_slide": cart, "hinge1": pin, "hinge2": pin}
    plant = Pendulum(params or PendulumParams(), friction)
    physics = PendulumPhysics.from_plant(plant)
    return control.Environment(physics, PendulumBalance(random=random), time_limit=time_limit,
                               control_timestep=control_period, n_sub_steps=None)
