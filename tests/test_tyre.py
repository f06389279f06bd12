"""Reference and property tests of the shared tyre law (``cornering.bike.tyre``).

The reference numbers are computed by hand from the seed's formula layout (docs/seed-parameters.md,
"Tyres"): λ_eq, S_H, B, ... exactly as printed there, not from the code's rearranged expression.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cornering.bike import tyre
from cornering.bike.tyre import (
    TyreParams,
    aligning_moment,
    lateral_force,
    longitudinal_force,
    normal_moment,
    outside_data,
    peak_force,
    peak_slip,
    pneumatic_trail,
    rolling_resistance_arm,
    rolling_resistance_kernel,
    rolling_resistance_moment,
    rolling_resistance_moments,
    seed_front,
    seed_rear,
    twisting_moment,
    tyre_params_from_mapping,
)

TYRE_FILE = Path(__file__).resolve().parents[1] / "models" / "tyres" / "seed_mf.yaml"

FRONT = seed_front(1000.0)          # N0 = 1000 N
REAR = seed_rear(1300.0)            # N0 = 1300 N
BOTH = pytest.mark.parametrize("p", [FRONT, REAR], ids=["front", "rear"])


def d0_of(p, camber, load):
    """Independent D0 = d4 N / (1 + d7 γ²) [N]."""
    return p.d4 * load / (1.0 + p.d7 * camber**2)


def c_lambda_of(p, camber, load):
    """Independent C_λ = (d1 N0 + d2 (N − N0)) / (1 + d5 γ²) [N/rad]."""
    c0 = p.d1 * p.nominal_load_N + p.d2 * (load - p.nominal_load_N)
    return c0 / (1.0 + p.d5 * camber**2)


slips = st.floats(-1.5, 1.5)
cambers = st.floats(-1.4, 1.4)
loads = st.floats(0.0, 1e5)
fxs = st.floats(-3000.0, 3000.0)


# --------------------------------------------------------------------------------------------------
# Hand-computed reference values
# --------------------------------------------------------------------------------------------------


def test_reference_value_combined_slip_camber_and_fx():
    """F_y, peak slip and peak force against a step-by-step hand calculation."""
    # Seed front tyre, N0 = 1000 N; λ = 0.05 rad, γ = 0.5 rad, N = 1500 N, F_x = 300 N.
    #   C_λ0 = d1 N0 + d2 (N − N0) = 14·1000 + 9·500            = 18500 N/rad
    #   1 + d5 γ² = 1 + 0.15·0.25 = 1.0375;  1 + d7 γ² = 1.0375 as well (d5 = d7 = 0.15)
    #   C_λ  = 18500 / 1.0375                                   = 17831.325301 N/rad
    #   C_γ  = 0.043 · C_λ                                      = 766.746988 N/rad
    #   D0   = 1.2 · 1500 / 1.0375                              = 1734.939759 N
    #   D    = sqrt(1734.939759² − 300²)                        = 1708.805421 N  (D/D0 = 0.984936)
    #   S_V  = 0.1 · 1500 · 0.5 · D/D0 = 75 · 0.984936           = 73.870234 N
    #   S_H  = (C_γ γ − S_V)/C_λ = (383.373494 − 73.870234)/17831.325301 = 0.017357277 rad
    #   B    = C_λ/(C D0) = 17831.325301/(1.6 · 1734.939759)     = 6.423611 1/rad
    #   λ_eq = (D0/D)(0.05 + 0.043·0.5) − 0.043·0.5 = 1.015294·0.0715 − 0.0215 = 0.051093515 rad
    #   X    = B (λ_eq + S_H) = 6.423611 · 0.068450793           = 0.439701
    #   arctan X = 0.414257;  C arctan X = 0.662811;  sin = 0.615335
    #   F_y  = D · 0.615335 + S_V = 1051.487 + 73.870            = 1125.35753 N
    # Peak: X* = tan(π/(2·1.6)) = 1.496606; λ_eq* = X*/B − S_H = 0.215629;
    #   λ* = (D/D0)(λ_eq* + 0.0215) − 0.0215 = 0.212056 rad;  F_peak = D + S_V = 1782.67566 N
    assert lateral_force(FRONT, 0.05, 0.5, 1500.0, 300.0) == pytest.approx(1125.35753, abs=1e-4)
    assert peak_slip(FRONT, 0.5, 1500.0, 300.0) == pytest.approx(0.212056, abs=1e-6)
    assert peak_force(FRONT, 0.5, 1500.0, 300.0) == pytest.approx(1782.67566, abs=1e-4)


def test_reference_value_camber_thrust_alone():
    """Camber thrust at zero slip against a hand calculation."""
    # Seed front, N = N0 = 1000 N, λ = 0, γ = 0.5 rad, F_x = 0 (so D = D0, λ_eq = 0):
    #   C_λ = 14000/1.0375 = 13493.975904 N/rad;  C_γ = 0.043 C_λ = 580.240964 N/rad
    #   D0 = 1200/1.0375 = 1156.626506 N;  S_V = 0.1·1000·0.5 = 50 N
    #   S_H = (580.240964·0.5 − 50)/13493.975904 = 0.017794643 rad;  B = 7.291667 1/rad
    #   X = B S_H = 0.129753;  sin(1.6 arctan X) = sin(1.6·0.129032) = 0.204987
    #   F_y = 1156.626506·0.204987 + 50 = 287.09375 N   (linear C_γ γ would give 290.12 N)
    assert lateral_force(FRONT, 0.0, 0.5, 1000.0) == pytest.approx(287.09375, abs=1e-4)


def test_camber_thrust_small_camber_slope_is_c_gamma():
    """At λ = 0 the small-camber slope is C_γ = camber_ratio · C_λ."""
    # Seed front at N = N0 = 1000 N: C_λ = d1 N0 = 14000 N/rad, C_γ = 0.043 · 14000 = 602 N/rad.
    gamma = 1e-5
    slope = lateral_force(FRONT, 0.0, gamma, 1000.0) / gamma
    assert slope == pytest.approx(602.0, rel=1e-7)
    # Rear at N = N0 = 1300 N: C_γ = 0.04 · 13 · 1300 = 676 N/rad.
    assert lateral_force(REAR, 0.0, gamma, 1300.0) / gamma == pytest.approx(676.0, rel=1e-7)


@BOTH
@pytest.mark.parametrize("load", [300.0, 1000.0, 1300.0, 2500.0])
@pytest.mark.parametrize("fx_frac", [0.0, 0.4, -0.9])
def test_small_slip_slope_is_cornering_stiffness(p, load, fx_frac):
    """At γ = 0 the small-slip slope is C_λ0 = d1 N0 + d2 (N − N0)."""
    # At γ = 0 the slope dF_y/dλ at λ = 0 is C_λ0 = d1 N0 + d2 (N − N0), with or without F_x
    # (λ_eq scales the slip by D0/D exactly as the ellipse scales the peak by D/D0).
    fx = fx_frac * d0_of(p, 0.0, load)
    h = 1e-7
    slope = (lateral_force(p, h, 0.0, load, fx) - lateral_force(p, -h, 0.0, load, fx)) / (2 * h)
    expected = p.d1 * p.nominal_load_N + p.d2 * (load - p.nominal_load_N)
    assert slope == pytest.approx(expected, rel=1e-6)


# --------------------------------------------------------------------------------------------------
# Symmetry and zeros
# --------------------------------------------------------------------------------------------------


@BOTH
@settings(max_examples=300, deadline=None)
@given(slip=slips, camber=cambers, load=loads, fx=fxs)
def test_odd_in_slip_and_camber_jointly(p, slip, camber, load, fx):
    """F_y(−λ, −γ) = −F_y(λ, γ) exactly, for any F_x; moments likewise."""
    f = lateral_force(p, slip, camber, load, fx)
    # exact mirror for floats: every step is sign-symmetric given an odd libm sin/atan
    assert lateral_force(p, -slip, -camber, load, fx) == -f
    assert lateral_force(p, -slip, -camber, load, -fx) == -f     # F_x enters as F_x² only
    assert normal_moment(p, -slip, -camber, load, -f) == -normal_moment(p, slip, camber, load, f)
    # the negative extremum is the mirror of the positive maximum at opposite camber
    if load >= 1.0:   # below, the slip of the peak is −r γ plus a part lost to rounding
        lam_min = -peak_slip(p, -camber, load, fx)
        assert lateral_force(p, lam_min, camber, load, fx) == pytest.approx(
            -peak_force(p, -camber, load, fx), rel=1e-12)


def test_odd_symmetry_numpy_backend():
    """Odd symmetry through the NumPy backend."""
    lam = np.linspace(-1.5, 1.5, 61)[:, None]
    gam = np.linspace(-1.4, 1.4, 29)[None, :]
    for fx in (0.0, 500.0, 5000.0):
        f = lateral_force(FRONT, lam, gam, 1200.0, fx)
        np.testing.assert_allclose(lateral_force(FRONT, -lam, -gam, 1200.0, fx), -f,
                                   rtol=1e-15, atol=1e-12)


@BOTH
@pytest.mark.parametrize("load", [0.0, 10.0, 1000.0, 1e5])
@pytest.mark.parametrize("fx", [0.0, 250.0, -700.0, 1e6])
def test_zero_force_at_zero_slip_and_camber(p, load, fx):
    """No slip and no camber give no force, with or without F_x."""
    assert lateral_force(p, 0.0, 0.0, load, fx) == 0.0
    assert lateral_force(p, np.zeros(3), 0.0, load, fx).tolist() == [0.0, 0.0, 0.0]


@BOTH
@pytest.mark.parametrize("load", [0.0, -1.0, -1e4])
def test_off_the_ground_gives_zero(p, load):
    """N ≤ 0 gives zero forces and zero load-proportional moments."""
    for slip, camber, fx in [(0.1, 0.3, 0.0), (-1.2, 1.4, 500.0), (0.02, -0.7, -1e4)]:
        assert lateral_force(p, slip, camber, load, fx) == 0.0
        assert peak_force(p, camber, load, fx) == 0.0
        assert twisting_moment(p, camber, load) == 0.0
    assert longitudinal_force(p, 0.1, load) == 0.0
    assert rolling_resistance_moment(p, load, 0.3) == 0.0


@BOTH
def test_force_tends_to_zero_as_load_vanishes(p):
    """The force falls continuously to zero as N → 0+."""
    loads_ = np.array([1e-3, 1e-6, 1e-9, 1e-12, 1e-15, 0.0])
    for slip, camber, fx in [(0.1, 0.3, 0.0), (-0.05, 1.0, 0.0), (0.3, 0.5, 1e-7)]:
        f = np.abs(lateral_force(p, slip, camber, loads_, fx))
        # |F_y| <= D0 + |S_V| <= (d4 + d6 |γ|) N
        assert np.all(f <= (p.d4 + p.d6 * abs(camber)) * loads_ + 1e-300)
    # the peak slip tends to −(C_γ/C_λ) γ
    assert peak_slip(p, 0.5, 0.0) == pytest.approx(-p.camber_ratio * 0.5, rel=1e-9)
    assert peak_slip(p, 0.5, 1e-9) == pytest.approx(-p.camber_ratio * 0.5, rel=1e-6)


# --------------------------------------------------------------------------------------------------
# Peak and friction ellipse
# --------------------------------------------------------------------------------------------------


@BOTH
@pytest.mark.parametrize("camber", [-0.9, -0.2, 0.0, 0.3, 0.8, 1.2])
@pytest.mark.parametrize("load", [400.0, 1000.0, 2200.0])
@pytest.mark.parametrize("fx_frac", [0.0, 0.4, -0.9])
def test_peak_matches_dense_numeric_max(p, camber, load, fx_frac):
    """The analytic peak equals a dense numeric maximum over slip."""
    fx = fx_frac * d0_of(p, camber, load)
    lam = np.linspace(-1.5, 1.5, 300_001)                        # Δλ = 1e-5 rad
    f = lateral_force(p, lam, camber, load, fx)
    i = int(np.argmax(f))
    assert f[i] <= peak_force(p, camber, load, fx) * (1 + 1e-15)
    assert f[i] == pytest.approx(peak_force(p, camber, load, fx), rel=1e-8)   # grid resolution
    assert lam[i] == pytest.approx(peak_slip(p, camber, load, fx), abs=2e-5)
    assert lateral_force(p, peak_slip(p, camber, load, fx), camber, load, fx) == pytest.approx(
        peak_force(p, camber, load, fx), rel=1e-13)


@BOTH
@settings(max_examples=200, deadline=None)
@given(camber=cambers, load=st.floats(1.0, 1e5), fx_frac=st.floats(-0.999, 0.999))
def test_peak_force_is_d_plus_sv(p, camber, load, fx_frac):
    """The peak force is D + S_V and bounds the force everywhere."""
    d0 = d0_of(p, camber, load)
    fx = fx_frac * d0
    d = math.sqrt(d0**2 - fx**2)
    sv = p.d6 * load * camber * d / d0
    assert peak_force(p, camber, load, fx) == pytest.approx(d + sv, rel=1e-12)
    # the force never exceeds it, on either side of the peak
    for slip in (-1.5, -0.3, 0.0, 0.05, 0.2, 0.7, 1.5):
        assert lateral_force(p, slip, camber, load, fx) <= (d + sv) * (1 + 1e-12)


@BOTH
def test_friction_ellipse_reduces_peak(p):
    """The peak follows sqrt(D0² − F_x²) and F_y stays continuous past |F_x| = D0."""
    load, camber = 1500.0, 0.0
    d0 = d0_of(p, camber, load)                                  # 1800 N at γ = 0
    assert d0 == pytest.approx(1800.0)
    fx = np.linspace(0.0, 1.2 * d0, 1201)
    peak = peak_force(p, camber, load, fx)
    inside = fx < d0
    np.testing.assert_allclose(peak[inside], np.sqrt(d0**2 - fx[inside] ** 2), rtol=1e-12)
    assert np.all(np.diff(peak) <= 0.0)                          # shrinks as |F_x| grows
    assert np.all(peak[~inside] <= 1e-9 * d0 * 1.0001)           # no lateral grip left
    assert peak_force(p, camber, load, -900.0) == peak_force(p, camber, load, 900.0)
    # The lateral force is continuous in F_x through |F_x| = D0 and never NaN. Near the edge
    # D = sqrt(D0² − F_x²) has a square-root (not Lipschitz) behaviour: steps of ΔF_x move F_y by
    # at most about (1 + C)(D0 + |S_V|) sqrt(2 ΔF_x / D0); a jump would be of the order of F_y.
    for slip, gam in [(0.05, 0.0), (0.3, 0.6), (-0.02, 0.9)]:
        fy = lateral_force(p, slip, gam, load, fx)
        assert np.all(np.isfinite(fy))
        d0g = d0_of(p, gam, load)
        scale = (1 + p.shape_c) * (d0g + p.d6 * load * abs(gam))
        assert np.max(np.abs(np.diff(fy))) <= scale * math.sqrt(2 * (fx[1] - fx[0]) / d0g)
        for eps in (1e-4, 1e-8, 1e-12):
            assert abs(lateral_force(p, slip, gam, load, d0g * (1 - eps))) <= (
                scale * math.sqrt(2 * eps) * 1.01)
        assert abs(lateral_force(p, slip, gam, load, d0g)) <= 1e-8 * scale
        assert abs(fy[-1]) < 1e-6 * d0


@BOTH
@pytest.mark.parametrize("camber", [0.0, 0.5, 1.0])
def test_ellipse_with_camber(p, camber):
    """With camber the whole peak D + S_V scales by D/D0."""
    # With camber the peak is D (1 + d6 N γ / D0): both parts scale with D/D0.
    load = 1200.0
    d0 = d0_of(p, camber, load)
    for fx in (0.0, 0.3 * d0, 0.9 * d0):
        d = math.sqrt(d0**2 - fx**2)
        assert peak_force(p, camber, load, fx) == pytest.approx(
            d * (1 + p.d6 * load * camber / d0), rel=1e-12)


# --------------------------------------------------------------------------------------------------
# Continuity, trail and moments
# --------------------------------------------------------------------------------------------------


@BOTH
@pytest.mark.parametrize("camber", [0.0, 0.4, -1.1])
@pytest.mark.parametrize("fx", [0.0, 600.0])
def test_continuity_past_peak_and_slip_max(p, camber, fx):
    """No jumps in F_y over slip, past the peak and past ±λ_max."""
    # |dF_y/dλ| = C_λ |cos(C arctan X)| / (1 + X²) <= C_λ, so dense steps are bounded by C_λ Δλ.
    load = 1400.0
    lam = np.linspace(-1.5, 1.5, 600_001)
    dlam = lam[1] - lam[0]
    f = lateral_force(p, lam, camber, load, fx)
    assert np.all(np.isfinite(f))
    bound = c_lambda_of(p, camber, load) * dlam
    assert np.max(np.abs(np.diff(f))) <= bound * (1 + 1e-6)
    # specifically across the peak and across ±λ_max
    for edge in (peak_slip(p, camber, load, fx), p.slip_max_rad, -p.slip_max_rad):
        eps = 1e-9
        assert abs(lateral_force(p, edge + eps, camber, load, fx)
                   - lateral_force(p, edge - eps, camber, load, fx)) <= 2 * eps * bound / dlam


@BOTH
def test_pneumatic_trail(p):
    """Trail is t0 (1 − |λ|/λ_max), continuous, and zero beyond λ_max."""
    assert pneumatic_trail(p, 0.0) == p.trail0_m
    assert pneumatic_trail(p, 0.5 * p.slip_max_rad) == pytest.approx(0.5 * p.trail0_m)
    assert pneumatic_trail(p, -0.5 * p.slip_max_rad) == pytest.approx(0.5 * p.trail0_m)
    lam = np.linspace(-1.5, 1.5, 300_001)
    t = pneumatic_trail(p, lam)
    assert np.all(t >= 0.0)
    assert np.all(t[np.abs(lam) >= p.slip_max_rad] == 0.0)
    assert np.max(np.abs(np.diff(t))) <= p.trail0_m / p.slip_max_rad * (lam[1] - lam[0]) * 1.0001
    assert pneumatic_trail(p, p.slip_max_rad) == 0.0
    assert pneumatic_trail(p, p.slip_max_rad * (1 - 1e-9)) == pytest.approx(1e-9 * p.trail0_m)


def test_moments_values_and_signs():
    """Aligning, twisting, total normal and rolling-resistance moments."""
    p = FRONT
    # aligning: force +800 N acting 0.005 m behind the contact (λ = λ_max/2) → −4 N·m about +z
    assert aligning_moment(p, 0.05, 800.0) == pytest.approx(-4.0)
    assert aligning_moment(p, 0.2, 800.0) == 0.0
    # twisting: M1 γ = 0.024 · 1500 · 0.5 = 18 N·m, toward the lean
    assert twisting_moment(p, 0.5, 1500.0) == pytest.approx(18.0)
    assert twisting_moment(REAR, -0.5, 1500.0) == pytest.approx(-21.0)      # 0.028·1500·0.5
    assert normal_moment(p, 0.05, 0.5, 1500.0, 800.0) == pytest.approx(14.0)
    # rolling resistance: 0.015 · 1500 N · 0.3 m = 6.75 N·m
    assert rolling_resistance_moment(p, 1500.0, 0.3) == pytest.approx(6.75)
    lam = np.array([0.0, 0.05, 0.2])
    np.testing.assert_allclose(
        normal_moment(p, lam, 0.5, 1500.0, 800.0),
        aligning_moment(p, lam, 800.0) + twisting_moment(p, 0.5, 1500.0), rtol=1e-15)


AXLE = dataclasses.replace(FRONT, rolling_resistance_model="axle-moment")


def test_rolling_resistance_default_is_the_seeds_shifted_normal():
    """The seed model's form is the default, in the class and in the tyre file."""
    assert FRONT.rolling_resistance_model == REAR.rolling_resistance_model == "shifted-normal"
    assert tyre.ROLLING_RESISTANCE_MODELS[0] == "shifted-normal"


