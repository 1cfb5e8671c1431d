"""What every environment over a plant shares: its Physics, and the start of an episode."""

from __future__ import annotations

from dm_control import mujoco as dm_mujoco

__all__ = ["PlantPhysics", "start_episode"]


class PlantPhysics(dm_mujoco.Physics):
    """dm_control Physics over a plant's compiled model; the plant's friction serves dm_control's MjData."""

    plant = None

    @classmethod
    def from_plant(cls, plant):
        """dm_control's Physics over ``plant``'s compiled model, stepping the plant's friction with dm_control's
        MjData."""
        physics = cls.from_model(dm_mujoco.wrapper.MjModel(plant.model))
        physics.plant = plant
        plant.use_data(physics.data._data)  # the compiled friction callback finds the model by this MjData
        return physics


def start_episode(physics) -> None:
    """Put ``physics`` (a dm_control Physics holding a ``plant``) in the plant's initial state, with every
    friction law's internal state at rest (as :meth:`mjfriction.plants.base.Plant.reset` does)."""
    p = physics.plant
    qpos, qvel = p.initial_state()
    with physics.reset_context():
        physics.data.qpos[:] = qpos
        physics.data.qvel[:] = qvel
        p.attachment.reset(physics.data)
