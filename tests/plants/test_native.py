"""The compiled friction path (mjfriction.injection.native) against the Python reference.

* every law, kernel against Python, bit for bit, in stick, slip and the transitions (held, breakaway,
  caught, reversing, free laws with state); mutation caught: any change of a kernel's arithmetic
  (an operand order, a sign, a branch boundary) shows up as a differing double;
* the coupled solve of 2 and 3 joints against the Python general search: the same roles and decisions,
  forces to 1e-12 relative (Numba's LAPACK gesv against NumPy's for the stuck set's system);
* the unsafe module: arrays over MjData memory, mj_solveM and mj_applyFT called from compiled code
  against the bindings' own;
* whole runs of every shipped plant kind, native against ``run.injection = "python"``, bit for bit; a
  law without a kernel makes the dispatcher fall back to Python for every model.
"""

import numpy as np
import pytest

numba = pytest.importorskip("numba")

import mujoco  # noqa: E402

from mjfriction import run_scenario  # noqa: E402
from mjfriction.friction import Classical, Dahl, Karnopp, LuGre, ModifiedDahl, Stribeck, Tustin, Walrath  # noqa: E402
from mjfriction.friction.extended import ExtendedFriction  # noqa: E402
from mjfriction.friction.stick import solve_stick  # noqa: E402
from mjfriction.injection.native import laws as K  # noqa: E402
from mjfriction.injection.native.stick import solve, solve_one  # noqa: E402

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


def test_every_registered_law_is_held_to_its_compiled_kernel_or_runs_on_the_python_path():
    """The registry's conformance test for laws: every registered law with a compiled kernel is among the
    laws compared bit for bit below; one without (a user's) is refused by the kernels' packer, so the
    injection takes the Python path for it (test_a_law_without_kernel_falls_back_to_python_for_every_model).
    Mutation caught: a shipped law registered without a kernel test, a kernel code given to a law it does
    not transcribe."""
    from mjfriction import registry

    covered = {type(x) for x in LAWS}
    for name, cls in registry.LAWS.items():
        if cls in K.CODES:
            assert cls in covered, f"law {name!r} has a kernel but no bit-for-bit test"
            assert K.pack(cls())[0] == K.CODES[cls][0]
        else:
            try:
                law = cls()
            except TypeError:  # a user's law without defaults: nothing to pack
                continue
            with pytest.raises(TypeError):
                K.pack(law)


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


@pytest.mark.parametrize("law", LAWS, ids=[f"{type(x).__name__}{i}" for i, x in enumerate(LAWS)])
def test_each_law_kernel_equals_the_python_law_bit_for_bit(law):
    rng = np.random.default_rng(7)
    code, p = K.pack(law)
    roles = set()
    for v, state, a, w in _cases(law, rng):
        (f_ref,), (s_ref,) = solve_stick([law], [v], [state], [a], [[w]], H)
        f, s = solve_one(code, p, v, state[0] if state else 0.0, a, w, H)
        assert f == f_ref, (law, v, state, a, w, f, f_ref)
        assert s == (s_ref[0] if s_ref else 0.0), (law, v, state, a, w, s, s_ref)
        roles.add(law.role(v, state))
        assert K.ROLES[K.role(code, p, v, state[0] if state else 0.0)] == law.role(v, state)
    if law.name in ("tustin", "classical", "stribeck", "extended"):
        assert roles == {"held", "sliding"}  # both sides of every transition were visited


@pytest.mark.parametrize("law", [x for x in LAWS if x.load_dependent])
def test_load_dependent_kernel_equals_the_python_law_at_every_load(law):
    """A load-dependent law (BAM's M3-M6 forms) at drive and external torques of both signs and either larger:
    the kernel, reading the loads from its parameter row's load slots, gives the Python law's doubles.
    Mutation caught: the loads swapped, a quadratic branch on the wrong comparison, a sign test of the wrong
    torque."""
    rng = np.random.default_rng(11)
    code, p = K.pack(law)
    for v, state, a, w in _cases(law, rng, n=400):
        td, te = (float(x) for x in rng.normal(0.0, 0.6, size=2) * rng.choice([0.0, 1.0, 1.0], size=2))
        p[K.LOAD_DRIVE], p[K.LOAD_EXT] = td, te
        at = law.loaded(td, te)
        (f_ref,), (s_ref,) = solve_stick([at], [v], [state], [a], [[w]], H)
        f, s = solve_one(code, p, v, state[0], a, w, H)
        assert (f, s) == (f_ref, s_ref[0]), (law, td, te, v, state, a, w)
        assert K.hold_limit(code, p, 1.0) == at.hold_limit(1.0)


