"""Stick intervals of a velocity record (where a joint rests, to a tolerance, for a minimum time)."""

from __future__ import annotations

import numpy as np

__all__ = ["stick_intervals"]


def stick_intervals(
    t: np.ndarray, v: np.ndarray, *, min_duration: float = 1.0, tol: float = 1e-9
) -> list[tuple[float, float]]:
    """Intervals ``(start, end)`` (s) where ``|v| <= tol`` for at least ``min_duration``."""
    still = np.abs(np.asarray(v)) <= tol
    out = []
    i, n = 0, len(still)
    while i < n:
        if still[i]:
            j = i
            while j + 1 < n and still[j + 1]:
                j += 1
            if t[j] - t[i] >= min_duration:
                out.append((float(t[i]), float(t[j])))
            i = j + 1
        else:
            i += 1
    return out
