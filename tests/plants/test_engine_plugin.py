"""The engine plugin (mjfriction.engine, ``mjfriction.friction``) against the Python reference.

* the library's law table is the laws': every law with a kernel, its name, number of states and parameter
  names (mutation caught: a parameter out of order, a law missing from the library);
* every law, the plugin's stick solve against :func:`~mjfriction.friction.stick.solve_stick`, bit for bit on
  one joint (held, breakaway, caught, reversing, free laws with state) and at every load of the load-dependent
  law; several coupled joints to 1e-12 relative with the same decisions;
* whole models: a plugin model (the plant's own, its friction actuators turned into plugin actuators) stepped
  beside the plant on the Python reference path (MuJoCo's user callbacks), bit for bit, for every law, and for
  coupled joints with a tendon drive and a Cartesian force; MuJoCo's own machinery sees the law's state (mj_resetData,
  mj_getState/mj_setState, mujoco.rollout on several threads, mjd_transitionFD);
* a wrong configuration is one warning naming the key, and the model does not load.
"""

import ctypes

import mujoco
import numpy as np
import pytest

from mjfriction.engine import laws, library, load_plugin, plugin_config
from mjfriction.engine.export import attach_law, attach_servo, plugin_spec, servo_spec
from mjfriction.friction import Classical, Dahl, Karnopp, LuGre, ModifiedDahl, Stribeck, Tustin, Walrath
from mjfriction.friction.extended import ExtendedFriction
from mjfriction.friction.stick import solve_stick

load_plugin()  # a required part (tools/setup.sh installs a C compiler): a failed build fails here, naming why

H = 1e-3
LAWS = [
    Tustin(), Tustin(alpha0=10.0, mu=2.0, alpha2=50.0, x_stri=0.01),
    Classical(fs_pos=3.0, fs_neg=2.0, fk_pos=2.0, fk_neg=1.5, viscous_pos=0.3, viscous_neg=0.1),
    Stribeck(fs=8.0, fk=4.0, viscous=0.2, v_stribeck=0.005, shape=1.3), Stribeck(),
    Karnopp(fc=4.0, fs=8.0, dv=1e-3, viscous=0.5), Karnopp(fc=4.0, fs=8.0, dv=1e-2, deadbeat=False),
    LuGre(sigma0=1e4, sigma1=100.0, fc=5.0, fs=6.0), LuGre(),
    Dahl(), Dahl(exponent=1.0), Dahl(exponent=0.5, sigma=3e3, fc=2.0),
    ModifiedDahl(), ModifiedDahl(discretisation="paper", eps=1e-5), ModifiedDahl(alpha2=0.3),
    Walrath(), Walrath(omega=0.0, sigma=2.0),
    ExtendedFriction(), ExtendedFriction(friction_stribeck=0.08, load_friction_base=0.2, load_friction_stribeck=0.3,
                                         dtheta_stribeck=0.15, alpha=1.7),
    ExtendedFriction(friction_stribeck=0.08, load_friction_motor=0.29, load_friction_external=0.01,
                     load_friction_motor_stribeck=0.3, load_friction_external_stribeck=0.02,
                     load_friction_motor_quad=0.009, load_friction_external_quad=0.002, directional=True),
]


def _cases(law, rng, n=300):
    for _ in range(n):
        v = float(rng.choice([0.0, 1e-6, -1e-6, 1e-4, -1e-4, 1e-2, -1e-2, 0.3, -2.0])) * float(rng.uniform(0.5, 1.5))
        if law.n_state == 0:
            state = ()
        elif isinstance(law, (Tustin, Classical, Stribeck, ExtendedFriction)):
            state = (float(rng.choice([0.0, 1.0])),)
        else:
            scale = {"lugre": 5e-4, "dahl": 1.0, "modified_dahl": 3.0, "walrath": 0.1}[law.name]
            state = (float(rng.uniform(-scale, scale)),)
        a = float(rng.normal(0.0, 10.0)) * float(rng.choice([1e-3, 1.0, 30.0]))
        w = float(rng.uniform(0.2, 2.0))
        yield v, state, a, w


def _coupled_case(rng, k):
    laws = [LAWS[int(i)] for i in rng.choice([0, 2, 2, 3, 5, 7, 9, 12, 15], size=k)]
    v = [float(rng.choice([0.0, 0.0, 1e-4, -1e-4, 0.05])) for _ in range(k)]
    states = [() if law.n_state == 0 else ((float(rng.choice([0.0, 1.0])),) if law.name in ("tustin", "classical",
              "stribeck") else (float(rng.uniform(-1e-4, 1e-4)),)) for law in laws]
    a = [float(rng.normal(0, 4)) for _ in range(k)]
    L = rng.normal(size=(k, k))
    W = L @ L.T + k * np.eye(k) * 0.5  # symmetric positive definite, coupled
    return laws, v, states, a, W

