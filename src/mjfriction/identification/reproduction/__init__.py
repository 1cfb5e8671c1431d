"""The identification's own reproduction, a plugin as the papers are: ``mjfriction identify-report`` and its
section of ``mjfriction report`` (:mod:`.reproduce`): every actuator's bench against BAM's own simulator, and
the STS3215's published and shipped fits on the measured logs."""

from . import cli as _cli  # noqa: F401  (registers the identify-report subcommand)
