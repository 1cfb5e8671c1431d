import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def scenario_path():
    return lambda name: SCENARIOS / f"{name}.toml"


@pytest.fixture(autouse=True, scope="module")
def _no_plant_left_open(request):
    """Every test module closes the plants it opens: one left open keeps MuJoCo's process-wide friction
    callbacks installed for the modules after it (whose callback checks then fail far from the cause)."""
    from mjfriction.injection import dispatcher

    before = set(dispatcher._entries)
    yield
    left = set(dispatcher._entries) - before
    assert not left, f"{request.module.__name__} left {len(left)} plant(s) open (close them: `with Plant(...)`)"
