"""The package as a user gets it: a wheel installed outside the repository, run from another folder."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # the whole module (see pyproject's markers)

ROOT = Path(__file__).resolve().parents[2]


def test_wheel_runs_shipped_scenarios_by_name_from_anywhere(tmp_path):
    """Build the wheel, install it into a folder of its own (no dependencies: the test environment's serve),
    and from an unrelated folder: `list` shows the shipped scenarios, `run p1_pid` runs one by name with the
    model and scenario files from inside the wheel, `init` copies one out, and the package imported is the
    wheel's, not the checkout's; the engine plugin library was built into the wheel and loads from there (nothing
    compiled at first use). Mutation caught: models/ or scenarios/ left out of the wheel, the build hook off."""
    wheels = tmp_path / "wheels"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--build-constraint",
                        str(ROOT / "constraints.txt"), "-w", str(wheels), str(ROOT)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    wheel = next(wheels.glob("mjfriction-*.whl"))
    site = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site), str(wheel)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": str(site)}

    def mj(*args):
        return subprocess.run([sys.executable, "-m", "mjfriction", *args], cwd=elsewhere, env=env,
                              capture_output=True, text=True, timeout=600)
    where = subprocess.run([sys.executable, "-c", "import mjfriction; print(mjfriction.__file__)"], cwd=elsewhere,
                           env=env, capture_output=True, text=True, timeout=120).stdout
    assert where.startswith(str(site)), where
    lib = subprocess.run([sys.executable, "-c", "import mjfriction; print(mjfriction.load_plugin())"], cwd=elsewhere,
                         env={**env, "XDG_CACHE_HOME": str(tmp_path / "cache")}, capture_output=True, text=True,
                         timeout=120)
    built = site / "mjfriction" / "engine" / "lib" / "libmjfriction_plugin.so"
    assert lib.stdout.strip() == str(built), lib.stderr[-2000:]
    assert not (tmp_path / "cache").exists()  # the wheel's library matched: nothing was built
    out = mj("list")
    assert out.returncode == 0 and "p1_pid" in out.stdout and "p4_table1" in out.stdout, out.stderr
    out = mj("run", "p1_pid", "--set", "run.duration=1.0", "--out", "pid", "--no-progress")
    assert out.returncode == 0, out.stderr[-2000:]
    assert (elsewhere / "pid" / "run.mcap").stat().st_size > 0
    out = mj("init", "p0_design1", "mine.toml")
    assert out.returncode == 0 and "[scenario]" in (elsewhere / "mine.toml").read_text()
