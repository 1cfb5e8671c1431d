"""Paper code lives in its paper's package and reaches the generic layers only through the registry.

Mutations caught: a generic module importing a paper package by name (layering broken); a paper report,
metric or subcommand not registered (a sweep's report or metric unknown, `mjfriction crosscheck` gone);
the registry's lazy report names drifting from the reports module.
"""

import ast
from pathlib import Path

import pytest

from mjfriction import registry

SRC = Path(__file__).resolve().parents[2] / "src" / "mjfriction"
GENERIC = [p for p in SRC.rglob("*.py") if "papers" not in p.relative_to(SRC).parts]


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            out.add("." * node.level + (node.module or ""))
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_generic_layers_name_no_paper():
    offenders = {str(p.relative_to(SRC)): sorted(m for m in _imports(p) if ".p1" in m or ".p4" in m or "papers.p" in m)
                 for p in GENERIC}
    assert not {k: v for k, v in offenders.items() if v}
    # and the two imports that ran against the layering are gone: of analysis the scenario reads only its
    # [analysis] settings (analysis/settings.py, which owns them), none of the tools
    assert all(m in ("..analysis.settings", "..analysis.settings.AnalysisSettings")
               for m in _imports(SRC / "run" / "scenario.py") if m == "..analysis" or m.startswith("..analysis."))


def test_papers_register_their_reports_metrics_and_commands():
    from mjfriction.papers.p4.reports import REPORTS

    assert set(registry.reports.names()) == set(REPORTS) | {"p2_tolerance", "p0_map", "p0_map_k"}
    metrics = registry.all_metrics()
    assert {"spring_force_ptp_tail", "mu_hat_final", "fk_hat_final", "fk_fit_window", "omega_mean_window"} <= set(
        metrics
    )
    assert {"crosscheck", "p4-calibrate"} <= set(registry.commands.names())
    assert {"p0-report", "p2-report", "p3-report"} <= set(registry.reproductions.names())


def test_plugin_indexes_are_current():
    """What the registry lists from the plugins' indexes is what the plugins register. Mutations caught: a
    subcommand, report, reproduction or metric added, renamed or reworded in code but not in the index; a
    metric function's ``needs`` dropped from the index (its plugin would never load for a run)."""
    # each index file is its index_text: tests/system/test_generated.py
    registry.load(all_plugins=True)
    listed = registry.command_index()
    assert set(listed) == set(registry.commands) | set(registry.reproductions)
    assert all(listed[n][:2] == (c.help, c.description) for n, c in registry.commands.items())
    assert all(listed[n][:2] == (r.title, r.description) for n, r in registry.reproductions.items())
    assert registry.reproduction_index() == {n: (r.title, r.module) for n, r in sorted(registry.reproductions.items())}
    assert registry.report_names() == sorted(registry.reports)
    indexed = {n for i in registry.indexes().values() for n in (i or {}).get("metrics", {}).get("names", {})}
    assert indexed == set(registry.metrics)
    assert registry.indexes()["p4"]["metrics"]["needs"] == ["/friction/estimate:fk_hat", "/friction/estimate:omega"]


def test_one_door_per_kind_and_one_clash_rule_for_each():
    """Every kind of part is a :class:`~mjfriction.registry.Kind` of registry.KINDS with the same doors
    (``register`` as a call and as a decorator, ``get``, ``names``), one naming rule, and a taken name (an
    alias included, case and '-'/'_' folded for actuators) refused naming both owners (a shipped name is not
    replaced by a lab's file). Mutations caught: a kind's register writing to a side table; a kind without the
    clash rule; an alias not clash-checked; a name outside the rule accepted."""
    import shutil

    import pytest

    from mjfriction.actuators.description import descriptions_dir, find, known

    assert set(registry.KINDS) == {"laws", "plants", "controllers", "observers", "actuators", "metric_families",
                                   "metrics", "reports", "commands", "reproductions", "gym_ids"}
    assert all(isinstance(k, registry.Kind) and registry.KINDS[k.name] is k for k in registry.KINDS.values())
    assert registry.plants.group == "mjfriction.plants" and registry.metrics.group is None
    assert "stribeck" in registry.laws.names() and registry.plants.get("wagon").model_name == "wagon"
    assert "none" in registry.observers and "p1_observer" in registry.gym_ids.names()
    assert "rms_error" in registry.metric_families.names() and "mu_hat_final" in registry.metrics.names()
    known()  # the shipped descriptions enter the registry
    assert registry.actuators.get("sts3215") is find("sts3215") is registry.actuators.get("sts3215v12")
    with pytest.raises(KeyError, match="no friction law 'stribek'; the friction laws: .*stribeck"):
        registry.laws.get("stribek")
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        shutil.copyfile(descriptions_dir() / "sts3215.toml", Path(d) / "mine.toml")
        with pytest.raises(ValueError, match=r"'sts3215' is taken by .*sts3215\.toml; .*mine\.toml needs another"):
            registry.actuators.register(Path(d) / "mine.toml")
        text = (descriptions_dir() / "sts3215.toml").read_text(encoding="utf-8").replace(
            'name = "sts3215"', 'name = "lab_alias_probe"').replace('aliases = ["sts3215v12"]', 'aliases = ["MX-64"]')
        (Path(d) / "alias.toml").write_text(text, encoding="utf-8")
        with pytest.raises(ValueError, match=r"'MX-64' is taken by .*mx64\.toml"):
            registry.actuators.register(Path(d) / "alias.toml")
        assert "lab_alias_probe" not in registry.actuators  # refused whole: no name of it kept
    with pytest.raises(ValueError, match="a report needs a name|a sweep report needs a name"):
        registry.reports.register(lambda rows, sweep, out: {}, name="2bad name")
    with pytest.raises(ValueError, match="no registry kind"):
        registry.load("lawz")


