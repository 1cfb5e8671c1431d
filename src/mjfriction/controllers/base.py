"""Controller interface of the sampled-data loop."""

from __future__ import annotations

from collections.abc import Mapping

from ..registry import controllers

__all__ = ["Controller", "OpenLoop"]


class Controller:
    """A discrete-time controller run every control period ``T``.

    :meth:`step` receives the time, the measured signals, the reference and
    the friction estimate of the observer (``None`` without one) and returns
    the commands (held by zero-order hold until the next call).
    """

    name = ""
    command_units: dict[str, str] = {}
    # What the controller reads of the plant's contract (checked by the scenario before a run):
    needs_constants: tuple[str, ...] = ()  # fields of the plant's Constants
    needs_signals: tuple[str, ...] = ()  # measured signals
    needs_commands: tuple[str, ...] = ()  # commands it writes
    needs_coordinates: tuple[str, ...] = ()  # tracked coordinates whose reference it reads
    needs_driven_coordinates: bool = False  # every tracked coordinate must have a command

    def report(self) -> dict[str, float | str]:
        """What the controller was built with that a reader of the results needs (gains it computed
        itself, their origin): written to ``summary.json`` and the MCAP metadata (``controller``)."""
        return {}

    def reset(self) -> None:
        """Clear the internal state (integrators, memories)."""

    def step(self, t: float, y: Mapping[str, float], r: Mapping[str, float],
             estimate: Mapping[str, float] | None) -> dict[str, float]:
        """The commands of this control period, held (zero-order hold) until the next call.

        Parameters
        ----------
        t
            Time of the sample (s).
        y
            The measured signals (the scenario's sensors: quantised, noisy), by name, in their units.
        r
            The reference at ``t``: ``<position>_d``, ``<velocity>_d``, ``<acceleration>_d`` of every tracked
            coordinate.
        estimate
            The observer's output of this period (e.g. ``{"F_hat": ...}``), or None without an observer.

        Returns
        -------
        dict
            One value per command of the plant it writes (``command_units``), in the command's unit.
        """
        raise NotImplementedError


@controllers.register()
class OpenLoop(Controller):
    """Zero command on every command of the plant: it runs on its kinematic inputs alone."""

    name = "none"

    def __init__(self, commands: Mapping[str, str]):
        self.command_units = dict(commands)

    def step(self, t, y, r, estimate):
        """Zero on every command."""
        return {k: 0.0 for k in self.command_units}
