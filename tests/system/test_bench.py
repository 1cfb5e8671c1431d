"""The C bench (identification/replay.py, engine/bench.c) against MuJoCo stepping the exported bench.

The exported bench is what ``mjfriction export`` writes for a servo scenario (engine/export.servo_spec: the servo
and friction plugins on the 1-dof hinge), stepped by ``mujoco.rollout`` (identification/rollout.py). The C bench
replays the same lanes in one library call. They agree to round-off (:data:`ROUND_OFF`): only the gravity torque
is computed otherwise (MuJoCo's RNE through the body's rotation, the bench as G sin(q + q_offset)),
:func:`test_the_bench_body_is_the_compiled_model_s` measures by how much.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from mjfriction import registry
from mjfriction.actuators.description import find
from mjfriction.engine import laws
from mjfriction.identification import replay
from mjfriction.identification.bench import DIVERGED_MAE, bench_params
from mjfriction.identification.logs import read_logs
from mjfriction.identification.model import BenchModel, read_model
from mjfriction.identification.rollout import rollout_logs
from mjfriction.paths import repo_data_dir
from mjfriction.plants.servo_pendulum import ServoPendulum

DATA = repo_data_dir() / "sts3215"
ROUND_OFF = 1e-12
"""rad: the C bench against MuJoCo (tests/system/test_identification.py's bound, the same reason)."""

SERVO_SCALE = {  # each law at a servo's scale (N·m, rad/s): sticking and slipping on the bench's logs
    "tustin": dict(alpha0=0.08, mu=0.04, alpha2=0.05, x_stri=0.05),
    "classical": dict(fs_pos=0.12, fs_neg=0.1, fk_pos=0.08, fk_neg=0.07, viscous_pos=0.05, viscous_neg=0.04),
    "stribeck": dict(fs=0.12, fk=0.08, viscous=0.05, v_stribeck=0.05),
    "karnopp": dict(fc=0.08, fs=0.12, dv=0.02, viscous=0.05),
    "lugre": dict(sigma0=200.0, sigma1=5.0, sigma2=0.05, fc=0.08, fs=0.12, vs=0.05),
    "dahl": dict(sigma=200.0, fc=0.08),
    "modified_dahl": dict(alpha0=0.08, alpha1=0.08, eps=0.001, v0=0.04),
    "walrath": dict(tc=0.08, omega=3.5),
}
"""Every law of the plugin library but the extended one (BAM's published M6 stands for it)."""

FIRMWARES = {  # one servo per firmware mode
    "voltage": lambda: read_model(DATA / "published" / "m6.json").actuator,
    "current_pd": lambda: find("erob80_50").actuator(),
    "torque_pd": lambda: find("unitree_go1").actuator(armature=0.01),
}


def _logs():
    logs = read_logs(DATA / "logs")
    by = {}
    for lg in logs:
        by.setdefault(lg.trajectory, lg)
    return list(by.values())[:4]


def _law(name):
    if name == "extended":
        return read_model(DATA / "published" / "m6.json").law
    registry.load("laws")
    return registry.laws[name](**SERVO_SCALE[name])


def test_every_library_law_is_covered():
    """The laws the C bench runs are the laws tested below. Mutation caught: a law added to the library and not
    to this test."""
    assert set(laws()) == set(SERVO_SCALE) | {"extended"}


CASES = [pytest.param(name, mode, marks=() if name == "extended" else pytest.mark.slow)
         for name in sorted(set(SERVO_SCALE) | {"extended"}) for mode in sorted(FIRMWARES)]
"""Every law with every firmware mode; the fast tier runs the extended law's three (BAM's), the rest are slow."""


@pytest.mark.parametrize("name,mode", CASES)
def test_the_c_bench_is_the_exported_bench_stepped_by_mujoco(name, mode):
    """Each law with each firmware mode: the C bench's angles are MuJoCo's (the exported servo and friction
    plugins rolled out) to round-off on logs of four trajectory types, and the replay moves (friction neither
    always holding nor never). Mutations caught: a law's parameters read in another order, a firmware mode's
    gains (motor, back-EMF) taken from another mode, the friction state not carried between steps."""
    logs = _logs()
    law, actuator = _law(name), FIRMWARES[mode]()
    bench = replay.Logs(logs)
    out, nsim = replay.replay([BenchModel(model=name, law=law, actuator=actuator, source="test")], bench)
    ref = rollout_logs(logs, law, actuator, nthread=1)
    moved = 0.0
    for lg, a, b in zip(logs, replay.angles(out, bench, 0), ref, strict=True):
        if np.isnan(b).any():
            continue
        np.testing.assert_allclose(a, b, rtol=0, atol=ROUND_OFF, err_msg=f"{name} {mode} {lg.name}")
        moved = max(moved, float(np.ptp(b)))
    assert moved > 0.01


def test_lanes_do_not_depend_on_threads_or_company():
    """The doubles of a lane are its own: 1 or 3 threads, alone or beside other candidates, in any order.
    Mutation caught: a lane reading another's state (a shared friction or limiter variable), a thread's lanes
    written at another's offset."""
    logs = read_logs(DATA / "logs")[::12]
    bench = replay.Logs(logs)
    m1, m6 = (read_model(DATA / "published" / f"{n}.json") for n in ("m1", "m6"))
    alone, _ = replay.replay([m6], bench, threads=1)
    pair, _ = replay.replay([m1, m6], bench, threads=3)
    swapped, _ = replay.replay([m6, m1], bench, threads=2)
    total = int(bench.n.sum())
    np.testing.assert_array_equal(pair[total:], alone)
    np.testing.assert_array_equal(swapped[:total], alone)
    np.testing.assert_array_equal(pair[:total], swapped[total:])
    assert not np.array_equal(pair[:total], alone)


def test_a_diverged_lane_is_flagged():
    """A candidate that runs away (an armature too small for its gain: MuJoCo's bound on a finite state passed)
    is flagged by its simulated count and scored DIVERGED_MAE; its neighbours are not. Mutation caught: the
    divergence check dropped (inf or NaN scored as a number), a lane's count written to its neighbour."""
    logs = read_logs(DATA / "logs")[:3]
    bench = replay.Logs(logs)
    good = read_model(DATA / "published" / "m6.json")
    bad = dataclasses.replace(good, actuator=find("sts3215").actuator(kt=6.0, R=1.0, armature=1e-4))
    out, nsim = replay.replay([good, bad], bench)
    assert (nsim[0] == bench.n).all() and (nsim[1] < bench.n).all()
    scores = replay.maes(out, bench, 2)
    assert (scores[1] == DIVERGED_MAE).all() and (scores[0] < 0.2).all()


def test_the_bench_body_is_the_compiled_model_s():
    """The bench's inertia and gravity torque (replay.body) are the compiled model's: the mass matrix to 1e-15 relative,
    ``qfrc_bias`` to 8 ulp of G, on benches with and without an arm mass at random angles; MuJoCo's gravity
    differs from G sin(q + q_offset) in the last bits at most probes (the measured share printed). Mutations
    caught: the arm's inertia as m_a l^2/12, the gravity without the arm's half mass, the offset's sign."""
    lg = read_logs(DATA / "logs")[0]
    picks = [lg, dataclasses.replace(lg, arm_mass=0.05, length=0.15)]  # the logs have no arm mass: one with
    actuator = read_model(DATA / "published" / "m6.json").actuator
    rng = np.random.default_rng(7)
    differ = 0
    probes = 0
    for lg in picks:
        inertia, grav = replay.body(replay.Logs([lg]), actuator)
        with ServoPendulum(bench_params(lg, actuator), {}, physics_dt=lg.dt) as p:
            m, d = p.model, p.data
            for q in rng.uniform(-3.0, 3.0, 100):
                d.qpos[0], d.qvel[0] = q, 0.0
                mujoco.mj_forward(m, d)
                full = np.zeros((1, 1))
                mujoco.mj_fullM(m, d, full)
                assert abs(full[0, 0] - inertia[0]) <= 1e-15 * inertia[0]
                bias = grav[0] * np.sin(q + actuator.q_offset)
                assert abs(d.qfrc_bias[0] - bias) <= 8 * np.finfo(float).eps * grav[0]
                differ += d.qfrc_bias[0] != bias
                probes += 1
    print(f"gravity: MuJoCo's bias and G sin(q + q_offset) differ in the last bits at {differ} of {probes} probes")
