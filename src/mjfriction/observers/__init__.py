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
    "build_observer",
]

# every module of this package registers its observer (@observers.register), as a user's file does
from ..registry import import_package_modules, observers  # noqa: E402

import_package_modules(__name__, __path__)  # a module added here registers itself: nothing to edit


def build_observer(kind: str, params, plant, period: float) -> Observer | None:
    """Instantiate observer ``kind`` (``None`` for ``"none"``)."""
    if kind == "none":
        return None
    return observers[kind][0](params, plant.constants(), period)
