"""P4 plant against MuJoCo's native ``dcmotor`` + ``cogging`` + ``lugre`` (issue 4's cross-check)."""

from __future__ import annotations

import dataclasses

import mujoco
import pytest

from mjfriction.cli import main
from mjfriction.friction import LuGre
from mjfriction.papers.p4.crosscheck import crosscheck
from mjfriction.papers.p4.dcmotor_native import NativeDCMotor
from mjfriction.plants import DCMotor, DCMotorParams

LAW = LuGre(sigma0=0.95, sigma1=0.0, sigma2=0.0, fc=0.0813, fs=0.0976, vs=0.01)
PARAMS = DCMotorParams(ripple_amplitude=0.02, ripple_phase=0.4)


@pytest.mark.parametrize("theta,omega,z,u", [(0.0, 0.0, 0.0, 0.0), (0.3, 0.7, 0.05, 2.0),
                                             (-1.1, -0.02, -0.08, -9.0), (2.0, 3.0, 0.0856, 10.0)])
def test_native_mapping_equal_accelerations(theta, omega, z, u):
    """Term by term: same qacc from mj_forward at the same state and input (1e-9 rad/s^2)."""
    ours = DCMotor(PARAMS, {"rotor_hinge": LAW})
    native = NativeDCMotor(PARAMS, {"rotor_hinge": LAW})
    try:
        acc = []
        for p in (ours, native):
            d = p.data
            d.qpos[0], d.qvel[0], d.act[0] = theta, omega, z
            p.set_command({"u": u})
            p.prescribe(0.0)
            mujoco.mj_forward(p.model, d)
            acc.append(float(d.qacc[0]))
        assert acc[1] == pytest.approx(acc[0], abs=1e-9)
        assert dataclasses.astuple(native.constants()) == pytest.approx(
            dataclasses.astuple(ours.constants()), rel=1e-12
        )
    finally:
        ours.close()
        native.close()


def test_native_rejects_other_laws():
    from mjfriction.friction import Stribeck
    with pytest.raises(ValueError, match="LuGre"):
        NativeDCMotor(PARAMS, {"rotor_hinge": Stribeck()})


def test_crosscheck_agrees_and_converges_first_order(tmp_path):
    """Closed loop within one encoder count; open loop within 0.1 % of the motion; the gap is O(h)."""
    over = ["analysis.rms_start=2.0", "analysis.rms_length=4.0"]
    checks = {c.case: c.stats() for c in crosscheck("scenarios/p4_pid.toml", over, duration=6.0)}
    cl = checks["closed_loop_pid"]
    assert cl["max_abs_dx_rad"] < 0.00154
    assert cl["rms_error_native_rad"] == pytest.approx(cl["rms_error_ours_rad"], rel=0.02)
    for case in ("triangle", "no_friction"):
        assert checks[case]["max_abs_dx_rel"] < 1e-3
        assert checks[case]["x_range_rad"] > 0.5  # the inputs really move the rotor
    fine = {c.case: c.stats() for c in crosscheck("scenarios/p4_pid.toml", over + ["run.physics_dt=0.0005"],
                                                  duration=6.0)}
    for case in ("triangle", "no_friction"):
        ratio = checks[case]["max_abs_dx_rad"] / fine[case]["max_abs_dx_rad"]
        assert 1.6 < ratio < 2.5, (case, ratio)


def test_crosscheck_cli_writes_report_and_rejects_other_models(tmp_path, capsys):
    out = tmp_path / "cc"
    assert main(["crosscheck", "--duration", "1", "--set", "analysis.rms_start=0.0", "--out", str(out)]) == 0
    assert {"crosscheck.csv", "crosscheck.md", "crosscheck.png"} <= {p.name for p in out.iterdir()}
    assert main(["crosscheck", "scenarios/p1_stickslip_pull.toml", "--out", str(tmp_path / "no")]) == 2
    assert "scenario.model" in capsys.readouterr().err
    assert not (tmp_path / "no").exists()
