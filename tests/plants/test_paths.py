"""The two friction paths of the plants, the engine plugin (the default) and the Python reference (MuJoCo's user
callbacks, for a law written in Python or ``run.injection = "python"``).

* whole runs of every shipped plant kind, engine against ``run.injection = "python"``, bit for bit;
* a law without a kernel takes the Python path for its model while the others stay on the engine;
* the run's model attachment on both paths (the engine path's carries the plugin elements).
"""

import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.friction import Tustin

# p2_lqr: three coupled frictional joints under gravity, so the stick solve's bias force (Coriolis, gravity)
# is not zero (mutation caught: the Python injection's bias of the wrong sign, which no other run here sees)
RUNS = [("p1_observer", []), ("p1_stickslip_pull", []), ("p4_pid", []), ("arm2_lugre_pd", []),
        ("p1_closed_form", []), ("p1_stickslip_open", []), ("p2_lqr", [])]


@pytest.mark.parametrize("name,extra", RUNS, ids=[f"{n}{'-' + e[0] if e else ''}" for n, e in RUNS])
def test_engine_runs_equal_python_runs_bit_for_bit(scenario_path, name, extra):
    from mjfriction.injection import dispatcher

    out = {}
    for inj in ("python", "native"):  # native: the engine plugin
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


def test_a_law_without_kernel_takes_the_python_path_beside_the_engine():
    """A user's own law (no kernel) makes its model a Python-callback one; a shipped law's model beside it
    stays on the engine, and the two give the same doubles. Mutation caught: a user's law sent to the plugin
    (refused), the callbacks left installed after the last Python model leaves."""
    from dataclasses import dataclass

    from mjfriction.injection import dispatcher
    from mjfriction.plants import Wagon, WagonParams

    @dataclass(frozen=True)
    class MyTustin(Tustin):  # a user's own law: no kernel
        name = "my_tustin"

    with Wagon(WagonParams(), {"wagon_slide": Tustin()}) as a:
        assert a.engine and dispatcher.engine_for(a.model) and dispatcher.mode is None  # no callback needed
        with Wagon(WagonParams(), {"wagon_slide": MyTustin()}) as b:
            assert not b.engine and dispatcher.mode == "python" and dispatcher.engine_for(a.model)
            a.step(2000)
            b.step(2000)
            assert a.data.qpos[0] == b.data.qpos[0] and a.data.qvel[0] == b.data.qvel[0]
            assert abs(a.data.qpos[0]) > 0  # it moved
        assert dispatcher.mode is None
    assert dispatcher.mode is None and not dispatcher._entries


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


def test_the_model_attachment_is_written_on_the_python_path_too(tmp_path):
    """``MjSpec.to_xml`` compiles the spec, which fails while the Python callbacks are installed (a user's law
    without a kernel, or ``run.injection = "python"``): the run's ``model.xml`` attachment is made with the
    callbacks removed; on the engine path it carries the plugin elements (mutation caught: ``mjcf_xml`` without
    ``dispatcher.compiling()``, a traceback at the run's start)."""
    from mjfriction.injection import dispatcher
    from mjfriction.plants import Wagon, WagonParams

    xml = {}
    for native in (True, False):
        with Wagon(WagonParams(), {"wagon_slide": Tustin()}, native=native) as p:
            assert dispatcher.mode == (None if native else "python")
            xml[native] = p.mjcf_xml()
            assert dispatcher.mode == (None if native else "python")  # the callbacks restored
            p.step(10)
    assert "wagon_friction" in xml[False] and 'plugin="mjfriction.friction"' in xml[True]
    assert 'biastype="user"' in xml[False] and 'biastype="user"' not in xml[True]
    r = run_scenario("p1_observer", ["run.duration=0.5", 'run.injection="python"', "outputs.rerun=false",
                                     "outputs.plots=false", "analysis.tail=0.5", "analysis.rms_start=0.0",
                                     "analysis.rms_length=0.0"], out_dir=tmp_path, progress=False)
    assert r.summary["status"] == "ok" and (tmp_path / "run.mcap").stat().st_size > 0


def test_python_path_sees_every_actuator_passive_ones_included():
    """A passive actuator (no control, ``nactuator > nu``: a dcmotor with ``input="none"``, its back-EMF a
    damper) declared after the friction actuator is refused on the Python path as any late drive is (its force
    would be last step's); one declared before it is served and slows the slide. Mutation caught: the drives
    walked over ``range(model.nu)``, which misses the last passive actuator (silently left out)."""
    import mujoco

    from mjfriction.errors import ConfigError
    from mjfriction.friction import Classical
    from mjfriction.injection import FrictionBinding, dispatcher

    law = Classical(fs_pos=10.0, fs_neg=10.0, fk_pos=8.0, fk_neg=8.0)
    body = ('<mujoco><option timestep="1e-3"/><worldbody><body><joint name="x" type="slide" axis="1 0 0"/>'
            '<geom type="box" size=".1 .1 .1" mass="1" contype="0" conaffinity="0"/></body></worldbody>'
            '<actuator>{}</actuator></mujoco>')
    push = '<motor name="push" joint="x"/>'
    friction = ('<general name="friction" joint="x" gaintype="fixed" gainprm="0" biastype="user" dyntype="user" '
                'actdim="1"/>')  # the law's stick state
    damper = '<dcmotor name="damper" joint="x" input="none" motorconst="5 5" resistance="1"/>'  # 25 N s/m

    def moved(xml, force):
        with dispatcher.compiling():
            m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        dispatcher.register(m, [FrictionBinding("friction", "x", law)], data=d)
        try:
            d.ctrl[m.actuator_ctrladr[m.actuator("push").id]] = force
            mujoco.mj_step(m, d, 500)
            return float(d.qpos[0])
        finally:
            dispatcher.unregister(m)

    assert moved(body.format(push + friction), 9.0) == 0.0  # held below Fs
    free, damped = moved(body.format(push + friction), 12.0), moved(body.format(push + damper + friction), 12.0)
    assert free > 0.1 and 0 < damped < 0.5 * free
    with pytest.raises(ConfigError, match="damper"):
        moved(body.format(push + friction + damper), 12.0)
    assert dispatcher.mode is None