def _coupled_case(rng, k):
    laws = [LAWS[int(i)] for i in rng.choice([0, 2, 2, 3, 5, 7, 9, 12, 15], size=k)]
    v = [float(rng.choice([0.0, 0.0, 1e-4, -1e-4, 0.05])) for _ in range(k)]
    states = [() if law.n_state == 0 else ((float(rng.choice([0.0, 1.0])),) if law.name in ("tustin", "classical",
              "stribeck") else (float(rng.uniform(-1e-4, 1e-4)),)) for law in laws]
    a = [float(rng.normal(0, 4)) for _ in range(k)]
    L = rng.normal(size=(k, k))
    W = L @ L.T + k * np.eye(k) * 0.5  # symmetric positive definite, coupled
    return laws, v, states, a, W


@pytest.mark.parametrize("k", [2, 3])
def test_coupled_solve_equals_the_python_search(k):
    rng = np.random.default_rng(k)
    several_stuck = 0
    for _ in range(400):
        laws, v, states, a, W = _coupled_case(rng, k)
        f_ref, s_ref = solve_stick(laws, v, states, a, W, H)
        packed = [K.pack(x) for x in laws]
        codes = np.array([c for c, _ in packed], np.int64)
        params = np.array([p for _, p in packed])
        f, new = np.zeros(k), np.zeros(k)
        solve(codes, params, np.array(v), np.array([s[0] if s else 0.0 for s in states]), np.array(a), W, H, f,
              new, False)
        np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-9)
        assert list(new) == [s[0] if s else 0.0 for s in s_ref]  # the same decisions
        several_stuck += sum(s == (1.0,) for s in s_ref) >= 2
    assert several_stuck > 20  # the k x k system was exercised


def test_one_joint_general_flag_takes_the_general_search():
    law = LAWS[2]
    code, p = K.pack(law)
    f, new = np.zeros(1), np.zeros(1)
    solve(np.array([code]), p[None, :], np.array([0.0]), np.array([1.0]), np.array([1.0]), np.array([[1.0]]), H, f,
          new, True)
    (f_ref,), _ = solve_stick([law], [0.0], [(1.0,)], [1.0], [[1.0]], H, general=True)
    assert f[0] == f_ref


