"""``mjfriction p3-report``: every P3 reproduction, tables and figures (registered subcommand)."""

from __future__ import annotations

import sys
from pathlib import Path

from .. import registry

__all__ = ["configure", "run"]


def configure(p) -> None:
    p.add_argument("--out", help="output folder (default runs/p3_report)")
    p.add_argument("--quick", action="store_true", help="a shorter FRF experiment (30 s instead of 120 s)")


@registry.command("p3-report", help="P3 rotor: transfer function vs FRF, SPR region, compensation, chattering",
                  description="Derive eq. (1.2) from the compiled rotor and check it against a simulated FRF; map "
                  "the reduced-order observer's SPR region and simulate points on both sides; compare the pole "
                  "placement with the printed K; run the positioning task without and with compensation and the "
                  "smooth move with quantised, noisy encoders (reduced-order observer, the full-order fix); write "
                  "the tables (CSV + Markdown) and Figs. 4.2, 4.3 and the region.",
                  configure=configure)
def run(args) -> int:
    from .reproduce import reproduce

    out = Path(args.out) if args.out else Path("runs") / "p3_report"
    files = reproduce(out, quick=args.quick, progress=lambda m: print(m, file=sys.stderr, flush=True))
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
