"""Several stuck joints held together: the stuck set's block of M^-1, release order against closed forms.

Mutations these tests catch: solving each stuck joint with the diagonal of M^-1 alone (the pair creeps,
the arm sags); leaving out the force of another friction actuator (the rider's kinetic friction on the
base); releasing every violating joint at once instead of the worst first, or releasing at the wrong
level (release times off by far more than the 2 ms tolerance); a drive on a tendon ignored (nothing moves).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mjfriction.errors import ConfigError
from mjfriction.friction import Classical
from mjfriction.plants import MjcfParams, MjcfPlant

# A base slider A on the ground and a rider B sliding on A (q_B relative to A), a spring between them
# (stiffness on joint B), friction on both joints; a motor on the fixed tendon q_A + q_B pushes B in the
# world frame: generalised forces (P, P). M = [[mA + mB, mB], [mB, mB]] couples the joints.
NESTED = """
<mujoco model="nested">
  <option timestep="0.001" integrator="Euler" gravity="0 0 0"/>
  <worldbody>
    <body name="base" pos="0 0 0">
      <joint name="jA" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.2 0.1 0.05" mass="{mA}" contype="0" conaffinity="0"/>
      <body name="rider" pos="0 0 0.1">
        <joint name="jB" type="slide" axis="1 0 0" stiffness="{k}"/>
        <geom type="box" size="0.1 0.1 0.05" mass="{mB}" contype="0" conaffinity="0"/>
      </body>
    </body>
  </worldbody>
  <tendon><fixed name="world_x"><joint joint="jA" coef="1"/><joint joint="jB" coef="1"/></fixed></tendon>
  <actuator><motor name="push" tendon="world_x" gear="1"/></actuator>
