"""Any scenario as a dm_control environment: its plant, friction, sensors and reference, at its control period.

:func:`from_scenario` builds a ``control.Environment`` over the scenario's plant (the same compiled model
and friction callbacks as the scenario runner, stepping the environment's own MjData):

* **action**: one entry per plant command, normalised to [-1, 1] (``BoundedArray``): ``-1..1`` spans the
  actuator's control range where the model limits it (the motor's ±10 V, the pendulum's amplifier), else
  ``±action_scale[name]`` (default 1 in the command's unit); with ``physical_actions=True`` the action is
  the command itself, in its unit, bounded by the same range; held over one control period (zero-order
  hold, the scenario's ``run.control_period``; the physics steps at ``run.physics_dt`` in between);
* **observation**: ``measured`` (the scenario's sensors: quantised and noisy, seeded by ``run.seed``),
  ``reference`` (the reference at that time) and ``error`` (reference minus measured position of each
  tracked coordinate), float64 arrays in the order of ``observation_names``;
* **reward**: ``mean(exp(-(error/reward_scale)^2))`` over the tracked coordinates, in [0, 1];
  ``reward_scale`` is in the coordinates' own unit (m or rad; default 0.01, assumed: no paper sets a
  reward, 1 cm or 10 mrad is the error these testbeds' compensators are judged against);
* **episode**: the scenario's initial state, ``run.duration`` long unless ``time_limit`` says otherwise;
  a run past the scenario's ``[limits]`` ends it with discount 0.

The scenario's controller and observer are not run (the agent is the controller), and its
``[disturbance]`` impulse is not applied; its ``run.input_delay`` is not modelled either (the action acts
at once).
"""

from __future__ import annotations

import collections
import math

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from ..run.sensors import Sensors
from .episode import PlantPhysics, start_episode

__all__ = ["ScenarioPhysics", "ScenarioTask", "from_scenario"]


class ScenarioPhysics(PlantPhysics):
    """dm_control Physics whose MjData is the plant's: the plant's methods (commands, signals) act on it."""

    @classmethod
    def from_plant(cls, plant) -> ScenarioPhysics:
        """The Physics over ``plant``, the plant reading dm_control's MjData from now on (its sensors and readout)."""
        physics = super().from_plant(plant)
        plant.data = physics.data._data
        return physics


