"""mjfriction: a MuJoCo testbed for friction modelling and friction compensation.

Python API::

    from mjfriction import run_scenario, load_scenario
    res = run_scenario("scenarios/p1_observer.toml", overrides=["plant.damping=2"], write=False)
    x = res.signal("/state/true", "x"); res.summary
"""

__version__ = "0.1.0"

from .errors import ConfigError, DivergenceError  # noqa: E402
from .runner import RunResult, run_scenario  # noqa: E402
from .scenario import Scenario, load_scenario  # noqa: E402

__all__ = ["run_scenario", "load_scenario", "RunResult", "Scenario", "ConfigError", "DivergenceError", "__version__"]
