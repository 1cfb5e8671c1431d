"""The shipped actuator descriptions as text: ``mjfriction identify actuators`` and the docs' table."""

from __future__ import annotations

from ..actuators.description import SETTINGS, descriptions_dir, shipped

__all__ = ["actuator_table"]


def _g(v: float) -> str:
    return f"{v:.6g}"


def actuator_table() -> str:
    """Markdown: one row per shipped description, then each one's constants with their units and sources."""
    table = shipped()
    lines = [f"# Actuator descriptions ({descriptions_dir()})", "",
             "| name | actuator | firmware | also named | fit frees |", "|---|---|---|---|---|"]
    for d in table.values():
        also = ", ".join(d.aliases) or "-"
        lines.append(f"| {d.name} | {d.title} | {d.mode} | {also} | {', '.join(d.free)} |")
    lines += ["", "A servo in no table: a description file of your own, `--actuator FILE.toml` "
              "(docs/your-own-servo.md)."]
    for d in table.values():
        lines += ["", f"## {d.name}: {d.title}", "", d.source, "",
                  f"Firmware: `{d.mode}`, {d.sources['firmware.mode']}.", "",
                  "| constant | value | unit | search range | source |", "|---|---|---|---|---|"]
        for k, v in d.values.items():
            rng = d.search.get(k)
            lines.append(f"| {k} | {_g(v)} | {SETTINGS[k][0]} | {f'{_g(rng[0])} - {_g(rng[1])}' if rng else '-'} | "
                         f"{d.source_of(k)} |")
        if d.friction_search:
            lines += ["", "Friction search ranges: " + ", ".join(f"{k} {_g(a)} - {_g(b)}"
                                                                for k, (a, b) in d.friction_search.items())
                      + f" ({d.sources.get('search.friction', '')})"]
    return "\n".join(lines) + "\n"