NPARAM = 16
LOAD_DRIVE, LOAD_EXT = NPARAM - 2, NPARAM - 1


def _row(law) -> tuple[int, np.ndarray]:
    code, _, names = laws()[law.name]
    cfg = plugin_config(law)
    p = np.zeros(NPARAM)
    for k, n in enumerate(names):
        v = cfg[n]
        p[k] = {"true": 1.0, "false": 0.0, "paper": 1.0, "exact": 0.0}.get(v, None) if v in (
            "true", "false", "paper", "exact") else float(v)
    return code, p


def _solve(codes, params, v, states, a, W, h=H):
    lib = library()
    k = len(codes)
    dp = ctypes.POINTER(ctypes.c_double)
    c = np.ascontiguousarray(codes, np.int32)
    P = np.ascontiguousarray(params, float)
    V, S, A, Wm = (np.ascontiguousarray(x, float) for x in (v, states, a, W))
    f, new = np.zeros(k), np.zeros(k)
    rc = lib.mjfriction_solve(ctypes.c_int(k), c.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), P.ctypes.data_as(dp),
                              V.ctypes.data_as(dp), S.ctypes.data_as(dp), A.ctypes.data_as(dp), Wm.ctypes.data_as(dp),
                              ctypes.c_double(h), f.ctypes.data_as(dp), new.ctypes.data_as(dp))
    assert rc == 0
    return f, new


def test_every_shipped_law_with_a_kernel_has_a_bit_for_bit_test_here():
    """Each law of the library's table is among the laws compared bit for bit below (the table itself is held
    to the registered classes by tests/plants/test_conformance.py). Mutation caught: a kernel added without
    its comparison."""
    assert {type(x).name for x in LAWS} == set(laws())


@pytest.mark.parametrize("law", LAWS, ids=lambda x: f"{x.name}")
def test_each_law_in_the_plugin_equals_the_python_law_bit_for_bit(law):
    rng = np.random.default_rng(7)
    code, p = _row(law)
    roles = set()
    for v, state, a, w in _cases(law, rng):
        (f_ref,), (s_ref,) = solve_stick([law], [v], [state], [a], [[w]], H)
        f, s = _solve([code], p[None, :], [v], [state[0] if state else 0.0], [a], [[w]])
        assert f[0] == f_ref, (law, v, state, a, w, f[0], f_ref)
        assert s[0] == (s_ref[0] if s_ref else 0.0), (law, v, state, a, w, s[0], s_ref)
        roles.add(law.role(v, state))
    if law.name in ("tustin", "classical", "stribeck", "extended"):
        assert roles == {"held", "sliding"}


@pytest.mark.parametrize("law", [x for x in LAWS if x.load_dependent])
def test_the_load_dependent_law_in_the_plugin_at_every_load(law):
    rng = np.random.default_rng(11)
    code, p = _row(law)
    for v, state, a, w in _cases(law, rng, n=400):
        td, te = (float(x) for x in rng.normal(0.0, 0.6, size=2) * rng.choice([0.0, 1.0, 1.0], size=2))
        p[LOAD_DRIVE], p[LOAD_EXT] = td, te
        (f_ref,), (s_ref,) = solve_stick([law.loaded(td, te)], [v], [state], [a], [[w]], H)
        f, s = _solve([code], p[None, :], [v], [state[0]], [a], [[w]])
        assert (f[0], s[0]) == (f_ref, s_ref[0]), (law, td, te, v, state, a, w)


@pytest.mark.parametrize("k", [2, 3])
def test_the_coupled_solve_in_the_plugin_equals_the_python_search(k):
    rng = np.random.default_rng(k)
    several_stuck = 0
    for _ in range(400):
        laws_, v, states, a, W = _coupled_case(rng, k)
        f_ref, s_ref = solve_stick(laws_, v, states, a, W, H)
        rows = [_row(x) for x in laws_]
        f, new = _solve([c for c, _ in rows], np.array([p for _, p in rows]), v,
                        [s[0] if s else 0.0 for s in states], a, W)
        np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-9)
        assert list(new) == [s[0] if s else 0.0 for s in s_ref]
        several_stuck += sum(s == (1.0,) for s in s_ref) >= 2
    assert several_stuck > 20


SLIDE = """
<mujoco model="slide">
  <option timestep="0.001" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="cart"><joint name="x" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.1 0.1 0.1" mass="1" contype="0" conaffinity="0"/></body>
  </worldbody>
  <actuator><motor name="push" joint="x"/></actuator>
</mujoco>
"""


def _pair(plant):
    """The plugin model of a plant, with its data at the plant's state."""
    from mjfriction.injection import dispatcher

    with dispatcher.compiling():  # the plant's Python callbacks are installed
        m = plugin_spec(plant).compile()
    d = mujoco.MjData(m)
    src = plant.data
    d.qpos[:], d.qvel[:], d.act[:] = src.qpos, src.qvel, src.act
    return m, d