@pytest.mark.parametrize("gamma", [0.0, 0.3, -0.7])
def test_rolling_resistance_reference_values(gamma):
    """By hand, N = 1500 N, r = 0.3 m, r_roll = 0.28 m, f_w = 0.015 (d = 4.5 mm).

    shifted-normal: the force N z at d x ahead: (d x) × (N z) = −d N y, whatever the camber.
    axle-moment: −f_w N r_roll a with a = (0, cos γ, −sin γ) in the tyre frame.
    """
    d = 0.015 * 0.3
    assert rolling_resistance_arm(FRONT, 0.3) == pytest.approx(d)
    m_y, m_z = rolling_resistance_moments(FRONT, 1500.0, gamma, 0.3, 0.28)
    lever = np.array([d, 0.0, 0.0])                      # x forward, y left, z the normal
    moment = np.cross(lever, [0.0, 0.0, 1500.0])
    assert (m_y, m_z) == pytest.approx((moment[1], moment[2]), abs=1e-15)
    assert m_y == pytest.approx(-6.75e-3 * 1000.0)
    axle = np.array([0.0, math.cos(gamma), -math.sin(gamma)])
    m_y, m_z = rolling_resistance_moments(AXLE, 1500.0, gamma, 0.3, 0.28)
    expect = -0.015 * 1500.0 * 0.28 * axle
    assert (m_y, m_z) == pytest.approx((expect[1], expect[2]), abs=1e-15)
    assert math.hypot(m_y, m_z) == pytest.approx(rolling_resistance_moment(AXLE, 1500.0, 0.28))


