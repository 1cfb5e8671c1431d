"""Importing the package leaves a notebook's matplotlib alone."""

import subprocess
import sys

import pytest


@pytest.mark.slow
def test_no_module_switches_the_matplotlib_backend():
    """Every module of mjfriction imported (pkgutil.walk_packages), a run plotted through the API: the
    backend chosen before (svg) is still the backend (python-control imports pyplot itself, which leaves
    the backend alone). Mutation caught: a module-level matplotlib.use("Agg") anywhere (as every plotting
    module had)."""
    code = """
import importlib, pkgutil, sys
import matplotlib
matplotlib.use("svg")
import mjfriction
skip = ("mjfriction.envs.gym", "mjfriction.__main__")
for m in pkgutil.walk_packages(mjfriction.__path__, "mjfriction."):
    if not m.name.startswith(skip):
        importlib.import_module(m.name)
from mjfriction import run_scenario
fig = run_scenario("p1_observer", set={"run.duration": 0.5}).plot()
assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
print("ok")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip().endswith("ok"), r.stderr[-2000:]
