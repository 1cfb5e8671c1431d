"""mjfriction: a MuJoCo testbed for friction modelling and friction compensation.

Python API::

    from mjfriction import run_scenario, load_scenario
    res = run_scenario("scenarios/p1_observer.toml", overrides=["plant.damping=2"], write=False)
    x = res.signal("/state/true", "x"); res.summary
"""

__version__ = "0.1.0"

from .errors import ConfigError, DivergenceError  # noqa: E402

_LAZY = {"run_scenario": "runner", "RunResult": "runner", "load_scenario": "scenario", "Scenario": "scenario"}


def __getattr__(name: str):
    """The API is imported on first use, so that ``mjfriction.cli`` starts light (and a Ctrl-C during
    start-up lands inside the CLI's handler, not in an import)."""
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["run_scenario", "load_scenario", "RunResult", "Scenario", "ConfigError", "DivergenceError", "__version__"]
