"""``mjfriction p0-report``: P0's Fig. 4, the retuned gains, design 2's cases and the describing function
(registered subcommand)."""

from __future__ import annotations

from ... import registry

registry.reproductions.register(
    "mjfriction.papers.p0.reproduce", name="p0-report",
    title="P0 servo: exact/over/under compensation, retuned g, design 2's k, describing function",
    description=(
                 "Run P0's design 1 with exact, over- and under-compensation, search the gain g that restores the "
                 'response (P0: 0.66 and 1.3), design 2 with k = 150, 180, 250, 750, 1500, and the describing-function'
                 " predictions; write the tables (CSV + Markdown beside P0's numbers), Figs. 4, 6-8 and the Nyquist "
                 'plot.'),
    quick_help="scan g from 0.75 and 1.20 (near P0's answers) instead of from 1; the same g")