class ScenarioTask(base.Task):
    """See the module docstring."""

    def __init__(self, scenario, action_scale=None, reward_scale: float = 0.01, random=None,
                 physical_actions: bool = False):
        self.sc = scenario
        self.reward_scale = float(reward_scale)
        self.physical_actions = bool(physical_actions)
        self._action_scale = dict(action_scale or {})
        self._sensors = None
        self._cmd = None  # (command names, scales): worked out once
        self._names = None  # observation names: worked out once
        self._last = None  # (measured, reference, error) of the current control period
        super().__init__(random=random)

    # -- specs ---------------------------------------------------------------------------------------------
    def _commands(self, physics) -> tuple[list[str], np.ndarray]:
        """The plant's commands and the scale of each (the half control range, or ``action_scale``), worked
        out once: ``before_step`` runs every control period."""
        if self._cmd is None:
            p = physics.plant
            names, scales = list(p.contract.command_units), []
            for name in names:
                aid = p._ctrl_ids[name]
                lo, hi = p.model.actuator_ctrlrange[aid]
                limited = bool(p.model.actuator_ctrllimited[aid]) and hi > lo
                scales.append(0.5 * (hi - lo) if limited else float(self._action_scale.get(name, 1.0)))
            self._cmd = (names, np.array(scales))
        return self._cmd

    def action_spec(self, physics):
        """The action's bounds for ``physics``: -1..1 (normalised) or the commands' physical range."""
        names, scales = self._commands(physics)
        bound = scales if self.physical_actions else np.ones(len(names))
        return specs.BoundedArray(shape=(len(names),), dtype=np.float64, minimum=-bound, maximum=bound,
                                  name="\t".join(names))

    def observation_names(self, physics) -> dict[str, list[str]]:
        """The names of each observation array's entries."""
        if self._names is None:
            p = physics.plant
            self._names = {"measured": list(self._sensor_params(physics)),
                           "reference": list(p.contract.reference_units),
                           "error": [c.name for c in p.contract.coordinates]}
        return self._names

    def _sensor_params(self, physics):
        return {n: self.sc.sensors.get(n) or Sensors.default() for n in physics.plant.contract.signal_units}

    # -- episode -------------------------------------------------------------------------------------------
    def initialize_episode(self, physics) -> None:
        """The scenario's start on ``physics`` (the plant's initial state, friction states at rest, the sensors
        reset)."""
        start_episode(physics)
        self._sensors = Sensors(self._sensor_params(physics), np.random.default_rng(self.sc.run.seed))
        self._sensors.reset()
        physics.plant.prescribe(physics.data.time)
        super().initialize_episode(physics)
        self._measure(physics)

    def before_step(self, action, physics) -> None:
        """Hold the ``action`` (scaled to the commands) on ``physics`` for the control period."""
        names, scales = self._commands(physics)
        a = np.asarray(action, dtype=float).reshape(-1)
        u = np.clip(a, -scales, scales) if self.physical_actions else np.clip(a, -1.0, 1.0) * scales
        physics.plant.set_command(dict(zip(names, u.tolist(), strict=True)))
        physics.plant.prescribe(physics.data.time)

    def after_step(self, physics) -> None:
        """After the physics steps of a period: impose the plant's inputs on ``physics`` and sample the sensors."""
        physics.plant.prescribe(physics.data.time)
        self._measure(physics)

    def _measure(self, physics) -> None:
        """Read the sensors once per control period (reward and observation see the same noisy sample)."""
        if self._sensors is None:  # asked before the first episode (for a spec): the sensors' initial state
            self._sensors = Sensors(self._sensor_params(physics), np.random.default_rng(self.sc.run.seed))
        p = physics.plant
        y = self._sensors.measure(p.true_state())
        r = self.sc.reference(physics.data.time)
        e = np.array([r.get(c.keys[0], 0.0) - y[c.position] for c in p.contract.coordinates], dtype=float)
        self._last = (y, r, e)

    def _observed(self, physics):
        if self._last is None:
            self._measure(physics)
        return self._last

    def get_observation(self, physics):
        """The sensors' measurements, the reference and the error of the tracked coordinates on ``physics``."""
        y, r, e = self._observed(physics)
        names = self.observation_names(physics)
        obs = collections.OrderedDict()
        obs["measured"] = np.array([y[n] for n in names["measured"]], dtype=float)
        obs["reference"] = np.array([r.get(n, 0.0) for n in names["reference"]], dtype=float)
        obs["error"] = e
        return obs

    def get_reward(self, physics) -> float:
        """The mean over the tracked coordinates of ``exp(-(e/reward_scale)^2)`` of their measured error ``e`` on
        ``physics`` (1 on target)."""
        e = self._observed(physics)[2]
        return float(np.mean(np.exp(-(e / self.reward_scale) ** 2))) if len(e) else 0.0

    def get_termination(self, physics):
        """End the episode (discount 0) where a true signal of ``physics`` is not finite or passes its ``[limits]``
        bound; None otherwise."""
        st = physics.plant.true_state()
        for key, bound in self.sc.limits.items():
            v = st.get(key)
            if v is not None and (not math.isfinite(v) or abs(v) > bound):
                return 0.0
        return None


def from_scenario(scenario, set=None, *, time_limit: float | None = None, action_scale=None,  # noqa: A002
                  reward_scale: float = 0.01, physical_actions: bool = False, task: type = ScenarioTask,
                  random=None) -> control.Environment:
    """A dm_control environment over ``scenario`` (a shipped name, a path or a loaded Scenario; ``set``
    overrides as in :func:`mjfriction.run_scenario`). ``task``: a :class:`ScenarioTask` subclass with its
    own observation or reward (the testbeds' tasks, :mod:`.tasks`). Close it with ``env.close()`` (releases
    the plant)."""
    from ..run.scenario import Scenario, load_scenario

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, (), set)
    plant = sc.build_plant()
    physics = ScenarioPhysics.from_plant(plant)
    task = task(sc, action_scale=action_scale, reward_scale=reward_scale, random=random,
                physical_actions=physical_actions)
    env = control.Environment(physics, task, time_limit=sc.run.duration if time_limit is None else time_limit,
                              control_timestep=sc.run.control_period)
    orig_close = env.close

    def close():
        orig_close()
        plant.close()
    env.close = close
    return env