def test_rolling_resistance_models_differ_by_the_radial_component():
    """About the axle the shifted normal gives −d N cos γ; about the wheel's in-plane radial line
    e = (0, sin γ, cos γ) it gives −d N sin γ, which the axle moment lacks (it is normal to e)."""
    gamma, n, r = 0.45, 900.0, 0.296
    axle = np.array([0.0, math.cos(gamma), -math.sin(gamma)])
    radial = np.array([0.0, math.sin(gamma), math.cos(gamma)])
    shifted = np.array([0.0, *rolling_resistance_moments(FRONT, n, gamma, r, r)])
    pure = np.array([0.0, *rolling_resistance_moments(AXLE, n, gamma, r, r)])
    assert shifted @ axle == pytest.approx(-0.015 * r * n * math.cos(gamma))
    assert shifted @ radial == pytest.approx(-0.015 * r * n * math.sin(gamma))
    assert pure @ axle == pytest.approx(-0.015 * r * n)
    assert pure @ radial == pytest.approx(0.0, abs=1e-15)
    # upright the two are the same moment
    assert rolling_resistance_moments(FRONT, n, 0.0, r, r) == pytest.approx(
        rolling_resistance_moments(AXLE, n, 0.0, r, r))


@pytest.mark.parametrize("p", [FRONT, AXLE], ids=["shifted-normal", "axle-moment"])
def test_rolling_resistance_backends_and_kernel(p):
    """Zero off the ground; floats, arrays and the bound kernel give the same numbers."""
    assert all(v == 0.0 for v in rolling_resistance_moments(p, -10.0, 0.3, 0.3, 0.28))
    rng = np.random.default_rng(3)
    load, gam = rng.uniform(-100, 3000, 20), rng.uniform(-1.2, 1.2, 20)
    rr = rng.uniform(0.2, 0.3, 20)
    ay, az = rolling_resistance_moments(p, load, gam, 0.31, rr)
    kernel = rolling_resistance_kernel(p, 0.31)
    for i in range(20):
        f = rolling_resistance_moments(p, float(load[i]), float(gam[i]), 0.31, float(rr[i]))
        assert all(isinstance(v, float) for v in f)
        assert f == pytest.approx((ay[i], az[i]), rel=1e-14, abs=1e-14)
        assert kernel(float(load[i]), float(gam[i]), float(rr[i])) == f


