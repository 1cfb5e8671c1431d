"""Actuators as data: a servo's firmware and motor described in a file (:mod:`.description`), run by one class
(:mod:`.firmware`), for the servo bench and its identification (docs/your-own-servo.md)."""

from .description import MODES, SETTINGS, Description, find, known_names, load_description, register_shipped, shipped
from .firmware import Firmware

register_shipped()  # this package is the shipped descriptions' plugin (entry point `actuators`)

__all__ = ["Description", "Firmware", "MODES", "SETTINGS", "find", "known_names", "load_description", "shipped"]
