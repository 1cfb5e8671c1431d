"""The P4 tuner's design-model step response, compiled by Numba (:func:`.pid_tuning.step_response` is its
documented entry; this module is imported only where a tuning runs, so a run whose gains are cached imports no
Numba). Its ``py_func`` is the same code interpreted, tested bit for bit against it."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["_step_response"]


@njit(cache=True)
def _step_response(kp, kd, ki, c1, c2, c3, u_max, fk, viscous, period, q_pos, q_vel, amplitude, duration, dt, delay):
    n_sub = max(1, int(round(period / dt)))
    h = period / n_sub
    n = int(round(duration / period))
    n_delay = min(n_sub, int(round(delay * n_sub)))
    th = w = integ = u_old = 0.0
    out = np.empty(n + 1)
    for k in range(n + 1):
        out[k] = th
        y = round(th / q_pos) * q_pos if q_pos > 0 else th
        yv = round(w / q_vel) * q_vel if q_vel > 0 else w
        e = amplitude - y
        u = (kp * e + kd * (0.0 - yv) + ki * integ + c1 * yv) / c3
        if abs(u) < u_max or u * e < 0:  # anti-windup: integrate only while not pushing into the limit
            integ += period * e
        u = min(max(u, -u_max), u_max)
        for i in range(n_sub):
            drive = c3 * (u_old if i < n_delay else u) - c1 * w
            if w == 0.0 and abs(drive) <= c2 * fk:
                continue  # stuck: friction balances the drive
            a = drive - c2 * (fk * math.copysign(1.0, w if w != 0.0 else drive) + viscous * w)
            w_new = w + h * a
            if w != 0.0 and w_new * w < 0.0:  # crossed zero within the step: stop there
                w_new = 0.0
            w = w_new
            th += h * w
        u_old = u
    return out
