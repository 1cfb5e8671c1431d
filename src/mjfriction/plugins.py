"""Your own friction laws, plants, controllers, observers and actuator descriptions, usable by name from
scenarios, the CLI and sweeps.

Each kind is one door with ``register`` (the part, or the decorator that registers it), ``get`` and ``names``.
Three ways in, to the one registry (:mod:`mjfriction.registry`, its table of kinds
:data:`~mjfriction.registry.KINDS`), the way the shipped parts enter it too:

* a decorator, for a script or notebook (the classes exist in that process and in the worker processes a
  local sweep forks from it)::

      from mjfriction.plugins import laws
      @laws.register
      @dataclass(frozen=True)
      class MyLaw(FrictionLaw): name: ClassVar[str] = "my_law"; ...

* a file of your own, without packaging: ``mjfriction run my.toml --plugin my_controllers.py`` (also
  ``sweep``), or ``[plugins] files = ["my_controllers.py"]`` in the scenario (relative to it); imported once
  per process, in every sweep worker, local or Ray, too (:func:`~mjfriction.registry.load_plugin_file`);

* a Python entry point, for a package (found in every process, the CLI's and a Ray worker's included)::

      [project.entry-points."mjfriction.laws"]   # or .plants, .controllers, .observers, .actuators
      my_law = "my_package.friction:MyLaw"

  Entry points are loaded the first time a scenario is validated (:func:`load_entry_points`). A controller
  or observer entry point names the class; its parameter dataclass is the class's ``Params`` attribute. An
  actuator entry point names a :class:`~mjfriction.actuators.description.Description` or its file's path. A
  whole package of parts goes in the group ``mjfriction.plugins``, as the shipped parts do.

A name already taken (a shipped one included) is refused, so a plugin cannot silently replace a law a
reproduction depends on. A law of your own runs through the Python callbacks (the engine plugin,
:mod:`mjfriction.engine`, has kernels for the shipped laws only).
"""

from .registry import KINDS, actuators, controllers, laws, load_entry_points, observers, plants

__all__ = ["laws", "plants", "controllers", "observers", "actuators", "load_entry_points", "KINDS"]
