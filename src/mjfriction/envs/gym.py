"""A Gymnasium wrapper of the scenario environments (``pip install 'mjfriction[gym]'``).

:func:`gym_env` wraps :func:`mjfriction.envs.from_scenario`: the action space is ``Box(-1, 1, (n,))`` (the
normalised commands), the observation space a ``Dict`` of ``Box`` (``measured``, ``reference``, ``error``),
``terminated`` when the episode ends with discount 0 (a bound of ``[limits]`` crossed), ``truncated`` when
it ends at its time limit. ``reset(seed=...)`` reseeds the sensors' noise. Checked by Gymnasium's own
``env_checker``.
"""

from __future__ import annotations

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # an optional extra: say how to get it
    raise ImportError("mjfriction.envs.gym needs gymnasium: pip install 'mjfriction[gym]'") from e

__all__ = ["GymEnv", "gym_env"]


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
