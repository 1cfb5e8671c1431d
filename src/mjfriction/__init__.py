"""mjfriction: a MuJoCo testbed for friction modelling and friction compensation.

Python API (docs/api.md)::

    from mjfriction import run_scenario, read_run
    res = run_scenario("<name>", set={"plant.mass": 2.0})   # a shipped name or a path; out="runs/x" writes files
    x = res.signal("/state/true", "x"); res.summary; res.to_dataframe(); res.plot()
    data = read_run("runs/x")                                         # a recorded run back as arrays
    mjfriction.load_plugin()   # the laws as a MuJoCo engine plugin, for any MuJoCo program (docs/engine-plugin.md)
"""

__version__ = "0.1.0"

import sys as _sys
import time as _time

_STARTED = _time.perf_counter()
"""When this package was first imported: a command's line counts its time from here (what the user waited for,
imports, model builds and any one-time compile included)."""

from .errors import ConfigError, DivergenceError  # noqa: E402

_LAZY = {"run_scenario": "run.runner", "RunResult": "run.runner", "read_run": "run.runner",
         "load_scenario": "run.scenario", "Scenario": "run.scenario", "scenarios_dir": "paths",
         "load_plugin": "engine"}


def __getattr__(name: str):
    """The API is imported on first use, so that ``mjfriction.cli`` starts light (and a Ctrl-C during
    start-up lands inside the CLI's handler, not in an import)."""
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["run_scenario", "read_run", "load_scenario", "RunResult", "Scenario", "scenarios_dir", "load_plugin",
           "ConfigError", "DivergenceError", "__version__"]


if "gymnasium" in _sys.modules:  # Gymnasium in use: the shipped scenarios as its ids (envs/registration.py)
    from .envs.registration import register_scenarios as _register_gym

    _register_gym()
