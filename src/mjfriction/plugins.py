"""Your own friction laws, controllers and observers, usable by name from scenarios, the CLI and sweeps.

Two ways in, one registry each (:data:`mjfriction.friction.LAWS`, :data:`mjfriction.controllers.CONTROLLERS`,
:data:`mjfriction.observers.OBSERVERS`):

* a decorator, for a script or notebook (the classes exist in that process and in the worker processes a
  local sweep forks from it)::

      from mjfriction.plugins import register_law
      @register_law
      @dataclass(frozen=True)
      class MyLaw(FrictionLaw): name: ClassVar[str] = "my_law"; ...

* a Python entry point, for a package (found in every process, the CLI's and a Ray worker's included)::

      [project.entry-points."mjfriction.laws"]          # or mjfriction.controllers, mjfriction.observers
      my_law = "my_package.friction:MyLaw"

  Entry points are loaded the first time a scenario is validated (:func:`load_entry_points`). A controller
  or observer entry point names the class; its parameter dataclass is the class's ``Params`` attribute.

A name already taken (a shipped one included) is refused, so a plugin cannot silently replace a law a
reproduction depends on. A law of your own runs through the Python callbacks (the compiled path has kernels
for the shipped laws only: :mod:`mjfriction.native.laws`).
"""

from __future__ import annotations

import dataclasses
import threading
from importlib import metadata
from typing import Any

__all__ = ["register_law", "register_controller", "register_observer", "load_entry_points", "GROUPS"]

GROUPS = {"laws": "mjfriction.laws", "controllers": "mjfriction.controllers", "observers": "mjfriction.observers"}
"""The entry-point groups."""

_loaded = False
_lock = threading.Lock()


def _check_name(name: Any, registry: dict, what: str, obj: Any) -> str:
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"a {what} needs a name that is a Python identifier (got {name!r} for {obj!r})")
    taken = registry.get(name)
    if isinstance(taken, tuple):  # controllers and observers: (class, parameters)
        taken = taken[0]
    if name in registry and taken is not obj:  # registering the same class again is harmless
        raise ValueError(f"the {what} name {name!r} is taken (by {registry[name]!r}); choose another")
    return name


def register_law(cls: type) -> type:
    """Register a :class:`~mjfriction.friction.base.FrictionLaw` subclass (a frozen dataclass whose fields are
    its parameters, declared with :func:`mjfriction.params.param`) under its ``name``; returns the class."""
    from .friction import LAWS
    from .friction.base import FrictionLaw

    if not (isinstance(cls, type) and issubclass(cls, FrictionLaw) and dataclasses.is_dataclass(cls)):
        raise TypeError(f"register_law takes a FrictionLaw dataclass, got {cls!r}")
    LAWS[_check_name(cls.name, LAWS, "friction law", cls)] = cls
    return cls


def _register_typed(registry: dict, what: str, name: str | None, params: type | None):
    def deco(cls: type) -> type:
        p = params if params is not None else getattr(cls, "Params", None)
        if p is not None and not dataclasses.is_dataclass(p):
            raise TypeError(f"the {what} {cls.__name__}'s parameters must be a dataclass, got {p!r}")
        key = _check_name(name or getattr(cls, "name", None), registry, what, cls)
        registry[key] = (cls, p)
        return cls
    return deco


def register_controller(name: str | None = None, params: type | None = None):
    """Decorator: register a :class:`~mjfriction.controllers.base.Controller` subclass as ``[controller] type =
    name`` (default: the class's ``name``) with its parameter dataclass (default: the class's ``Params``).
    It is constructed as ``cls(params, constants, period, resolutions, input_delay, contract=...)``."""
    from .controllers import CONTROLLERS

    return _register_typed(CONTROLLERS, "controller", name, params)


def register_observer(name: str | None = None, params: type | None = None):
    """Decorator: register an :class:`~mjfriction.observers.base.Observer` subclass as ``[observer] type = name``;
    it is constructed as ``cls(params, constants, period)``."""
    from .observers import OBSERVERS

    return _register_typed(OBSERVERS, "observer", name, params)


def load_entry_points() -> None:
    """Load the installed plugins' entry points once per process (a broken one raises, naming itself)."""
    global _loaded
    if _loaded:
        return
    with _lock:
        if _loaded:
            return
        _loaded = True
        for kind, group in GROUPS.items():
            for ep in metadata.entry_points(group=group):
                try:
                    obj = ep.load()
                except Exception as e:  # noqa: BLE001 - say which plugin failed, whatever it raised
                    raise ImportError(f"mjfriction plugin {ep.name!r} ({group} = {ep.value!r}) failed to load: "
                                      f"{type(e).__name__}: {e}") from e
                if kind == "laws":
                    register_law(obj)
                elif kind == "controllers":
                    register_controller(ep.name)(obj)
                else:
                    register_observer(ep.name)(obj)
