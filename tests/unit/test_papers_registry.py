"""Paper code lives in its paper's package and reaches the generic layers only through the registry.

Mutations caught: a generic module importing a paper package by name (layering broken); a paper report,
metric or subcommand not registered (a sweep's report or metric unknown, `mjfriction crosscheck` gone);
the registry's lazy report names drifting from the reports module.
"""

import ast
from pathlib import Path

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

    assert set(registry.reports()) == set(REPORTS) | {"p2_tolerance", "p0_map", "p0_map_k"}
    metrics = registry.all_metrics()
    assert {"spring_force_ptp_tail", "mu_hat_final", "fk_hat_final", "fk_fit_window", "omega_mean_window"} <= set(
        metrics
    )
    assert {"crosscheck", "p0-report", "p2-report", "p3-report"} <= set(registry.commands())


def test_command_indexes_are_current():
    """Every plugin's commands.toml is what its registrations give (``python -m mjfriction.registry`` rewrites
    them). Mutations caught: a subcommand added, renamed or reworded in code but not in the index the CLI lists."""
    import importlib.util

    for plugin, module in registry._plugins().items():
        text = registry.command_index_text(plugin)
        path = Path(importlib.util.find_spec(module).submodule_search_locations[0]) / registry.COMMAND_INDEX
        if "\n[" in text:
            assert path.is_file() and path.read_text(encoding="utf-8") == text, \
                f"{path} is stale: python -m mjfriction.registry"
    listed = registry.command_index()
    assert set(listed) == set(registry.commands())
    assert all(listed[n][:2] == (c.help, c.description) for n, c in registry.commands().items())


def test_cli_lists_subcommands_without_importing_the_papers():
    """Building the parser (``mjfriction list``, ``--help``) imports no paper package; running one of their
    subcommands imports that paper only. Mutation caught: the parser importing every plugin to list its help."""
    import subprocess
    import sys

    probe = ("import sys; from mjfriction.cli import build_parser; p = build_parser({argv!r}); "
             "print(sorted(m for m in sys.modules if m.startswith('mjfriction.papers.')))")
    for argv, expected in ((["list"], []), (["p1-report", "--help"], ["p1"])):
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

    registry.load()
    taken = sorted(registry.reports())[0]

    def mine(rows, sweep, out):
        return {}

    with pytest.raises(ValueError, match=rf"'{taken}' is taken by .*; .*mine needs another"):
        registry.report(taken)(mine)
    assert registry.reports()[taken] is not mine
    with pytest.raises(ValueError, match=r"'crosscheck' is taken by mjfriction\.papers\.p4"):
        registry.command("crosscheck", "h", "d", lambda p: None)(mine)
    assert registry.commands()["crosscheck"].run is not mine
