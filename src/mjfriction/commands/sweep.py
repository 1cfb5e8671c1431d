"""``mjfriction sweep``: run or resume a sweep, locally or on Ray."""

from __future__ import annotations

import argparse
import sys

from .. import registry
from ._common import plugin_files


def configure_sweep(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction sweep``."""
    p.add_argument("sweep", help="sweep TOML file, or the name of a shipped one (mjfriction list)")
    p.add_argument("--executor", choices=("local", "ray"), default="local",
                    help="local worker processes (default) or Ray (pip install 'mjfriction[ray]')")
    p.add_argument("--address", help="Ray cluster address (default: start a local Ray instance)")
    p.add_argument("--workers", type=int, help="parallel runs (default: all CPUs)")
    p.add_argument("--out", help="output folder (default runs/<sweep name>)")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="override a value of the base scenario; repeatable")
    p.add_argument("--axis", action="append", default=[], metavar="KEY=V1,V2,...",
                    help="the values of the axis of KEY (TOML literals) instead of the file's; repeatable")
    p.add_argument("--limit", type=int, help="run only the first N runs, in the sweep's order (recorded in "
                    "sweep.json; a larger limit later resumes)")
    p.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                    help="a Python file of laws, controllers or observers, imported here and in every worker "
                    "(local or Ray); repeatable")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


@registry.commands.register(name="sweep", help="run a parameter sweep",
                  description=("Run (or resume) a sweep: one run per point of its axes and seed; results.csv (one "
                               "row per run, appended as runs finish), results.parquet, summary.csv/.md and plots "
                               "in the output folder. Rerunning the same command resumes."),
                  configure=configure_sweep, preload=("mjfriction.sweep", "mjfriction.run.runner"))
def cmd_sweep(args) -> int:
    """Run or resume the sweep; one line of counts, the failures after it."""
    from ..paths import resolve_file
    from ..sweep import load_sweep, run_sweep

    sw = load_sweep(resolve_file(args.sweep), args.set, plugins=plugin_files(args.plugin), axes_override=args.axis,
                    limit=args.limit)
    for note in sw.notes:
        print(f"{sw.name}: note: {note}", file=sys.stderr)
    res = run_sweep(sw, executor=args.executor, workers=args.workers, address=args.address, out_dir=args.out,
                    progress=not args.no_progress)
    counts: dict[str, int] = {}
    for r in res.rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    tally = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
    where = f"results in {res.files['results']}" if "results" in res.files else "nothing written"
    print(f"{sw.name}: {len(res.rows)} of {len(sw.tasks)} runs recorded ({tally}); this call ran {res.ran} "
          f"in {res.wall_s:.3g} s, {res.skipped} were already done; {where}")
    for r in res.failed[:5]:
        print(f"  run {r['index']} {r['status']}: {r['message']}", file=sys.stderr)
    if len(res.failed) > 5:
        print(f"  ... {len(res.failed) - 5} more failed runs (see the status column)", file=sys.stderr)
    if res.status != "complete":
        by = f" by {res.stopped_by}" if res.stopped_by else ""
        print(f"{sw.name}: interrupted{by}; run the same command again to resume", file=sys.stderr)
        return 1
    return 0
