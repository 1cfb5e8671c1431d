"""Scenario validation, --set overrides, CLI exit codes, README schema in step with the code."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from mjfriction.cli import main
from mjfriction.errors import ConfigError
from mjfriction.paths import scenarios_dir
from mjfriction.reporting.schema_doc import schema_text
from mjfriction.run.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def _is_sweep(p: Path) -> bool:
    return "sweep" in tomllib.loads(p.read_text())


@pytest.mark.parametrize("path", sorted(p for p in scenarios_dir().glob("*.toml") if not _is_sweep(p)),
                         ids=lambda p: p.name)
def test_shipped_scenarios_validate(path):
    sc = load_scenario(path)
    assert sc.info.description


@pytest.mark.parametrize("path", sorted(p for p in scenarios_dir().glob("*.toml") if _is_sweep(p)),
                         ids=lambda p: p.name)
def test_shipped_sweeps_validate(path):
    from mjfriction.sweep import load_sweep

    sw = load_sweep(path)
    assert sw.info.description and len(sw.tasks) > 1 and sw.plots


BAD = [  # (toml text, key named in the error, fragment of the expectation)
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\nmuu=3\n', "friction.muu", "known keys"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[plant]\nmass=-1\n', "plant.mass", "> 0"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[plant]\nmass="heavy"\n', "plant.mass", "a number"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[run]\ncontrol_period=0.0015\n', "run.control_period",
     "whole multiple"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="nope"\n', "friction.law", "one of"),
    ('[scenario]\nmodel="wagon"\n', "friction.law", "true friction law"),
    ('[scenario]\nmodel="tank"\n[friction]\nlaw="tustin"\n', "scenario.model", "registered plant"),
    ('[scenario]\nmodel="nothere.xml"\n[friction]\nlaw="tustin"\n', "scenario.model", "readable MJCF"),
    ('[scenario]\nmodel="./bad.toml"\n[friction]\nlaw="tustin"\n', "scenario.model", "readable MJCF file ("),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[friction.hinge]\nlaw="none"\n', "friction.hinge",
     "frictional joint of the plant: wagon_slide"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[controller]\ntype="computed_torque"\n', "controller.type",
     "'computed_torque' needs the constants 'c1', 'c2', 'c3', 'u_max', which plant 'wagon' does not declare"),
    ('[scenario]\nmodel="dcmotor"\n[friction]\nlaw="lugre"\n[observer]\ntype="friedland_park"\n', "observer.type",
     "'friedland_park' needs the constants 'm', 'k', 'c', 'v1', which plant 'dcmotor' does not declare"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[sensors.z]\nnoise_std=1\n', "sensors.z", "measurable"),
    ('[scenario]\nmodel="wagon"\n[friction]\nlaw="tustin"\n[bogus]\n', "bogus", "sections"),
]


@pytest.mark.parametrize("text,key,expected", BAD)
def test_bad_input_names_file_key_and_expectation(tmp_path, text, key, expected):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_scenario(f)
    msg = str(e.value)
    assert str(f) in msg and f"'{key}'" in msg and expected in msg


def test_override_errors_name_set(scenario_path):
    with pytest.raises(ConfigError, match=r"^--set: key 'plant.stiffness'"):
        load_scenario(scenario_path("p1_pid"), ["plant.stiffness=-3"])
    sc = load_scenario(scenario_path("p1_pid"), ["plant.stiffness=3", "friction.mu=5", "scenario.name=x"])
    assert sc.plant.stiffness == 3.0 and sc.friction["wagon_slide"].mu == 5.0 and sc.info.name == "x"


@pytest.mark.slow
def test_cli_exit_codes_and_nothing_written_on_bad_input(tmp_path, scenario_path, capsys):
    out = tmp_path / "o"
    assert main(["run", str(scenario_path("p1_pid")), "--set", "plant.mass=0", "--out", str(out)]) == 2
    assert not out.exists()
    assert "plant.mass" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "missing.toml")]) == 2
    assert main(["list"]) == 0
    assert "  p1_observer " in capsys.readouterr().out
    assert (
        main(["run", str(scenario_path("p1_pid")), "--set", "run.duration=2.0", "--out", str(out), "--no-progress"])
        == 0
    )
    assert {p.name for p in out.iterdir()} >= {"run.mcap", "run.rrd", "summary.json", "plot.png"}


def test_docs_metrics_page_is_generated_from_the_registry():
    """docs/metrics.md lists every metric a run can report (the generic and the papers'), with its unit and
    window, as the registry has them. Mutation caught: a metric added without its page row, a stale page."""
    from mjfriction import registry
    from mjfriction.reporting.schema_doc import metrics_text

    text = metrics_text()  # the page's section (tests/system/test_generated.py holds it to this)
    assert all(f"| `{name}` |" in text for name in registry.all_metrics())
    assert "| `rms_error` | coordinate unit |" in text and "| `mu_hat_final` | N |" in text


def test_schema_types_an_array_by_its_elements():
    """[plant] track takes joint names: the schema says strings, numbers stay numbers (run.*, controller gains).
    Mutation caught: every array typed "array of numbers" (the issue's report)."""
    text = schema_text()
    assert "| `track` | array of strings |" in text
    assert "| `kp` | array of numbers | `[20.0]` |" in text
    assert "| `replace_model_friction` | true or false |" in text


def test_names_not_paths_run_init_and_list(tmp_path, monkeypatch, capsys):
    """A shipped scenario or sweep runs by its name from any folder; `init` copies one out (a sweep with its base
    scenario) and never overwrites; `list` separates scenarios and sweeps and groups them by paper. Mutation
    caught: a name resolved against the current folder only (was: "expected an existing scenario file")."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", "p1_pid", "--set", "run.duration=0.2", "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    assert (tmp_path / "o" / "run.mcap").exists()
    assert main(["init", "p1_pid", str(tmp_path / "mine.toml")]) == 0
    assert "[scenario]" in (tmp_path / "mine.toml").read_text()
    capsys.readouterr()
    assert main(["init", "p1_pid", str(tmp_path / "mine.toml")]) == 2 and "DEST" in capsys.readouterr().err
    (tmp_path / "sw").mkdir()
    assert main(["init", "p2_tolerance", str(tmp_path / "sw")]) == 0
    assert {p.name for p in (tmp_path / "sw").iterdir()} == {"p2_tolerance.toml", "p2_disturbance.toml"}
    assert main(["init", "no_such_thing"]) == 2
    capsys.readouterr()
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    scen, sweeps = out.split("Sweeps")
    assert "  p2_lqr " in scen and "  p2_tolerance " in sweeps and "  p2_tolerance " not in scen
    assert " P0\n" in scen and " other\n" in scen and scen.index(" P0\n") < scen.index(" P4\n") < scen.index(" other\n")


def test_version():
    """`mjfriction --version` prints the package's version (that of its metadata) and exits 0."""
    from importlib.metadata import version

    r = subprocess.run([sys.executable, "-m", "mjfriction", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == f"mjfriction {version('mjfriction')}"


def test_run_line_says_what_its_times_count(tmp_path, capsys):
    """The final line names the simulation loop's time and the whole command's ("10 s simulated in 2.97 s"
    was printed for a command of 12.9 s). Mutation caught: the loop's time printed as the command's."""
    assert main(["run", "p1_pid", "--set", "run.duration=1.0", "--set", "outputs.rerun=false", "--no-progress",
                 "--out", str(tmp_path / "r")]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    m = re.search(r"1 s simulated in ([0-9.e+-]+) s of simulation loop \(([0-9.e+-]+) s in all", line)
    assert m and float(m.group(1)) <= float(m.group(2)), line


def test_a_run_compiles_its_model_once_and_the_scenario_is_a_plain_value(tmp_path, monkeypatch):
    """Loading and running a scenario (the CLI's ``run``, a sweep's base) compiles the model once: the
    validation's compile checks it (MuJoCo's own checks) and the run is handed that plant, which the scenario
    does not keep (a plain value: equal to a copy, pickled whole; a run of a loaded Scenario compiles its own);
    ``mjfriction run`` checks the output folder once, where it enters. Mutations caught: the run compiling a
    model beside the validation's; a plant kept on the scenario; the runner checking a checked folder again;
    the sweep validating its base twice."""
    import dataclasses
    import pickle

    import mjfriction.paths as paths
    import mjfriction.run.runner as runner
    from mjfriction.plants.base import Plant
    from mjfriction.sweep import load_sweep

    built, checked = [], []
    init, check = Plant.__init__, paths.check_output_dir

    def counting_init(self, *a, **k):
        built.append(type(self).__name__)
        init(self, *a, **k)

    def counting_check(path, key="--out"):
        checked.append(str(path))
        return check(path, key)
    monkeypatch.setattr(Plant, "__init__", counting_init)
    monkeypatch.setattr(paths, "check_output_dir", counting_check)
    res = runner.run_scenario("p1_pid", set={"run.duration": 0.2})
    assert res.ok and built == ["Wagon"]
    built.clear()
    assert main(["run", "p1_pid", "--set", "run.duration=0.2", "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    assert built == ["Wagon"] and checked == [str(tmp_path / "o")]
    built.clear()
    load_sweep("p1_stickslip_map")
    assert built == ["Wagon"]
    built.clear()
    sc = runner.load_scenario("p1_pid", set={"run.duration": 0.2})
    assert pickle.loads(pickle.dumps(sc)) == sc == dataclasses.replace(sc)
    assert not any(isinstance(v, Plant) for v in vars(sc).values())
    assert runner.run_scenario(sc).ok and built == ["Wagon", "Wagon"]  # the load's check, the run's own
    assert runner.run_scenario(res.scenario).data.signals["/state/true"]["x"].tobytes() == \
        res.data.signals["/state/true"]["x"].tobytes()  # a reopened plant runs as a fresh one
    heavier = dataclasses.replace(sc, plant=dataclasses.replace(sc.plant, mass=2.0))
    plant = heavier.build_plant()
    try:
        assert plant.params.mass == 2.0
    finally:
        plant.close()
