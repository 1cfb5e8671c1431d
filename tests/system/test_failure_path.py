"""One failure path: a run whose part raises or exits ends the same way from the CLI, the API and a sweep.

A user's controller (a plugin file) raises at t = 0.3 s, or calls ``sys.exit(3)``: the log is finished and kept,
``summary.json`` says status ``error`` with the exception, its ``file:line`` and the traceback, the CLI prints its
one status line (no traceback) and exits 1, the API raises ``RunFailed`` with the log's folder, and a sweep's row
carries the message with the ``file:line`` and its ``log_dir``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mjfriction.cli import main
from mjfriction.errors import RunFailed
from mjfriction.run.runner import read_run, run_scenario
from mjfriction.sweep import load_sweep, read_results, run_sweep

PLUGIN = '''
import sys
from dataclasses import dataclass

from mjfriction.plugins import controllers
from mjfriction.controllers.base import Controller
from mjfriction.params import param


@dataclass(frozen=True)
class FailingParams:
    at: float = param(0.3, unit="s", source="test", doc="when it fails", min=0.0)
    how: str = param("raise", unit="-", source="test", doc="raise or exit", choices=("raise", "exit"))


@controllers.register(name="failing", params=FailingParams)
class Failing(Controller):
    def __init__(self, params, constants, period, resolutions=None, input_delay=0.0, contract=None):
        self.p, self.c = params, contract.coordinates[0]
        self.command_units = {self.c.command: contract.command_units[self.c.command]}

    def reset(self):
        pass

    def step(self, t, y, r, estimate):
        if t >= self.p.at:
            if self.p.how == "exit":
                sys.exit(3)
            raise RuntimeError("the part failed")
        return {self.c.command: 0.0}
'''

SCENARIO = '''
[scenario]
name = "failing"
model = "wagon"
[plugins]
files = ["{parts}"]
[run]
duration = 1.0
control_period = 0.01
[friction]
law = "tustin"
[reference]
type = "step"
amplitude = 0.1
[controller]
type = "failing"
how = "{how}"
'''


RAISE_LINE, EXIT_LINE = (PLUGIN.splitlines().index(ln) + 1 for ln in (
    '            raise RuntimeError("the part failed")', "                sys.exit(3)"))


@pytest.fixture(scope="module")
def parts(tmp_path_factory):
    """The plugin file, one for the module (its controller's name is registered once per process)."""
    f = tmp_path_factory.mktemp("plugin") / "parts.py"
    f.write_text(PLUGIN)
    return f


@pytest.fixture
def scenario(tmp_path, parts):
    def write(how="raise"):
        f = tmp_path / f"{how}.toml"
        f.write_text(SCENARIO.format(how=how, parts=parts.as_posix()))
        return f
    return write


@pytest.mark.parametrize("how,what", [("raise", f"RuntimeError: the part failed (parts.py:{RAISE_LINE})"),
                                      ("exit", f"SystemExit: 3 (parts.py:{EXIT_LINE})")])
def test_the_cli_finishes_the_log_and_says_it_in_one_line(tmp_path, scenario, capsys, how, what):
    """Exit 1, one status line naming the exception, its file:line and the log (was: a traceback and exit 1 with
    no summary.json; a sys.exit(3) ended the run silently); summary.json status error with the traceback; the
    MCAP whole up to the failure, its status error. Mutation caught: the summary skipped on an error, the
    exit of a part not caught."""
    out = tmp_path / "out"
    code = main(["run", str(scenario(how)), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and what in err[0] and "log kept in" in err[0] and "Traceback" not in err[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "error" and summary["error"]["where"] == what.split("(")[1].rstrip(")")
    assert "Traceback" in summary["error"]["traceback"]
    data = read_run(out)
    assert data.run["status"] == "error" and 0.25 < data["/state/true"]["t"][-1] < 0.35


@pytest.mark.slow
def test_the_api_raises_with_the_log_and_a_sweep_row_carries_it(tmp_path, scenario):
    """run_scenario raises RunFailed, the part's exception as its cause, the result and log folder attached; a
    sweep over the scenario records each run's error with the file:line and the kept log's folder (was: the
    row said "RuntimeError: ..." without file or line and its log_dir was empty though the log existed)."""
    with pytest.raises(RunFailed) as e:
        run_scenario(scenario(), out=tmp_path / "api")
    assert isinstance(e.value.__cause__, RuntimeError) and e.value.log_dir == tmp_path / "api"
    assert e.value.result.status == "error" and (tmp_path / "api" / "summary.json").is_file()
    s = tmp_path / "s.toml"
    s.write_text(f'[sweep]\nscenario = "{scenario()}"\nmetrics = ["samples"]\nlogs = "all"\n[[axis]]\n'
                 'key = "controller.at"\nvalues = [0.2, 0.4]\n')
    res = run_sweep(load_sweep(s), workers=1, out_dir=tmp_path / "sw", progress=False)
    rows = read_results(tmp_path / "sw")
    assert [r["status"] for r in rows] == ["error", "error"] and res.rows
    for r in rows:
        assert f"parts.py:{RAISE_LINE}" in r["message"] and (Path(r["log_dir"]) / "run.mcap").is_file(), r