def test_rolling_resistance_model_is_checked():
    """Unknown models are refused by name, in the class and in a tyre table."""
    with pytest.raises(ValueError, match="rolling_resistance_model.*shifted-normal"):
        dataclasses.replace(FRONT, rolling_resistance_model="contact-force")
    base = dict(tyre.SEED_FRONT)
    assert tyre_params_from_mapping({**base, "rolling_resistance_model": "axle-moment"},
                                    700.0).rolling_resistance_model == "axle-moment"
    with pytest.raises(ValueError, match="rolling_resistance_model"):
        tyre_params_from_mapping({**base, "rolling_resistance_model": "axle"}, 700.0)
    with pytest.raises(TypeError, match="rolling_resistance_model"):
        tyre_params_from_mapping({**base, "rolling_resistance_model": 1}, 700.0)


def test_outside_data():
    """The tyre-data edge |λ| > λ_max, for floats and arrays."""
    assert outside_data(FRONT, 0.1) is False
    assert outside_data(FRONT, -0.1000001) is True
    assert outside_data(REAR, 0.08) is True
    out = outside_data(FRONT, np.array([-0.2, -0.05, 0.0, 0.099, 0.11]))
    assert out.dtype == bool
    assert out.tolist() == [True, False, False, False, True]


# --------------------------------------------------------------------------------------------------
# Longitudinal law
# --------------------------------------------------------------------------------------------------


