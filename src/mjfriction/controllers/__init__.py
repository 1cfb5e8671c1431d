"""Controllers, one per module; the registry maps the scenario's ``controller.type``."""

from __future__ import annotations

from .base import Controller, OpenLoop
from .computed_torque import ComputedTorque, ComputedTorqueParams
from .joint_pd import JointPD, JointPDParams
from .servo import KarnoppServo, KarnoppServoParams
from .state_feedback import StateFeedback, StateFeedbackParams
from .wagon_pid import WagonPID, WagonPIDParams

__all__ = [
    "Controller",
    "OpenLoop",
    "WagonPID",
    "WagonPIDParams",
    "ComputedTorque",
    "ComputedTorqueParams",
    "JointPD",
    "JointPDParams",
    "StateFeedback",
    "StateFeedbackParams",
    "KarnoppServo",
    "KarnoppServoParams",
    "build_controller",
]

# every module of this package registers its controller (@controllers.register), as a user's file does
from ..registry import controllers, import_package_modules  # noqa: E402

import_package_modules(__name__, __path__)  # a module added here registers itself: nothing to edit


def build_controller(kind: str, params, plant, period: float, resolutions: dict[str, float] | None = None,
                     input_delay: float = 0.0) -> Controller:
    """Instantiate controller ``kind`` with validated ``params`` for ``plant``.

    ``resolutions`` (signal -> sensor quantisation) is given to every
    controller; those whose design uses it (the P4 benchmark's step tuning)
    read it, the others ignore it; so is ``input_delay``, the loop's
    computation delay as a fraction of ``period``.
    """
    if kind == "none":
        return OpenLoop(plant.contract.command_units)
    return controllers[kind][0](params, plant.constants(), period, resolutions, input_delay, contract=plant.contract)
