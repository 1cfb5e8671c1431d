"""The public API is documented: every public function, class and method of its modules has a docstring
(ruff's D1 rules on those files), and every parameter of the entry points a user calls is in its docstring's
numpydoc ``Parameters`` section. Mutation caught: a parameter added to an entry point without its line in the
docstring, a public method without a docstring."""

import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

MODULES = ["run/runner.py", "run/scenario.py", "registry.py", "plugins.py", "engine/__init__.py", "plants/base.py",
           "controllers/base.py", "observers/base.py", "friction/base.py", "identification/logs.py",
           "identification/model.py", "identification/evaluate.py", "identification/fit.py",
           "identification/crossval.py", "sweep/driver.py", "sweep/spec.py"]
"""The modules of the public API (docs/api.md, docs/extend.md, docs/identification.md)."""

ENTRY_POINTS = [
    "mjfriction.run.runner:run_scenario", "mjfriction.run.runner:read_run", "mjfriction.run.scenario:load_scenario",
    "mjfriction.registry:register_controller", "mjfriction.registry:register_observer",
    "mjfriction.engine:load_plugin", "mjfriction.controllers.base:Controller.step",
    "mjfriction.observers.base:Observer.update", "mjfriction.friction.base:FrictionLaw.step",
    "mjfriction.friction.base:StaticFrictionLaw.slip_force", "mjfriction.friction.base:StaticFrictionLaw.breakaway",
    "mjfriction.sweep.spec:load_sweep", "mjfriction.sweep.driver:run_sweep",
    "mjfriction.identification.logs:read_logs", "mjfriction.identification.model:read_model",
    "mjfriction.identification.evaluate:Evaluator", "mjfriction.identification.fit:fit",
    "mjfriction.identification.crossval:crossvalidate", "mjfriction.plants.base:Plant",
]
"""What a user calls or overrides: each parameter documented in a ``Parameters`` section."""


def test_every_public_name_of_the_api_modules_has_a_docstring():
    files = [str(ROOT / "src" / "mjfriction" / m) for m in MODULES]
    r = subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "D100,D101,D102,D103,D106,D419",
                        "--output-format", "concise", *files], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def _documented(doc: str) -> set[str]:
    """The names of a numpydoc ``Parameters`` section (``a, b : type`` lines at the section's indent)."""
    m = re.search(r"(?:^|\n)([ \t]*)Parameters\n[ \t]*-+\n(.*?)(?:\n[ \t]*\n[ \t]*[A-Z][a-z]+\n[ \t]*-+\n|\Z)", doc,
                  flags=re.S)
    if not m:
        return set()
    indent = len(m.group(1))
    names = set()
    for line in m.group(2).split("\n"):
        if line.strip() and len(line) - len(line.lstrip()) == indent:
            names.update(n.strip().lstrip("*") for n in line.split(":")[0].split(","))
    return names


@pytest.mark.parametrize("target", ENTRY_POINTS)
def test_every_parameter_of_an_entry_point_is_documented(target):
    module, _, qual = target.partition(":")
    obj = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    fn = obj.__init__ if inspect.isclass(obj) else obj
    doc = inspect.getdoc(obj) if inspect.isclass(obj) else inspect.getdoc(fn)
    if inspect.isclass(obj) and fn.__doc__ and "Parameters" in fn.__doc__:
        doc = inspect.getdoc(fn)
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    missing = [p for p in params if p not in _documented(doc or "")]
    assert not missing, f"{target}: parameters without a line in the docstring's Parameters section: {missing}"
