"""Each friction law against its closed form (steady curves, pre-sliding stiffness, limits, exact steps)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjfriction.errors import ConfigError
from mjfriction.friction import (
    SLIP,
    STICK,
    Classical,
    Dahl,
    Karnopp,
    LuGre,
    ModifiedDahl,
    StickContext,
    Stribeck,
    Tustin,
    Walrath,
    make_law,
)
from mjfriction.registry import laws as LAWS


def test_classical_asymmetric_curve_and_limits():
    law = Classical(fs_pos=2.0, fs_neg=3.0, fk_pos=1.0, fk_neg=1.5, viscous_pos=0.5, viscous_neg=0.25)
    np.testing.assert_allclose(law.steady(np.array([0.2, -0.4])), [1.0 + 0.1, -1.5 - 0.1])  # P4 eqs. 6, 9
    ctx = StickContext(a_free=1.9, minv=1.0, h=1e-3)  # applied 1.9 N < Fs+ = 2
    f, s = law.step(0.0, (STICK,), ctx, 1e-3)
    assert s == (STICK,) and f == pytest.approx(1.9)
    f, s = law.step(0.0, (STICK,), StickContext(2.1, 1.0, 1e-3), 1e-3)  # breakaway, slides at Fk+
    assert s == (SLIP,) and f == pytest.approx(1.0)
    f, s = law.step(0.0, (STICK,), StickContext(-2.9, 1.0, 1e-3), 1e-3)  # holds up to Fs- = 3
    assert s == (STICK,) and f == pytest.approx(-2.9)


def test_static_law_sticks_when_velocity_would_cross_zero():
    law = Classical(fs_pos=2.0, fs_neg=2.0, fk_pos=1.0, fk_neg=1.0)
    h = 1e-3
    ctx = StickContext(a_free=0.5, minv=1.0, h=h)
    v = 0.5e-3  # decelerates by (1 - 0.5)*h = 0.5e-3 -> reaches zero in this step
    f, s = law.step(v, (SLIP,), ctx, h)
    assert s == (STICK,)
    assert v + h * (ctx.a_free - ctx.minv * f) == pytest.approx(0.0, abs=1e-15)


def test_stribeck_limits():
    law = Stribeck(fs=2.0, fk=1.0, viscous=0.1, v_stribeck=0.01)
    assert law.steady(np.array([1e-9]))[0] == pytest.approx(2.0, rel=1e-6)  # tends to Fs at 0+
    assert law.steady(np.array([1.0]))[0] == pytest.approx(1.0 + 0.1, rel=1e-9)  # Fk + mu V far from 0
    v = 0.01  # one Stribeck velocity: (Fs - Fk) e^-1 above Fk (P4 eq. 4)
    assert law.steady(np.array([-v]))[0] == pytest.approx(-(1.0 + math.exp(-1.0) + 0.1 * v))


def test_tustin_split_and_limits():
    law = Tustin()
    for v in (1e-4, 3e-3, 0.02, 0.2, -0.05):
        sigma, known = law.split(v)
        assert law.mu * sigma + known == pytest.approx(law.slip_force(v, math.copysign(1, v)), rel=1e-12)
    assert law.slip_force(0.0, 1.0) == pytest.approx(law.alpha0)  # continuous breakaway
    assert law.slip_force(1.0, 1.0) == 0.0  # clamped beyond mu/alpha2


def test_karnopp_band():
    law = Karnopp(fc=6.0, fs=25.0, dv=0.02)
    assert law.step(0.03, (), None, 1e-3)[0] == pytest.approx(6.0)
    f, _ = law.step(0.0, (), StickContext(a_free=10.0, minv=0.5, h=1e-3), 1e-3)  # applied 20 N < 25 N
    assert f == pytest.approx(20.0)
    f, _ = law.step(0.0, (), StickContext(a_free=15.0, minv=0.5, h=1e-3), 1e-3)  # applied 30 N > 25 N
    assert f == pytest.approx(25.0)


def _integrate(rhs, y0, t):
    sol = solve_ivp(rhs, (0, t), [y0], method="LSODA", rtol=1e-11, atol=1e-13)
    return sol.y[0, -1]


@pytest.mark.parametrize("i", [0.5, 1.0, 1.5, 2.0])
def test_dahl_exact_step_matches_ode(i):
    law = Dahl(sigma=1e3, fc=1.0, exponent=i)
    v, h, f0 = 0.01, 0.05, -0.3

    def rhs(t, y):  # P4 eq. 2 in time: dF/dt = sigma*v*|u|^i*sgn(u), u = 1 - F/Fc*sgn(v)
        u = 1 - y[0] / law.fc * np.sign(v)
        return [law.sigma * v * abs(u) ** i * np.sign(u)]

    _, (f1,) = law.step(v, (f0,), None, h)
    assert f1 == pytest.approx(_integrate(rhs, f0, h), rel=1e-7, abs=1e-9)


def test_dahl_presliding_stiffness_and_limit():
    law = Dahl(sigma=2e4, fc=1.0, exponent=1.5)
    dx = 1e-9  # tiny displacement from rest: F = sigma*dx to first order
    _, (f,) = law.step(1e-4, (0.0,), None, dx / 1e-4)
    assert f / dx == pytest.approx(law.sigma, rel=1e-3)
    _, (f,) = law.step(1.0, (0.0,), None, 10.0)
    assert f == pytest.approx(law.fc, rel=1e-6)


def test_walrath_sigma_form_is_dahl_exponent_one_and_omega_form_is_first_order():
    w = Walrath(tc=0.5, sigma=100.0, omega=0.0)
    d = Dahl(sigma=100.0, fc=0.5, exponent=1.0)
    assert w.step(0.2, (0.1,), None, 0.01)[1][0] == pytest.approx(d.step(0.2, (0.1,), None, 0.01)[1][0], rel=1e-12)
    w = Walrath(tc=0.5, sigma=0.0, omega=3.5)  # tau*dTf/dt + Tf = Tc*sgn(v), tau = 1/omega (P4 eq. 12)
    assert w.step(-0.1, (0.2,), None, 0.3)[1][0] == pytest.approx(-0.5 + (0.2 + 0.5) * math.exp(-3.5 * 0.3))
    with pytest.raises(ConfigError):
        make_law({"law": "walrath", "sigma": 1.0, "omega": 1.0})


def test_modified_dahl_exact_and_paper_forms():
    law = ModifiedDahl()
    _, (z,) = law.step(0.05, (0.0,), None, 10.0)
    assert z == pytest.approx(law.f(0.05), rel=1e-9)  # steady state f(v), P2 eq. 8
    paper = ModifiedDahl(discretisation="paper")
    T, v, z0 = 1e-3, 0.5, 0.2  # T|v|/eps = 0.5: P2 eq. 9 verbatim
    assert paper.step(v, (z0,), None, T)[1][0] == pytest.approx(
        (1 - T * v / paper.eps) * z0 + T * v / paper.eps * paper.f(v)
    )
    assert paper.step(3.0, (z0,), None, T)[1][0] == pytest.approx(paper.alpha0)  # T|v|/eps = 3 > 1: switched


def test_lugre_steady_state_presliding_and_exact_step():
    law = LuGre()
    _, (z,) = law.step(0.01, (0.0,), None, 5.0)
    f, _ = law.step(0.01, (z,), None, 1e-3)
    assert f == pytest.approx(float(law.steady(np.array([0.01]))[0]), rel=1e-6)  # g(v) + sigma2 v
    v, h, z0 = 2e-3, 2e-3, -5e-6

    def rhs(t, y):  # Canudas de Wit 1995 eq. 2
        return [v - law.sigma0 * abs(v) * y[0] / law.g(v)]

    assert law.step(v, (z0,), None, h)[1][0] == pytest.approx(_integrate(rhs, z0, h), rel=1e-8)
    v, dx = 1e-4, 1e-9  # pre-sliding from rest: the bristle deflects by dx, F = sigma0*dx to first order
    _, (z,) = law.step(v, (0.0,), None, dx / v)
    assert law.sigma0 * z / dx == pytest.approx(law.sigma0, rel=1e-3)


def test_registry_and_validation_errors():
    assert set(LAWS) == {"classical", "stribeck", "karnopp", "tustin", "dahl", "walrath", "modified_dahl", "lugre",
                         "extended"}
    with pytest.raises(ConfigError, match="friction.fk"):
        make_law({"law": "stribeck", "fs": 1.0, "fk": 2.0})
    with pytest.raises(ConfigError, match="friction.law"):
        make_law({"law": "coulombish"})
    with pytest.raises(ConfigError, match="friction.sigma0"):
        make_law({"law": "lugre", "sigma0": -1.0})


def test_extended_plain_law_in_directional_form_gives_the_same_force():
    """ExtendedFriction.as_directional (the start of an M5/M6 fit from M1-M4): k_m = k_e = k_l and k_ms = k_es =
    k_ls give the same level at any loads, both signs, stick and slip. Mutation caught: the Stribeck weights
    left in the plain slots (counted twice), k_e set from k_ls."""
    from mjfriction.friction.extended import ExtendedFriction

    plain = ExtendedFriction(friction_base=0.1, friction_stribeck=0.05, load_friction_base=0.04,
                             load_friction_stribeck=0.07, friction_viscous=0.05)
    d = plain.as_directional()
    assert d.directional and d.load_friction_base == 0.0 and d.as_directional() is d
    for tm, te in [(0.3, -0.5), (1.2, 0.4), (-0.7, 0.9), (0.0, 0.6)]:
        for v in (-0.3, -0.01, 0.0, 0.02, 0.5):
            assert math.isclose(d.loaded(tm, te).level(v), plain.loaded(tm, te).level(v), rel_tol=1e-14)
