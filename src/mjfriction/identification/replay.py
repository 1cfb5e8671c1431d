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

from ..actuators.firmware import MODE_CODES
from ..injection import native
from ..plants.servo_pendulum import ServoPendulum

native.drop_stale_cache(Path(__file__).parent, depends_on=Path(native.__file__).parent)  # before the kernel loads

from numba import njit  # noqa: E402

from ..injection.native.memory import counting_warnings, step  # noqa: E402

__all__ = ["replay"]

# firmware parameters, in this order, in the kernel's float vector
(_RATE, _GAIN, _VIN, _MAX_DUTY, _FF_C, _FF_V, _PERIOD, _R, _KT, _HAS_FF, _MODE, _I_LIM, _KP, _DAMPING, _MAX_I,
 _MAX_TAU, _RATIO) = range(17)


@njit(cache=True)
def _replay(model_address, data_address, qpos, qvel, ctrl, qadr, dadr, motor, emf, goal, enable, prm, n_sub,
            warnings, out):
    """Fill ``out`` (angles at each sample); return the number of samples simulated before MuJoCo warned.
    The firmware is :class:`mjfriction.actuators.Firmware`'s, operation for operation."""
    goal_rate, duty_gain, vin, max_duty = prm[_RATE], prm[_GAIN], prm[_VIN], prm[_MAX_DUTY]
    ff_c, ff_v, period, r_res, kt = prm[_FF_C], prm[_FF_V], prm[_PERIOD], prm[_R], prm[_KT]
    has_ff = prm[_HAS_FF] != 0.0
    mode = int(prm[_MODE])
    i_lim, kp, damping, max_i, max_tau, ratio = prm[_I_LIM], prm[_KP], prm[_DAMPING], prm[_MAX_I], prm[_MAX_TAU], \
        prm[_RATIO]
    g = 0.0  # the limiter's state starts at 0 (Firmware.reset)
    for k in range(out.shape[0]):
        q = qpos[qadr]
        out[k] = q
        before = g
        if goal_rate > 0.0:  # min(max(goal, g - s), g + s), as Python's min and max pick
            s = goal_rate * period
            lo = g - s
            hi = g + s
            x = lo if lo > goal[k] else goal[k]
            g = hi if hi < x else x
        else:
            g = goal[k]
        on = 1.0 if enable[k] != 0.0 else 0.0
        if mode == 0:
            duty = (g - q) * duty_gain
            if has_ff:
                r = (g - before) / period
                sign = float((r > 0.0) - (r < 0.0))
                duty += r_res / kt * (ff_c * sign + ff_v * r) / vin
            if i_lim > 0.0:
                center = kt * qvel[dadr] / vin
                span = r_res * i_lim / vin
                lo = center - span
                x = lo if lo > duty else duty
                hi = center + span
                duty = hi if hi < x else x
            lo = -max_duty
            x = lo if lo > duty else duty
            duty = max_duty if max_duty < x else x
            ctrl[motor] = vin * duty * on
            ctrl[emf] = on
        elif mode == 1:
            dq = qvel[dadr]
            amps = (g - q) * kp - damping * np.sqrt(kp) * dq
            lo = -max_i
            x = lo if lo > amps else amps
            amps = (max_i if max_i < x else x) * on
            bound = kt / r_res * vin
            back = kt * kt * dq / r_res
            tau = kt * amps
            lo = -bound - back
            x = lo if lo > tau else tau
            hi = bound - back
            ctrl[motor] = hi if hi < x else x
            ctrl[emf] = 0.0
        else:
            tau = (g - q) * kp * ratio - damping * qvel[dadr]
            lo = -max_tau
            x = lo if lo > tau else tau
            ctrl[motor] = (max_tau if max_tau < x else x) * on
            ctrl[emf] = 0.0
        step(model_address, data_address, n_sub)
        if warnings[0] != 0:
            return k + 1
    return out.shape[0]


def replay(plant: ServoPendulum, goal: np.ndarray, enable: np.ndarray, n_sub: int) -> np.ndarray:
    """Angles (rad) of an open, reset ``plant`` at each of ``len(goal)`` samples, the firmware updating once
    per sample and holding its drive over ``n_sub`` physics steps; NaN from the sample where the
    simulation diverged (MuJoCo warned and reset the data) on."""
    p = plant.params
    prm = np.array([p.goal_rate, plant._firmware.duty_gain, p.vin, p.max_duty, p.ff_coulomb, p.ff_viscous,
                    n_sub * plant.dt, p.R, p.kt, 1.0 if (p.ff_coulomb or p.ff_viscous) else 0.0,
                    float(MODE_CODES[p.mode]), p.current_limit, p.kp, p.damping, p.max_current, p.max_torque,
                    p.torque_ratio])
    m, d = plant.model, plant.data
    out = np.full(len(goal), np.nan)
    with counting_warnings() as warnings:  # a diverging candidate is scored, not printed
        _replay(m._address, d._address, d.qpos, d.qvel, d.ctrl, plant._q, plant._d, plant._motor, plant._emf,
                np.ascontiguousarray(goal, float), np.ascontiguousarray(enable, float), prm, int(n_sub),
                warnings, out)
    return out  # the samples after a divergence keep their NaN (the kernel returns before writing them)
