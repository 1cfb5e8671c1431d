"""Friction identification from measured logs (docs/identification.md).

:mod:`.logs` reads measured logs (BAM JSON, CSV, run folders); :mod:`.bench` replays one on the simulated
servo-pendulum bench and synthesises logs; :mod:`.model` reads and writes an identified model
(``params.json``, BAM's published files); :mod:`.evaluate` scores a model on logs in worker processes;
:mod:`.fit` fits one with CMA-ES; :mod:`.compare`, :mod:`.report` and :mod:`.compensate` write the tables
and figures; :mod:`.cli` is ``mjfriction identify``.
"""