@BOTH
@pytest.mark.parametrize("load", [200.0, 1500.0, 5e4])
def test_longitudinal_slope_peak_and_oddness(p, load):
    """Longitudinal law: slope long_stiffness · N, peak long_peak · N, odd."""
    h = 1e-8
    slope = (longitudinal_force(p, h, load) - longitudinal_force(p, -h, load)) / (2 * h)
    assert slope == pytest.approx(20.0 * load, rel=1e-7)        # C_κ = 20 N
    kappa = np.linspace(-2.0, 2.0, 400_001)
    fx = longitudinal_force(p, kappa, load)
    np.testing.assert_array_equal(longitudinal_force(p, -kappa, load), -fx)
    assert np.max(fx) == pytest.approx(1.2 * load, rel=1e-9)     # D_x = 1.2 N
    # peak where C_x arctan(B_x κ) = π/2, B_x = 20 / (1.65 · 1.2)
    k_peak = math.tan(math.pi / (2 * 1.65)) / (20.0 / (1.65 * 1.2))
    assert kappa[np.argmax(fx)] == pytest.approx(k_peak, abs=2e-5)
    assert longitudinal_force(p, 0.0, load) == 0.0
    assert longitudinal_force(p, 0.05, load) > 0.0                # driving slip, forward force


# --------------------------------------------------------------------------------------------------
# Backends: float and NumPy agree; no NaN anywhere
# --------------------------------------------------------------------------------------------------


@BOTH
@settings(max_examples=300, deadline=None)
@given(slip=slips, camber=cambers, load=st.floats(-100.0, 1e5), fx=st.floats(-2e5, 2e5),
       kappa=st.floats(-3.0, 3.0), r=st.floats(0.0, 0.5))
