"""Every model: runs for a second without MuJoCo warnings; every element is named; determinism."""

import mujoco
import numpy as np
import pytest

from mjfriction import run_scenario
from mjfriction.friction import Classical
from mjfriction.paths import models_dir
from mjfriction.plants import MjcfPlant, resolve_model
from mjfriction.registry import plants as PLANTS

MODELS = sorted(p.name for p in models_dir().iterdir() if p.is_dir())


def _plant(name, law=None):
    """The model's plant (a registered class, or the generic MJCF plant), ``law`` on every frictional joint."""
    cls, xml = resolve_model(name, None)
    params = cls.Params()
    joints = cls.declare(params, xml).friction_joints
    law = law or Classical(fs_pos=0.05, fs_neg=0.05, fk_pos=0.03, fk_neg=0.03)  # small against every drive
    return cls(params, {j: law for j in joints}, model=xml)


def test_every_model_folder_has_a_readme_and_runs_on_its_plant_or_the_mjcf_plant():
    """A model folder without a registered plant (arm2) runs on MjcfPlant (the registered plants' folders are
    held by tests/plants/test_conformance.py)."""
    for m in MODELS:
        assert (models_dir() / m / "README.md").is_file()
        assert resolve_model(m, None)[0] is (PLANTS[m] if m in PLANTS else MjcfPlant)


@pytest.mark.parametrize("name", MODELS)
def test_every_model_has_a_dated_changelog(name):
    """Each model's CHANGELOG.md: versions newest first, each ``## X.Y.Z (YYYY-MM-DD)`` with what changed, the
    dates not decreasing with the versions, not in the future. Mutation caught: an entry without its day, a
    version out of order, a model without a changelog."""
    import datetime
    import re

    text = (models_dir() / name / "CHANGELOG.md").read_text(encoding="utf-8")
    heads = re.findall(r"^## (\d+)\.(\d+)\.(\d+) \((\d{4}-\d{2}-\d{2})\)\n\n- \S", text, flags=re.M)
    assert heads and len(heads) == len(re.findall(r"^## ", text, flags=re.M)), f"{name}: every entry dated"
    versions = [tuple(map(int, h[:3])) for h in heads]
    days = [datetime.date.fromisoformat(h[3]) for h in heads]
    assert versions == sorted(versions, reverse=True) and len(set(versions)) == len(versions)
    assert days == sorted(days, reverse=True) and days[0] <= datetime.date.today()


@pytest.mark.parametrize("name", MODELS)
def test_model_runs_one_second_without_warnings(name):
    """Every command at a third of its range for 1 s: the model moves (friction broken away), no MuJoCo
    warning, a finite state. (Mutation caught: a drive that does not reach its joint, a friction that
    never releases; the old form ran the motor with an 8 N·m law it could never break.)"""
    with _plant(name) as plant:
        q0 = plant.data.qpos.copy()
        m = plant.model
        plant.set_command({c.name: float(m.actuator_ctrlrange[m.actuator(c.actuator).id, 1]) / 3
                           if m.actuator_ctrllimited[m.actuator(c.actuator).id] else 0.1
                           for c in plant.contract.commands})
        plant.step(int(1.0 / plant.dt))
        assert plant.warnings() == {}
        assert np.isfinite(plant.data.qpos).all()
        moved = np.abs(plant.data.qpos - q0)
        for j in plant.contract.friction_joints:  # every frictional joint slid
            assert moved[m.jnt_qposadr[m.joint(j).id]] > 1e-3, j
        assert plant.friction_signals()["force"]


@pytest.mark.parametrize("name", MODELS)
def test_every_element_is_named(name):
    with _plant(name) as plant:
        m = plant.model
        for kind, n in [(mujoco.mjtObj.mjOBJ_JOINT, m.njnt), (mujoco.mjtObj.mjOBJ_GEOM, m.ngeom),
                        (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu), (mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor),
                        (mujoco.mjtObj.mjOBJ_TENDON, m.ntendon), (mujoco.mjtObj.mjOBJ_BODY, m.nbody)]:
            for i in range(1 if kind == mujoco.mjtObj.mjOBJ_BODY else 0, n):  # body 0 is the world
                assert mujoco.mj_id2name(m, kind, i), f"unnamed {kind.name} {i} in {name}"


def test_same_seed_same_log_bit_for_bit(scenario_path):
    sets = ["run.duration=5.0", "sensors.x.noise_std=1e-4", "sensors.v.noise_std=1e-3"]
    a = run_scenario(scenario_path("p1_observer"), sets + ["run.seed=3"], write=False)
    b = run_scenario(scenario_path("p1_observer"), sets + ["run.seed=3"], write=False)
    c = run_scenario(scenario_path("p1_observer"), sets + ["run.seed=4"], write=False)
    for topic in a.data.signals:
        for n in a.data.signals[topic]:
            np.testing.assert_array_equal(a.data.signals[topic][n], b.data.signals[topic][n])
    assert not np.array_equal(a.signal("/state/measured", "x"), c.signal("/state/measured", "x"))
