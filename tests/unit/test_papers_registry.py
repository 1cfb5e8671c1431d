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
    assert all(m in (".analysis.settings", ".analysis.settings.AnalysisSettings") for m in _imports(SRC / "scenario.py")
               if m == ".analysis" or m.startswith(".analysis."))


def test_papers_register_their_reports_metrics_and_commands():
    from mjfriction.papers.p4.reports import REPORTS

    assert set(registry.reports()) == set(REPORTS) | {"p2_tolerance", "p0_map", "p0_map_k"}
    metrics = registry.all_metrics()
    assert {"spring_force_ptp_tail", "mu_hat_final", "fk_hat_final", "fk_fit_window", "omega_mean_window"} <= set(metrics)
    assert {"crosscheck", "p0-report", "p2-report", "p3-report"} <= set(registry.commands())
