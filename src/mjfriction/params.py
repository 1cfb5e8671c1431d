"""Validated, documented parameters: the schema machinery of the package.

Every configurable object (friction law, plant, controller, observer, sensor,
reference, run settings) is a frozen dataclass whose fields are declared with
:func:`param`.  A field carries its unit, its source (paper and equation, or
"assumed: <reason>") and its admissible range, so that

* :func:`build` turns a TOML table into the dataclass, rejecting unknown keys,
  wrong types and out-of-range values with a :class:`~mjfriction.errors.ConfigError`
  that names the key and what was expected;
* :func:`schema_markdown` renders docs/schema.md's tables from the same
  declarations (a test keeps the page and the code in step).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import types
import typing
from collections.abc import Mapping
from typing import Any

from .errors import ConfigError, close_names

__all__ = ["param", "build", "check_field", "describe", "schema_markdown", "as_dict", "whole_multiple"]


def param(default: Any, *, unit: str = "-", source: str, doc: str, min: float | None = None,
          max: float | None = None, exclusive_min: bool = False, choices: tuple | None = None,
          search: tuple[float, float] | None = None) -> Any:
    """Declare a documented dataclass field.

    Parameters
    ----------
    default
        Default value (immutable: numbers, strings, tuples).
    unit
        SI unit of the value ("-" for dimensionless, "" for none).
    source
        Where the value comes from: paper and equation, or ``"assumed: why"``.
    doc
        One-line meaning of the parameter.
    min, max
        Admissible range (inclusive unless ``exclusive_min``).
    choices
        Admissible values for a string parameter.
    search
        ``(low, high)``: the range an identification searches by default (``mjfriction identify fit``), where
        it is narrower than ``[min, max]`` (a law's levels on a hobby servo's shaft, say); an actuator
        description's ``[search.friction]`` replaces it by name.
    """
    meta = dict(unit=unit, source=source, doc=doc, min=min, max=max,
                exclusive_min=exclusive_min, choices=choices, search=search)
    return dataclasses.field(default=default, metadata={"mjf": meta})


def _type_name(tp: Any) -> str:
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    origin = typing.get_origin(tp)
    if origin is tuple:
        elem = typing.get_args(tp)[0] if typing.get_args(tp) else float
        return {str: "an array of strings", int: "an array of integers"}.get(elem, "an array of numbers")
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(tp) if a is not type(None)) + " or absent"
    return str(tp)


def _coerce(tp: Any, value: Any, key: str) -> Any:
    """Check ``value`` against the annotation ``tp``; return the canonical value."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        for a in args:
            try:
                return _coerce(a, value, key)
            except ConfigError:
                pass
        raise ConfigError(key, _type_name(tp), got=value, has_got=True)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(key, "a number", got=value, has_got=True)
        v = float(value)
        if not math.isfinite(v):
            raise ConfigError(key, "a finite number", got=value, has_got=True)
        return v
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(key, "an integer", got=value, has_got=True)
        return int(value)
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(key, "true or false", got=value, has_got=True)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(key, "a string", got=value, has_got=True)
        if "\x00" in value:
            raise ConfigError(key, "a string without NUL characters", got=value, has_got=True)
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(key, _type_name(tp), got=value, has_got=True)
        (elem, *_rest) = typing.get_args(tp)
        return tuple(_coerce(elem, v, f"{key}[{i}]") for i, v in enumerate(value))
    raise TypeError(f"unsupported parameter type {tp!r} for {key}")


def _check_range(meta: dict, value: Any, key: str) -> None:
    if meta["choices"] is not None and value not in meta["choices"]:
        raise ConfigError(key, "one of " + ", ".join(repr(c) for c in meta["choices"]), got=value, has_got=True)
    vals = value if isinstance(value, tuple) else (value,)
    for v in vals:
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            continue
        lo, hi = meta["min"], meta["max"]
        if lo is not None and (v < lo or (meta["exclusive_min"] and v == lo)):
            op = ">" if meta["exclusive_min"] else ">="
            raise ConfigError(key, f"a value {op} {lo:g} {meta['unit']}".rstrip(), got=value, has_got=True)
        if meta["exclusive_min"] and lo == 0.0 and 0.0 < v < sys.float_info.min:
            # a subnormal: its reciprocal overflows (a LuGre sigma0 of 1e-320 makes the bristle's target inf)
            raise ConfigError(key, f"a value > 0 {meta['unit']} that is a normal double (>= "
                              f"{sys.float_info.min:g})", got=value, has_got=True)
        if hi is not None and v > hi:
            raise ConfigError(key, f"a value <= {hi:g} {meta['unit']}".rstrip(), got=value, has_got=True)


