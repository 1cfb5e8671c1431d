"""``mjfriction identify-report``: the identification's validation and shipped fits in one call."""

from ... import registry

registry.report_command(
    "identify-report", help="identification: every actuator against BAM's simulator, the STS3215's fits",
    description="Replay the logs BAM's own simulator wrote for every actuator of its table (data/bam_synthetic) "
    "on the bench, score BAM's published STS3215 files and the shipped fits on the 180 measured logs; write "
    "the tables, the figures and the shape criteria.",
    module="mjfriction.identification.reproduction.reproduce",
    quick_help="the same as the full form (its evaluations take seconds)")
