"""Our bench against BAM's own simulator with MuJoCo's position update, every BAM actuator and M1-M6.

``data/bam_synthetic_euler`` holds logs written by BAM's ``Simulator`` (tools/bam_synthetic_logs.py
``--integrator mujoco``: BAM's firmware, motor, friction budget and clip, the position advanced as MuJoCo's
semi-implicit Euler advances it) from BAM's published files. Replayed from the same files on our bench, the only
differences left by construction are:

* the point mass's own inertia (1e-10 kg·m² in ``models/servo_pendulum``, a relative 1e-8 of the benches'):
  up to about 1e-7 rad over a log;
* the stick solve's hold where a law's static level exceeds its friction at the step's speed (a Stribeck drop,
  M2-M6): a joint arriving at rest under a torque between the two is held here and reverses for a step in BAM's
  clip (tests/unit/test_reversal.py); measured up to 5.2e-4 rad on MX-106 M5, 2.1e-4 on MX-64 M6, 2.4e-4 on XL330
  M4, nothing beyond 1e-7 elsewhere.

Before the implicit step (the old direction's friction kept through an unheld reversal) the per-file mean was
1.2e-4 to 1.3e-3 rad and the worst sample 0.005-0.049 rad.
"""

from __future__ import annotations

import numpy as np
import pytest

from mjfriction.identification import replay
from mjfriction.identification.logs import read_log
from mjfriction.identification.model import read_model
from mjfriction.identification.reproduction.reproduce import EULER_HOLD_TOL, EULER_M1_TOL
from mjfriction.paths import repo_data_dir

EULER = repo_data_dir() / "bam_synthetic_euler"
CASES = [(p.parent.parent.name, p.stem) for p in sorted(EULER.glob("*/published/m*.json"))]


def _replayed(actuator: str, model: str) -> list[np.ndarray]:
    m = read_model(EULER / actuator / "published" / f"{model}.json")
    logs = [read_log(p) for p in sorted((EULER / actuator / "logs").glob(f"{model}_*.json.gz"))]
    bench = replay.Logs(logs)
    out, nsim = replay.replay([m], bench)
    assert (nsim[0] == bench.n).all()
    return [np.abs(q - lg.position) for q, lg in zip(replay.angles(out, bench, 0), logs, strict=True)]


def test_every_actuator_and_model_has_its_logs():
    """Seven actuators, M1-M6 where BAM publishes them (the STS3215 M1 only), ten logs each. Mutation caught: a
    folder or a model left out of the data."""
    assert len({a for a, _ in CASES}) == 7 and len(CASES) == 37
    for actuator, model in CASES:
        assert len(list((EULER / actuator / "logs").glob(f"{model}_*.json.gz"))) == 10


@pytest.mark.parametrize(("actuator", "model"), CASES, ids=[f"{a}-{m}" for a, m in CASES])
def test_the_bench_is_bam_s_simulator_with_mujoco_s_integrator(actuator, model):
    """M1 (Coulomb-viscous: BAM's clip is our implicit step exactly) within the inertia's round-off
    (EULER_M1_TOL) on every log; M2-M6 within it but where the hold at the static level acts (EULER_HOLD_TOL).
    Mutations caught: the old direction's friction through an unheld reversal (worst 0.005-0.049 rad), a hold
    at the static level alone (the viscous part of the budget not holding), the friction budget at the
    end-of-step speed."""
    gaps = _replayed(actuator, model)
    worst = max(float(g.max()) for g in gaps)
    bound = EULER_M1_TOL if model == "m1" else EULER_HOLD_TOL
    assert worst <= bound, (actuator, model, worst)
    assert float(np.mean([g.mean() for g in gaps])) <= (1e-8 if model == "m1" else 1e-5)
