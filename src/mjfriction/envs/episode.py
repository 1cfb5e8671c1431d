"""What every environment over a plant does at the start of an episode."""

from __future__ import annotations

__all__ = ["start_episode"]


def start_episode(physics) -> None:
    """Put ``physics`` (a dm_control Physics holding a ``plant``) in the plant's initial state, with every
    friction law's internal state at rest (as :meth:`mjfriction.plants.base.Plant.reset` does)."""
    p = physics.plant
    qpos, qvel = p.initial_state()
    with physics.reset_context():
        physics.data.qpos[:] = qpos
        physics.data.qvel[:] = qvel
        for b in p._bindings:
            physics.data.act[b.act_adr:b.act_adr + b.law.n_state] = b.law.initial_state()