def _lockstep(plant, m, d, n, drive):
    """Step the plant (dispatcher path) and the plugin model side by side; each step's states and forces."""
    a, b = [], []
    for i in range(n):
        drive(i, plant.data)
        d.ctrl[:] = plant.data.ctrl
        d.xfrc_applied[:] = plant.data.xfrc_applied
        plant.step(1)
        mujoco.mj_step(m, d)
        a.append(np.concatenate([plant.data.qpos, plant.data.qvel, plant.data.act, plant.data.actuator_force]))
        b.append(np.concatenate([d.qpos, d.qvel, d.act, d.actuator_force]))
    return np.array(a), np.array(b)


@pytest.mark.parametrize("law", LAWS, ids=lambda x: f"{x.name}")
def test_a_plugin_model_steps_as_the_plant_bit_for_bit(tmp_path, law):
    """A 1 kg slide pushed back and forth through stick, breakaway and reversals: the plugin model's every
    position, velocity, friction state and actuator force equal the plant's on the Python reference path
    (MuJoCo's user callbacks calling the readable laws).
    Mutation caught: a force assembled in another order, the state written as anything but the rate
    (next - now)/h, a force of the wrong sign."""
    from mjfriction.plants import MjcfParams, MjcfPlant

    path = tmp_path / "slide.xml"
    path.write_text(SLIDE)
    amp = 3.0 * max(float(np.max(np.abs(law.steady(np.array([1e-4, 0.05, 0.5]))))), 1.0)  # beyond breakaway
    with MjcfPlant(MjcfParams(track=("x",)), {"x": law}, physics_dt=H, model=str(path), native=False) as p:
        p.reset()
        m, d = _pair(p)
        ref, got = _lockstep(p, m, d, 3000, lambda i, data: p.set_command({"push": amp * np.sin(0.004 * i)}))
    assert np.ptp(ref[:, 0]) > 1e-4  # it moved
    np.testing.assert_array_equal(got, ref)


def test_coupled_joints_tendon_drive_and_cartesian_force_bit_for_bit(tmp_path):
    """Two nested sliders, both frictional, driven through a tendon, the rider pushed by a Cartesian force:
    the coupled stick solve in the plugin equals the plant's step by step."""
    from test_coupled_stick import NESTED

    from mjfriction.plants import MjcfParams, MjcfPlant

    path = tmp_path / "nested.xml"
    path.write_text(NESTED.format(mA=1.0, mB=2.0, k=40.0))
    law = {"jA": Classical(fs_pos=8.0, fs_neg=8.0, fk_pos=4.0, fk_neg=4.0), "jB": LuGre(fc=3.0, fs=4.0)}
    with MjcfPlant(MjcfParams(track=("jA", "jB")), law, physics_dt=H, model=str(path), native=False) as p:
        p.reset()
        m, d = _pair(p)

        def drive(i, data):
            p.set_command({"push": 12.0 * np.sin(0.004 * i)})
            data.xfrc_applied[2, 0] = 3.0 * np.cos(0.003 * i)
        ref, got = _lockstep(p, m, d, 1500, drive)
    assert np.ptp(ref[:, 1]) > 0.01
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(got[:, 4:6], ref[:, 4:6])  # the friction states: the same decisions


def _lugre_slide():
    spec = mujoco.MjSpec.from_string(SLIDE)
    attach_law(spec, "x", LuGre(sigma0=1e5, sigma1=316.0, sigma2=0.4, fc=8.0, fs=10.0, vs=1e-3), "x_friction")
    return spec.compile()


