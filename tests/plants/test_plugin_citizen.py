"""The engine plugin as a MuJoCo citizen: what a hand-written MJCF or a viewer's edit can give it.

* every configuration value is checked against the Python parameters' declared ranges, from one declaration
  (``engine/generated/params.h``, written from the classes; a test holds it current): for every law parameter
  and firmware constant with a bound, a value just past it is refused by the Python parameters and by the
  library alike, naming the key, in one message;
* the model is read at each step: a timestep edit steps as a model compiled at that step, a drive's gear edit
  is seen at once, RK4 and a zero friction gear are refused with one warning and no friction, a disabled
  friction group has no force and no state change, a failed rebuild is an error;
* the servo honours a timestep that divides its period and refuses (torque off, one warning) one that does not.
"""

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from mjfriction import params as params_mod
from mjfriction.actuators.firmware import MODE_KEYS
from mjfriction.engine import load_plugin, plugin_config
from mjfriction.engine.export import attach_law, attach_servo
from mjfriction.errors import ConfigError
from mjfriction.export.plugin_tables import KERNELS
from mjfriction.friction import Classical, LuGre
from mjfriction.plants.servo_pendulum import ServoPendulumParams
from mjfriction.registry import laws as LAWS
from mjfriction.registry import load

load_plugin()
load("laws")

SLIDE = """<mujoco><option timestep="{h}"/><worldbody><body name="b"><joint name="x" type="slide" axis="1 0 0"/>
<geom type="box" size=".1 .1 .1" mass="1" contype="0" conaffinity="0"/></body></worldbody>
<actuator><motor name="push" joint="x" gear="1"/></actuator></mujoco>"""


def _past(meta):
    """A value just past the declared lower or upper bound (None where there is none)."""
    if meta.get("min") is not None:
        lo = meta["min"]
        return lo if meta.get("exclusive_min") else math.nextafter(lo, -math.inf)
    if meta.get("max") is not None:
        return math.nextafter(meta["max"], math.inf)
    return None


def _law_cases():
    for name in KERNELS:
        cls = LAWS[name]
        for f in dataclasses.fields(cls):
            meta = f.metadata.get("mjf", {})
            if f.type in ("float", float) and _past(meta) is not None:
                yield name, f.name, _past(meta)
        for lo, hi in getattr(cls, "ordered", ()):
            yield name, (lo, hi), None
    yield "lugre", "sigma0", 1e-320  # a subnormal positive: its reciprocal overflows


def _compile_law(law_name, config):
    spec = mujoco.MjSpec.from_string(SLIDE.format(h=1e-3))
    law = LAWS[law_name]()
    attach_law(spec, "x", law, "x_friction")
    p = spec.plugins[-1]
    p.config = {**dict(p.config), **config}
    return spec.compile()


@pytest.mark.parametrize("law,key,value", list(_law_cases()), ids=lambda x: str(x))
def test_every_law_bound_is_refused_by_python_and_by_the_library(law, key, value):
    """One value past each declared bound (and each ordered pair reversed): the Python parameters refuse it,
    and a hand-written instance with it fails to load with one message naming the key. Mutation caught: a range
    missing in C (sigma0 = 0 or 1e-320, Dahl fc = 0, LuGre sigma2 < 0 injecting energy), a message repeated."""
    cls = LAWS[law]
    if isinstance(key, tuple):  # high below low
        lo, hi = key
        base = cls()
        table = {lo: getattr(base, hi) + 1.0, hi: getattr(base, hi)}
        key, config = lo, {k: repr(float(v)) for k, v in table.items()}
    else:
        table, config = {key: value}, {key: repr(value)}
    with pytest.raises(ConfigError):
        params_mod.build(cls, table, "friction")
    with pytest.raises(ValueError) as e:
        _compile_law(law, config)
    text = str(e.value)
    assert f"key '{key}'" in text and text.count(f"key '{key}'") == 1, text


def _servo_spec(h, period=0.005, **changes):
    spec = mujoco.MjSpec.from_string(SLIDE.format(h=h).replace('<actuator><motor name="push" joint="x" gear="1"/>'
                                                               '</actuator>', ""))
    firmware = ServoPendulumParams(**changes) if changes else ServoPendulumParams()
    attach_servo(spec, "x", firmware, period, "goal", "enable", name="servo")
    return spec


def _servo_cases():
    keys = MODE_KEYS["voltage"]
    for f in dataclasses.fields(ServoPendulumParams):
        if f.name in keys and f.name not in ("vin",) and _past(f.metadata["mjf"]) is not None:
            yield f.name, _past(f.metadata["mjf"])
    yield "vin", 0.0  # the firmware divides by it


