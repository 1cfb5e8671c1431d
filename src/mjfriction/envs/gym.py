"""A Gymnasium wrapper of the scenario environments (``pip install 'mjfriction[gym]'``).

:func:`gym_env` wraps :func:`mjfriction.envs.from_scenario`: the action space is ``Box(-1, 1, (n,))`` (the
normalised commands), the observation space a ``Dict`` of ``Box`` (``measured``, ``reference``, ``error``),
``terminated`` when the episode ends with discount 0 (a bound of ``[limits]`` crossed), ``truncated`` when
it ends at its time limit. ``reset(seed=...)`` reseeds the sensors' noise. Checked by Gymnasium's own
``env_checker``.

Every shipped scenario is a Gymnasium id, ``mjfriction/<scenario>-v0`` (:mod:`.registration`):
``gymnasium.make("mjfriction:mjfriction/p1_pid-v0")`` in a fresh interpreter, or ``gymnasium.make("mjfriction/
p1_pid-v0")`` once ``mjfriction`` is imported after Gymnasium (or this module is imported); ``make``'s keyword
arguments reach :func:`gym_env` (``set``, ``time_limit``, ...). The tasks, their observations, actions and
rewards: ``docs/gymnasium.md``.
"""

from __future__ import annotations

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # an optional extra: say how to get it
    raise ImportError("mjfriction.envs.gym needs gymnasium: pip install 'mjfriction[gym]'") from e

from .registration import register_scenarios  # noqa: E402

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
        """Gymnasium's reset: the episode's start (``seed`` becomes the scenario's ``run.seed``, the sensors' noise;
        ``options`` is not used)."""
        super().reset(seed=seed)
        if seed is not None:
            import dataclasses

            task = self._env.task
            task.sc = dataclasses.replace(task.sc, run=dataclasses.replace(task.sc.run, seed=int(seed)))
        ts = self._env.reset()
        return self._obs(ts), {}

    def step(self, action):
        """Gymnasium's step: the ``action`` held for one control period; returns observation, reward, terminated,
        truncated and info."""
        ts = self._env.step(np.asarray(action, dtype=np.float64))
        last = ts.last()
        terminated = bool(last and ts.discount == 0.0)
        return self._obs(ts), float(ts.reward or 0.0), terminated, bool(last and not terminated), {}

    def close(self):
        self._env.close()


def gym_env(scenario, set=None, **kw) -> GymEnv:  # noqa: A002
    """A Gymnasium environment over ``scenario`` (arguments as :func:`mjfriction.envs.from_scenario`)."""
    return GymEnv(scenario, set, **kw)


ENV_IDS = register_scenarios()
"""The Gymnasium ids of the shipped scenarios (:mod:`.registration`)."""


def describe() -> list[dict]:
    """One row per registered id: its actions (command, unit, what -1..1 spans), observations, reward and
    episode (``docs/gymnasium.md`` is this table; its test keeps the two equal)."""
    rows = []
    for env_id in ENV_IDS:
        spec = gymnasium.spec(env_id)
        env = gym_env(**spec.kwargs)
        try:
            task, physics = env._env.task, env._env.physics
            names, scales = task._commands(physics)
            units = physics.plant.contract.command_units
            obs = task.observation_names(physics)
            sc = task.sc
            rows.append({
                "id": env_id,
                "action": ", ".join(f"{n} ±{s:g} {units[n]}" for n, s in zip(names, scales, strict=True)),
                "measured": ", ".join(obs["measured"]),
                "reward": f"mean exp(-(e/{task.reward_scale:g})²) over {', '.join(obs['error'])}",
                "episode": f"{spec.max_episode_steps} x {sc.run.control_period:g} s",
            })
        finally:
            env.close()
    return rows


def markdown_table() -> str:
    """:func:`describe` as the Markdown table of ``docs/gymnasium.md``."""
    lines = ["| id | action: -1..1 spans | observation `measured` | reward | episode (steps x period) |",
             "|---|---|---|---|---|"]
    lines += [f"| `{r['id']}` | {r['action']} | {r['measured']} | {r['reward']} | {r['episode']} |"
              for r in describe()]
    return "\n".join(lines) + "\n"
