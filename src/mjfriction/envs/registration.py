"""The shipped scenarios as Gymnasium ids, ``mjfriction/<scenario>-v0``, registered without building anything.

Gymnasium 1.x has no entry-point discovery of environment packages (its ``gymnasium.envs`` plugin group was
removed in 1.0); its mechanism is the module prefix of ``gymnasium.make``: ``"module:id"`` imports the module
first. Importing :mod:`mjfriction` registers the ids when Gymnasium is imported already, so in a fresh
interpreter both

* ``gymnasium.make("mjfriction:mjfriction/p0_design1-v0")`` and
* ``import gymnasium, mjfriction; gymnasium.make("mjfriction/p0_design1-v0")``

work, as does importing :mod:`mjfriction.envs.gym`. The entry point is a string (``mjfriction.envs.gym:GymEnv``),
so registering imports neither dm_control nor a plant. Each id's ``max_episode_steps`` is its scenario's episode:
``run.duration / run.control_period`` control periods (the environment ends there itself; ``gymnasium.make(...,
max_episode_steps=N)`` or ``time_limit=`` (s) shortens it).
"""

from __future__ import annotations

import tomllib

from .. import registry
from ..paths import scenarios_dir

__all__ = ["register_scenarios", "episode_steps"]


def episode_steps(raw: dict) -> int:
    """Control periods in a scenario's episode, from its TOML table (the run settings' defaults where it is
    silent)."""
    from ..run.loop import LoopSettings

    run = {**{k: getattr(LoopSettings(), k) for k in ("duration", "control_period")}, **raw.get("run", {})}
    return max(1, round(float(run["duration"]) / float(run["control_period"])))


def _register_ids() -> None:
    """Every shipped scenario (not the sweeps) in the registry's ``gym_ids`` (this module is their plugin, entry
    point ``gym_ids``)."""
    for path in sorted(scenarios_dir().glob("*.toml")):
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        if "sweep" not in raw:
            registry.gym_ids.register(path, name=path.stem, max_episode_steps=episode_steps(raw))


def register_scenarios() -> list[str]:
    """Register every shipped scenario as the Gymnasium id ``mjfriction/<name>-v0`` (from the registry's
    ``gym_ids``); returns the ids. A call again registers nothing twice."""
    import gymnasium

    ids = []
    for name in registry.gym_ids.names():
        entry = registry.gym_ids.get(name)
        if entry.id not in gymnasium.registry:
            gymnasium.register(entry.id, entry_point="mjfriction.envs.gym:GymEnv", kwargs={"scenario": name},
                               max_episode_steps=entry.max_episode_steps)
        ids.append(entry.id)
    return ids


_register_ids()
