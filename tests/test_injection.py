"""Friction injection: true stick (no creep), breakaway, several models in one process."""

import mujoco
import pytest

from mjfriction.friction import Classical, Dahl, Karnopp, LuGre, Stribeck, Tustin
from mjfriction.injection import dispatcher
from mjfriction.plants import Wagon, WagonParams

STATIC = {
    "classical": Classical(fs_pos=8.0, fs_neg=8.0, fk_pos=4.0, fk_neg=4.0),
    "stribeck": Stribeck(fs=8.0, fk=4.0, v_stribeck=0.005),
    "tustin": Tustin(),
    "karnopp": Karnopp(fc=4.0, fs=8.0, dv=1e-3),
}


def _held(law, preload, seconds=5.0, damping=1.0):
    """Wagon held by the string at a fixed driver: max |v| and drift of x."""
    p = WagonParams(damping=damping, drive_velocity=0.0, preload=preload)
    with Wagon(p, {"wagon_slide": law}, physics_dt=1e-3) as plant:
        plant.step(int(seconds / plant.dt))
        s = plant.true_state()
        return abs(s["v"]), abs(s["x"]), plant.warnings()


@pytest.mark.parametrize("name", list(STATIC))
def test_true_stick_below_static_level(name):
    v, x, warn = _held(STATIC[name], preload=7.9)  # 7.9 N < 8 N static level
    assert v < 1e-9 and x < 1e-9  # the target: below 1e-9 m/s at a 1 ms step
    assert warn == {}


@pytest.mark.parametrize("name", list(STATIC))
def test_breakaway_above_static_level(name):
    v, x, _ = _held(STATIC[name], preload=8.5, seconds=1.0)
    assert x > 1e-3


def test_two_models_in_one_process_are_independent():
    def run(law, n):
        with Wagon(WagonParams(), {"wagon_slide": law}) as p:
            p.set_command({"U": 1.0})
            p.step(n)
            return p.true_state()["x"], float(p.data.act[0])

    alone_a, alone_b = run(Tustin(), 3000), run(Dahl(sigma=1e3, fc=9.0), 3000)
    a = Wagon(WagonParams(), {"wagon_slide": Tustin()})
    b = Wagon(WagonParams(), {"wagon_slide": Dahl(sigma=1e3, fc=9.0)})
    try:
        for p in (a, b):
            p.set_command({"U": 1.0})
        for _ in range(3):  # interleaved stepping through the same process-wide callbacks
            a.step(1000)
            b.step(1000)
        assert (a.true_state()["x"], float(a.data.act[0])) == alone_a
        assert (b.true_state()["x"], float(b.data.act[0])) == alone_b
    finally:
        a.close()
        b.close()


def test_activation_holds_the_exact_state_update():
    law = LuGre(sigma0=1e4, sigma1=100.0, fc=5.0, fs=6.0)
    with Wagon(WagonParams(damping=0.0), {"wagon_slide": law}) as p:
        p.step(100)
        v, z = float(p.data.qvel[1]), float(p.data.act[0])
        expected = law.step(v, (z,), None, p.dt)[1][0]
        mujoco.mj_step(p.model, p.data)
        assert float(p.data.act[0]) == pytest.approx(expected, rel=1e-12)


def test_callbacks_reset_when_last_model_leaves():
    with Wagon(WagonParams(), {"wagon_slide": Tustin()}):
        assert mujoco.get_mjcb_act_bias() is not None
    if not dispatcher._entries:
        assert mujoco.get_mjcb_act_bias() is None
