"""Off the shipped path: a user's own model and controller, where a run used to be silently wrong (issue 26)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mjfriction.cli import main
from mjfriction.run.runner import read_run, run_scenario


def _slider(tmp_path, kp: float, ctrlrange: str = 'ctrlrange="-40 40"'):
    xml = tmp_path / "slider.xml"
    xml.write_text('<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
                   '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
                   f'<actuator><motor name="push" joint="s" {ctrlrange}/></actuator></mujoco>')
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nmodel = "slider.xml"\n[run]\nduration = 1.0\n[analysis]\ntail = 0.5\n'
                  '[friction.s]\nlaw = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\nfk_pos = 2.0\nfk_neg = 2.0\n'
                  f'[reference]\ntype = "step"\namplitude = -0.5\n[controller]\ntype = "joint_pd"\nkp = [{kp}]\n'
                  'kd = [40.0]\n')
    return sc


def test_a_saturated_command_is_logged_as_asked_and_as_applied_and_warned(tmp_path, capsys):
    """A PD asking -200 N of a +-40 N actuator: /command keeps what it asked, /command/applied what MuJoCo applied
    (clamped), summary.json gives saturation_fraction.push, and the run's line warns on stderr. Mutations
    caught: the applied group logging the asked value, the fraction counting periods inside the range, no
    warning, limits missing from the MCAP metadata."""
    sc = _slider(tmp_path, kp=400.0)
    out = tmp_path / "o"
    assert main(["run", str(sc), "--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    data = read_run(out)
    asked, applied = data.signals["/command"]["push"], data.signals["/command/applied"]["push"]
    assert asked.min() <= -199.0 and applied.min() == -40.0 and np.all(np.abs(applied) <= 40.0)
    np.testing.assert_array_equal(applied, np.clip(asked, -40.0, 40.0))
    summary = json.loads((out / "summary.json").read_text())
    frac = summary["saturation_fraction.push"]
    assert frac == pytest.approx(float(np.mean(np.abs(asked) >= 40.0)), rel=1e-11) and 0.05 < frac < 1.0
    assert "warning: command 'push' at its actuator's ctrlrange" in err and f"{frac:.1%}" in err
    assert json.loads(data.metadata["plant"]["command_limits_json"]) == {"push": [-40.0, 40.0]}


def test_an_unsaturated_or_unlimited_command_is_not_warned(tmp_path, capsys):
    """The same slider with a gentle PD: a fraction below the threshold and no warning; without ctrlrange, no
    applied group and no fraction (nothing clamps). Mutation caught: a warning on every limited command."""
    res = run_scenario(_slider(tmp_path, kp=20.0), write=False)
    assert res.summary["saturation_fraction.push"] < res.scenario.analysis.saturation_warn
    unlimited = run_scenario(_slider(tmp_path, kp=400.0, ctrlrange=""), write=False)
    assert "/command/applied" not in unlimited.data.signals
    assert not any(k.startswith("saturation_fraction") for k in unlimited.summary)


def _pd(tmp_path, kd: float):
    xml = tmp_path / "slider.xml"
    xml.write_text('<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
                   '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
                   '<actuator><motor name="push" joint="s" ctrlrange="-40 40"/></actuator></mujoco>')
    sc = tmp_path / "pd.toml"
    sc.write_text('[scenario]\nmodel = "slider.xml"\n[run]\nduration = 2.0\ncontrol_period = 0.01\n'
                  '[analysis]\ntail = 1.0\n[friction.s]\nlaw = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\n'
                  'fk_pos = 2.0\nfk_neg = 2.0\n[reference]\ntype = "step"\namplitude = -0.5\n'
                  f'[controller]\ntype = "joint_pd"\nkp = [100.0]\nkd = [{kd}]\n')
    return sc


@pytest.mark.slow
def test_a_chattering_sampled_pd_is_named_in_the_summary_and_warned(tmp_path, capsys):
    """kd T / m = 3 > 2: the sampled PD's velocity loop is unstable and the command flips every period against
    its range (100 sign changes per second at 100 Hz), the velocity swings 0.2 m/s about a step's zero reference
    velocity: summary chatter is true and the run's line says so; the same PD with kd T / m = 0.1 settles
    (chatter false, no warning). Mutations caught: chatter judged on the velocity alone (a stuck joint), on
    the sign changes alone, the flag never set."""
    assert main(["run", str(_pd(tmp_path, 600.0)), "--out", str(tmp_path / "bad"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    s = json.loads((tmp_path / "bad" / "summary.json").read_text())
    assert s["chatter"] is True and s["command_sign_changes_per_s_tail"] > 90.0
    assert s["velocity_ptp_tail"] > 0.1 and s["reference_velocity_ptp_tail"] == 0.0
    assert "chatters over the tail window" in err
    assert main(["run", str(_pd(tmp_path, 20.0)), "--out", str(tmp_path / "good"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    s = json.loads((tmp_path / "good" / "summary.json").read_text())
    assert s["chatter"] is False and "chatters" not in err


PLUGIN = '''
from dataclasses import dataclass

from mjfriction.controllers.joint_pd import JointPD, JointPDParams
from mjfriction.params import param
from mjfriction.plugins import controllers


@dataclass(frozen=True)
class PDCoulombFFParams(JointPDParams):
    fc: float = param(2.0, unit="N", source="the user's estimate", doc="Coulomb feed-forward", min=0.0)


@controllers.register(params=PDCoulombFFParams)
class PDCoulombFF(JointPD):
    name = "pd_coulomb_ff"

    def __init__(self, params, *args, **kw):
        super().__init__(params, *args, **kw)
        self.fc = params.fc

    def step(self, t, y, r, estimate):
        u = super().step(t, y, r, estimate)
        for c in self.coords:
            v = r[c.keys[1]] if r[c.keys[1]] != 0.0 else r[c.keys[0]] - y[c.position]
            u[c.command] += self.fc * ((v > 0) - (v < 0))
        return u
'''


def _user_project(tmp_path, name: str = "pd_coulomb_ff"):
    """A user's folder: a slider model, a scenario, and a file registering the controller ``name`` (distinct per
    test: one process refuses a name registered twice)."""
    (tmp_path / "my_controllers.py").write_text(PLUGIN.replace("pd_coulomb_ff", name))
    (tmp_path / "slider.xml").write_text(
        '<mujoco><worldbody><body name="b"><joint name="s" type="slide" axis="1 0 0"/>'
        '<geom type="box" size="0.1 0.1 0.1" mass="2"/></body></worldbody>'
        '<actuator><motor name="push" joint="s"/></actuator></mujoco>')
    sc = tmp_path / "sc.toml"
    sc.write_text('[scenario]\nmodel = "slider.xml"\n[run]\nduration = 0.5\n[analysis]\ntail = 0.5\n'
                  '[friction.s]\nlaw = "classical"\nfs_pos = 3.0\nfs_neg = 3.0\nfk_pos = 2.0\nfk_neg = 2.0\n'
                  '[reference]\ntype = "sine"\namplitude = 0.1\nfrequency = 1.0\n'
                  '[controller]\ntype = "joint_pd"\nkp = [100.0]\nkd = [20.0]\n')
    return sc


@pytest.mark.slow
def test_a_controller_in_the_users_own_file_runs_by_its_name(tmp_path, capsys):
    """`run --plugin my_controllers.py --set controller.type="pd_coulomb_ff"` and a scenario's [plugins] files
    (relative to the scenario) both run the user's controller and record the file; without it the unknown type
    says how to add one; a plugin file that fails to import is one line naming it. Mutations caught: the CLI
    seeing entry points only, a relative path taken from the working folder, the file not recorded."""
    sc = _user_project(tmp_path)
    ctl = '--set=controller.type="pd_coulomb_ff"'
    assert main(["run", str(sc), ctl, "--out", str(tmp_path / "none"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "pd_coulomb_ff" in err and "--plugin FILE" in err and len(err.strip().splitlines()) == 1
    assert main(["run", str(sc), ctl, "--plugin", str(tmp_path / "my_controllers.py"), "--out",
                 str(tmp_path / "a"), "--no-progress"]) == 0
    resolved = json.loads((tmp_path / "a" / "summary.json").read_text())
    meta = read_run(tmp_path / "a").metadata["scenario"]["resolved_json"]
    assert json.loads(meta)["controller"]["type"] == "pd_coulomb_ff" and resolved["status"] == "ok"
    assert json.loads(meta)["plugins"]["files"] == [str((tmp_path / "my_controllers.py").resolve())]
    own = tmp_path / "own.toml"
    own.write_text(sc.read_text().replace('type = "joint_pd"', 'type = "pd_coulomb_ff"\nfc = 2.5') +
                   '[plugins]\nfiles = ["my_controllers.py"]\n')
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    import os
    cwd = os.getcwd()
    os.chdir(elsewhere)
    try:
        assert main(["run", str(own), "--out", str(tmp_path / "b"), "--no-progress"]) == 0
    finally:
        os.chdir(cwd)
    (tmp_path / "broken.py").write_text("raise RuntimeError('no licence server')\n")
    assert main(["run", str(sc), "--plugin", str(tmp_path / "broken.py"), "--out", str(tmp_path / "c"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "broken.py" in err[0] and "no licence server" in err[0] and "--plugin" in err[0]


def _sweep_users_controller(tmp_path, capsys, name: str, values: str, *executor: str) -> list[str]:
    """`sweep --plugin my_controllers.py` over the controller's own parameter fc; the results' rows."""
    sc = _user_project(tmp_path, name)
    sc.write_text(sc.read_text().replace('type = "joint_pd"', f'type = "{name}"'))
    sweep = tmp_path / "sw.toml"
    sweep.write_text('[sweep]\nscenario = "sc.toml"\nmetrics = ["rms_error"]\n'
                     f'[[axis]]\nkey = "controller.fc"\nvalues = [{values}]\n')
    code = main(["sweep", str(sweep), "--plugin", str(tmp_path / "my_controllers.py"), *executor, "--workers", "2",
                 "--out", str(tmp_path / "o"), "--no-progress"])
    assert code == 0, capsys.readouterr().err
    return (tmp_path / "o" / "results.csv").read_text().strip().splitlines()


@pytest.mark.slow
def test_a_sweep_of_the_users_controller_runs_in_worker_processes(tmp_path, capsys):
    """`sweep --plugin FILE --workers 2`: the spawned workers import the file too (every run ok), and the
    controller's own parameter is an axis. Mutation caught: the plugin loaded in the driver only."""
    rows = _sweep_users_controller(tmp_path, capsys, "pd_coulomb_ff_sweep", "0.0, 1.0, 2.0")
    assert len(rows) == 4 and all(",ok," in r for r in rows[1:])


