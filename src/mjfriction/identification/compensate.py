"""Close the loop in simulation: a friction compensator added to the servo's own loop, on the identified bench.

The identified model is the plant (its law and constants). The compensator is a friction feed-forward
added to the firmware's voltage (:class:`~mjfriction.plants.servo_pendulum.ServoPendulumParams`
``ff_coulomb``, ``ff_viscous``): ``R/kt * (F_c sgn(r) + F_v r)``, with ``r`` the rate of the rate-limited
goal and ``F_c``, ``F_v`` the identified law's Coulomb level at rest without load (``friction_base``, plus
``friction_stribeck`` for a Stribeck model, whose excess the feed-forward would over-compensate while moving:
it takes ``friction_base`` alone) and viscous coefficient. Each is scored by the tracking error the goal
trajectories leave, ``mean |q - goal|`` over a log's torque-on samples, averaged over logs, against the
firmware's P loop alone on the same goals.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..reporting.tables import write_table
from .bench import simulate_log
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["tracking_error", "compensate"]


def tracking_error(log: MeasuredLog, model: BenchModel, gain: float = 1.0) -> float:
    """Mean |q - goal| (rad) over the torque-on samples of ``log`` simulated on ``model``, with the friction
    feed-forward at ``gain`` times the identified levels (0: the firmware alone)."""
    law = model.law
    a = dataclasses.replace(model.actuator, ff_coulomb=gain * float(getattr(law, "friction_base", 0.0)),
                            ff_viscous=gain * float(getattr(law, "friction_viscous", 0.0)))
    q = simulate_log(log, law, a)
    on = log.enable > 0.5
    return float(np.mean(np.abs(q - log.goal)[on]))


def compensate(logs: list[MeasuredLog], model: BenchModel, out: str | Path, gains=(0.0, 0.5, 1.0)) -> Path:
    """``compensation.csv``/``.md``: the tracking error per trajectory type for each feed-forward gain."""
    types = sorted({lg.trajectory or "(none)" for lg in logs})
    rows = []
    for g in gains:
        e = [tracking_error(lg, model, g) for lg in logs]
        by = [np.mean([x for lg, x in zip(logs, e, strict=True) if (lg.trajectory or "(none)") == t]) for t in types]
        rows.append([f"{g:g}", f"{np.mean(e):.4f}", *[f"{x:.4f}" for x in by]])
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return write_table(out, "compensation", ["feed-forward gain", "tracking MAE all (rad)",
                                             *[f"{t} (rad)" for t in types]], rows,
                       title=f"Friction feed-forward in the servo's loop, on the identified {model.model} bench",
                       notes=f"{len(logs)} logs' goals; gain 0 is the firmware's P loop alone, 1 the identified "
                             f"Coulomb level {getattr(model.law, 'friction_base', 0.0):.4g} N·m and viscous "
                             f"coefficient {getattr(model.law, 'friction_viscous', 0.0):.4g} N·m·s/rad. "
                             f"Tracking MAE: mean |q - goal| over the torque-on samples, averaged over logs.")
