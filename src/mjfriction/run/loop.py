"""The sampled-data loop: physics at its step, controller and observer at their period.

Every control period ``T`` (a whole multiple of the physics step ``h``):

1. the sensors sample the plant's true signals (noise, quantisation, delay);
2. the observer updates its friction estimate from the measurements and the
   command held during the last period;
3. the controller computes the command from measurements, reference and
   estimate; the command is held (zero-order hold) for ``T/h`` physics steps;
   with a computation delay ``input_delay = d`` (a fraction of ``T``) the
   previous command stays on the plant for the first ``d*T`` of the period
   and the new one takes over after it (``d = 1``: the command computed at
   ``t_k`` acts from ``t_{k+1}``, the usual "output at the next tick" of a
   digital controller);
4. the recorder logs the sample (every ``log_period``), then the plant steps.

The loop knows nothing about any particular plant, controller or observer.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from ..errors import ConfigError, DivergenceError
from ..params import param, whole_multiple
from .disturbance import check_limits

__all__ = ["LoopSettings", "LoopParts", "run_loop", "whole_multiple"]

_BAD_STATE = tuple(int(w) for w in (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL,
                                    mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADCTRL))


@dataclass(frozen=True)
class LoopSettings:
    """Timing of a run (the ``[run]`` table of a scenario)."""

    duration: float = param(
        100.0, unit="s", source="P1 section IV (100 s)", doc="simulated time", min=0.0, exclusive_min=True
    )
    physics_dt: float = param(
        1e-3, unit="s", source="P1 verification target (1 ms)", doc="physics step h", min=0.0, exclusive_min=True
    )
    control_period: float = param(1e-2, unit="s",
                                  source="assumed: P1 states no sample rate; 100 Hz is 50x the closed loop's fastest "
                                         "pole", doc="controller/observer period T (multiple of h)", min=0.0,
                                  exclusive_min=True)
    log_period: float = param(
        1e-2, unit="s", source="scenario", doc="logging period (multiple of T)", min=0.0, exclusive_min=True
    )
    seed: int = param(0, unit="", source="scenario", doc="seed of every noise source", min=0)
    input_delay: float = param(0.0, unit="control periods", min=0.0, max=1.0, source="scenario (0: none)",
                               doc="computation delay d: a command acts d*T after the sample it was computed from")
    max_steps: int = param(100_000_000, unit="steps", min=1,
                           source="assumed: a limit on work, ~2 h of a one-joint plant here; raise it to run longer",
                           doc="largest number of physics steps (duration/physics_dt) a run may take")
    max_samples: int = param(2_000_000, unit="samples", min=1,
                             source="assumed: a limit on memory (~2 GB of in-memory log); raise it to log more",
                             doc="largest number of logged samples (duration/log_period) a run may keep")
    injection: str = param(
        "native",
        unit="",
        choices=("native", "python"),
        source="testbed: native, the engine plugin (mjfriction.engine, compiled C inside mj_step) for every law "
        "with a kernel in it; python, MuJoCo's user callbacks calling the readable laws (a law written in Python "
        "always runs there); the same results bit for bit",
        doc="friction path: the engine plugin or the Python reference",
    )

    def validate(self, prefix: str) -> None:
        """Refuse a run of more than ``max_steps`` physics steps or ``max_samples`` logged samples, and a period
        that is not a whole multiple of the one below it: the control period (and its input delay) of the
        physics step, the log period and the duration of the control period (``prefix``: the table's key)."""
        steps = self.duration / self.physics_dt
        if not math.isfinite(steps) or steps > self.max_steps:
            raise ConfigError(f"{prefix}.duration", f"at most {prefix}.max_steps = {self.max_steps} physics steps "
                              f"(duration/physics_dt = {steps:.3g}; raise {prefix}.max_steps to run longer)",
                              got=self.duration, has_got=True, also=(f"{prefix}.physics_dt", f"{prefix}.max_steps"))
        samples = self.duration / self.log_period
        if not math.isfinite(samples) or samples > self.max_samples:
            raise ConfigError(f"{prefix}.duration", f"a run of at most {prefix}.max_samples = {self.max_samples} "
                              f"logged samples ({prefix}.duration / {prefix}.log_period = {self.duration:g} s / "
                              f"{self.log_period:g} s = {samples:.3g}: shorten the run, log less often with "
                              f"{prefix}.log_period, or raise {prefix}.max_samples)",
                              got=self.duration, has_got=True, also=(f"{prefix}.log_period", f"{prefix}.max_samples"))
        whole_multiple(self.control_period, self.physics_dt, f"{prefix}.control_period", "physics_dt")
        if self.input_delay > 0:
            whole_multiple(self.input_delay * self.control_period, self.physics_dt, f"{prefix}.input_delay",
                           "physics_dt (as input_delay x control_period)")
        whole_multiple(self.log_period, self.control_period, f"{prefix}.log_period", "control_period")
        whole_multiple(self.duration, self.control_period, f"{prefix}.duration", "control_period")

    @property
    def substeps(self) -> int:
        return int(round(self.control_period / self.physics_dt))

    @property
    def delay_steps(self) -> int:
        """Physics steps of each period during which the previous command still acts."""
        return int(round(self.input_delay * self.control_period / self.physics_dt))

    @property
    def log_every(self) -> int:
        return int(round(self.log_period / self.control_period))

    @property
    def n_control(self) -> int:
        return int(round(self.duration / self.control_period))


def _check_commands(controller, u, plant) -> None:
    """The first command a controller returns names only the plant's commands (a user's controller returning
    ``{"u": ...}`` on a plant whose command is ``push`` ends here, in one line, not in a KeyError)."""
    if not isinstance(u, dict):
        raise ConfigError("controller.type", f"a controller whose step() returns a dict of the plant's commands "
                          f"({', '.join(plant.contract.command_units)}); controller "
                          f"'{getattr(controller, 'name', '') or type(controller).__name__}' returned a "
                          f"{type(u).__name__}")
    unknown = [k for k in u if k not in plant.contract.command_units]
    if unknown:
        raise ConfigError("controller.type", f"a controller whose commands are plant '{plant.contract.model}''s: "
                          f"{', '.join(plant.contract.command_units)} (controller "
                          f"'{getattr(controller, 'name', '') or type(controller).__name__}' returned "
                          f"{', '.join(repr(k) for k in unknown)}; its contract argument names the plant's "
                          "commands: docs/extend.md)")


@dataclass(frozen=True)
class LoopParts:
    """What one run's loop steps: the plant and what acts on it every control period.

    ``disturbance`` (a :class:`~mjfriction.run.disturbance.Disturbance`) is set or cleared at the start of
    every period; ``limits`` (signal -> bound) stop the run as diverged when a true signal leaves its bound.
    """

    plant: Any
    controller: Any
    observer: Any  # None without one
    sensors: Any
    reference: Callable[[float], Mapping[str, float]]
    settings: LoopSettings
    disturbance: Any = None
    limits: Mapping[str, float] | None = None


def run_loop(parts: LoopParts, recorder, progress=None, stop=None) -> None:
    """Run the sampled-data loop (see the module docstring) over ``parts`` into ``recorder``.

    ``progress(k)`` is called after every period; ``stop`` (a :class:`~mjfriction.run.stopping.StopFlag`) ends
    the loop after the period in which it is set, without the final sample.

    Raises
    ------
    DivergenceError
        When the plant's state or the command becomes non-finite, or a signal
        leaves its limit; what was logged until then stays in ``recorder``.
    """
    plant, controller, observer, sensors = parts.plant, parts.controller, parts.observer, parts.sensors
    reference, settings, disturbance, limits = parts.reference, parts.settings, parts.disturbance, parts.limits
    n_sub, log_every, n_delay = settings.substeps, settings.log_every, settings.delay_steps
    T = settings.control_period
    d = plant.data
    u_prev = {k: 0.0 for k in controller.command_units}
    est = None
    qpos, qvel, act, warned = d.qpos, d.qvel, d.act, d.warning.number  # live views, made once
    total = np.add.reduce
    n_act = len(act)
    units = plant.contract.signal_units
    for k in range(settings.n_control):
        t = k * T
        true = plant.true_state()
        if limits:
            check_limits(t, true, limits, units)
        if disturbance is not None:
            disturbance.apply(k)
        y = sensors.measure(true)
        r = reference(t)
        est = observer.update(t, y, r, u_prev) if observer is not None else None
        u = controller.step(t, y, r, est)
        if k == 0:
            _check_commands(controller, u, plant)
        if observer is not None:
            observer.applied(u)
        if not math.isfinite(sum(u.values())):  # finite unless a command is NaN or infinite (or ~1e308: diverged)
            raise DivergenceError(t, f"non-finite command {u}")
        plant.set_command(u_prev if n_delay else u)  # computation delay: the previous command acts first
        if k % log_every == 0:
            recorder.sample(t, plant, true, y, r, u, est)
        if n_delay:
            plant.step(n_delay)
            plant.set_command(u)
        if n_sub > n_delay:
            plant.step(n_sub - n_delay)
        for w in _BAD_STATE:  # MuJoCo checks qpos, qvel (at each step's start) and qacc, resets a bad state and warns
            if warned[w]:
                raise DivergenceError(plant.time, f"MuJoCo warning {mujoco.mjtWarning(w).name} (state reset by MuJoCo)")
        # MuJoCo does not check the activations (the friction states): a sum is finite unless a value is NaN or
        # infinite (or the sum overflows, |values| ~ 1e308: diverged too). What a plant imposes on qpos/qvel
        # after a step (Plant.prescribe) is checked by MuJoCo at the next one, and after the last one below.
        if n_act and not math.isfinite(sum(act.tolist())):  # a Python sum: NumPy's reduce of a few values costs
            # 2.3-2.6 us a call here, the list's 0.45 us (an overflow is infinite in both)
            raise DivergenceError(plant.time, "non-finite plant state")
        u_prev = u
        if progress is not None:
            progress(k + 1)
        if stop:  # a signal arrived: end between two periods, with every logged sample whole
            return
    if not math.isfinite(total(qpos) + total(qvel) + total(act)):  # imposed after the last step (see above)
        raise DivergenceError(plant.time, "non-finite plant state")
    if settings.n_control % log_every == 0:  # the final sample, at t = duration: what the controller and the
        t = settings.n_control * T          # observer make of it, as at every other sample (nothing acts after it)
        true = plant.true_state()
        y, r = sensors.measure(true), reference(t)
        est = observer.update(t, y, r, u_prev) if observer is not None else None
        u = controller.step(t, y, r, est)
        recorder.sample(t, plant, true, y, r, u, est)