def test_float_and_numpy_backends_agree(p, slip, camber, load, fx, kappa, r):
    """Every function gives the same value through both backends."""
    def close(a, b, scale):
        assert isinstance(a, float)
        assert isinstance(b, np.ndarray) and b.shape == (1,)
        assert abs(a - b[0]) <= 1e-12 * (abs(a) + scale)

    arr = np.array
    n = max(load, 0.0)
    close(lateral_force(p, slip, camber, load, fx), lateral_force(p, arr([slip]), camber, load, fx),
          1e-3 * n)
    close(peak_force(p, camber, load, fx), peak_force(p, arr([camber]), load, fx), 1e-3 * n)
    close(peak_slip(p, camber, load, fx), peak_slip(p, camber, arr([load]), fx), 1e-6)
    close(pneumatic_trail(p, slip), pneumatic_trail(p, arr([slip])), 1e-6)
    close(aligning_moment(p, slip, fx), aligning_moment(p, arr([slip]), fx), 1e-6)
    close(twisting_moment(p, camber, load), twisting_moment(p, arr([camber]), load), 1e-6)
    close(normal_moment(p, slip, camber, load, fx), normal_moment(p, slip, camber, arr([load]), fx),
          1e-6)
    close(longitudinal_force(p, kappa, load), longitudinal_force(p, arr([kappa]), load), 1e-3 * n)
    close(rolling_resistance_moment(p, load, r), rolling_resistance_moment(p, load, arr([r])),
          1e-6)
    assert outside_data(p, slip) == bool(outside_data(p, arr([slip]))[0])


def test_backend_types_and_broadcasting():
    """Floats in give floats out; array-likes broadcast to arrays."""
    p = FRONT
    assert type(lateral_force(p, 0.1, 0.2, 1000.0)) is float
    assert type(lateral_force(p, 0.1, 0.2, 1000, 0)) is float            # ints are fine
    out = lateral_force(p, np.linspace(-0.1, 0.1, 5)[:, None], [0.0, 0.5], 1000.0, 100.0)
    assert isinstance(out, np.ndarray) and out.shape == (5, 2)
    assert out[3, 1] == lateral_force(p, float(np.linspace(-0.1, 0.1, 5)[3]), 0.5, 1000.0, 100.0)
    assert peak_slip(p, np.zeros(4), 1000.0).shape == (4,)
    assert longitudinal_force(p, [0.01, 0.02], [1000.0, 0.0]).shape == (2,)


@BOTH
def test_no_nan_for_extreme_inputs(p):
    """Extreme slip, camber, load and F_x never give NaN or inf."""
    lam = np.array([-1.5, -0.3, -1e-12, 0.0, 1e-12, 0.1, 1.5])[:, None, None, None]
    gam = np.array([-1.4, -0.5, 0.0, 0.5, 1.4])[None, :, None, None]
    n = np.array([-1e3, 0.0, 1e-300, 1e-9, 1.0, 1e3, 1e5])[None, None, :, None]
    fx = np.array([-1e7, -2.0e5, -500.0, 0.0, 500.0, 1.2e5, 1e7, np.inf])[None, None, None, :]
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        for value in (lateral_force(p, lam, gam, n, fx), peak_force(p, gam, n, fx),
                      peak_slip(p, gam, n, fx), normal_moment(p, lam, gam, n, fx[..., :-1]),
                      longitudinal_force(p, lam * 10, n), twisting_moment(p, gam, n),
                      pneumatic_trail(p, lam), rolling_resistance_moment(p, n, 0.3)):
            assert np.all(np.isfinite(value))
    # the same extremes through the float backend
    for a in lam.ravel():
        for g in gam.ravel():
            for nn in n.ravel():
                for f in fx.ravel():
                    assert math.isfinite(lateral_force(p, float(a), float(g), float(nn), float(f)))
                    assert math.isfinite(peak_slip(p, float(g), float(nn), float(f)))
    # |F_x| > D0: the lateral force has (essentially) vanished
    assert abs(lateral_force(p, 0.1, 0.5, 1000.0, 5000.0)) < 1e-5


# --------------------------------------------------------------------------------------------------
# Parameters: seed values, file, validation
# --------------------------------------------------------------------------------------------------


def test_seed_values():
    """The seed constants match docs/seed-parameters.md, Tyres."""
    assert (FRONT.d1, FRONT.d2, FRONT.d4, FRONT.d5, FRONT.d6, FRONT.d7) == (
        14, 9, 1.2, 0.15, 0.1, 0.15)
    assert (REAR.d1, REAR.d2, REAR.d4, REAR.d5, REAR.d6, REAR.d7) == (13, 4, 1.2, 0.4, 0.1, 0.15)
    assert (FRONT.shape_c, FRONT.camber_ratio, FRONT.trail0_m, FRONT.slip_max_rad,
            FRONT.twist_coeff_m_per_rad) == (1.6, 0.043, 0.010, 0.10, 0.024)
    assert (REAR.shape_c, REAR.camber_ratio, REAR.trail0_m, REAR.slip_max_rad,
            REAR.twist_coeff_m_per_rad) == (1.6, 0.04, 0.009, 0.075, 0.028)
    for q in (FRONT, REAR):
        assert (q.rolling_resistance, q.long_stiffness, q.long_shape_c, q.long_peak) == (
            0.015, 20.0, 1.65, 1.2)
    assert FRONT.nominal_load_N == 1000.0 and REAR.nominal_load_N == 1300.0