def test_memory_helpers_read_and_write_mjdata_and_call_mujoco():
    from numba import njit

    from mjfriction.injection.native.memory import address, as_pointer, f64_array, mj_applyFT, mj_solveM

    xml = """<mujoco><worldbody><body name="a"><joint name="j1" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.05" mass="2"/>
      <body pos="0.5 0 0"><joint type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.4 0 0"
      size="0.04" mass="1"/></body></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qpos[:] = [0.3, -0.7]
    mujoco.mj_forward(m, d)

    @njit
    def go(m_addr, d_addr, qvel_addr, x_addr, y_addr, f_addr, pt_addr, q_addr):
        qv = f64_array(qvel_addr, 2)
        qv[1] = 2.5
        mj_solveM(as_pointer(m_addr), as_pointer(d_addr), as_pointer(x_addr), as_pointer(y_addr), 2)
        mj_applyFT(as_pointer(m_addr), as_pointer(d_addr), as_pointer(f_addr), as_pointer(f_addr + 24),
                   as_pointer(pt_addr), 2, as_pointer(q_addr))
        return qv[0]

    y = np.array([[1.0, 0.0], [0.3, -2.0]])
    x = np.zeros_like(y)
    ft = np.array([1.0, 2.0, -3.0, 0.1, 0.2, 0.3])
    pt = np.array([0.4, 0.1, 0.2])
    q = np.zeros(2)
    assert go(m._address, d._address, address(d.qvel), address(x), address(y), address(ft), address(pt),
              address(q)) == 0.0
    assert d.qvel[1] == 2.5  # written through to MjData
    x_ref = np.zeros_like(y)
    mujoco.mj_solveM(m, d, x_ref, y)
    q_ref = np.zeros(2)
    mujoco.mj_applyFT(m, d, ft[:3], ft[3:], pt, 2, q_ref)
    assert np.array_equal(x, x_ref) and np.array_equal(q, q_ref) and np.any(q != 0)
    with pytest.raises(ValueError):
        address(np.zeros((3, 3))[:, 0])


# p2_lqr: three coupled frictional joints under gravity, so the stick solve's bias force (Coriolis, gravity)
# is not zero (mutation caught: the Python injection's bias of the wrong sign, which no other run here sees)
RUNS = [("p1_observer", []), ("p1_stickslip_pull", []), ("p4_pid", []), ("arm2_lugre_pd", []),
        ("p1_closed_form", []), ("p1_stickslip_open", []), ("p2_lqr", [])]


@pytest.mark.parametrize("name,extra", RUNS, ids=[f"{n}{'-' + e[0] if e else ''}" for n, e in RUNS])
def test_native_runs_equal_python_runs_bit_for_bit(scenario_path, name, extra):
    from mjfriction.injection import dispatcher

    out = {}
    for inj in ("python", "native"):
        short = ["run.duration=3.0", "analysis.tail=3.0", "analysis.rms_start=0.0", "analysis.rms_length=0.0"]
        r = run_scenario(scenario_path(name), [*short, f'run.injection="{inj}"', *extra], write=False,
                         progress=False)
        out[inj] = r.data.signals
    a, b = out["python"], out["native"]
    assert set(a) == set(b)
    for g in a:
        for n in a[g]:
            np.testing.assert_array_equal(a[g][n], b[g][n], err_msg=f"{g}.{n}")
    assert dispatcher.mode is None  # both plants released


def test_xfrc_and_tendon_drives_natively(tmp_path):
    """A Cartesian force (xfrc_applied) on the rider and the tendon drive of the nested sliders: the
    compiled path equals the Python one step by step."""
    from test_coupled_stick import NESTED

    from mjfriction.plants import MjcfParams, MjcfPlant

    path = tmp_path / "nested.xml"
    path.write_text(NESTED.format(mA=1.0, mB=2.0, k=40.0))
    traj = {}
    for native in (False, True):
        law = {"jA": Classical(fs_pos=8.0, fs_neg=8.0, fk_pos=4.0, fk_neg=4.0), "jB": LuGre(fc=3.0, fs=4.0)}
        with MjcfPlant(MjcfParams(track=("jA", "jB")), law, physics_dt=H, model=str(path), native=native) as p:
            from mjfriction.injection import dispatcher
            assert dispatcher.native_for(p.model) == native
            rows = []
            for i in range(1500):
                p.set_command({"push": 12.0 * np.sin(0.004 * i)})
                p.data.xfrc_applied[2, 0] = 3.0 * np.cos(0.003 * i)
                p.step(1)
                rows.append(np.concatenate([p.data.qpos, p.data.qvel, p.data.act, p.data.actuator_force]))
            traj[native] = np.array(rows)
    assert np.ptp(traj[True][:, 2:4]) > 0.01  # it moved
    np.testing.assert_array_equal(traj[True], traj[False])


def test_a_law_without_kernel_falls_back_to_python_for_every_model():
    from dataclasses import dataclass

    from mjfriction.injection import dispatcher
    from mjfriction.plants import Wagon, WagonParams

    @dataclass(frozen=True)
    class MyTustin(Tustin):  # a user's own law: no kernel
        name = "my_tustin"

    with Wagon(WagonParams(), {"wagon_slide": Tustin()}) as a:
        assert dispatcher.mode == "native"
        with Wagon(WagonParams(), {"wagon_slide": MyTustin()}) as b:
            assert dispatcher.mode == "python" and not dispatcher.native_for(a.model)
            a.step(2000)
            b.step(2000)
            assert a.data.qpos[0] == b.data.qpos[0] and a.data.qvel[0] == b.data.qvel[0]
        assert dispatcher.mode == "native"
    assert dispatcher.mode is None


def test_tuned_gains_are_cached_on_disk_and_reported(tmp_path, monkeypatch, scenario_path):
    """The P4 benchmark gains: a miss tunes and writes the cache file, a hit (a fresh process would see the
    same) returns the very same doubles without tuning; the gains reach summary.json and the MCAP metadata.
    Mutation caught: a cache key that leaves out an argument (the second design would be the first's)."""
    import json

    from mjfriction.design.cache import cached_json
    from mjfriction.sinks.mcap_sink import read_mcap

    monkeypatch.setenv("MJFRICTION_CACHE_DIR", str(tmp_path / "cache"))
    calls = []

    def compute(x):
        calls.append(x)
        return {"kp": x * 0.1, "kd": 3.0}

    for x in (1.0, 1.0, 2.0):
        value, path, hit = cached_json("demo", {"x": x}, lambda x=x: compute(x), sources=(__file__,),
                                       versions={"numpy": np.__version__})
        assert value == {"kp": x * 0.1, "kd": 3.0} and path.exists()
    assert calls == [1.0, 2.0]  # the second call of x = 1 was a hit
    monkeypatch.setenv("MJFRICTION_CACHE_DIR", "off")
    assert cached_json("demo", {"x": 1.0}, lambda: compute(1.0), sources=(__file__,), versions={})[2] is False
    monkeypatch.setenv("MJFRICTION_CACHE_DIR", str(tmp_path / "cache"))
    from mjfriction.design.pid_tuning import tune_benchmark

    tune_benchmark.cache_clear()  # the process's own cache would answer before the disk's
    r = run_scenario(scenario_path("p4_pid"), ["run.duration=1.0", "analysis.tail=1.0", "analysis.rms_start=0.0",
                                               "analysis.rms_length=0.0"], out_dir=tmp_path / "run",
                     progress=False)
    gains = json.loads((tmp_path / "run" / "summary.json").read_text())["controller"]
    assert gains["gains"] == "tuned" and gains["kp"] > 0 and gains["kp"] == r.summary["controller"]["kp"]
    assert float(read_mcap(tmp_path / "run" / "run.mcap").metadata["controller"]["kp"]) == gains["kp"]
    assert len(list((tmp_path / "cache" / "p4_benchmark_gains").glob("*.json"))) == 1


def test_compiled_step_response_is_the_interpreted_one_bit_for_bit():
    """The P4 tuner's design-model step response runs compiled by Numba; its interpreted twin (the same
    source, ``py_func``) gives the same doubles for random gains, with and without quantisation, delay and
    saturation. Mutation caught: a rounding that differs (floor(x + 0.5) for Python's half-to-even round),
    a stuck test on |drive| < (not <=) c2*fk."""
    from mjfriction.design.pid_tuning import _step_response

    rng = np.random.default_rng(4)
    for i in range(60):
        args = (rng.uniform(10, 2000), rng.uniform(1, 100), rng.uniform(0, 5000), 1.875, 125.0, 12.5,
                [10.0, 0.5][i % 2], 0.0813, [0.0, 0.02][i % 2], [0.02, 0.01][i % 2], [0.00154, 0.0, 1e-3][i % 3],
                [0.012, 0.0, 0.1][i % 3], 0.25, 1.5, 1e-3, [0.0, 0.5, 1.0][i % 3])
        np.testing.assert_array_equal(_step_response(*args), _step_response.py_func(*args))


def test_stale_kernel_cache_is_dropped_when_a_source_changes(tmp_path):
    """Numba would keep a caller's cached code after an edit of a callee's file; the package's digest
    check empties the cache then. Mutation caught: a digest of one file only, or no check at all."""
    from mjfriction.injection.native import drop_stale_cache

    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    (cache / "a.f-1.py311.nbi").write_text("index")
    assert drop_stale_cache(tmp_path)  # first sight: no digest yet
    (cache / "a.f-1.py311.nbi").write_text("index")
    assert not drop_stale_cache(tmp_path) and (cache / "a.f-1.py311.nbi").exists()  # unchanged sources
    (tmp_path / "b.py").write_text("y = 2\n")  # the callee's file changes
    assert drop_stale_cache(tmp_path) and not (cache / "a.f-1.py311.nbi").exists()


def test_the_model_attachment_is_written_on_the_python_path_too(tmp_path):
    """``MjSpec.to_xml`` compiles the spec, which fails while the Python callbacks are installed (a user's law
    without a kernel, or ``run.injection = "python"``): the run's ``model.xml`` attachment is made with the
    callbacks removed, and is the compiled path's (mutation caught: ``mjcf_xml`` without
    ``dispatcher.compiling()``, a traceback at the run's start)."""
    from mjfriction.injection import dispatcher
    from mjfriction.plants import Wagon, WagonParams

    xml = {}
    for native in (True, False):
        with Wagon(WagonParams(), {"wagon_slide": Tustin()}, native=native) as p:
            assert dispatcher.mode == ("native" if native else "python")
            xml[native] = p.mjcf_xml()
            assert dispatcher.mode == ("native" if native else "python")  # the callbacks restored
            p.step(10)
    assert xml[False] == xml[True] and "wagon_friction" in xml[False]
    r = run_scenario("p1_observer", ["run.duration=0.5", 'run.injection="python"', "outputs.rerun=false",
                                     "outputs.plots=false", "analysis.tail=0.5", "analysis.rms_start=0.0",
                                     "analysis.rms_length=0.0"], out_dir=tmp_path, progress=False)
    assert r.summary["status"] == "ok" and (tmp_path / "run.mcap").stat().st_size > 0
