"""Simulator against the closed forms of P1 section II-A (constant dynamic friction, c = 0).

Tolerance 0.1 % (the issue's target) at a 1 ms step: the events are resolved to
one physics step, so the cases keep t1 above 1 s (1 ms is then <= 0.1 %).
"""

import numpy as np
import pytest

from mjfriction.friction import Classical
from mjfriction.papers.p1.closed_form import closed_form
from mjfriction.plants import Wagon, WagonParams

CASES = [  # (m kg, k N/m, v1 m/s, alpha0 N, Fd N)
    (1.0, 1.0, 0.05, 8.0, 4.0),      # P1 section IV constants (Fd assumed)
    (2.0, 2.0, 0.1, 10.0, 7.0),      # other values: heavier wagon, stiffer string, faster drive
    (0.5, 0.2, 0.02, 3.0, 2.5),      # lighter wagon, softer string, slower drive
]


def _simulate(m, k, v1, a0, fd, duration):
    p = WagonParams(mass=m, stiffness=k, damping=0.0, drive_velocity=v1, preload=a0)
    with Wagon(p, {"wagon_slide": Classical(fs_pos=a0, fs_neg=a0, fk_pos=fd, fk_neg=fd)}, physics_dt=1e-3) as plant:
        n = int(round(duration / plant.dt))
        t, v, mode = np.empty(n), np.empty(n), np.empty(n)
        for i in range(n):
            plant.step(1)
            t[i], v[i], mode[i] = plant.time, plant.true_state()["v"], plant.data.act[0]
    return t, v, mode


@pytest.mark.parametrize("m,k,v1,a0,fd", CASES)
def test_stick_slip_event_times_within_0p1_percent(m, k, v1, a0, fd):
    cf = closed_form(m=m, k=k, v1=v1, alpha0=a0, fd=fd)
    t, v, mode = _simulate(m, k, v1, a0, fd, cf.t3 + 0.5)
    slip = np.flatnonzero(mode == 0)
    first_stick = np.flatnonzero((mode == 1) & (t > t[slip[0]]))[0]
    stop = t[first_stick]
    peak = t[np.argmax(v[:first_stick])]
    again = t[np.flatnonzero((mode == 0) & (t > stop))[0]]
    assert peak == pytest.approx(cf.t1, rel=1e-3)      # P1 eq. 10
    assert stop == pytest.approx(cf.t2, rel=1e-3)      # t2 = 2 t1
    assert again == pytest.approx(cf.t3, rel=1e-3)     # string back at alpha0
    stuck = (t > stop + 0.01) & (t < again - 0.01)
    assert np.max(np.abs(v[stuck])) < 1e-9             # true stick: no creep
