"""``mjfriction p2-report``: every P2 reproduction, tables and figures (registered subcommand)."""

from __future__ import annotations

import sys
from pathlib import Path

from .. import registry

__all__ = ["configure", "run"]


def configure(p) -> None:
    p.add_argument("--out", help="output folder (default runs/p2_report)")
    p.add_argument("--quick", action="store_true", help="10 s regulation runs instead of 20 s")


@registry.command("p2-report", help="P2 pendulum: identification, gains, regulation, figures",
                  description="Fit the pendulum to P2's printed A, B; compare the LQR gains with the printed K; "
                  "run the regulation without and with the MD compensator (12-bit + noise, 12-bit, ideal sensors) and the "
                  "printed-K cases; write the tables (CSV + Markdown beside P2's numbers) and Figs. 2, 4, 5, 6-7.",
                  configure=configure)
def run(args) -> int:
    from .reproduce import reproduce

    out = Path(args.out) if args.out else Path("runs") / "p2_report"
    files = reproduce(out, quick=args.quick, progress=lambda m: print(m, file=sys.stderr, flush=True))
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
