"""A Gymnasium wrapper of the scenario environments (``pip install 'mjfriction[gym]'``).

:func:`gym_env` wraps :func:`mjfriction.envs.from_scenario`: the action space is ``Box(-1, 1, (n,))`` (the
normalised commands), the observation space a ``Dict`` of ``Box`` (``measured``, ``reference``, ``error``),
``terminated`` when the episode ends with discount 0 (a bound of ``[limits]`` crossed), ``truncated`` when
it ends at its time limit. ``reset(seed=...)`` reseeds the sensors' noise. Checked by Gymnasium's own
``env_checker``.

Importing this module registers every shipped scenario with Gymnasium as ``mjfriction/<scenario>-v0``, so
``gymnasium.make("mjfriction/p1_pid-v0")`` works after ``import mjfriction.envs.gym``, and
``gymnasium.make("mjfriction.envs.gym:mjfriction/p1_pid-v0")`` from a fresh interpreter (Gymnasium imports
the module named before the colon); ``make``'s keyword arguments reach :func:`gym_env` (``set``,
``time_limit``, ...).
"""

from __future__ import annotations

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # an optional extra: say how to get it
    raise ImportError("mjfriction.envs.gym needs gymnasium: pip install 'mjfriction[gym]'") from e

__all__ = ["GymEnv", "gym_env", "register_scenarios", "ENV_IDS"]


class GymEnv(gymnasium.Env):
    """See the module docstring."""

    metadata = {"render_modes": []}

    def __init__(self, scenario, set=None, **kw):  # noqa: A002 - the API's name
        from .scenario_env import from_scenario

        self._env = from_scenario(scenario, set, **kw)
        a = self._env.action_spec()
        self.action_space = spaces.Box(low=a.minimum.astype(np.float32), high=a.maximum.astype(np.float32),
                                       dtype=np.float32)
        self.observation_space = spaces.Dict({k: spaces.Box(-np.inf, np.inf, shape=s.shape, dtype=np.float64)
                                              for k, s in self._env.observation_spec().items()})

    def _obs(self, ts):
        return {k: np.asarray(v, dtype=np.float64) for k, v in ts.observation.items()}

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            import dataclasses

            task = self._env.task
            task.sc = dataclasses.replace(task.sc, run=dataclasses.replace(task.sc.run, seed=int(seed)))
        ts = self._env.reset()
        return self._obs(ts), {}

    def step(self, action):
        ts = self._env.step(np.asarray(action, dtype=np.float64))
        last = ts.last()
        terminated = bool(last and ts.discount == 0.0)
        return self._obs(ts), float(ts.reward or 0.0), terminated, bool(last and not terminated), {}

    def close(self):
        self._env.close()


def gym_env(scenario, set=None, **kw) -> GymEnv:  # noqa: A002
    """A Gymnasium environment over ``scenario`` (arguments as :func:`mjfriction.envs.from_scenario`)."""
    return GymEnv(scenario, set, **kw)


def register_scenarios() -> list[str]:
    """Register every shipped scenario (not the sweeps) as ``mjfriction/<name>-v0``; returns the ids. Done at
    import; a call again registers nothing twice."""
    import tomllib

    from ..paths import scenarios_dir

    ids = []
    for path in sorted(scenarios_dir().glob("*.toml")):
        if "sweep" in tomllib.loads(path.read_text(encoding="utf-8")):
            continue
        env_id = f"mjfriction/{path.stem}-v0"
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point=GymEnv, kwargs={"scenario": path.stem})
        ids.append(env_id)
    return ids


ENV_IDS = register_scenarios()
"""The Gymnasium ids of the shipped scenarios."""
