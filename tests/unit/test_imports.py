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


def test_every_mjfriction_import_of_the_scripts_resolves():
    """The benchmarks and tools are not run by the tests, so every ``mjfriction`` name they import (at module
    level or inside a function) is resolved here: the module exists and has the name. Mutation caught: a module
    moved (``mjfriction.loop`` into ``mjfriction.run``) with a script still importing it from the old place."""
    import ast
    import importlib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    bad = []
    for f in sorted([*root.glob("benchmarks/*.py"), *root.glob("tools/*.py")]):
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("mjfriction"):
                try:
                    mod = importlib.import_module(node.module)
                except ImportError as e:
                    bad.append(f"{f.name}: {node.module} ({e})")
                    continue
                for a in node.names:
                    if not hasattr(mod, a.name):
                        try:
                            importlib.import_module(f"{node.module}.{a.name}")
                        except ImportError:
                            bad.append(f"{f.name}: {node.module}.{a.name}")
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("mjfriction"):
                        try:
                            importlib.import_module(a.name)
                        except ImportError as e:
                            bad.append(f"{f.name}: {a.name} ({e})")
    assert not bad, bad