def test_tyre_file_matches_seed_functions():
    """models/tyres/seed_mf.yaml loads to the seed parameter sets."""
    yaml = pytest.importorskip("yaml")
    data = yaml.safe_load(TYRE_FILE.read_text(encoding="utf-8"))
    assert data["name"] == "seed-mf"
    assert data["front"]["nominal_load_N"] == "static"
    assert tyre_params_from_mapping(data["front"], 812.5) == seed_front(812.5)
    assert tyre_params_from_mapping(data["rear"], 950.0) == seed_rear(950.0)


def test_mapping_loader():
    """tyre_params_from_mapping accepts good tables and names bad keys."""
    base = {k: v for k, v in tyre.SEED_FRONT.items()}
    assert tyre_params_from_mapping(base, 700.0) == seed_front(700.0)   # N0 defaults to static
    assert tyre_params_from_mapping({**base, "nominal_load_N": 900}, 700.0).nominal_load_N == 900.0
    minimal = {k: v for k, v in base.items()
               if k not in ("rolling_resistance", "long_stiffness", "long_shape_c", "long_peak")}
    assert tyre_params_from_mapping(minimal, 700.0) == seed_front(700.0)          # class defaults
    with pytest.raises(KeyError, match="d4"):
        tyre_params_from_mapping({k: v for k, v in base.items() if k != "d4"}, 700.0)
    with pytest.raises(KeyError, match="d3"):
        tyre_params_from_mapping({**base, "d3": 1.0}, 700.0)
    with pytest.raises(TypeError, match="d5"):
        tyre_params_from_mapping({**base, "d5": "0.15"}, 700.0)
    with pytest.raises(TypeError, match="shape_c"):
        tyre_params_from_mapping({**base, "shape_c": True}, 700.0)
    with pytest.raises(TypeError, match="nominal_load_N"):
        tyre_params_from_mapping({**base, "nominal_load_N": "dynamic"}, 700.0)
    with pytest.raises(ValueError, match="nominal_load_N"):
        tyre_params_from_mapping(base, None)
    with pytest.raises(ValueError, match="d4"):
        tyre_params_from_mapping({**base, "d4": -1.2}, 700.0)
    with pytest.raises(TypeError):
        tyre_params_from_mapping([("d1", 14)], 700.0)


@pytest.mark.parametrize("field, value", [
    ("d1", 0.0), ("d2", 15.0), ("d4", -1.2), ("d4", 0.0), ("d5", -0.1), ("d7", -0.1),
    ("shape_c", 1.0), ("shape_c", 2.0), ("shape_c", 0.5), ("camber_ratio", -0.01),
    ("trail0_m", -0.001), ("slip_max_rad", 0.0), ("slip_max_rad", -0.1),
    ("twist_coeff_m_per_rad", -0.02), ("nominal_load_N", 0.0), ("nominal_load_N", -100.0),
    ("rolling_resistance", -0.01), ("long_stiffness", 0.0), ("long_shape_c", 2.0),
    ("long_peak", 0.0), ("d6", math.nan), ("d1", math.inf),
])
def test_validation_names_the_field(field, value):
    """Physically impossible values raise ValueError naming the field."""
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(FRONT, **{field: value})


def test_params_are_frozen_and_floats():
    """Parameters are frozen, coerced to float, and replace() validates."""
    p = TyreParams(**{**tyre.SEED_REAR, "d1": 13}, nominal_load_N=1000)
    assert type(p.d1) is float and type(p.nominal_load_N) is float
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.d1 = 1.0  # type: ignore[misc]
    q = dataclasses.replace(p, d4=1.0)
    assert q.d4 == 1.0 and p.d4 == 1.2
    q.validate()
    with pytest.raises(TypeError, match="d4"):
        dataclasses.replace(p, d4="1.2")


def test_float_entry_point_equals_public_functions():
    from cornering.bike.tyre import (lateral_force, longitudinal_force, normal_moment, seed_front,
                                tyre_forces_float)
    p = seed_front(900.0)
    for slip, camber, load, kappa in ((0.03, 0.5, 1000.0, 0.01), (-0.08, -0.2, 400.0, -0.2),
                                      (0.2, 0.9, 0.0, 0.05)):
        fx, fy, mz = tyre_forces_float(p, slip, camber, load, kappa)
        assert fx == longitudinal_force(p, kappa, load)
        assert fy == lateral_force(p, slip, camber, load, fx)
        assert mz == normal_moment(p, slip, camber, load, fy)


def test_longitudinal_slip_inverts_longitudinal_force():
    import numpy as np
    from cornering.bike.tyre import longitudinal_force, longitudinal_slip, seed_rear
    p = seed_rear(1400.0)
    kappa = np.linspace(-0.04, 0.04, 81)
    for load in (300.0, 1400.0):
        fx = longitudinal_force(p, kappa, load)
        assert np.allclose(longitudinal_slip(p, fx, load), kappa, atol=1e-12)
    # small slip: about F/(C_kappa N)
    assert longitudinal_slip(p, 150.0, 1490.0) == pytest.approx(150.0 / (20.0 * 1490.0),
                                                                rel=5e-3)


# --------------------------------------------------------------------------------------------------
# The simulation's fast float kernel against the reference functions
# --------------------------------------------------------------------------------------------------

