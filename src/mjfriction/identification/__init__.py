"""Friction identification from measured logs: logs in (:mod:`.logs`), the bench replayed in simulation
(:mod:`.bench`), BAM's published models read as our laws (:mod:`.bam`)."""