def check_field(cls: type, name: str, value: Any, key: str) -> None:
    """Check ``value`` against the declared range of the field ``name`` of ``cls`` (a ConfigError naming ``key``
    where it is outside); a field without a declaration passes."""
    for f in dataclasses.fields(cls):
        if f.name == name and f.metadata.get("mjf") is not None:
            _check_range(f.metadata["mjf"], value, key)


def build(cls: type, table: Mapping[str, Any] | None, prefix: str = "", *, ignore: tuple[str, ...] = ()) -> Any:
    """Build the frozen dataclass ``cls`` from a TOML table, validating every key.

    Parameters
    ----------
    cls
        Dataclass whose fields were declared with :func:`param`.
    table
        The user's values; missing keys take the defaults.
    prefix
        Key path of ``table`` in the file (for error messages), e.g. ``"friction"``.
    ignore
        Keys of ``table`` handled by the caller (e.g. the ``law`` selector).

    Raises
    ------
    ConfigError
        For an unknown key, a wrong type or a value out of range.
    """
    table = dict(table or {})
    for k in ignore:
        table.pop(k, None)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    hints = typing.get_type_hints(cls)
    for k in table:
        if k not in fields:
            allowed = ", ".join(sorted(fields)) or "no keys"
            raise ConfigError(_join(prefix, k), f"one of the known keys ({allowed}){close_names(k, fields)}")
    kwargs = {}
    for name, f in fields.items():
        if name not in table:
            continue
        key = _join(prefix, name)
        value = _coerce(hints[name], table[name], key)
        meta = f.metadata.get("mjf")
        if meta is not None:
            _check_range(meta, value, key)
        kwargs[name] = value
    obj = cls(**kwargs)
    check = getattr(obj, "validate", None)
    if check is not None:
        check(prefix)
    return obj


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def as_dict(obj: Any) -> dict[str, Any]:
    """Plain-dict view of a parameter dataclass (tuples as lists, for TOML/JSON)."""
    out = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


def describe(cls: type) -> list[dict[str, Any]]:
    """Rows (name, type, default, unit, range, source, doc) for the fields of ``cls``."""
    rows = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        meta = f.metadata.get("mjf", {})
        rng = ""
        if meta.get("choices"):
            rng = " \\| ".join(f"`{c}`" for c in meta["choices"])
        else:
            lo, hi = meta.get("min"), meta.get("max")
            if lo is not None or hi is not None:
                lo_s = "" if lo is None else (f"> {lo:g}" if meta.get("exclusive_min") else f">= {lo:g}")
                hi_s = "" if hi is None else f"<= {hi:g}"
                rng = ", ".join(s for s in (lo_s, hi_s) if s)
        default = f.default
        rows.append(dict(name=f.name, type=_type_name(hints[f.name]).replace("a ", "").replace("an ", ""),
                         default=default, unit=meta.get("unit", ""), range=rng,
                         source=meta.get("source", ""), doc=meta.get("doc", "")))
    return rows


def schema_markdown(cls: type, title: str) -> str:
    """A Markdown table documenting ``cls`` (used for docs/schema.md)."""
    lines = [f"**{title}**", "", "| key | type | default | unit | range | meaning | source |",
             "|---|---|---|---|---|---|---|"]
    for r in describe(cls):
        d = r["default"]
        d = "" if d is None else (f"`{list(d)}`" if isinstance(d, tuple) else f"`{d}`")
        lines.append(f"| `{r['name']}` | {r['type']} | {d} | {r['unit']} | {r['range']} | {r['doc']} | {r['source']} |")
    return "\n".join(lines) + "\n"


def whole_multiple(value: float, base: float, key: str, base_name: str) -> int:
    """``value/base`` as an integer, or a ConfigError if it is not one (to 1e-9 relative)."""
    n = value / base
    if not math.isfinite(n):
        raise ConfigError(key, f"a whole multiple of {base_name} = {base:g} s (the ratio overflows)", got=value,
                          has_got=True)
    k = int(round(n))
    if k < 1 or not math.isclose(n, k, rel_tol=1e-9, abs_tol=1e-9):
        raise ConfigError(key, f"a whole multiple of {base_name} = {base:g} s", got=value, has_got=True)
    return k