#: The kernel must reproduce the reference to round-off: relative 1e-12 (forces in N, moment in
#: N·m; the absolute floor is far below any force that matters and only serves exact zeros).
KERNEL_REL, KERNEL_ABS = 1e-12, 1e-9


def _reference_forces(p, slip, camber, load, kappa):
    fx = longitudinal_force(p, kappa, load)
    fy = lateral_force(p, slip, camber, load, fx)
    return fx, fy, normal_moment(p, slip, camber, load, fy)


def _assert_kernel_matches(p, kernel, slip, camber, load, kappa):
    got = kernel(slip, camber, load, kappa)
    want = _reference_forces(p, slip, camber, load, kappa)
    for name, g, w in zip(("F_x", "F_y", "M_z"), got, want):
        assert type(g) is float
        assert math.isclose(g, w, rel_tol=KERNEL_REL, abs_tol=KERNEL_ABS), (
            f"{name}: kernel {g!r} reference {w!r} at slip={slip!r} camber={camber!r} "
            f"load={load!r} kappa={kappa!r}")


@pytest.mark.parametrize("p", [FRONT, REAR, seed_front(713.0),
                               TyreParams(**{**tyre.SEED_REAR, "d2": -30.0, "long_peak": 0.9,
                                             "long_shape_c": 1.2}, nominal_load_N=1500.0)],
                         ids=["front", "rear", "front-713", "odd-params"])
def test_fast_kernel_equals_reference_on_random_inputs(p):
    """50,000 random points over and beyond the operating range: slip ±1.5 rad, camber ±1.4
    rad, loads −100 N to 10 kN (off the ground included), κ ±3 (far past both force peaks,
    so the friction ellipse floor is exercised too)."""
    kernel = tyre.tyre_forces_kernel(p)
    rng = np.random.default_rng(20240611)
    n = 50_000
    slip = rng.uniform(-1.5, 1.5, n)
    camber = rng.uniform(-1.4, 1.4, n)
    load = rng.uniform(-100.0, 1e4, n)
    kappa = np.where(rng.random(n) < 0.5, rng.uniform(-0.05, 0.05, n), rng.uniform(-3, 3, n))
    worst = 0.0
    for a, b, c, d in zip(slip.tolist(), camber.tolist(), load.tolist(), kappa.tolist()):
        got = kernel(a, b, c, d)
        want = _reference_forces(p, a, b, c, d)
        for g, w in zip(got, want):
            assert math.isclose(g, w, rel_tol=KERNEL_REL, abs_tol=KERNEL_ABS), (a, b, c, d, g, w)
            if w:
                worst = max(worst, abs(g - w) / abs(w))
    assert worst <= KERNEL_REL


@settings(max_examples=300, deadline=None)
@given(slip=slips, camber=cambers, load=st.floats(-100.0, 1e5), kappa=st.floats(-3.0, 3.0))
def test_fast_kernel_equals_reference_property(slip, camber, load, kappa):
    for p in (FRONT, REAR):
        _assert_kernel_matches(p, tyre.tyre_forces_kernel(p), slip, camber, load, kappa)


def test_fast_kernel_edge_cases():
    """Zero and negative load, |F_x| at and past the peak, exact zeros and signed zeros."""
    kernel = tyre.tyre_forces_kernel(FRONT)
    for args in ((0.0, 0.0, 1000.0, 0.0), (0.05, 0.6, 0.0, 0.01), (0.05, 0.6, -5.0, 0.01),
                 (-0.0, -0.0, 500.0, -0.0), (0.02, 0.3, 1200.0, 3.0), (0.02, 0.3, 1e-300, 1.0),
                 (1.5, 1.4, 1e5, -3.0), (0.1, 0.0, 1000, 0)):
        _assert_kernel_matches(FRONT, kernel, *args)
    assert kernel(0.05, 0.6, -5.0, 0.01) == (0.0, 0.0, 0.0)


def test_lateral_slip_inverts_lateral_force_on_the_rising_branch():
    """The solver's first guess uses the inverse; beyond the peak force it gives the peak slip."""
    from cornering.bike.tyre import lateral_slip, tyre_moments_arrays
    rng = np.random.default_rng(3)
    for p in (FRONT, REAR):
        gam = rng.uniform(-0.9, 0.9, 500)
        load = rng.uniform(50.0, 3000.0, 500)
        fx = rng.uniform(-0.6, 0.6, 500) * load
        top, bottom = peak_slip(p, gam, load, fx), -peak_slip(p, -gam, load, fx)
        lam = bottom + (top - bottom) * rng.uniform(0.01, 0.99, 500)
        fy = lateral_force(p, lam, gam, load, fx)
        np.testing.assert_allclose(lateral_slip(p, fy, gam, load, fx), lam, rtol=0, atol=1e-12)
        assert lateral_slip(p, 1e6, 0.3, 1000.0) == pytest.approx(peak_slip(p, 0.3, 1000.0),
                                                                 rel=1e-12)
        # the solver's one-call entry point is the same laws
        rr = rng.uniform(0.2, 0.35, 500)
        fy2, m_al, m_tw, m_lat, m_norm = tyre_moments_arrays(p, lam, gam, load, fx, 0.3, rr)
        assert np.array_equal(fy2, fy)
        assert np.array_equal(m_al, aligning_moment(p, lam, fy))
        assert np.array_equal(m_tw, twisting_moment(p, gam, load))
        ref = rolling_resistance_moments(p, load, gam, 0.3, rr)
        assert np.array_equal(m_lat, ref[0]) and np.array_equal(m_norm, ref[1])
