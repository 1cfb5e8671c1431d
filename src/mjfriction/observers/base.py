"""Observer interface of the sampled-data loop."""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["Observer"]


class Observer:
    """A discrete-time friction observer run every control period.

    :meth:`update` receives the time, the measured signals, the reference and the command
    applied during the last period, and returns the estimate (at least
    ``F_hat``, the estimated friction force) used by the controller now.
    """

    name = ""
    estimate_units: dict[str, str] = {}
    # What the observer reads of the plant's contract (checked by the scenario before a run):
    needs_constants: tuple[str, ...] = ()
    needs_signals: tuple[str, ...] = ()
    needs_commands: tuple[str, ...] = ()  # commands it reads back (the one applied in the last period)
    needs_coordinates: tuple[str, ...] = ()

    def reset(self) -> None:
        """Return to the initial estimate."""

    def update(self, t: float, y: Mapping[str, float], r: Mapping[str, float],
               u_prev: Mapping[str, float]) -> dict[str, float]:
        """The estimate of this control period, from the measurements and the command held during the last one.

        Parameters
        ----------
        t
            Time of the sample (s).
        y
            The measured signals, by name, in their units.
        r
            The reference at ``t``.
        u_prev
            The commands held during the period that ended at ``t``, by name.

        Returns
        -------
        dict
            The estimate, one value per name of ``estimate_units`` (e.g. ``F_hat`` in the joint's force unit).
        """
        raise NotImplementedError

    def applied(self, u: Mapping[str, float]) -> None:
        """Record the command that the controller has just issued (held until the next update)."""