@pytest.mark.parametrize("key,value", list(_servo_cases()))
def test_every_firmware_bound_is_refused_by_the_library(key, value):
    """Each voltage-mode constant just past its declared bound (max_duty < 0 ran away to -9.9 rad, goal_rate < 0
    was taken for no limiter): one message naming the key. Mutation caught: a bound not in the table."""
    spec = _servo_spec(1e-3)
    p = spec.plugins[-1]
    p.config = {**dict(p.config), key: repr(value)}
    with pytest.raises(ValueError) as e:
        spec.compile()
    assert str(e.value).count(f"key '{key}'") == 1, str(e.value)


def _lugre_run(h_compiled, h_run, n=2000):
    spec = mujoco.MjSpec.from_string(SLIDE.format(h=h_compiled))
    attach_law(spec, "x", LuGre(sigma0=1e4, sigma1=100.0, fc=5.0, fs=6.0), "x_friction")
    m = spec.compile()
    m.opt.timestep = h_run
    d = mujoco.MjData(m)
    out = []
    for i in range(n):
        d.ctrl[0] = 8.0 * math.sin(2 * math.pi * 0.5 * i * h_run)
        mujoco.mj_step(m, d)
        out.append(d.qpos[0])
    return np.array(out)


def test_a_timestep_edit_steps_as_a_model_compiled_at_that_step():
    """``m.opt.timestep = 0.004`` on a model compiled at 0.001 (a viewer's Physics panel): the LuGre slide's
    trajectory equals the model compiled at 0.004, bit for bit. Before, the plugin kept the compiled step and
    the slide went to |q| = 41 540 m. Mutation caught: a timestep cached at init."""
    np.testing.assert_array_equal(_lugre_run(0.001, 0.004), _lugre_run(0.004, 0.004))


def test_a_drive_gear_edit_is_seen_at_once():
    """A Coulomb joint held against a motor below its level; the motor's gear doubled at run time (still below
    the level): the joint stays exactly still; raised past the level, it slides. Before, the cached gear left it
    creeping (4.5 mm/s). Mutation caught: drive gears cached at init."""
    spec = mujoco.MjSpec.from_string(SLIDE.format(h=1e-3))
    attach_law(spec, "x", Classical(fs_pos=5.0, fs_neg=5.0, fk_pos=4.0, fk_neg=4.0), "x_friction")
    m = spec.compile()
    d = mujoco.MjData(m)
    d.ctrl[0] = 2.0
    for _ in range(100):
        mujoco.mj_step(m, d)
    m.actuator_gear[0, 0] = 2.0  # 4 N, below fs = 5
    for _ in range(1000):
        mujoco.mj_step(m, d)
    assert d.qpos[0] == 0.0 and d.qvel[0] == 0.0
    m.actuator_gear[0, 0] = 3.0  # 6 N: it breaks away
    for _ in range(100):
        mujoco.mj_step(m, d)
    assert d.qvel[0] > 0.0


def test_rk4_and_a_zero_gear_at_run_time_are_refused_with_one_warning_and_no_friction():
    """After ``m.opt.integrator = RK4`` (which the model's compile refuses): one warning, then no friction force
    and no state change while it lasts; the same for a friction actuator's gear set to 0. Mutation caught: an
    RK4 edit passing the compile-time refusal, a warning per step."""
    seen = []
    old = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(seen.append)
    try:
        spec = mujoco.MjSpec.from_string(SLIDE.format(h=1e-3))
        attach_law(spec, "x", LuGre(), "x_friction")
        m = spec.compile()
        d = mujoco.MjData(m)
        d.ctrl[0] = 0.5
        for _ in range(50):
            mujoco.mj_step(m, d)
        z = d.act[0]
        assert d.actuator_force[1] != 0.0
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        for _ in range(50):
            mujoco.mj_step(m, d)
        assert d.actuator_force[1] == 0.0 and d.act[0] == z
        assert sum("RK4" in s for s in seen) == 1
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
        m.actuator_gear[1, 0] = 0.0
        for _ in range(50):
            mujoco.mj_step(m, d)
        assert d.actuator_force[1] == 0.0 and d.act[0] == z
        assert sum("nonzero gear" in s for s in seen) == 1
    finally:
        mujoco.set_mju_user_warning(old)


def test_a_disabled_friction_group_has_no_force_and_no_state_change():
    """The friction actuator in group 3, ``opt.disableactuator = 1 << 3``: its force is 0, its state unchanged,
    the slide moves as the model without friction, bit for bit; the other joint's friction still acts. Before,
    the state stopped and the force did not (the slide settled at 0.0176 m/s). Mutation caught: the disabled
    group ignored by the plugin."""
    two = SLIDE.format(h=1e-3).replace('</body></worldbody>', '</body><body name="c"><joint name="y" type="slide" '
                                       'axis="0 1 0"/><geom type="box" size=".1 .1 .1" mass="1" contype="0" '
                                       'conaffinity="0"/></body></worldbody>').replace(
        '</actuator>', '<motor name="push_y" joint="y"/></actuator>')
    spec = mujoco.MjSpec.from_string(two)
    attach_law(spec, "x", LuGre(), "x_friction").group = 3
    attach_law(spec, "y", LuGre(), "y_friction")
    m = spec.compile()
    m.opt.disableactuator = 1 << 3
    d = mujoco.MjData(m)
    bare = mujoco.MjModel.from_xml_string(SLIDE.format(h=1e-3))
    db = mujoco.MjData(bare)
    for i in range(500):
        d.ctrl[0] = db.ctrl[0] = 3.0 * math.sin(0.01 * i)
        d.ctrl[1] = 3.0
        mujoco.mj_step(m, d)
        mujoco.mj_step(bare, db)
    fx = m.actuator("x_friction").id
    assert d.actuator_force[fx] == 0.0 and d.act[m.actuator_actadr[fx]] == 0.0
    assert d.qpos[0] == db.qpos[0]
    assert d.actuator_force[m.actuator("y_friction").id] != 0.0


