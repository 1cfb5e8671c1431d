"""The plant contract: pairing checked before a run, per-joint sweep keys (reads limited to what is declared:
tests/plants/test_conformance.py).

Mutations caught: a controller built on a plant that lacks what it reads (the pairing check off: the run
dies with a KeyError instead of exit 2); a sweep that cannot reach friction.<joint>.<param>.
"""

import mujoco
import pytest

from mjfriction import run_scenario
from mjfriction.cli import main
from mjfriction.errors import ConfigError
from mjfriction.friction import Tustin
from mjfriction.run.scenario import load_scenario


def test_mismatched_controller_exits_2_naming_both_sides(scenario_path, tmp_path, capsys):
    out = tmp_path / "o"
    code = main(["run", str(scenario_path("p1_pid")), "--set", "controller.type=computed_torque", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and not out.exists()
    assert "'computed_torque'" in err and "plant 'wagon'" in err and "Traceback" not in err
    code = main(["run", str(scenario_path("p4_pid")), "--set", "observer.type=friedland_park", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "'friedland_park'" in err and "plant 'dcmotor'" in err and "'m'" in err


def test_sweep_addresses_friction_of_the_joint(tmp_path, scenario_path):
    from mjfriction.sweep import load_sweep

    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nscenario = "{scenario_path("p1_pid")}"\nmetrics = ["rms_error"]\n'
                 '[[axis]]\nkey = "friction.wagon_slide.mu"\nvalues = [3.0, 4.0]\n')
    assert len(load_sweep(f).tasks) == 2
    f.write_text(f'[sweep]\nscenario = "{scenario_path("p1_pid")}"\nmetrics = ["rms_error"]\n'
                 '[[axis]]\nkey = "friction.nojoint.mu"\nvalues = [3.0, 4.0]\n')
    with pytest.raises(ConfigError, match="axis\\[0\\].key"):
        load_sweep(f)


def test_friction_table_of_one_joint(scenario_path):
    # [friction.<joint>] without a law changes the common law's parameters; law = "none" removes the
    # joint's friction actuator (and its signals).
    sc = load_scenario(scenario_path("p1_pid"), ["friction.wagon_slide.mu=5.0"])
    assert isinstance(sc.friction["wagon_slide"], Tustin) and sc.friction["wagon_slide"].mu == 5.0
    assert sc.friction["wagon_slide"].alpha0 == load_scenario(scenario_path("p1_pid")).friction["wagon_slide"].alpha0
    from mjfriction.run.scenario import validate_raw

    base = load_scenario(scenario_path("p1_pid"), ["run.duration=0.1"])
    sc = validate_raw({**base.raw, "friction": {"law": "none"}}, base.path)
    assert sc.friction == {"wagon_slide": None}
    plant = sc.build_plant()
    try:
        names = [mujoco.mj_id2name(plant.model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(plant.model.nu)]
        assert names == ["wagon_force"]
    finally:
        plant.close()
    res = run_scenario(sc, write=False)
    assert res.ok and "/friction/true" not in res.data.signals