def test_an_actuator_description_of_ones_own_registers_and_is_found_by_name(tmp_path):
    """A lab's description (its own file, name and all) registered is taken by name like a shipped one.
    Mutation caught: find() reading the shipped folder only."""
    from mjfriction.actuators.description import descriptions_dir, find

    text = (descriptions_dir() / "sts3215.toml").read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith(("name ", "name=", "aliases"))]
    (tmp_path / "lab_servo.toml").write_text('name = "lab_servo"\n' + "\n".join(lines) + "\n", encoding="utf-8")
    d = registry.actuators.register(tmp_path / "lab_servo.toml")
    assert find("lab_servo") is d and find("lab-servo") is d and d.name == "lab_servo"


@pytest.mark.slow
def test_a_run_imports_only_the_plugins_whose_parts_it_uses():
    """A run imports a paper package only when it logged what that paper's metrics read: P1's wagon imports
    P1's package, P0's servo and the arm none; the metrics are those of the run before (the summary digests
    of test_determinism hold them bit for bit). Mutation caught: every run importing every paper."""
    import subprocess
    import sys

    probe = ("import sys; from mjfriction import run_scenario; r = run_scenario({name!r}); "
             "print(sorted({{m.split('.')[2] for m in sys.modules if m.startswith('mjfriction.papers.')}})); "
             "print(sorted(k for k in r.summary if k in ('spring_force_ptp_tail', 'mu_hat_final')))")
    for name, papers, metrics in (("p0_design1", [], []), ("arm2_lugre_pd", [], []),
                                  ("p1_observer", ["p1"], ["mu_hat_final", "spring_force_ptp_tail"])):
        out = subprocess.run([sys.executable, "-c", probe.format(name=name)], capture_output=True, text=True,
                             timeout=120, check=True).stdout.splitlines()
        assert out[-2:] == [repr(papers), repr(metrics)], (name, out)


def test_cli_lists_subcommands_without_importing_the_papers():
    """Building the parser (``mjfriction list``, ``--help``) imports no paper package; running one of their
    subcommands imports that paper only. Mutation caught: the parser importing every plugin to list its help."""
    import subprocess
    import sys

    probe = ("import sys; from mjfriction.cli import build_parser; p = build_parser({argv!r}); "
             "print(sorted(m for m in sys.modules if m.startswith('mjfriction.papers.')))")
    for argv, expected in ((["list"], []), (["run", "--help"], []), (["p1-report", "--help"], ["p1"])):
        out = subprocess.run([sys.executable, "-c", probe.format(argv=argv)], capture_output=True, text=True,
                             timeout=120, check=True).stdout
        papers = sorted({m.split(".")[2] for m in eval(out)})  # noqa: S307 - our own printed list
        assert papers == expected, (argv, out)
    help_text = subprocess.run([sys.executable, "-m", "mjfriction", "--help"], capture_output=True, text=True,
                               timeout=120, check=True).stdout
    assert all(name in help_text for name in registry.command_index())


def test_a_taken_report_or_subcommand_name_is_refused_naming_both_owners():
    """One clash rule for every kind: a sweep report or a subcommand under a taken name is refused, naming the
    part that has it and the one that asked (were: overwritten silently). Mutation caught: the name
    overwritten."""
    import pytest

    taken = sorted(registry.reports.names())[0]

    def mine(rows, sweep, out):
        return {}

    with pytest.raises(ValueError, match=rf"'{taken}' is taken by .*; .*mine needs another"):
        registry.reports.register(name=taken)(mine)
    assert registry.reports.get(taken) is not mine
    with pytest.raises(ValueError, match=r"'crosscheck' is taken by mjfriction\.papers\.p4"):
        registry.commands.register(name="crosscheck", help="h", description="d", configure=lambda p: None)(mine)
    assert registry.commands.get("crosscheck").run is not mine


def test_a_part_registers_while_another_thread_loads_a_plugin():
    """A module imported directly by one thread registers its part while another thread holds the loaders'
    lock importing a plugin (registration takes its own short lock, never held while importing: waiting on
    the loaders' lock there could deadlock against Python's import locks). Mutation caught: ``register``
    under the loaders' lock (the thread below waits until the load ends)."""
    import threading

    def mine(rows, sweep, out):
        """A probe report."""
        return {}

    done = threading.Event()

    def register():
        registry.reports.register(mine, name="thread_probe_report")
        done.set()

    with registry._lock:  # a load in progress on this thread
        t = threading.Thread(target=register)
        t.start()
        registered = done.wait(timeout=30)  # microseconds of work; 30 s only bounds a hung thread
    t.join()
    registry.reports.entries.pop("thread_probe_report", None)
    assert registered
