"""``mjfriction p3-report``: every P3 reproduction, tables and figures (registered subcommand)."""

from __future__ import annotations

from ... import registry

registry.reproductions.register(
    "mjfriction.papers.p3.reproduce", name="p3-report",
    title='P3 rotor: transfer function vs FRF, SPR region, compensation, chattering',
    description=(
                 'Derive eq. (1.2) from the compiled rotor and check it against a simulated FRF; map the reduced-order'
                 " observer's SPR region and simulate points on both sides; compare the pole placement with the "
                 'printed K; run the positioning task without and with compensation and the smooth move with '
                 'quantised, noisy encoders (reduced-order observer, the full-order fix); write the tables (CSV + '
                 'Markdown) and Figs. 4.2, 4.3 and the region.'),
    quick_help="the same as the full form (its runs take seconds)")
