"""A log replayed in compiled code: the firmware's loop and the physics of every sample without the interpreter.

:func:`mjfriction.identification.bench.simulate_log` is the readable reference (one Python iteration per
sample: record the angle, :meth:`ServoPendulum.firmware`, ``mj_step``); :func:`replay` does the same in one
Numba loop that calls ``mj_step`` itself (:func:`mjfriction.injection.native.memory.step`), so the friction
callback, the firmware and the integrator run without a Python call per physics step. The firmware's
arithmetic is :meth:`ServoPendulum.firmware`'s, in the same order of floating-point operations (Python's
``min``/``max`` written as their comparisons), and ``tests/system/test_identification.py`` checks that the
two paths give the same doubles, sample for sample, on real logs, with the compensator's feed-forward, with
sub-steps, and on a diverging candidate.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..injection import native
from ..plants.servo_pendulum import ServoPendulum

native.drop_stale_cache(Path(__file__).parent, depends_on=Path(native.__file__).parent)  # before the kernel loads

from numba import njit  # noqa: E402

from ..injection.native.memory import counting_warnings, step  # noqa: E402

__all__ = ["replay"]

# firmware parameters, in this order, in the kernel's float vector
_RATE, _GAIN, _VIN, _MAX_DUTY, _FF_C, _FF_V, _PERIOD, _R, _KT, _HAS_FF = range(10)


@njit(cache=True)
def _replay(model_address, data_address, qpos, ctrl, qadr, motor, emf, goal, enable, prm, n_sub, warnings, out):
    """Fill ``out`` (angles at each sample); return the number of samples simulated before MuJoCo warned."""
    goal_rate, duty_gain, vin, max_duty = prm[_RATE], prm[_GAIN], prm[_VIN], prm[_MAX_DUTY]
    ff_c, ff_v, period, r_res, kt = prm[_FF_C], prm[_FF_V], prm[_PERIOD], prm[_R], prm[_KT]
    has_ff = prm[_HAS_FF] != 0.0
    g = 0.0  # the limiter's state starts at 0 (ServoPendulum.reset)
    for k in range(out.shape[0]):
        out[k] = qpos[qadr]
        before = g
        if goal_rate > 0.0:  # min(max(goal, g - s), g + s), as Python's min and max pick
            s = goal_rate * period
            lo = g - s
            hi = g + s
            x = lo if lo > goal[k] else goal[k]
            g = hi if hi < x else x
        else:
            g = goal[k]
        duty = (g - qpos[qadr]) * duty_gain
        if has_ff:
            r = (g - before) / period
            sign = float((r > 0.0) - (r < 0.0))
            duty += r_res / kt * (ff_c * sign + ff_v * r) / vin
        lo = -max_duty
        x = lo if lo > duty else duty
        duty = max_duty if max_duty < x else x
        on = 1.0 if enable[k] != 0.0 else 0.0
        ctrl[motor] = vin * duty * on
        ctrl[emf] = on
        step(model_address, data_address, n_sub)
        if warnings[0] != 0:
            return k + 1
    return out.shape[0]


def replay(plant: ServoPendulum, goal: np.ndarray, enable: np.ndarray, n_sub: int) -> np.ndarray:
    """Angles (rad) of an open, reset ``plant`` at each of ``len(goal)`` samples, the firmware updating once
    per sample and holding its voltage over ``n_sub`` physics steps; NaN from the sample where the
    simulation diverged (MuJoCo warned and reset the data) on."""
    p = plant.params
    prm = np.array([p.goal_rate, plant._duty_gain, p.vin, p.max_duty, p.ff_coulomb, p.ff_viscous,
                    n_sub * plant.dt, p.R, p.kt, 1.0 if (p.ff_coulomb or p.ff_viscous) else 0.0])
    m, d = plant.model, plant.data
    out = np.full(len(goal), np.nan)
    with counting_warnings() as warnings:  # a diverging candidate is scored, not printed
        _replay(m._address, d._address, d.qpos, d.ctrl, plant._q, plant._motor, plant._emf,
                       np.ascontiguousarray(goal, float), np.ascontiguousarray(enable, float), prm, int(n_sub),
                       warnings, out)
    return out  # the samples after a divergence keep their NaN (the kernel returns before writing them)