def test_a_failed_rebuild_in_a_multi_model_rollout_is_an_error():
    """One MjData stepped with a second model the plugin refuses (RK4): ``mujoco.rollout`` raises, naming the
    reason. Before, the rollout returned with no friction force. Mutation caught: a failed rebuild ignored."""
    from mujoco import rollout

    spec = mujoco.MjSpec.from_string(SLIDE.format(h=1e-3))
    attach_law(spec, "x", LuGre(), "x_friction")
    m1 = spec.compile()
    m2 = spec.compile()
    m2.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    d = mujoco.MjData(m1)
    state = np.zeros((2, mujoco.mj_stateSize(m1, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    with pytest.raises(Exception, match="rebuilt.*RK4"):
        rollout.rollout([m1, m2], d, state, np.ones((2, 10, m1.nu)))


def test_the_servo_honours_a_timestep_that_divides_its_period_and_refuses_one_that_does_not():
    """A 5 ms firmware compiled at 1 ms: at 2.5 ms (2 steps a period) it steps as a model compiled at 2.5 ms,
    bit for bit; at 4 ms one warning and the torque off (the goal no longer drives the joint). Mutation caught:
    the step count cached at init (a 20 ms firmware at 4 ms)."""
    def run(h_compiled, h_run, n=400):
        m = _servo_spec(h_compiled).compile()
        d = mujoco.MjData(m)  # made at the compiled step; the edit comes after, as a viewer's
        m.opt.timestep = h_run
        d.ctrl[:] = [0.2, 1.0]
        q = []
        for _ in range(n):
            mujoco.mj_step(m, d)
            q.append(d.qpos[0])
        return np.array(q), d

    np.testing.assert_array_equal(run(0.001, 0.0025)[0], run(0.0025, 0.0025)[0])
    seen = []
    old = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(seen.append)
    try:
        q, d = run(0.001, 0.004)
    finally:
        mujoco.set_mju_user_warning(old)
    assert np.all(q == 0.0) and np.all(d.actuator_force == 0.0)
    assert sum("firmware period" in s for s in seen) == 1


def test_plugin_config_round_trips_through_the_table():
    """Every law's default configuration (what the exporter writes) loads: the table accepts what the Python
    side declares valid. Mutation caught: a generated bound stricter than the Python one."""
    for name in KERNELS:
        spec = mujoco.MjSpec.from_string(SLIDE.format(h=1e-3))
        attach_law(spec, "x", LAWS[name](), "x_friction")
        mujoco.MjData(spec.compile())
        assert plugin_config(LAWS[name]())["law"] == name


def test_a_friction_gear_edit_is_divided_out_and_a_disabled_servo_has_no_force():
    """A friction actuator's gear set to 2 at run time: the joint still sees the law's force (the actuator's
    force halves), the slide's trajectory unchanged bit for bit. A servo whose goal actuator is in a disabled
    group drives nothing. Mutation caught: the friction doubled by a gear edit, a disabled servo's torque."""
    def slide(gear):
        spec = mujoco.MjSpec.from_string(SLIDE.format(h=1e-3))
        attach_law(spec, "x", LuGre(), "x_friction")
        m = spec.compile()
        d = mujoco.MjData(m)
        m.actuator_gear[1, 0] = gear
        q = []
        for i in range(300):
            d.ctrl[0] = 2.0 * math.sin(0.02 * i)
            mujoco.mj_step(m, d)
            q.append(d.qpos[0])
        return np.array(q), d.actuator_force[1]

    (q1, f1), (q2, f2) = slide(1.0), slide(2.0)
    np.testing.assert_array_equal(q1, q2)
    assert f2 == f1 / 2.0
    spec = _servo_spec(1e-3)
    spec.actuators[0].group = 4
    m = spec.compile()
    m.opt.disableactuator = 1 << 4
    d = mujoco.MjData(m)
    d.ctrl[:] = [0.3, 1.0]
    for _ in range(200):
        mujoco.mj_step(m, d)
    assert d.qpos[0] == 0.0 and d.actuator_force[0] == 0.0
