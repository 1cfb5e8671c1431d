"""``mjfriction p1-report``: P1's reproductions in one call (registered subcommand)."""

from ... import registry

registry.reproductions.register(
    "mjfriction.papers.p1.reproduce", name="p1-report",
    title="P1: stick-slip without compensation, none with the friction observer",
    description="Rerun P1's open-loop stick-slip against its closed form and Figs. 5-7 (PID without and with "
    "the Friedland-Park observer); write p1.md/.csv, the figures and the shape criteria.",
    quick_help="the same as the full form (its runs take seconds)")
