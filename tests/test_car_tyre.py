"""The car's Magic Formula (cornering.car.tyre): reference values of the published equations at
the published coefficients, and the law's properties.

The reference numbers below are the MF 6.1 equations (Pacejka 2012, 4.E9-4.E67) evaluated by
hand at the FSAE set's coefficients (models/tyres/fsae_mf61.yaml); the closed forms are noted
beside each.
"""

import math

import numpy as np
import pytest

from cornering.car.tyre import (camber_stiffness, cornering_stiffness, forces, load_tyre,
                                peak_friction, pure_forces, tyre_path)
from cornering.common.schema import ModelError


@pytest.fixture(scope="module")
def p():
    return load_tyre(tyre_path("fsae_mf61"))


def test_set_is_the_published_one_with_our_marked_changes(p):
    assert p.version == 61 and p.fnomin == 1000.0
    assert (p.PKY1, p.PKY2, p.PKY4, p.PKY6, p.PDY1, p.PDY2, p.PCY1) == (-45, 2, 2, -2, 3, -0.5, 1.3)
    assert (p.PKX1, p.PDX1, p.RBX1, p.RBY1, p.RVY4) == (50, 2.5, 10, 4.9, 20)
    # ours, each with its reason in the file
    assert (p.LMUX, p.LMUY, p.PKX2) == (0.6, 0.6, 0.0)
    assert set(p.assumptions) == {"LMUX", "LMUY", "PKX2"}


def test_cornering_stiffness_closed_form(p):
    # K_ya = PKY1 Fz0 sin(PKY4 atan(Fz/(PKY2 Fz0))): at Fz = Fz0, sin(2 atan(1/2)) = 4/5
    assert cornering_stiffness(p, 1000.0) == pytest.approx(-36000.0, rel=1e-12)
    h = 1e-7
    slope = (forces(p, 0.0, h, 0.0, 1000.0)[1] - forces(p, 0.0, -h, 0.0, 1000.0)[1]) / (2 * h)
    assert slope == pytest.approx(-36000.0, rel=1e-6)
    # at 500 N: sin(2 atan(1/4)) = 8/17
    assert cornering_stiffness(p, 500.0) == pytest.approx(-45000.0 * 8 / 17, rel=1e-12)


def test_camber_thrust_closed_form(p):
    # MF 6.1 with PVY3 = PVY4 = 0: S_Hy = K_yg0 sin(g)/K_ya, so dF_y/dg = K_yg0 = PKY6 Fz
    assert camber_stiffness(p, 1000.0) == pytest.approx(-2000.0, rel=1e-6)
    assert camber_stiffness(p, 700.0) == pytest.approx(-1400.0, rel=1e-6)
    # toward the lean: positive inclination (top toward -y) pushes toward -y
    assert forces(p, 0.0, 0.0, math.radians(2), 800.0)[1] < 0


def test_peak_values(p):
    # mu_y = (PDY1 + PDY2 dfz) LMUY: 3 x 0.6 at Fz0; 1.8 x 1000 N peak
    a = np.tan(np.radians(np.linspace(0.0, 30.0, 30001)))
    fy = -forces(p, 0 * a, a, 0 * a, np.full_like(a, 1000.0))[1]
    assert fy.max() == pytest.approx(1800.0, rel=1e-7)
    mux, muy = peak_friction(p, 1500.0)
    assert muy == pytest.approx((3.0 - 0.5 * 0.5) * 0.6)
    assert mux == pytest.approx((2.5 - 0.1 * 0.5) * 0.6)
    k = np.linspace(0.0, 0.5, 20001)
    fx = forces(p, k, 0 * k, 0 * k, np.full_like(k, 1000.0))[0]
    assert fx.max() == pytest.approx(1500.0, rel=1e-7)
    # slip stiffness PKX1 Fz (PKX2 = PKX3 = 0)
    h = 1e-8
    assert (forces(p, h, 0.0, 0.0, 800.0)[0] - forces(p, -h, 0.0, 0.0, 800.0)[0]) / (2 * h) \
        == pytest.approx(50 * 800.0, rel=1e-6)


