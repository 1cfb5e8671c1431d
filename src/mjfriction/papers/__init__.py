"""The five papers' own code, one package each (``p1``, ``p4``, ...), plugins of :mod:`mjfriction.registry`.

What belongs to one paper -- its reports, paper-only metrics, calibration,
cross-checks and CLI subcommands -- lives in that paper's package; each is
named in the entry-point group ``mjfriction.plugins`` (``pyproject.toml``),
and the generic layers reach it only through :mod:`mjfriction.registry`.
"""