@pytest.mark.slow
def test_a_sweep_of_the_users_controller_runs_on_ray_workers(tmp_path, capsys):
    """The same sweep on Ray (a local instance): its workers import the plugin file from the resolved scenario.
    Mutation caught: --plugin handed to the local executor only."""
    import ray  # noqa: F401 - installed with the tests (.[test,ray]): an import that fails fails the test
    rows = _sweep_users_controller(tmp_path, capsys, "pd_coulomb_ff_ray", "0.0, 2.0", "--executor", "ray")
    assert len(rows) == 3 and all(",ok," in r for r in rows[1:])


def _run_with_stderr_on(tmp_path, tty: bool) -> str:
    """`mjfriction run p1_pid` (2 s) in a child process, stderr on a pseudo-terminal or a pipe; what it wrote."""
    import fcntl
    import os
    import pty
    import struct
    import subprocess
    import sys
    import termios

    argv = [sys.executable, "-m", "mjfriction", "run", "p1_pid", "--set", "run.duration=2.0", "--set",
            "analysis.tail=2.0", "--set", "outputs.rerun=false", "--set", "outputs.plots=false", "--out",
            str(tmp_path / ("tty" if tty else "pipe"))]
    if not tty:
        return subprocess.run(argv, capture_output=True, text=True, timeout=600).stderr
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal's 100 x 24
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    chunks = []
    while True:  # read until the child closes its end (EOF: EIO on Linux)
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=600)
    os.close(master)
    return b"".join(chunks).decode(errors="replace")


