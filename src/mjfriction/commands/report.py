"""``mjfriction report``: every reproduction into one HTML and Markdown page."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import registry
from ..errors import ConfigError


def configure_report(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction report``."""
    p.add_argument("--quick", action="store_true", help="the short regression forms (minutes)")
    p.add_argument("--out", help="output folder (default runs/report)")
    p.add_argument("--force", action="store_true", help="rerun the reproductions already done")
    p.add_argument("--only", action="append", metavar="NAME", help="only this reproduction (repeatable)")
    p.add_argument("--update-docs", action="store_true",
                   help="then rewrite the docs' generated files, the reproductions' tables quoted from this report "
                        "(mjfriction docs --report DIR), and keep its criteria as what the quick form is checked "
                        "against (full_checks.json)")


@registry.commands.register(name="report", help="rerun every paper's reproductions into one HTML + Markdown page",
                  description=("Rerun every paper's reproductions (with --quick their short forms, minutes) and "
                               "write one static page, index.html and report.md: each table beside the printed "
                               "numbers, each figure with its caption, every shape criterion passed or failed, the "
                               "versions and the wall time. A reproduction already done in the same mode is kept "
                               "(resume); --force reruns it."),
                  configure=configure_report)
def cmd_report(args) -> int:
    """Rerun the reproductions into one HTML and Markdown page (and the docs' tables with --update-docs)."""
    from ..reporting.report import build_report

    out = Path(args.out) if args.out else Path("runs") / "report"
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", "a folder for the report", got=str(out), has_got=True)
    if args.update_docs:
        from ..paths import repo_docs_dir

        docs = repo_docs_dir()
        if docs is None:
            raise ConfigError("--update-docs", "a checkout of mjfriction (its docs/ folder beside src/)")
        if args.quick:
            raise ConfigError("--update-docs", "the full report (the docs quote the full forms), without --quick")
    files = build_report(out, quick=args.quick, force=args.force, only=args.only or None)
    from ..reporting.report import terminal_summary

    print(terminal_summary(out, "quick" if args.quick else "full"))
    print(f"wrote {files['html']} and {files['md']}")
    if args.update_docs:
        from .docs import regenerate

        changed = regenerate(docs, report=out)
        print("updated " + (", ".join(str(p) for p in changed) if changed else "nothing (the docs were current)"))
        from ..reporting.report import write_full_checks

        print("kept the full form's criteria in " + ", ".join(str(p) for p in write_full_checks(out)))
    return 0