def test_mujoco_s_own_machinery_sees_the_friction_state():
    """mj_resetData zeroes the bristle state; mj_getState/mj_setState carry it (a restored run continues bit for
    bit); mujoco.rollout on two threads gives the single-thread trajectory; mjd_transitionFD has the state's
    row and column (a LuGre bristle responds to velocity)."""
    from mujoco import rollout

    m = _lugre_slide()
    d = mujoco.MjData(m)
    d.ctrl[0] = 5.0  # below Fs: held by the bristles
    for _ in range(500):
        mujoco.mj_step(m, d)
    assert 0 < d.act[0] < 1e-4 and abs(d.actuator_force[1] + 5.0) < 0.05
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    d.ctrl[0] = 11.0
    for _ in range(300):
        mujoco.mj_step(m, d)
    after = np.concatenate([d.qpos, d.qvel, d.act])
    d2 = mujoco.MjData(m)
    mujoco.mj_setState(m, d2, state, spec)
    d2.ctrl[0] = 11.0
    for _ in range(300):
        mujoco.mj_step(m, d2)
    np.testing.assert_array_equal(np.concatenate([d2.qpos, d2.qvel, d2.act]), after)
    assert after[0] > 0.01  # it broke away above Fs
    mujoco.mj_resetData(m, d)
    assert d.act[0] == 0.0

    n, steps = 6, 400
    init = np.tile(state, (n, 1))
    ctrl = np.zeros((n, steps, m.nu))
    ctrl[:, :, 0] = np.linspace(4.0, 14.0, n)[:, None]
    one, _ = rollout.rollout(m, mujoco.MjData(m), init, ctrl)
    with rollout.Rollout(nthread=2) as r:
        two, _ = r.rollout(m, [mujoco.MjData(m) for _ in range(2)], init, ctrl)
    np.testing.assert_array_equal(one, two)
    moved = np.abs(one[:, -1, 1] - state[1]) > 0.01  # [time, qpos, qvel, act, ...]: qpos
    assert list(moved[[0, 1, 4, 5]]) == [False, False, True, True]  # 4 and 6 N held (Fc 8), 12 and 14 moved (Fs 10)

    A = np.zeros((2 * m.nv + m.na, 2 * m.nv + m.na))
    mujoco.mj_setState(m, d, state, spec)
    mujoco.mjd_transitionFD(m, d, 1e-7, 1, A, None, None, None)
    assert A[2, 2] != 0.0 and A[1, 2] != 0.0  # the bristle state evolves and acts on the velocity


@pytest.mark.parametrize("config,key", [({"law": "coulomb"}, "law"), ({"fs": "x1"}, "fs"), ({"sigma0": ""}, "sigma0"),
                                        ({"mu": "3"}, "mu")])
def test_a_wrong_configuration_is_refused_naming_the_key(config, key):
    """An unknown law, a number that is not one, a missing parameter, a parameter of another law: MuJoCo
    refuses the model, the message names the key."""
    spec = mujoco.MjSpec.from_string(SLIDE)
    attach_law(spec, "x", LuGre(), "x_friction")
    p = spec.plugins[-1]
    cfg = dict(p.config)
    for k, v in config.items():
        if v == "":
            cfg.pop(k)
        else:
            cfg[k] = v
    p.config = cfg
    with pytest.raises(Exception, match=f"key '{key}'"):
        m = spec.compile()
        mujoco.MjData(m)


def test_the_state_dimension_and_joint_are_checked():
    spec = mujoco.MjSpec.from_string(SLIDE)
    a = attach_law(spec, "x", Stribeck(), "x_friction")
    a.actdim = 0
    with pytest.raises(Exception, match="actdim"):
        mujoco.MjData(spec.compile())
    spec = mujoco.MjSpec.from_string(SLIDE)
    attach_law(spec, "x", Karnopp(), "x_friction")
    assert mujoco.MjModel.from_xml_string(spec.to_xml()).na == 0  # Karnopp has no state; the file reads back


