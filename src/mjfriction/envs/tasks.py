"""The testbeds' own tasks: four dm_control environments derived from :func:`~.scenario_env.from_scenario`.

Each ``load_*`` takes a shipped scenario for its run settings (physics step, reference, ``[limits]``), puts
in the plant parameters and friction laws it is given (defaults below), and builds the environment with
:func:`from_scenario` and ``physical_actions=True`` (the action is the command in its unit). What each
adds is its task: the observation of the true state and its reward.

=================== ============== ===================== ======================================== ==========
function            scenario       action                observation (float64)                    reward
=================== ============== ===================== ======================================== ==========
:func:`load_wagon`  ``p1_pid``     U (N), ±1e4           position x, velocity v, driver x1 (m,    exp(-(e/0.01)²)
                                                         m/s), error x_d - x (m), P1's ramp
:func:`load_pendulum` ``p2_lqr``   u (V), ±u_max         position [x, th1, phi], velocity, state  exp(-(th1²+th2²)/0.05²
                                                         P2's [x, th1, th2, v, w1, w2]            - (x/0.2)²)
:func:`load_rotor`  ``p3_position`` u (V), ±u_max        position [q1, q2] (rad), velocity,       exp(-|e|²/0.01²)
                                                         error target - position
:func:`load_servo`  ``p0_design1`` F (N), ±1000          position, velocity, error amplitude - x  exp(-(e/0.01)²)
=================== ============== ===================== ======================================== ==========

The pendulum's episode ends with discount 0 when a link passes the scenario's ``[limits]`` (0.5 rad: fallen).
The rewards' scales are assumed (no paper sets a reward): 1 cm or 10 mrad, the errors the papers judge their
compensators by. Close an environment with ``env.close()`` (or ``env.physics.plant.close()``).
"""

from __future__ import annotations

import collections
import dataclasses
import functools

import numpy as np
from dm_control.rl import control

from ..friction import Classical, FrictionLaw, Karnopp, Tustin
from ..plants import PendulumParams, RotorParams, ServoParams, WagonParams
from .scenario_env import ScenarioTask, from_scenario

__all__ = ["WagonTracking", "PendulumBalance", "RotorPositioning", "ServoStep", "load_wagon", "load_pendulum",
           "load_rotor", "load_servo", "FALLEN"]

FALLEN = 0.5
"""rad from the upright where the pendulum has fallen (the P2 scenarios' ``[limits]``)."""


def _scenario(name: str, params, friction: dict, control_period: float):
    """The shipped scenario ``name`` at ``control_period`` (logged at it) with these plant parameters and laws."""
    from ..run.scenario import load_scenario

    sc = load_scenario(name, set={"run.control_period": control_period, "run.log_period": control_period})
    return dataclasses.replace(sc, plant=params, friction=friction)


def _coulomb(level: float) -> Classical:
    return Classical(fs_pos=level, fs_neg=level, fk_pos=level, fk_neg=level)


class _TrueStateTask(ScenarioTask):
    """A task observing the true state: its reward is ``exp(-|error|² / reward_scale²)`` of the observation's
    ``error`` (``reward_scale`` 0.01, in m or rad); ``setpoint`` is the target of the set-point tasks."""

    def __init__(self, scenario, *, setpoint: float = 0.0, **kw):
        self.setpoint = float(setpoint)
        super().__init__(scenario, **kw)

    def get_reward(self, physics) -> float:
        e = self.get_observation(physics)["error"]
        return float(np.exp(-float(e @ e) / self.reward_scale ** 2))


class WagonTracking(_TrueStateTask):
    """Follow P1's ramp ``x_d(t)`` with the force on the wagon (P1 section IV)."""

    def get_observation(self, physics):
        """The wagon's true position and velocity, the driver's position and the error to P1's ramp on ``physics``."""
        s = physics.plant.true_state()
        e = self.sc.reference(float(physics.data.time))["x_d"] - s["x"]
        return collections.OrderedDict(position=np.array([s["x"]]), velocity=np.array([s["v"]]),
                                       driver=np.array([s["x1"]]), error=np.array([e]))


