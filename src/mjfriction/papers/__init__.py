"""The five papers' own code, one package each (``p1``, ``p4``, ...), registered in :mod:`.registry`.

What belongs to one paper -- its reports, paper-only metrics, calibration
and tuning, cross-checks and CLI subcommands -- lives in that paper's
package; the generic layers reach it only through :mod:`.registry`.
"""
