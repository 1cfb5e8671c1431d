"""``mjfriction p0-report``: P0's Fig. 4, the retuned gains and design 2's cases (registered subcommand)."""

from __future__ import annotations

import sys
from pathlib import Path

from .. import registry

__all__ = ["configure", "run"]


def configure(p) -> None:
    p.add_argument("--out", help="output folder (default runs/p0_report)")
    p.add_argument("--quick", action="store_true", help="search g on a 0.05 grid near P0's answers instead of 0.01 over [0.3, 2]")


@registry.command("p0-report", help="P0 servo: exact/over/under compensation, retuned g, design 2's k",
                  description="Run P0's design 1 with exact, over- and under-compensation, search the gain g that "
                  "restores the response (P0: 0.66 and 1.3), and design 2 with k = 150, 180, 250, 750, 1500; write "
                  "the tables (CSV + Markdown beside P0's numbers) and Figs. 4, 6-8.", configure=configure)
def run(args) -> int:
    from .reproduce import reproduce

    out = Path(args.out) if args.out else Path("runs") / "p0_report"
    files = reproduce(out, quick=args.quick, progress=lambda m: print(m, file=sys.stderr, flush=True))
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