class PendulumBalance(_TrueStateTask):
    """Keep both links upright, the cart near the centre, from P2's initial state."""

    def get_observation(self, physics):
        """The true cart position, link angles and their velocities, and the full state, on ``physics``."""
        s = physics.plant.true_state()
        return collections.OrderedDict(position=np.array([s["x"], s["th1"], s["phi"]]),
                                       velocity=np.array([s["v"], s["w1"], s["phi_v"]]),
                                       state=np.array([s[k] for k in ("x", "th1", "th2", "v", "w1", "w2")]))

    def get_reward(self, physics) -> float:
        """``exp(-(th1^2 + th2^2)/0.05^2 - (x/0.2)^2)`` of ``physics``' true state: 1 upright at the rail's centre."""
        s = physics.plant.true_state()
        return float(np.exp(-(s["th1"] ** 2 + s["th2"] ** 2) / 0.05 ** 2 - (s["x"] / 0.2) ** 2))


class RotorPositioning(_TrueStateTask):
    """Bring both inertias to ``setpoint`` (rad) from the plant's initial angles (P3 Fig. 4.2: to 0 rad)."""

    def get_observation(self, physics):
        """Both rotors' true angles and velocities and their error to the set-point on ``physics``."""
        s = physics.plant.true_state()
        pos = np.array([s["q1"], s["q2"]])
        return collections.OrderedDict(position=pos, velocity=np.array([s["w1"], s["w2"]]),
                                       error=self.setpoint - pos)


class ServoStep(_TrueStateTask):
    """Follow a step to ``setpoint`` (m) from rest at 0 (P0 Fig. 4: 2 m)."""

    def get_observation(self, physics):
        """The servo mass's true position and velocity and its error to the step's set-point on ``physics``."""
        s = physics.plant.true_state()
        return collections.OrderedDict(position=np.array([s["x"]]), velocity=np.array([s["v"]]),
                                       error=np.array([self.setpoint - s["x"]]))


def load_wagon(*, params: WagonParams | None = None, friction: FrictionLaw | None = None,
               control_period: float = 0.01, time_limit: float = 100.0, random=None) -> control.Environment:
    """The wagon (defaults: P1 section IV's plant, its Tustin law; a 10 ms period)."""
    sc = _scenario("p1_pid", params or WagonParams(), {"wagon_slide": friction or Tustin()}, control_period)
    return from_scenario(sc, time_limit=time_limit, action_scale={"U": 1e4}, physical_actions=True,
                         task=WagonTracking, random=random)


def load_pendulum(*, params: PendulumParams | None = None, friction: dict[str, FrictionLaw] | None = None,
                  control_period: float = 0.008, time_limit: float = 10.0, random=None) -> control.Environment:
    """The pendulum (defaults: the identified plant; Coulomb levels 2.5 N on the cart and 0.5 mN·m on each hinge;
    P2's 8 ms period)."""
    if friction is None:
        friction = {"cart_slide": _coulomb(2.5), "hinge1": _coulomb(5e-4), "hinge2": _coulomb(5e-4)}
    sc = _scenario("p2_lqr", params or PendulumParams(), friction, control_period)
    return from_scenario(sc, time_limit=time_limit, physical_actions=True, task=PendulumBalance, random=random)


def load_rotor(*, params: RotorParams | None = None, friction: FrictionLaw | None = None, target: float = 0.0,
               control_period: float = 0.001, time_limit: float = 4.0, random=None) -> control.Environment:
    """The rotor (defaults: the assumed plant from 0.5 rad, 0.01 N·m Coulomb friction on the motor as in the P3
    scenarios; a 1 kHz period)."""
    sc = _scenario("p3_position", params or RotorParams(q1_0=0.5, q2_0=0.5),
                   {"motor_hinge": friction or _coulomb(0.01)}, control_period)
    return from_scenario(sc, time_limit=time_limit, physical_actions=True,
                         task=functools.partial(RotorPositioning, setpoint=target), random=random)


def load_servo(*, params: ServoParams | None = None, friction: FrictionLaw | None = None, amplitude: float = 2.0,
               control_period: float = 0.001, time_limit: float = 10.0, random=None) -> control.Environment:
    """P0's servo mass (defaults: P0's Karnopp friction, a 2 m step, 1 kHz)."""
    sc = _scenario("p0_design1", params or ServoParams(), {"mass_slide": friction or Karnopp()}, control_period)
    return from_scenario(sc, time_limit=time_limit, physical_actions=True,
                         task=functools.partial(ServoStep, setpoint=amplitude), random=random)
