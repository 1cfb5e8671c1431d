"""Friction observers, one per module; the registry maps the scenario's ``observer.type``."""

from __future__ import annotations

from .adaptive_regressor import AdaptiveRegressor, AdaptiveRegressorParams
from .base import Observer
from .friedland_park import FriedlandPark, FriedlandParkParams
from .karnopp_compensator import KarnoppCompensator, KarnoppCompensatorParams
from .md_dahl import MdDahl, MdDahlParams
from .mrac_friction import MracFriction, MracFrictionParams
from .state_observers import FullOrder, FullOrderParams, ReducedOrder, ReducedOrderParams
from .walrath_predictor import WalrathPredictor, WalrathPredictorParams

__all__ = [
    "Observer",
    "FriedlandPark",
    "FriedlandParkParams",
    "MracFriction",
    "MracFrictionParams",
    "AdaptiveRegressor",
    "AdaptiveRegressorParams",
    "WalrathPredictor",
    "WalrathPredictorParams",
    "MdDahl",
    "MdDahlParams",
    "ReducedOrder",
    "ReducedOrderParams",
    "FullOrder",
    "FullOrderParams",
    "KarnoppCompensator",
    "KarnoppCompensatorParams",
    "OBSERVERS",
    "build_observer",
]

# OBSERVERS is the registry's: every observer module above registers its class (@register_observer)
from ..registry import OBSERVERS, import_package_modules  # noqa: E402

import_package_modules(__name__, __path__)  # a module added here registers itself: nothing to edit


def build_observer(kind: str, params, plant, period: float) -> Observer | None:
    """Instantiate observer ``kind`` (``None`` for ``"none"``)."""
    if kind == "none":
        return None
    return OBSERVERS[kind][0](params, plant.constants(), period)