@pytest.mark.slow
def test_a_run_shows_a_bar_on_a_terminal_and_plain_lines_in_a_pipe(tmp_path):
    """On a pseudo-terminal the run draws a bar in place (carriage returns, simulated seconds, a rate and an
    ETA); into a pipe it writes one plain line per tenth of the run and no carriage return. Mutations caught:
    the bar disabled on a terminal (the issue's 28 silent seconds), tqdm's carriage returns in a pipe."""
    on_tty = _run_with_stderr_on(tmp_path, tty=True)
    assert "\r" in on_tty and "s simulated" in on_tty and "%|" in on_tty
    piped = _run_with_stderr_on(tmp_path, tty=False)
    lines = [ln for ln in piped.splitlines() if ln.startswith("p1_pid: ") and "ETA" in ln]
    assert "\r" not in piped and len(lines) == 10
    assert lines[-1].startswith("p1_pid: 100% (2 of 2 s simulated")


def test_init_into_a_folder_that_does_not_exist_yet(tmp_path, monkeypatch, capsys):
    """`init p1_stickslip_map sw/` (and `new/deeper` without a slash) create the folder and put the sweep and its
    base scenario in it (was: a file named sw, the base scenario in the current folder); a .toml name is a file.
    Mutations caught: the trailing slash dropped, the base scenario written beside the current folder."""
    monkeypatch.chdir(tmp_path)
    assert main(["init", "p1_stickslip_map", "sw/"]) == 0
    assert {p.name for p in (tmp_path / "sw").iterdir()} == {"p1_stickslip_map.toml", "p1_stickslip_pull.toml"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sw"]
    assert main(["init", "p1_pid", "new/deeper"]) == 0 and (tmp_path / "new" / "deeper" / "p1_pid.toml").is_file()
    assert main(["init", "p1_pid", "mine.toml"]) == 0 and (tmp_path / "mine.toml").is_file()
    capsys.readouterr()
    assert main(["init", "p1_pid", "missing/mine.toml"]) == 2 and "DEST" in capsys.readouterr().err


def test_small_breakages_out_under_proc_broken_mjcf_misspelt_name(tmp_path, capsys):
    """`--out /proc/x` is one line, exit 2 (was: FileNotFoundError traceback); a broken MJCF names MuJoCo's line
    number (was: "XML parse error 6:"); a misspelt shipped name gets a "did you mean". Mutations caught: the
    mkdir outside the ConfigError, the parser's detail line dropped, the suggestion missing."""
    def one_line(code):
        err = capsys.readouterr().err
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
        return err
    assert "a folder that can be created" in one_line(main(["run", "p1_pid", "--out", "/proc/x", "--no-progress"]))
    (tmp_path / "m.xml").write_text('<mujoco>\n<worldbody>\n<body name="b">\n<joint name="s" type="slide"/>\n'
                                    '<geom type="box" size="0.1 0.1 0.1"\n</body></worldbody></mujoco>\n')
    (tmp_path / "sc.toml").write_text('[scenario]\nmodel = "m.xml"\n[friction]\nlaw = "none"\n')
    assert "at line 5" in one_line(main(["run", str(tmp_path / "sc.toml"), "--out", str(tmp_path / "o")]))
    assert "did you mean 'p1_observer'?" in one_line(main(["run", "p1_observr"]))
    assert not (tmp_path / "o").exists()


def test_summary_metrics_carry_units_and_the_wall_time_reads_as_a_number(tmp_path):
    """summary.json has `units` for every metric it holds, the plant's units filled in (m, m/s, N for the
    wagon's PID); read_run(...).run gives the wall time as a float (MCAP metadata is text by definition).
    Mutations caught: a metric without its unit, "coordinate unit" left unfilled, wall_time_s a string."""
    out = tmp_path / "o"
    assert main(["run", "p1_pid", "--set", "run.duration=1.0", "--set", "analysis.tail=1.0", "--out", str(out),
                 "--no-progress"]) == 0
    s = json.loads((out / "summary.json").read_text())
    u = s["units"]
    assert u["rms_error"] == "m" and u["max_abs_velocity"] == "m/s" and u["command_rms_tail"] == "N"
    assert u["wall_time_s"] == "s" and u["control_energy"] == "N^2·s"
    from mjfriction.registry import all_metrics
    metrics = [k for k in s if k.partition(".")[0] in all_metrics()]
    assert set(u) == set(metrics) and not any("unit" in v for v in u.values())
    run = read_run(out).run
    assert run["status"] == "ok" and isinstance(run["wall_time_s"], float) and run["wall_time_s"] > 0


def test_report_only_adds_a_section_and_keeps_the_others(tmp_path, monkeypatch, capsys):
    """`report --only b` after `report --only a` into the same folder: the page holds both sections, in the
    registry's order (was: only b's); a section done in the other mode is not mixed in. Mutation caught: the
    sections limited to --only's. With a bar, a reproduction shows its stages out of its last run's count
    (stages.json) instead of a line per stage."""
    import sys
    import types

    from mjfriction import registry
    from mjfriction.reporting.report import build_report

    def fake(name):
        mod = types.ModuleType(f"fake_repro_{name}")

        def reproduce(out, quick=False, progress=print):
            progress(f"{name}: stage 1")
            progress(f"{name}: stage 2")
            (out / f"{name}.md").write_text(f"# table of {name}\n\n| x |\n|---|\n| 1 |\n")
            return {"table": out / f"{name}.md"}
        mod.reproduce = reproduce
        sys.modules[mod.__name__] = mod
        return mod.__name__
    repros = {"a-report": ("Section A", fake("a")), "b-report": ("Section B", fake("b")),
              "c-report": ("Section C", fake("c"))}
    monkeypatch.setattr(registry, "reproduction_index", lambda: repros)
    quiet = lambda m: None  # noqa: E731
    build_report(tmp_path, quick=False, only=["c-report"], progress=quiet)  # full mode: not on the quick page
    build_report(tmp_path, quick=True, only=["b-report"], progress=quiet)
    build_report(tmp_path, quick=True, only=["a-report"], progress=quiet)
    page = (tmp_path / "index.html").read_text()
    assert "Section A" in page and "Section B" in page and page.index("Section A") < page.index("Section B")
    assert "Section C" not in page and "table of b" in (tmp_path / "report.md").read_text()
    from mjfriction.reporting.report import terminal_summary

    lines = terminal_summary(tmp_path, "quick").splitlines()  # the terminal's short form, not the tables
    assert [ln.split(":")[0] for ln in lines] == ["a-report", "b-report"]
    assert all("0 of 0 shape criteria passed" in ln for ln in lines)
    assert json.loads((tmp_path / "a-report" / "stages.json").read_text()) == {"quick": 2}
    build_report(tmp_path, quick=True, only=["a-report"], force=True, progress=quiet, bar=True)  # a bar of 2
    err = capsys.readouterr().err
    assert "a-report: 100% (2 of 2 stages" in err and "stage 1" not in err


def test_quick_report_is_checked_against_the_full_forms_numbers(tmp_path, monkeypatch):
    """A reproduction's quick numbers beside its full form's, kept in full_checks.json beside its module
    (write_full_checks, from a full report): within the tolerance each criterion states, or flagged on the
    page and the terminal; a criterion the full form lacks is not counted as within. Mutation caught: the
    tolerance ignored (everything within), the comparison against the quick run's own numbers, a missing full
    value taken as a match, a relative tolerance taken as absolute."""
    import importlib
    import sys

    from mjfriction import registry
    from mjfriction.reporting.report import (
        build_report,
        quick_against_full,
        terminal_summary,
        tolerance_text,
        within_tolerance,
        write_checks,
        write_full_checks,
    )

    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "fake_quick_repro.py").write_text(
        "G = {'full': 0.67, 'quick': 0.67}\n"
        "def reproduce(out, quick=False, progress=print):\n"
        "    from mjfriction.reporting.report import write_checks\n"
        "    checks = [('retuned g', G['quick' if quick else 'full'], 'near 0.66', True, {'abs': 0.005}),\n"
        "              ('energy ratio', 2.0, '>= 4', False)]\n"
        "    if quick:\n"
        "        checks.append(('only in the quick form', 1.0, '-', True))\n"
        "    return {'checks': write_checks(out, checks)}\n")
    monkeypatch.syspath_prepend(str(pkg))
    mod = importlib.import_module("fake_quick_repro")
    monkeypatch.setattr(registry, "reproduction_index", lambda: {"q-report": ("Section Q", "fake_quick_repro")})
    quiet = lambda m: None  # noqa: E731
    out = tmp_path / "report"
    build_report(out, quick=False, progress=quiet)
    assert write_full_checks(out) == [pkg / "full_checks.json"]
    assert [c["measured"] for c in json.loads((pkg / "full_checks.json").read_text())] == [0.67, 2.0]
    mod.G["quick"] = 0.674  # within 0.005 of 0.67
    build_report(out, quick=True, progress=quiet)
    line = terminal_summary(out, "quick")
    assert "2 of 3 within tolerance of the full form (outside or missing: only in the quick form)" in line
    page = (out / "index.html").read_text()
    assert "Quick form against the full form" in page and "no full value" in page and "± 0.005" in page
    mod.G["quick"] = 0.68  # 0.01 off: outside
    build_report(out, quick=True, force=True, progress=quiet)
    assert "1 of 3 within tolerance" in terminal_summary(out, "quick")
    assert "OUTSIDE" in (out / "index.html").read_text()
    sys.modules.pop("fake_quick_repro", None)

    assert within_tolerance(1.0, 1.019, {"rel": 0.02}) and not within_tolerance(1.0, 1.03, {"rel": 0.02})
    assert not within_tolerance(0.5, 0.52, {"rel": 0.02})  # 2 % of 0.52, not 0.02 absolute
    assert within_tolerance(float("nan"), float("nan"), {"abs": 0.1}) and not within_tolerance(1.0, float("nan"),
                                                                                               {"abs": 10.0})
    assert within_tolerance("ok", "ok", {"rel": 1e-6}) and not within_tolerance("ok", "diverged", {"rel": 1.0})
    assert not within_tolerance(True, 1.0, {"abs": 1.0})
    assert tolerance_text({"abs": 0.005}) == "± 0.005" and tolerance_text({"rel": 0.02}) == "± 2 %"
    assert quick_against_full([{"criterion": "a", "measured": 1.0}], [])[0]["within"] is None
    with pytest.raises(ValueError, match="quick tolerance"):
        write_checks(tmp_path, [("a", 1.0, "-", True, {"absolute": 0.1})])
