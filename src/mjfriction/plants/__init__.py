"""Plants: one module per testbed, each beside its MJCF in ``models/``; any other MJCF model through :mod:`.mjcf`."""

from pathlib import Path

from ..errors import ConfigError
from ..paths import model_xml
from .base import Plant
from .contract import Command, Contract, Coordinate, Joint, SignalSpec, check_pairing
from .dcmotor import DCMotor, DCMotorConstants, DCMotorParams
from .mjcf import MjcfConstants, MjcfParams, MjcfPlant
from .pendulum import Pendulum, PendulumConstants, PendulumParams
from .rotor import Rotor, RotorConstants, RotorParams
from .servo import Servo, ServoConstants, ServoParams
from .wagon import Wagon, WagonConstants, WagonParams

__all__ = [
    "Plant",
    "Contract",
    "Joint",
    "Command",
    "SignalSpec",
    "Coordinate",
    "check_pairing",
    "Wagon",
    "WagonParams",
    "WagonConstants",
    "DCMotor",
    "DCMotorParams",
    "DCMotorConstants",
    "MjcfPlant",
    "MjcfParams",
    "MjcfConstants",
    "Pendulum",
    "PendulumParams",
    "PendulumConstants",
    "Rotor",
    "RotorParams",
    "RotorConstants",
    "Servo",
    "ServoParams",
    "ServoConstants",
    "resolve_model",
]

# every module of this package registers its plant (@plants.register), as a user's file does
from ..registry import import_package_modules, plants  # noqa: E402

import_package_modules(__name__, __path__)  # a module added here registers itself: nothing to edit


def resolve_model(model: str, scenario_path: str | Path | None) -> tuple[type[Plant], str | None]:
    """``(plant class, model file or None)`` for a scenario's ``model`` entry.

    A registered name gives its plant class; a folder name under ``models/``
    (``models/<name>/<name>.xml``) or a path to an ``.xml`` file (relative to
    the scenario file's folder) gives :class:`MjcfPlant` on that file.
    """
    if model in plants:
        return plants[model], None
    if model and "/" not in model and "\\" not in model and not model.endswith(".xml"):
        xml = model_xml(model)
        if not xml.is_file():
            raise ConfigError("scenario.model", "a registered plant (" + ", ".join(plants) + "), a model folder under "
                              "models/, or a path to an MJCF .xml file", got=model, has_got=True)
        return MjcfPlant, str(xml)
    p = Path(model)
    if not p.is_absolute() and scenario_path is not None:
        p = Path(scenario_path).parent / p
    return MjcfPlant, str(p)