def test_combined_slip_weights_closed_form(p):
    kappa, ta, fz = 0.05, 0.1, 1000.0
    fx0, fy0 = pure_forces(p, kappa, ta, 0.0, fz)
    fx, fy = forces(p, kappa, ta, 0.0, fz)
    # G_xa = cos(RCX1 atan(RBX1 cos(atan(RBX2 k)) a)): 10 cos(atan 0.6) = 8.5749,
    # cos(0.9 atan 0.85749)
    bxa = 10.0 / math.sqrt(1.36)
    assert fx / fx0 == pytest.approx(math.cos(0.9 * math.atan(bxa * 0.1)), rel=1e-12)
    assert fx / fx0 == pytest.approx(0.803321, abs=1e-6)
    # G_yk = cos(RCY1 atan(RBY1 cos(atan(RBY2 a)) k)); S_Vyk = 0 (RVY1..3 = 0)
    byk = 4.9 / math.sqrt(1.0 + 0.22 ** 2)
    assert fy / fy0 == pytest.approx(math.cos(math.atan(byk * 0.05)), rel=1e-12)
    assert fy / fy0 == pytest.approx(0.972546, abs=1e-6)


def test_zero_cases_and_symmetry(p):
    assert forces(p, 0.0, 0.0, 0.0, 900.0) == (0.0, 0.0)
    assert forces(p, 0.1, 0.1, 0.05, 0.0) == (0.0, 0.0)
    assert forces(p, 0.1, 0.1, 0.05, -50.0) == (0.0, 0.0)
    rng = np.random.default_rng(1)
    k, a = rng.uniform(-0.3, 0.3, 200), rng.uniform(-0.4, 0.4, 200)
    g = rng.uniform(-0.1, 0.1, 200)
    fz = rng.uniform(100, 2000, 200)
    fx1, fy1 = forces(p, k, a, g, fz)
    fx2, fy2 = forces(p, -k, -a, -g, fz)
    np.testing.assert_allclose(fx2, -fx1, atol=1e-9)
    np.testing.assert_allclose(fy2, -fy1, atol=1e-9)
    # scalar and array backends agree
    for i in range(5):
        s = forces(p, float(k[i]), float(a[i]), float(g[i]), float(fz[i]))
        assert s[0] == pytest.approx(fx1[i], rel=1e-13) and s[1] == pytest.approx(fy1[i], rel=1e-13)


def test_continuous_past_the_peak(p):
    a = np.tan(np.radians(np.linspace(0, 60, 6001)))
    fy = forces(p, 0 * a, a, 0 * a, np.full_like(a, 800.0))[1]
    assert np.all(np.isfinite(fy)) and np.abs(np.diff(fy)).max() < 0.01 * np.abs(fy).max()


def test_mf52_version_of_the_same_coefficients(p):
    import dataclasses
    p52 = dataclasses.replace(p, version=52)
    # PAC2002's K_ya has the same closed form here (2 for PKY4), but no PKY6 camber stiffness
    assert cornering_stiffness(p52, 1000.0) == pytest.approx(-36000.0, rel=1e-12)
    assert camber_stiffness(p52, 1000.0) == pytest.approx(0.0, abs=1e-9)
    p52g = p52.with_scaling(PHY3=0.01)
    # MF 5.2: S_Hy = PHY3 g: the camber thrust is K_ya PHY3 per radian
    assert camber_stiffness(p52g, 1000.0) == pytest.approx(-36000.0 * 0.01, rel=1e-5)


def test_bad_tyre_files(tmp_path):
    f = tmp_path / "t.yaml"
    f.write_text("schema: cornering-car-tyre/1\nname: x\nprovenance: y\nfittyp: 61\n"
                 "fnomin_N: 1000\ncoefficients: {PCX1: 1.5, PCY1: 1.3, PKY1: -20, PXY9: 1}\n")
    with pytest.raises(ModelError, match="PXY9"):
        load_tyre(f)
    f.write_text("schema: cornering-car-tyre/1\nname: x\nprovenance: y\nfittyp: 7\n"
                 "fnomin_N: 1000\ncoefficients: {PCX1: 1.5, PCY1: 1.3}\n")
    with pytest.raises(ModelError, match="fittyp"):
        load_tyre(f)
