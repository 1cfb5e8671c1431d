"""What a plant declares, as data, and the check that a controller or observer fits it.

A plant's :class:`Contract` lists

* its **joints** (name, ``slide`` or ``hinge``; the unit follows: m or rad),
* its **commands** (name, the actuator it sets, unit),
* the **signals** it exposes (name, unit, the MJCF element it is read from),
* its **tracked coordinates** (what a reference gives and a tracking metric
  compares: the position and velocity signals, the joint, the command that
  drives it),
* its :attr:`Contract.constants` type: a frozen dataclass the plant fills
  from the compiled model (``Plant.constants()``).

Controllers and observers declare what they read (``needs_constants``,
``needs_signals``, ``needs_commands``, ``needs_coordinates``,
``needs_driven_coordinates``); :func:`check_pairing` refuses a
mismatch with a :class:`~mjfriction.errors.ConfigError` that names both sides,
before anything is compiled or run.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..errors import ConfigError

__all__ = ["Joint", "Command", "SignalSpec", "Coordinate", "Contract", "check_pairing", "constant", "JOINT_UNITS"]

JOINT_UNITS = {"slide": ("m", "m/s", "m/s^2", "N"), "hinge": ("rad", "rad/s", "rad/s^2", "N·m")}
"""Joint kind -> (position, velocity, acceleration, force) units."""


def constant(unit: str, doc: str):
    """A field of a plant's ``Constants`` dataclass, with its unit and where it is read from."""
    return dataclasses.field(metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class Joint:
    """A joint of the plant: ``kind`` is ``"slide"`` or ``"hinge"``."""

    name: str
    kind: str

    @property
    def unit(self) -> str:
        """Unit of the joint's position."""
        return JOINT_UNITS[self.kind][0]

    @property
    def force_unit(self) -> str:
        """Unit of a generalised force on the joint (friction, a joint motor)."""
        return JOINT_UNITS[self.kind][3]


@dataclass(frozen=True)
class Command:
    """A command of the plant: written to actuator ``actuator``'s control."""

    name: str
    actuator: str
    unit: str
    doc: str = ""


@dataclass(frozen=True)
class SignalSpec:
    """A true signal the plant exposes (and a sensor may measure)."""

    name: str
    unit: str
    element: str  # the MJCF element it is read from
    doc: str = ""


@dataclass(frozen=True)
class Coordinate:
    """A tracked coordinate: what a reference prescribes and the tracking metrics compare.

    The reference gives ``<position>_d``, ``<velocity>_d`` and
    ``<acceleration>_d`` (e.g. ``x_d``, ``v_d``, ``a_d``).
    """

    name: str
    joint: str
    position: str  # signal name of the position
    velocity: str  # signal name of the velocity
    acceleration: str  # name used for the desired acceleration
    unit: str  # of the position
    command: str = ""  # the command that drives this coordinate ("" if none)

    @property
    def keys(self) -> tuple[str, str, str]:
        """The reference's keys for this coordinate."""
        return f"{self.position}_d", f"{self.velocity}_d", f"{self.acceleration}_d"

    @property
    def units(self) -> tuple[str, str, str]:
        return self.unit, f"{self.unit}/s", f"{self.unit}/s^2"


@dataclass(frozen=True)
class Contract:
    """Everything a plant declares (see the module docstring)."""

    model: str
    joints: tuple[Joint, ...]
    commands: tuple[Command, ...]
    signals: tuple[SignalSpec, ...]
    coordinates: tuple[Coordinate, ...]
    constants: type
    friction_joints: tuple[str, ...]  # joints that may carry friction

    def joint(self, name: str) -> Joint:
        """The declared joint ``name`` (StopIteration where the plant has none)."""
        return next(j for j in self.joints if j.name == name)

    @property
    def signal_units(self) -> dict[str, str]:
        return {s.name: s.unit for s in self.signals}

    @property
    def command_units(self) -> dict[str, str]:
        return {c.name: c.unit for c in self.commands}

    @property
    def constant_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(self.constants))

    @property
    def reference_units(self) -> dict[str, str]:
        """Unit of every reference key, coordinate by coordinate."""
        return {k: u for c in self.coordinates for k, u in zip(c.keys, c.units, strict=True)}


def check_pairing(contract: Contract, user, section: str, kind: str) -> None:
    """Refuse a controller or observer class ``user`` whose needs ``contract`` does not meet.

    Parameters
    ----------
    contract
        The plant's declaration.
    user
        The controller or observer class (its ``needs_*`` attributes).
    section, kind
        ``"controller"``/``"observer"`` and its ``type`` (for the message).

    Raises
    ------
    ConfigError
        Key ``<section>.type``, naming what ``kind`` needs and what the plant
        declares.
    """
    who = f"{section} '{kind}'"
    plant = f"plant '{contract.model}'"
    checks = (
        ("constant", getattr(user, "needs_constants", ()), contract.constant_names),
        ("signal", getattr(user, "needs_signals", ()), tuple(contract.signal_units)),
        ("command", getattr(user, "needs_commands", ()), tuple(contract.command_units)),
        ("tracked coordinate", getattr(user, "needs_coordinates", ()), tuple(c.name for c in contract.coordinates)),
    )
    for what, needed, declared in checks:
        missing = [n for n in needed if n not in declared]
        if missing:
            raise ConfigError(f"{section}.type", f"a {section} that {plant} can serve: {who} needs the {what}"
                              f"{'s' if len(missing) > 1 else ''} {', '.join(repr(n) for n in missing)}, which {plant} "
                              f"does not declare (it declares {', '.join(declared) or 'none'})",
                              got=kind, has_got=True)
    if getattr(user, "needs_driven_coordinates", False):
        undriven = [c.name for c in contract.coordinates if not c.command]
        if undriven:
            raise ConfigError(f"{section}.type", f"a {section} that {plant} can serve: {who} drives every tracked "
                              f"coordinate, and {', '.join(repr(n) for n in undriven)} has no command on its joint",
                              got=kind, has_got=True)
