"""``mjfriction identify-report``: the identification's validation and shipped fits in one call."""

from ... import registry

registry.reproductions.register(
    "mjfriction.identification.reproduction.reproduce", name="identify-report",
    title="identification: every actuator against BAM's simulator, the STS3215's fits",
    description="Replay the logs BAM's own simulator wrote for every actuator of its table (data/bam_synthetic) "
    "on the bench, score BAM's published STS3215 files and the shipped fits on the 180 measured logs; write "
    "the tables, the figures and the shape criteria.",
    quick_help="the same as the full form (its evaluations take seconds)")