</mujoco>
"""
MA, MB, H = 1.0, 2.0, 1e-3


def _nested(tmp_path, laws, k=0.0):
    path = tmp_path / "nested.xml"
    path.write_text(NESTED.format(mA=MA, mB=MB, k=k))
    return MjcfPlant(MjcfParams(track=("jA", "jB")), laws, physics_dt=H, model=str(path))


def _law(fs, fk):
    return Classical(fs_pos=fs, fs_neg=fs, fk_pos=fk, fk_neg=fk)


def test_stuck_pair_holds_a_push_only_the_pair_resists(tmp_path):
    # P = 5 N on B in the world: joint A must hold 5 N and joint B 5 N (both below their static levels),
    # but each alone with the other free would need P - P = 0 (A) or P mA/(mA+mB) (B): solved one by one
    # the pair moves at once.
    with _nested(tmp_path, {"jA": _law(8.0, 4.0), "jB": _law(6.0, 3.0)}, k=50.0) as p:
        p.set_command({"push": 5.0})
        vmax = 0.0
        for _ in range(2000):
            p.step(1)
            vmax = max(vmax, float(np.max(np.abs(p.data.qvel))))
        forces = p.friction_signals()["force"]
        assert vmax < 1e-12
        assert forces["jA"] == pytest.approx(5.0, abs=1e-9) and forces["jB"] == pytest.approx(5.0, abs=1e-9)
        assert p.warnings() == {}


def _release_times(plant, rate, t_end):
    """Ramp the push P = rate*t; the first time each joint moves (|v| > 1e-9)."""
    out = {}
    n = int(round(t_end / H))
    for _ in range(n):
        plant.set_command({"push": rate * plant.time})
        plant.step(1)
        s = plant.true_state()
        for j in ("jA", "jB"):
            if j not in out and abs(s[f"{j}_vel"]) > 1e-9:
                out[j] = plant.time
    return out


def test_release_order_base_first(tmp_path):
    # fs_A = 3 < fs_B = 6: A breaks away at P = fs_A; the pair then slides together, and B (stuck on A)
    # must carry mB*a = mB (P - fk_A)/(mA + mB) of P: B releases when
    # P - mB (P - fk_A)/(mA + mB) = fs_B, i.e. P* = (fs_B (mA + mB) - mB fk_A)/mA.
    fsA, fkA, fsB, fkB, rate = 3.0, 2.0, 6.0, 3.0, 1.0
    with _nested(tmp_path, {"jA": _law(fsA, fkA), "jB": _law(fsB, fkB)}, k=50.0) as p:
        got = _release_times(p, rate, 16.0)
    p_star = (fsB * (MA + MB) - MB * fkA) / MA
    assert got["jA"] == pytest.approx(fsA / rate, abs=2e-3)
    assert got["jB"] == pytest.approx(p_star / rate, abs=2e-3)


def test_release_order_rider_first_base_follows_the_spring(tmp_path):
    # fs_B = 4 < fs_A = 5: B slides on A first, at P = fs_B; A holds k q_B + fk_B (the spring and B's
    # kinetic friction) until that reaches fs_A. With A stuck, mB q_B'' = P(t) - k q_B - fk_B from rest
    # at t_B = fs_B/rate: q_B = (P - fk_B)/k - ((fs_B - fk_B)/k) cos w tau - (rate/(k w)) sin w tau,
    # w = sqrt(k/mB), tau = t - t_B; A releases where rate t - (fs_B - fk_B) cos w tau - (rate/w) sin w tau = fs_A.
    fsA, fkA, fsB, fkB, k, rate = 5.0, 4.0, 4.0, 3.0, 50.0, 1.0
    with _nested(tmp_path, {"jA": _law(fsA, fkA), "jB": _law(fsB, fkB)}, k=k) as p:
        got = _release_times(p, rate, 6.0)
    tB, w = fsB / rate, math.sqrt(k / MB)
    tA = brentq(lambda t: rate * t - (fsB - fkB) * math.cos(w * (t - tB)) - rate / w * math.sin(w * (t - tB)) - fsA,
                tB + 1e-6, tB + math.pi / w)
    assert got["jB"] == pytest.approx(tB, abs=2e-3)
    assert got["jA"] == pytest.approx(tA, abs=2e-3)


def test_friction_actuator_must_drive_its_joint():
    import mujoco

    from mjfriction.injection import FrictionBinding, dispatcher

    spec = mujoco.MjSpec.from_string(NESTED.format(mA=MA, mB=MB, k=0.0))
    spec.add_actuator(name="wrong", target="jB", trntype=mujoco.mjtTrn.mjTRN_JOINT,
                      gaintype=mujoco.mjtGain.mjGAIN_FIXED, biastype=mujoco.mjtBias.mjBIAS_USER)
    with dispatcher.compiling():
        m = spec.compile()
    with pytest.raises(ConfigError, match="joint transmission on joint 'jA'"):
        dispatcher.register(m, [FrictionBinding(actuator="wrong", joint="jA", law=_law(1.0, 0.5))])


def test_one_joint_path_equals_the_general_search():
    # The single-joint fast path of solve_stick must make the same decisions with the same floating-point
    # operations as the general active-set search (bit for bit), for static, Karnopp and dynamic laws.
    from mjfriction.friction import Karnopp, LuGre, Stribeck, Tustin
    from mjfriction.friction.stick import solve_stick

    rng = np.random.default_rng(0)
    laws = [_law(3.0, 2.0), Stribeck(fs=8.0, fk=4.0, v_stribeck=0.005), Tustin(), Karnopp(fc=4.0, fs=8.0, dv=1e-3),
            LuGre(sigma0=1e4, sigma1=100.0, fc=5.0, fs=6.0)]
    for law in laws:
        for _ in range(400):
            v = float(rng.choice([0.0, 1e-4, -1e-4, 1e-2, -1e-2, 0.5])) * float(rng.uniform(0.5, 1.5))
            state = tuple(float(rng.choice([0.0, 1.0])) for _ in range(law.n_state)) if law.name != "lugre" \
                else (float(rng.uniform(-5e-4, 5e-4)),)
            a, w = float(rng.normal(0.0, 10.0)), float(rng.uniform(0.2, 2.0))
            fast = solve_stick([law], [v], [state], [a], [[w]], H)
            slow = solve_stick([law], [v], [state], [a], [[w]], H, general=True)
            assert fast == slow, (law.name, v, state, a, w)


def test_worst_violator_breaks_away_first(tmp_path):
    # A 6 N step push on the rider in the world frame: held together, joint A needs 6 N (2x its 3 N static
    # level) and joint B 6 N (1.2x its 5 N). Releasing the worst, A, leaves B needing
    # (P mA + mB fk_A)/(mA + mB) = (6 + 4)/3 = 3.3 N < 5 N: the pair slides together, B stays stuck on A.
    # Releasing B first instead (the least violating) would leave A with B's kinetic 4 N > 3 N: both slide.
    with _nested(tmp_path, {"jA": _law(3.0, 2.0), "jB": _law(5.0, 4.0)}) as p:
        p.set_command({"push": 6.0})
        vb = 0.0
        for _ in range(200):
            p.step(1)
            vb = max(vb, abs(p.true_state()["jB_vel"]))
        s = p.true_state()
    assert vb < 1e-12 and s["jA_vel"] == pytest.approx((6.0 - 2.0) / (MA + MB) * 0.2, rel=1e-2)