def test_python_path_leaves_the_processs_other_callbacks_alone():
    """A run on the Python path installs MuJoCo's two actuator callbacks and removes only those: a user's
    ``mjcb_control`` and the timer MuJoCo's bindings install survive it, and an actuator callback another part of
    the process set is refused, not replaced. Mutations caught: ``mj_resetCallbacks`` on removal (the user's
    callback and ``d.timer`` silently gone), a foreign ``mjcb_act_bias`` overwritten."""
    import mujoco

    from mjfriction.errors import ConfigError
    from mjfriction.injection import dispatcher
    from mjfriction.plants import Wagon, WagonParams

    calls = []
    m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><joint type="slide"/><geom size=".1"/></body>'
                                       '</worldbody></mujoco>')
    d = mujoco.MjData(m)
    try:
        with Wagon(WagonParams(), {"wagon_slide": Tustin()}, native=False) as w:
            assert not w.engine and dispatcher.mode == "python"
            mujoco.set_mjcb_control(lambda m, d: calls.append(1))  # after the compile (MuJoCo calls it there)
            w.step(10)
        calls.clear()
        mujoco.mj_step(m, d, 5)
        assert len(calls) >= 5 and mujoco.get_mjcb_control() is not None
        assert d.timer[mujoco.mjtTimer.mjTIMER_STEP].number == 5  # MuJoCo's own timer still counts
        assert d.timer[mujoco.mjtTimer.mjTIMER_STEP].duration > 0
    finally:
        mujoco.set_mjcb_control(None)
    from mjfriction.injection import FrictionBinding

    with dispatcher.compiling():
        m = mujoco.MjModel.from_xml_string(
            '<mujoco><worldbody><body><joint name="x" type="slide"/><geom size=".1" mass="1"/></body></worldbody>'
            '<actuator><general name="f" joint="x" gainprm="0" biastype="user" dyntype="user" actdim="1"/>'
            '</actuator></mujoco>')
    mujoco.set_mjcb_act_bias(lambda m, d, i: 0.0)
    try:
        with pytest.raises(ConfigError, match="mjcb_act_bias"):
            dispatcher.register(m, [FrictionBinding("f", "x", Tustin())])
        assert not dispatcher._entries and dispatcher.mode is None
    finally:
        mujoco.set_mjcb_act_bias(None)


def test_the_model_is_compiled_once_with_the_ripple_in_its_friction_instance(monkeypatch):
    """P4's motor with its torque ripple on the engine path: one compile of the specification (the ripple
    configured in the friction's plugin instance before it; it compiled twice), the ripple written by that
    instance (no Python step by step), the same doubles as the Python path. Mutation caught: a second compile,
    the ripple left to Python on the engine path, the ripple dropped from the instance."""
    import mujoco

    from mjfriction.friction import LuGre
    from mjfriction.plants import DCMotor, DCMotorParams

    compiles = []
    real = mujoco.MjSpec.compile
    monkeypatch.setattr(mujoco.MjSpec, "compile", lambda self, *a: compiles.append(1) or real(self, *a))
    params = DCMotorParams(ripple_amplitude=0.01, ripple_periods=4.0, ripple_phase=0.3)
    with DCMotor(params, {"rotor_hinge": LuGre()}) as eng:
        assert len(compiles) == 1 and eng.engine and eng.attachment.served == {"rotor_hinge": (0.01, 4.0, 0.3)}
        assert eng.unserved_periodic() == () and not eng._per_step
        cfg = {p.name: dict(zip(p.config[::2], p.config[1::2], strict=True)) if isinstance(p.config, list) else p.config
               for p in eng.spec_copy().plugins}
        assert any("0.01" in str(c) for c in cfg.values()), cfg
        with DCMotor(params, {"rotor_hinge": LuGre()}, native=False) as py:
            assert not py.engine and py.attachment.served == {}
            for p in (eng, py):
                p.set_command({"u": 2.0})
                p.step(500)
            assert eng.data.qpos[0] == py.data.qpos[0] and eng.data.qfrc_applied[0] == py.data.qfrc_applied[0]
            assert eng.data.qfrc_applied[0] != 0.0
