"""Which logged velocity a logged friction force was computed from.

The recorder logs a sample at time t_k after the physics step that ends there (``docs/logging.md``, "What a
sample means"): ``/state/true`` holds the state at t_k, while ``/friction/true`` holds the force of that last
step, which the law computed from the state at t_k - physics_dt. With ``log_period == physics_dt`` that state
is the previous sample, and pairing a force with its own sample's velocity is wrong where the velocity
changes fast: at a zero crossing the two differ by the whole stick-slip jump (6.9 N on the servo bench), while
the previous sample's gives the law's value to round-off. With several physics steps per logged sample, the
velocity the law saw is not in the log; the same sample's, one physics step later, is the nearest.
"""

from __future__ import annotations

import json

import numpy as np

__all__ = ["friction_with_velocity"]


def friction_with_velocity(data, joint: str, velocity: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(v, f, exact)``: the true friction force on ``joint`` (``/friction/true``) beside the velocity
    ``velocity`` of ``/state/true`` it was computed from; ``exact`` is False where the log holds only the nearest
    one (several physics steps per logged sample: the same sample's velocity, one physics step after the one
    the law saw)."""
    st, fr = data.signals["/state/true"], data.signals["/friction/true"]
    run = json.loads(data.metadata.get("scenario", {}).get("resolved_json", "{}")).get("run", {})
    h, period = run.get("physics_dt"), run.get("log_period")
    if h is not None and period is not None and np.isclose(period, h, rtol=1e-9, atol=0.0):
        return np.asarray(st[velocity][:-1]), np.asarray(fr[joint][1:]), True
    return np.asarray(st[velocity]), np.asarray(fr[joint]), False
