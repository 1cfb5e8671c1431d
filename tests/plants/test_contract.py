"""The plant contract: pairing checked before a run, reads limited to what is declared, per-joint sweep keys.

Mutations caught: a controller built on a plant that lacks what it reads (the pairing check off: the run
dies with a KeyError instead of exit 2); a controller or observer reading a signal, reference key or
command it did not declare; a sweep that cannot reach friction.<joint>.<param>.
"""

import mujoco
import numpy as np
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


class _Declared(dict):
    """A mapping that refuses every key outside ``allowed`` (an undeclared read is a contract breach)."""

    def __init__(self, values, allowed, what):
        super().__init__(values)
        self.allowed, self.what = set(allowed), what

    def __getitem__(self, k):
        if k not in self.allowed:
            raise AssertionError(f"read undeclared {self.what} {k!r}")
        return super().__getitem__(k)

    def get(self, k, default=None):
        return self[k] if k in self else default


def _reads_only_declared(sc) -> None:
    """Three control periods of ``sc``'s controller and observer on its plant, every mapping they get refusing
    what they did not declare (as built: a part whose needs follow the plant, such as the state feedback's
    positions, declares them on the instance); the commands are exactly the plant's."""
    from mjfriction.controllers import CONTROLLERS, build_controller
    from mjfriction.observers import build_observer

    plant = sc.build_plant()
    try:
        ctl = build_controller(sc.controller_type, sc.controller, plant, sc.run.control_period)
        obs = build_observer(sc.observer_type, sc.observer, plant, sc.run.control_period)
        assert isinstance(ctl, CONTROLLERS[sc.controller_type][0])
        ccls, ocls = ctl, obs  # the declarations as built
        true = plant.true_state()
        coords = [c for c in sc.contract.coordinates]
        for t in (0.0, 0.02, 0.04):
            r_all = sc.reference(t)
            u_prev = {c.name: 0.0 for c in sc.contract.commands}
            est = None
            if obs is not None:
                used = [c for c in coords if c.name in ocls.needs_coordinates]
                est = obs.update(t, _Declared(true, ocls.needs_signals, "signal"),
                                 _Declared(r_all, [k for c in used for k in c.keys], "reference key"),
                                 _Declared(u_prev, ocls.needs_commands, "command"))
            used = coords if ccls.needs_driven_coordinates else [c for c in coords if c.name in ccls.needs_coordinates]
            signals = set(ccls.needs_signals) | ({s for c in used for s in (c.position, c.velocity)}
                                                 if ccls.needs_driven_coordinates else set())
            u = ctl.step(t, _Declared(true, signals, "signal"),
                         _Declared(r_all, [k for c in used for k in c.keys], "reference key"), est)
            assert set(u) == set(sc.contract.command_units)
            assert all(np.isfinite(v) for v in u.values()), u
            if obs is not None:
                obs.applied(u)
    finally:
        plant.close()


@pytest.mark.parametrize("scenario,overrides", [
    ("p1_observer", []), ("p4_pid", []), ("p4_pid", ["observer.type=aec1"]), ("p4_pid", ["observer.type=aec2"]),
    ("p4_pid", ["observer.type=aec3"])])
def test_controllers_and_observers_read_only_what_they_declare(scenario_path, scenario, overrides):
    _reads_only_declared(load_scenario(scenario_path(scenario), overrides))


def _a_plant_that_offers(section: str, kind: str):
    """The first shipped scenario that, with ``<section>.type = kind``, validates (its plant offers what the
    part declares it needs, the scenario's contract check): the scenario as shipped first, then any."""
    from mjfriction.errors import ConfigError
    from mjfriction.paths import scenarios_dir

    files = [f for f in sorted(scenarios_dir().glob("*.toml")) if "[sweep]" not in f.read_text()]
    uses = [f for f in files if f'type = "{kind}"' in f.read_text()]
    for f in uses + [f for f in files if f not in uses]:
        try:
            return load_scenario(f, [] if f in uses else [f'{section}.type="{kind}"'])
        except ConfigError:
            continue
    return None


def _registered(section: str) -> list[str]:
    from mjfriction import registry

    return [k for k in (registry.CONTROLLERS if section == "controller" else registry.OBSERVERS) if k != "none"]


@pytest.mark.parametrize("section,kind", [(s, k) for s in ("controller", "observer") for k in _registered(s)])
def test_every_registered_controller_and_observer_meets_its_contract_on_a_plant_that_offers_it(section, kind):
    """The registry's conformance test, which every entry gets for free (a user's controller registered in
    the process included): some shipped plant offers what it declares, and on it the part reads only what it
    declares and commands exactly the plant's commands, finite. Mutation caught: a registered part no plant
    can run, one that reads an undeclared signal or returns a command the plant lacks."""
    sc = _a_plant_that_offers(section, kind)
    assert sc is not None, f"no shipped plant offers what {section} {kind!r} declares it needs"
    _reads_only_declared(sc)
