"""Friction injection: true stick (no creep), breakaway, several models in one process."""

import mujoco
import numpy as np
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
    def run(law):
        with Wagon(WagonParams(), {"wagon_slide": law}) as p:
            p.set_command({"U": 1.0})
            for _ in range(3):  # the same periods as below (the driver is reset exactly at each boundary)
                p.step(1000)
            return p.true_state()["x"], float(p.data.act[0])

    alone_a, alone_b = run(Tustin()), run(Dahl(sigma=1e3, fc=9.0))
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
    # Every other test closes its plants, so this one is the last to leave: the callbacks must be gone
    # (mutation caught: unregister that forgets mj_resetCallbacks, or a plant that leaks its registration).
    # The engine path installs no callback at all.
    import ctypes

    from mjfriction.engine.build import _libmujoco

    lib = ctypes.CDLL(str(_libmujoco(mujoco)))

    def installed():  # the C global itself
        return ctypes.c_void_p.in_dll(lib, "mjcb_act_bias").value

    assert dispatcher._entries == {}
    for native in (True, False):
        with Wagon(WagonParams(), {"wagon_slide": Tustin()}, native=native):
            assert (installed() is None) == native and dispatcher.mode == (None if native else "python")
        assert dispatcher._entries == {} and dispatcher.mode is None
        assert installed() is None and mujoco.get_mjcb_act_bias() is None


def test_lugre_presliding_is_a_damped_spring():
    """Below breakaway LuGre is a spring sigma0 and a damper sigma1 + sigma2 (Canudas de Wit 1995, eq. 2-4
    linearised at z = 0): a 1 kg slider under a step push F0 obeys m x'' + (sigma1 + sigma2) x' + sigma0 x = F0.
    Checked against scipy's solve_ivp of that ODE; the push is 2 % of fc, so the neglected term
    sigma0 |v| z / g(v) is of order 2 %. Mutations caught: sigma1's sign flipped (the oscillation grows),
    sigma1 left out of the force (decay 1/(2m) sigma2 only), the z update of the wrong sign."""
    from scipy.integrate import solve_ivp

    law = LuGre(sigma0=1e4, sigma1=40.0, sigma2=1.0, fc=10.0, fs=12.0, vs=0.05)
    F0, T = 0.2, 0.5
    with Wagon(WagonParams(stiffness=1e-9, damping=0.0, drive_velocity=0.0, preload=0.0),
               {"wagon_slide": law}, physics_dt=1e-4) as p:
        p.set_command({"U": F0})
        ts, xs = [], []
        for _ in range(int(T / p.dt)):
            p.step(1)
            ts.append(p.time)
            xs.append(p.true_state()["x"])
        z_end, f_end = float(p.data.act[0]), p.friction_signals()["force"]["wagon_slide"]
    c, k = law.sigma1 + law.sigma2, law.sigma0
    ref = solve_ivp(lambda t, y: [y[1], F0 - c * y[1] - k * y[0]], (0, T), [0.0, 0.0], t_eval=ts, rtol=1e-10,
                    atol=1e-14).y[0]
    xs = np.array(xs)
    assert np.max(np.abs(xs - ref)) < 0.05 * F0 / k  # within 5 % of the static deflection
    # settled (decay time 2m/c = 0.05 s): at rest the bristles carry the push exactly, F = sigma0 z = F0
    # (x itself ends ~5 % further: the sliding part sigma0 |v| z / g of each swing accumulates)
    assert z_end == pytest.approx(F0 / k, rel=1e-3) and f_end == pytest.approx(F0, rel=1e-3)
