"""Friction laws, one per module, and the registry that builds them from a scenario.

Each law class says what it is (``summary``) and where it comes from (``source``); :func:`law_table` is the
table of every registered law (``docs/friction-laws.md``, tested against it).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ConfigError, close_names
from ..params import as_dict, build
from .base import SLIP, STICK, FrictionLaw, StaticFrictionLaw, StickContext
from .classical import Classical
from .dahl import Dahl
from .extended import ExtendedFriction
from .karnopp import Karnopp
from .lugre import LuGre
from .modified_dahl import ModifiedDahl
from .stribeck import Stribeck
from .tustin import Tustin
from .walrath import Walrath

__all__ = ["FrictionLaw", "StaticFrictionLaw", "StickContext", "STICK", "SLIP", "make_law", "make_friction",
           "friction_table", "law_table",
           "Classical", "Stribeck", "Karnopp", "Tustin", "Dahl", "Walrath", "ModifiedDahl", "LuGre",
           "ExtendedFriction"]

# every module of this package registers its law (@laws.register), as a user's file does
from ..registry import import_package_modules, laws  # noqa: E402

import_package_modules(__name__, __path__)  # a module added here registers itself: nothing to edit


COMMON_NAMES = {
    "coulomb": "'classical' with fs_* = fk_* (Coulomb with true stick; viscous_* for Coulomb-viscous), or 'karnopp'",
    "coulomb_viscous": "'classical' with fs_* = fk_* and viscous_*",
    "viscous": "'classical' with every level 0 and viscous_*",
    "stick_slip": "'classical' (fs_* above fk_*) or 'stribeck'",
    "bam": "'extended' (BAM's M1-M6 as presets: docs/identification.md)",
}
"""Names a user types for a law that a shipped law covers, and which one (the error of an unknown law says it)."""


def make_law(table: Mapping[str, Any], prefix: str = "friction") -> FrictionLaw:
    """Build a law from a table with a ``law`` key and the law's parameters."""
    name = table.get("law")
    if name not in laws:
        hint = f"; '{name}' is {COMMON_NAMES[name]}" if isinstance(name, str) and name in COMMON_NAMES else ""
        hint = hint or close_names(name, laws)
        raise ConfigError(
            f"{prefix}.law", "one of " + ", ".join(repr(n) for n in laws) + hint + "; a law of your own: register "
            "it in a Python file and pass it with --plugin FILE or [plugins] files (docs/extend.md)",
            got=name, has_got="law" in table
        )
    return build(laws[name], table, prefix, ignore=("law",))


def make_friction(table: Mapping[str, Any], joints: tuple[str, ...], prefix: str = "friction"
                  ) -> tuple[dict[str, FrictionLaw | None], FrictionLaw | None]:
    """The law of every frictional joint from a scenario's ``[friction]`` table, and the common law.

    ``None`` stands for no friction.

    * keys of ``[friction]`` itself (``law`` and its parameters) are the law of
      every frictional joint in ``joints``;
    * a ``[friction.<joint>]`` table gives that joint its own: with no ``law``,
      or the same one, it changes parameters of the common law; with another
      ``law`` it is that law with its own parameters (defaults for the rest);
      ``law = "none"`` takes friction off the joint;
    * without a common ``law`` a joint with no table of its own has no friction.
    """
    table = dict(table or {})
    subs = {k: v for k, v in table.items() if isinstance(v, Mapping)}
    common = {k: v for k, v in table.items() if k not in subs}
    for j in subs:
        if j not in joints:
            raise ConfigError(f"{prefix}.{j}", "a frictional joint of the plant: " + (", ".join(joints) or "none")
                              + " (or a parameter of the law)")
    if not common and not subs:
        raise ConfigError(f"{prefix}.law", "the name of the true friction law (or \"none\")")
    if common and "law" not in common:
        raise ConfigError(f"{prefix}.law", "the name of the law of every frictional joint, beside its parameters "
                          f"({', '.join(common)})")
    default = None
    if common and common["law"] != "none":
        default = make_law(common, prefix)
    elif common and len(common) > 1:
        raise ConfigError(f"{prefix}." + next(k for k in common if k != "law"), "no parameter with law = \"none\"")
    out: dict[str, FrictionLaw | None] = {}
    for j in joints:
        sub = subs.get(j)
        if sub is None:
            out[j] = default
            continue
        sub = dict(sub)
        law = sub.get("law", common.get("law"))
        if law is None:
            raise ConfigError(f"{prefix}.{j}.law", "the name of the joint's friction law (or \"none\")")
        if law == "none":
            if len(sub) > 1 or "law" not in sub:
                extra = next((k for k in sub if k != "law"), "law")
                raise ConfigError(f"{prefix}.{j}.{extra}", "no parameter with law = \"none\"")
            out[j] = None
            continue
        merged = {**common, **sub} if law == common.get("law") else {**sub, "law": law}
        out[j] = make_law(merged, f"{prefix}.{j}")
    return out, default


def friction_table(laws: Mapping[str, FrictionLaw | None], common: FrictionLaw | None, has_common: bool,
                   per_joint: bool) -> dict:
    """The resolved ``[friction]`` table: the common law (if one was given), one table per joint if ``per_joint``."""
    def tab(law):
        if law is None:
            return {"law": "none"}
        return {"law": law.name, **as_dict(law)}
    out = tab(common) if has_common else {}
    if per_joint:
        out.update({j: tab(law) for j, law in laws.items()})
    return out


def law_table() -> str:
    """The Markdown table of every registered law: its ``law`` name, what it is, its source, its internal
    state (``docs/friction-laws.md``)."""
    lines = ["| `law` | what | source | internal state |", "|---|---|---|---|"]
    for name, cls in laws.items():
        state = ("stick/slip mode" if cls.state_names == ("mode",) else ", ".join(cls.state_names) or "none")
        lines.append(f"| `{name}` | {cls.summary} | {cls.source} | {state} |")
    return "\n".join(lines) + "\n"