def test_an_exported_scenario_runs_in_a_plain_mujoco_program(tmp_path, capsys):
    """`mjfriction export p3_move`: the rotor's model with its two frictional joints as plugin actuators; a
    program that imports only mujoco loads the library by its path, compiles the file and steps it; the
    file's friction is the scenario's (its law and parameters read back from the file). Mutation caught: the
    law's parameters not written, the plugin element missing from the file."""
    import subprocess
    import sys

    from mjfriction.cli import main
    from mjfriction.run.scenario import load_scenario

    out = tmp_path / "rotor.xml"
    assert main(["export", "p3_move", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    code = ("import sys, mujoco, numpy as np; mujoco.mj_loadPluginLibrary(sys.argv[1]); "
            "m = mujoco.MjModel.from_xml_path(sys.argv[2]); d = mujoco.MjData(m); d.ctrl[0] = 0.2; "
            "[mujoco.mj_step(m, d) for _ in range(2000)]; print(m.nplugin, m.na, np.isfinite(d.qpos).all())")
    r = subprocess.run([sys.executable, "-c", code, load_plugin(), str(out)], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    sc = load_scenario("p3_move")
    assert r.stdout.split() == [str(len(sc.friction)), str(sum(x.n_state for x in sc.friction.values())), "True"]
    spec = mujoco.MjSpec.from_file(str(out))
    configs = {p.name: dict(p.config) for p in spec.plugins}
    for joint, law in sc.friction.items():
        assert any(c == plugin_config(law) for c in configs.values()), joint
    with sc.build_plant() as plant:  # the file reads back as the plant's model, to the last bit
        mine = plugin_spec(plant).compile()
    theirs = spec.compile()
    for field in ("body_mass", "body_inertia", "body_pos", "dof_armature", "dof_damping", "jnt_stiffness",
                  "actuator_gainprm", "actuator_gear"):
        np.testing.assert_array_equal(getattr(theirs, field), getattr(mine, field), err_msg=field)
    assert theirs.opt.timestep == mine.opt.timestep


def test_export_of_a_law_written_in_python_is_one_line(tmp_path):
    """In a process of its own (a registered law stays registered): the scenario's law is a user's, which has no
    kernel in the library; one line naming it, exit 2, no file."""
    import subprocess
    import sys

    plugin = tmp_path / "mylaw.py"
    plugin.write_text(
        "from dataclasses import dataclass\nfrom typing import ClassVar\nfrom mjfriction.plugins import laws\n"
        "from mjfriction.friction.base import StaticFrictionLaw\nfrom mjfriction.params import param\n\n"
        "@laws.register\n@dataclass(frozen=True)\nclass CV(StaticFrictionLaw):\n"
        "    name: ClassVar[str] = 'export_test_coulomb'\n"
        "    fc: float = param(5.0, unit='N', source='assumed: an example', doc='Coulomb level', min=0.0)\n"
        "    def slip_force(self, v, s):\n        return self.fc * s\n"
        "    def breakaway(self, s):\n        return self.fc\n")
    out = tmp_path / "x.xml"
    r = subprocess.run([sys.executable, "-m", "mjfriction", "export", "p1_pid", "--plugin", str(plugin), "--set",
                        'friction={law="export_test_coulomb"}', "--out", str(out)], capture_output=True, text=True,
                       timeout=120)
    err = r.stderr
    assert r.returncode == 2 and "export_test_coulomb" in err and "kernel" in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert not out.exists()


SERVO_CASES = [("sts3215", {}), ("sts3215", {"ff_coulomb": 0.05, "ff_viscous": 0.01, "goal_rate": 0.0}),
               ("mx64", {}), ("xl330", {}), ("erob80_100", {}), ("unitree_go1", {})]


@pytest.mark.parametrize("actuator,extra", SERVO_CASES, ids=[f"{a}{'-ff' if e else ''}" for a, e in SERVO_CASES])
def test_the_servo_firmware_plugin_steps_as_the_bench_bit_for_bit(actuator, extra):
    """The servo bench of each firmware mode (voltage with its goal-rate limiter, current limit and a friction
    feed-forward; current PD; torque PD) with BAM's M6-form friction on the shaft: the firmware and the friction
    as plugins (the goal and the enable the only controls, the firmware updating every 4 physics steps) step as
    the plant, which runs the firmware in Python, bit for bit, through goal steps, a sine and a torque-off phase.
    Mutation caught: the held command updated every step, the limiter's clip in another order, the back-EMF
    term without the enable, the update at the end of the period instead of its start."""
    import dataclasses

    from mjfriction.actuators import find
    from mjfriction.friction.extended import ExtendedFriction
    from mjfriction.plants.servo_pendulum import ServoPendulum, ServoPendulumParams

    d_ = find(actuator)
    act = d_.actuator()
    kp = 2.5 / (act.error_gain * act.error_gain_ratio) if act.mode == "voltage" else 20.0  # a duty of 2.5 per rad
    params = ServoPendulumParams(mass=0.5, length=0.15, kp=kp,
                                 vin=act.default_vin or 12.0, mode=act.mode, error_gain=act.error_gain,
                                 error_gain_ratio=act.error_gain_ratio, max_duty=act.max_duty, kt=act.kt, R=act.R,
                                 armature=act.armature, goal_rate=act.goal_rate, current_limit=act.current_limit,
                                 damping=act.default_damping or 0.5, max_current=act.max_current,
                                 max_torque=act.max_torque or 5.0, torque_ratio=act.torque_ratio)
    params = dataclasses.replace(params, **extra)
    law = ExtendedFriction(friction_base=0.05, friction_stribeck=0.03, load_friction_motor=0.05,
                           load_friction_external=0.02, dtheta_stribeck=0.2, directional=True, friction_viscous=0.02)
    h, n = 1e-3, 4
    with ServoPendulum(params, {"shaft": law}, physics_dt=h, native=False) as p:
        p.reset()
        from mjfriction.injection import dispatcher

        with dispatcher.compiling():
            m = servo_spec(p, period=n * h).compile()
        d = mujoco.MjData(m)
        goal, enable = m.actuator("motor").id, m.actuator("emf").id
        ref, got = [], []
        for k in range(600):
            t = k * n * h
            g = (0.8 if t < 0.5 else -0.4) if t < 1.0 else 0.6 * np.sin(4.0 * t)
            e = 0.0 if 1.6 < t < 1.9 else 1.0
            p.set_command({"goal": g, "enable": e})
            p.step(n)
            d.ctrl[goal], d.ctrl[enable] = g, e
            for _ in range(n):
                mujoco.mj_step(m, d)
            ref.append([*p.data.qpos, *p.data.qvel, *p.data.act, *p.data.actuator_force])
            got.append([*d.qpos, *d.qvel, *d.act, *d.actuator_force])
    ref, got = np.array(ref), np.array(got)
    assert np.ptp(ref[:, 0]) > 0.2  # the servo moved the arm (the eRob 80 100:1: 0.29 rad)
    np.testing.assert_array_equal(got, ref)


ARM = """<mujoco model="my_arm"><option timestep="0.001"/>
<worldbody><body name="link"><joint name="elbow" type="hinge" axis="0 1 0"/>
<geom type="capsule" fromto="0 0 0 0 0 -0.15" size="0.01" mass="0.5"/></body></worldbody></mujoco>"""


def test_an_identified_servo_exported_onto_a_user_s_model(tmp_path, capsys):
    """`mjfriction export --params m6.json --model arm.xml --joint elbow --kp 32 --period 0.005`: the shipped M6
    fit of the STS3215 on a user's one-link arm. The file carries the description's firmware constants and the
    fit's (kt, R, goal rate), the fit's friction and its armature; in a plain MuJoCo program the goal control
    drives the arm to a goal of 0.5 rad (a P loop against gravity: within 0.05 rad), and the torque enable off
    lets it fall back. Mutation caught: the fit's constants not written, the enable ignored."""
    import subprocess
    import sys

    from mjfriction.cli import main
    from mjfriction.identification.model import read_model
    from mjfriction.paths import models_dir

    model = tmp_path / "arm.xml"
    model.write_text(ARM)
    params = models_dir() / "servo_pendulum" / "identified" / "m6.json"
    out = tmp_path / "arm_servo.xml"
    assert main(["export", "--params", str(params), "--model", str(model), "--joint", "elbow", "--kp", "32",
                 "--period", "0.005", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "elbow_goal" in text and "armature" in text
    fit = read_model(params)
    spec = mujoco.MjSpec.from_file(str(out))
    cfg = {p.name: dict(p.config) for p in spec.plugins}
    assert cfg["elbow_friction"] == plugin_config(fit.law)
    servo = cfg["elbow_servo"]
    assert (servo["mode"], float(servo["kt"]), float(servo["R"]), float(servo["goal_rate"]), float(servo["kp"])) \
        == ("voltage", fit.actuator.kt, fit.actuator.R, fit.actuator.goal_rate, 32.0)
    assert spec.joint("elbow").armature == fit.actuator.armature
    code = ("import sys, mujoco; mujoco.mj_loadPluginLibrary(sys.argv[1]);"
            " m = mujoco.MjModel.from_xml_path(sys.argv[2]); d = mujoco.MjData(m);"
            " g, e = m.actuator('elbow_goal').id, m.actuator('elbow_enable').id;"
            " d.ctrl[g], d.ctrl[e] = 0.5, 1.0; [mujoco.mj_step(m, d) for _ in range(2000)]; held = d.qpos[0];"
            " d.ctrl[e] = 0.0; [mujoco.mj_step(m, d) for _ in range(2000)]; print(held, d.qpos[0])")
    r = subprocess.run([sys.executable, "-c", code, load_plugin(), str(out)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    held, fallen = (float(x) for x in r.stdout.split())
    assert abs(held - 0.5) < 0.05 and abs(fallen) < 0.25 * abs(held), (held, fallen)


@pytest.mark.parametrize("args,key", [(["--kp", "32"], "--params"), (["--kp", "32", "--period", "0.0045"], "--period"),
                                      (["--kp", "32", "--period", "0.005", "--joint", "knee"], "--joint")])
def test_export_of_a_servo_with_a_missing_or_wrong_option_is_one_line(tmp_path, capsys, args, key):
    from mjfriction.cli import main
    from mjfriction.paths import models_dir

    model = tmp_path / "arm.xml"
    model.write_text(ARM)
    params = models_dir() / "servo_pendulum" / "identified" / "m1.json"
    base = ["export", "--params", str(params), "--model", str(model), "--out", str(tmp_path / "x.xml")]
    if "--joint" not in args:
        base += ["--joint", "elbow"]
    assert main(base + args) == 2
    err = capsys.readouterr().err
    assert f"'{key}'" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "x.xml").exists()


def _serial(m, ctrl, n):
    d = mujoco.MjData(m)
    out = []
    for i in range(n):
        d.ctrl[:] = ctrl[i]
        mujoco.mj_step(m, d)
        out.append(np.concatenate([d.qpos, d.qvel, d.act]))
    return np.array(out)


def test_models_with_different_laws_in_threads_and_in_mujoco_batch_equal_their_serial_runs():
    """Isolation: the plugin keeps its working arrays per MjData and nothing per process, so two models with
    different laws stepped at once in two Python threads, and four simulations in mujoco.batch on two threads,
    each give its serial run bit for bit. Mutation caught: a context shared between models or datas."""
    import threading

    from mujoco import batch

    models = []
    for law in (LuGre(sigma0=1e5, sigma1=316.0, fc=8.0, fs=10.0, vs=1e-3), Stribeck(fs=10.0, fk=8.0)):
        spec = mujoco.MjSpec.from_string(SLIDE)
        attach_law(spec, "x", law, "x_friction")
        models.append(spec.compile())
    n = 1500
    ctrl = [np.stack([12.0 * np.sin(np.arange(n) * 0.004 + k), np.zeros(n)], axis=1) for k in range(4)]
    serial = [_serial(models[k % 2], ctrl[k], n) for k in range(4)]  # even: the LuGre model, odd: the Stribeck
    got = [None, None]

    def run(k):
        got[k] = _serial(models[k], ctrl[k], n)
    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(2):
        np.testing.assert_array_equal(got[k], serial[k])
    b = batch.Batch(models[0], 4, nthread=2)
    b.reset()
    rec = b.rollout(n, control=np.stack(ctrl), control_spec=int(mujoco.mjtState.mjSTATE_CTRL),
                    record=("qpos", "qvel", "act"))
    for k in range(4):  # the batch's model is the first, each simulation with its own pushes
        one = serial[k] if k % 2 == 0 else _serial(models[0], ctrl[k], n)
        np.testing.assert_array_equal(np.concatenate([rec["qpos"][k], rec["qvel"][k], rec["act"][k]], axis=1), one)
    assert np.ptp(serial[0][:, 0]) > 0.01


BLOCK = """<mujoco model="block_on_rail">
  <option timestep="0.001" gravity="2.5 0 -9.5"/>
  <worldbody>
    <body name="block"><joint name="rail" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.05 0.05 0.05" mass="2"/></body>
  </worldbody>
  <actuator><motor name="push" joint="rail"/></actuator>
</mujoco>
"""
BLOCK_SCENARIO = """[scenario]
name = "block"
description = "a block on a tilted rail: 5 N of gravity along it"
model = "block.xml"

[run]
duration = 2.0
physics_dt = 1e-3
control_period = 1e-3
log_period = 1e-3

[friction]
law = "stribeck"
fs = {fs}
fk = {fk}
viscous = 0.1
v_stribeck = 0.01
shape = 2.0

[controller]
type = "none"
"""


@pytest.mark.parametrize("fs,fk,moves", [(6.0, 4.0, False), (4.4, 3.0, True)])
def test_a_user_s_model_exported_runs_as_our_runner_to_the_last_digit(tmp_path, fs, fk, moves):
    """A user's own MJCF (a 2 kg block on a rail, gravity tilted to pull 5 N along it) with Stribeck friction:
    `mjfriction export` of its scenario, stepped by a plain mujoco script (no mjfriction imported), gives the
    runner's logged trajectory to the last digit; with the static level above the pull (6 N) it does not move
    at all, below (4.4 N) it slides. (A 1 kg block of this size would not do: MuJoCo's writer drops a geom's
    mass where it equals the default density's, 1000 kg/m³ x 1 dm³, and the model read back computes its inertia
    along the density's path, 1e-16 apart.) Mutation caught: the exported file's physics rounded, the friction's
    sign reversed."""
    import subprocess
    import sys

    from mjfriction import run_scenario
    from mjfriction.cli import main

    (tmp_path / "block.xml").write_text(BLOCK)
    sc = tmp_path / "block.toml"
    sc.write_text(BLOCK_SCENARIO.format(fs=fs, fk=fk))
    ours = run_scenario(str(sc), write=False, progress=False).signal("/state/true", "rail")
    out = tmp_path / "exported.xml"
    assert main(["export", str(sc), "--out", str(out)]) == 0
    code = ("import sys, mujoco, numpy as np; mujoco.mj_loadPluginLibrary(sys.argv[1]);"
            " m = mujoco.MjModel.from_xml_path(sys.argv[2]); d = mujoco.MjData(m); x = [d.qpos[0]]\n"
            "for _ in range(2000):\n    mujoco.mj_step(m, d); x.append(d.qpos[0])\n"
            "np.save(sys.argv[3], np.array(x))")
    r = subprocess.run([sys.executable, "-c", code, load_plugin(), str(out), str(tmp_path / "x.npy")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    theirs = np.load(tmp_path / "x.npy")
    np.testing.assert_array_equal(theirs, ours)
    assert (np.ptp(ours) > 0.5) if moves else (np.ptp(ours) == 0.0)


def test_controls_and_force_outputs_are_addressed_as_mujoco_addresses_them():
    """A passive actuator (a dcmotor with no input: no control, one force output) declared first shifts every
    later actuator's control address against its id: the servo still reads its own goal and enable and the
    friction writes its own force output, so the arm moves as without it. Mutation caught: ctrl indexed by
    actuator id."""
    import types

    from mjfriction.friction.extended import ExtendedFriction

    firmware = types.SimpleNamespace(mode="voltage", kp=32.0, vin=12.0, error_gain=0.166, error_gain_ratio=1.0,
                                     max_duty=0.97, goal_rate=5.0, kt=3.4, R=7.0, current_limit=0.0, ff_coulomb=0.0,
                                     ff_viscous=0.0)
    runs = []
    for passive in (False, True):
        spec = mujoco.MjSpec.from_string(ARM)
        if passive:  # zero cogging, no LuGre: a force output of exactly 0
            a = spec.add_actuator(name="idle", target="elbow", trntype=mujoco.mjtTrn.mjTRN_JOINT)
            a.set_to_dcmotor(motorconst=[0.0, 0.0], resistance=1.0, ctrlspec=16)
        attach_servo(spec, "elbow", firmware, 0.005, "elbow_goal", "elbow_enable", name="elbow_servo")
        attach_law(spec, "elbow", ExtendedFriction(friction_base=0.05, friction_viscous=0.05), "elbow_friction")
        m = spec.compile()
        assert (m.nu, m.nactuator) == ((3, 4) if passive else (3, 3))
        d = mujoco.MjData(m)
        d.ctrl[m.actuator_ctrladr[m.actuator("elbow_goal").id]] = 0.5
        d.ctrl[m.actuator_ctrladr[m.actuator("elbow_enable").id]] = 1.0
        rows = []
        for _ in range(1500):
            mujoco.mj_step(m, d)
            rows.append([d.qpos[0], d.qvel[0], d.act[0]])
        runs.append(np.array(rows))
    assert abs(runs[0][-1, 0] - 0.5) < 0.05
    np.testing.assert_array_equal(runs[1], runs[0])


SLIDE_SCENARIO = """[scenario]
name = "slide"
description = "a 1 kg slide pushed below its static level"
model = "slide.xml"

[run]
duration = 1.0
physics_dt = 1e-3
control_period = 1e-3
log_period = 1e-3

[friction]
{law}

[controller]
type = "none"
"""


@pytest.mark.parametrize("law,form", [
    ('law = "lugre"\nsigma0 = 1e5\nsigma1 = 316.0\nsigma2 = 0.4\nfc = 8.0\nfs = 10.0\nvs = 0.001', "lugre"),
    ('law = "classical"\nfs_pos = 8.0\nfs_neg = 8.0\nfk_pos = 8.0\nfk_neg = 8.0\nviscous_pos = 0.5\n'
     'viscous_neg = 0.5', "coulomb")])
def test_native_export_writes_mujoco_s_own_friction_and_loses_what_the_docs_say(tmp_path, law, form):
    """`export --native`: LuGre as a passive dcmotor's lugre (sigma2 on the joint's damping), Coulomb-viscous as
    the joint's frictionloss and damping; the file needs no library (no plugin element). Held at 5 N (below the
    8 N level) for 1 s: the plugin's LuGre and MuJoCo's hold to the same bristle displacement within 5 %; the
    plugin's Coulomb holds exactly still, MuJoCo's frictionloss creeps (more than 1 mm/s). Mutation caught: a
    parameter written to the wrong slot, the sigma2 left out."""
    from mjfriction.cli import main

    (tmp_path / "slide.xml").write_text(SLIDE)
    sc = tmp_path / "slide.toml"
    sc.write_text(SLIDE_SCENARIO.format(law=law))
    runs = {}
    for native in (False, True):
        out = tmp_path / f"slide_{native}.xml"
        assert main(["export", str(sc), "--out", str(out), *(["--native"] if native else [])]) == 0
        text = out.read_text()
        assert ("mjfriction.friction" in text) != native
        m = mujoco.MjModel.from_xml_path(str(out))
        assert m.nplugin == (0 if native else 1)
        d = mujoco.MjData(m)
        d.ctrl[0] = 5.0
        for _ in range(1000):
            mujoco.mj_step(m, d)
        runs[native] = (float(d.qpos[0]), float(d.qvel[0]), m)
    m = runs[True][2]
    if form == "lugre":
        assert list(m.actuator_dynprm[1, 5:7]) == [1e5, 316.0] and list(m.actuator_biasprm[1, 3:6]) == [8.0, 10.0,
                                                                                                     1e-3]
        assert m.dof_damping[0] == 0.4
        assert 0 < runs[False][0] and abs(runs[True][0] / runs[False][0] - 1) < 0.05
    else:
        assert m.dof_frictionloss[0] == 8.0 and m.dof_damping[0] == 0.5 and m.nu == 1
        assert runs[False][0] == 0.0 and runs[True][1] > 1e-3


def test_native_export_of_a_law_without_an_equivalent_is_one_line(tmp_path, capsys):
    from mjfriction.cli import main

    out = tmp_path / "x.xml"
    assert main(["export", "p1_pid", "--native", "--out", str(out)]) == 2  # Tustin: no native equivalent
    err = capsys.readouterr().err
    assert "friction.wagon_slide.law" in err and "tustin" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()
