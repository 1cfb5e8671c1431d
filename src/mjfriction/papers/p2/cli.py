"""``mjfriction p2-report``: every P2 reproduction, tables and figures (registered subcommand)."""

from __future__ import annotations

from ... import registry

registry.reproductions.register(
    "mjfriction.papers.p2.reproduce", name="p2-report",
    title='P2 pendulum: identification, gains, regulation, figures',
    description=(
                 "Fit the pendulum to P2's printed A, B; compare the LQR gains with the printed K; run the regulation "
                 'without and with the MD compensator (12-bit + noise, 12-bit, ideal sensors) and the printed-K cases;'
                 " write the tables (CSV + Markdown beside P2's numbers) and Figs. 2, 4, 5, 6-7."),
    quick_help="the same as the full form (its runs take seconds)")
