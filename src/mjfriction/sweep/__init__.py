"""Parameter sweeps over scenarios: local worker processes by default, Ray on demand.

See :mod:`mjfriction.sweep.spec` for the sweep file, :mod:`.driver` for
running and resuming, :mod:`.results` for the results table and
:mod:`.executors` for where runs execute.
"""

from .driver import SweepResult, run_sweep
from .results import read_results
from .spec import Sweep, load_sweep

__all__ = ["Sweep", "SweepResult", "load_sweep", "run_sweep", "read_results"]
