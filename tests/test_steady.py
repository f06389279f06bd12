"""Steady-state solver: limit checks, equilibrium, mirror symmetry, torque split, kinematics."""

import dataclasses
import math

import numpy as np
import pytest

from cornering.bike.params import known_bikes, load_bike, with_rolling_resistance
from cornering.bike.steady import (IDX, N_UNKNOWNS, VehicleData, evaluate, kinematics,
                              max_feasible_speed, solve_batch, solve_turn)

G = 9.81


def _with_wheels(bike, **changes):
    """A copy of ``bike`` with the same changes applied to both wheels."""
    fw = dataclasses.replace(bike.front_wheel, **changes)
    rw = dataclasses.replace(bike.rear_wheel, **changes)
    return dataclasses.replace(bike, front_wheel=fw, rear_wheel=rw)


def _knife_edge(bike, spin=0.0):
    fw = dataclasses.replace(bike.front_wheel, torus_radius=bike.front_wheel.radius,
                             spin_inertia=spin or 0.0)
    rw = dataclasses.replace(bike.rear_wheel, torus_radius=bike.rear_wheel.radius,
                             spin_inertia=spin or 0.0)
    return dataclasses.replace(bike, front_wheel=fw, rear_wheel=rw)


@pytest.fixture(scope="module")
def venox():
    return load_bike("venox")


# ---------------------------------------------------------------- limits (docs/model.md)

@pytest.mark.parametrize("name", ["venox", "motorcycle1", "choinori"])
@pytest.mark.parametrize("R,V", [(1000.0, 30.0), (2000.0, 50.0)])
def test_knife_edge_no_spin_roll_is_atan_of_com_acceleration(name, R, V):
    bike = _knife_edge(load_bike(name))
    res = solve_turn(bike, R, V)
    assert res.ok
    expected = math.atan(res.com_speed ** 2 / (G * res.com_radius))
    assert math.degrees(abs(res.roll - expected)) < 0.01


def test_thick_tyres_follow_crown_radius_correction(venox):
    t = 0.05
    bike = _with_wheels(venox, spin_inertia=0.0)
    fw = dataclasses.replace(bike.front_wheel, torus_radius=bike.front_wheel.radius - t)
    rw = dataclasses.replace(bike.rear_wheel, torus_radius=bike.rear_wheel.radius - t)
    bike = dataclasses.replace(bike, front_wheel=fw, rear_wheel=rw)
    h = bike.total.com[2]
    for R, V in ((300.0, 15.0), (300.0, 30.0), (500.0, 40.0)):
        res = solve_turn(bike, R, V)
        phi0 = math.atan(V ** 2 / (G * R))
        approx = phi0 + math.asin(t * math.sin(phi0) / (h - t))
        knife = math.atan(res.com_speed ** 2 / (G * res.com_radius))
        # the correction explains the extra roll of thick tyres to within a few percent of itself
        assert abs(res.roll - approx) < 0.05 * (approx - phi0) + math.radians(0.02)
        assert res.roll - knife > 0.5 * (approx - phi0)


def test_spin_inertia_raises_roll_by_gyroscopic_ratio(venox):
    base = _knife_edge(venox)
    spin = _knife_edge(venox)
    spin = dataclasses.replace(
        spin, front_wheel=dataclasses.replace(spin.front_wheel, spin_inertia=venox.front_wheel
                                              .spin_inertia),
        rear_wheel=dataclasses.replace(spin.rear_wheel, spin_inertia=venox.rear_wheel.spin_inertia))
    R, V = 200.0, 25.0
    a, b = solve_turn(base, R, V), solve_turn(spin, R, V)
    omega = V / R
    gyro = sum(w.spin_inertia * V / w.radius for w in (venox.front_wheel, venox.rear_wheel))
    # roll moment balance: m g h sin(phi) = m a h cos(phi) + gyro*omega*cos(phi)
    m, h = venox.mass, venox.total.com[2]
    ratio = gyro * omega / (m * G * h)
    predicted = math.atan(math.tan(a.roll) + ratio) - a.roll
    assert b.roll > a.roll
    assert abs((b.roll - a.roll) - predicted) < 0.15 * predicted


# ---------------------------------------------------------------- equilibrium

@pytest.mark.parametrize("name", known_bikes())
def test_every_model_solves_a_mild_turn(name):
    bike = load_bike(name)
    res = solve_turn(bike, 50.0, 10.0)
    assert res.ok, res.message()
    assert res.residual < 1e-8
    assert 5.0 < math.degrees(res.roll) < 20.0
    assert res.normal_load_front > 0 and res.normal_load_rear > 0
    assert not res.warnings


@pytest.mark.parametrize("R,V", [(50.0, 20.0), (20.0, 8.0), (150.0, 30.0)])
def test_recomputed_forces_and_moments_balance(venox, R, V):
    """Newton-Euler from the reported bodies and contact forces, written independently."""
    res = solve_turn(venox, R, V)
    assert res.residual < 1e-8
    b = res.bodies
    omega = b["omega"] * np.array([0, 0, 1.0])
    centre = b["centre"]
    g = np.array([0, 0, -b["gravity"]])
    F = np.zeros(3)
    M = np.zeros(3)
    for part in ("front", "rear"):
        body = b[part]
        r = body["com"]
        rel = r - centre
        acc = -np.dot(omega, omega) * np.array([rel[0], rel[1], 0.0])
        H = body["inertia"] @ omega + body["spin_inertia"] * body["spin"] * body["spin_axis"]
        F += body["mass"] * (g - acc)
        M += np.cross(r, body["mass"] * (g - acc)) - np.cross(omega, H)
    for c in b["contacts"].values():
        F += c["force"]
        M += np.cross(c["point"], c["force"]) + c["moment"]
    scale = venox.mass * G
    assert np.max(np.abs(F)) / scale < 1e-8
    assert np.max(np.abs(M)) / (scale * venox.wheelbase) < 1e-8
    # reported loads carry the weight; lateral forces match the contact force vectors
    assert res.normal_load_front + res.normal_load_rear == pytest.approx(scale, rel=1e-9)


def test_steering_torque_parts_sum_to_total(venox):
    for R, V in ((50.0, 20.0), (30.0, 5.0), (200.0, 30.0)):
        res = solve_turn(venox, R, V)
        assert sum(res.steer_torque_parts.values()) == pytest.approx(res.steer_torque, abs=1e-9)
        assert {"gravity", "inertial", "gyroscopic", "normal_load", "lateral_force",
                "longitudinal_force", "aligning_moment", "twisting_moment",
                "rolling_resistance"} <= set(res.steer_torque_parts)


def test_front_wheel_spin_balance_gives_large_longitudinal_force_at_high_lean(venox):
    """docs/simulation-findings.md §5: about -46 N instead of -f N = -15 N at 43 deg lean
    (measured with rolling resistance as an axle moment)."""
    res = solve_turn(with_rolling_resistance(venox, "axle-moment"), 50.0, 20.0)
    assert math.degrees(res.roll) == pytest.approx(43.5, abs=0.2)
    assert res.longitudinal_force_front == pytest.approx(-46.0, abs=2.0)
    assert abs(res.longitudinal_force_front) > 2.5 * 0.015 * res.normal_load_front


def test_shifted_normal_in_the_spin_balance_and_the_steering_torque(venox):
    """The shifted normal force's moment is f_w r N cos γ about the front axle (the axle moment's
    f_w N r_roll), so the free wheel's longitudinal force is smaller by about
    f_w N (1 − r cos γ / r_roll); about the steering axis it adds f_w r N sin φ cos ε."""
    axle = solve_turn(with_rolling_resistance(venox, "axle-moment"), 50.0, 20.0)
    res = solve_turn(venox, 50.0, 20.0)            # the default: the seed's shifted normal
    w, f_w = venox.front_wheel, venox.front_wheel.tyre.rolling_resistance
    gam = res.camber_front
    r_roll = w.torus_radius + w.crown_radius * math.cos(gam)
    shift = f_w * res.normal_load_front * (1.0 - w.radius * math.cos(gam) / r_roll)
    assert shift > 3.0                                                  # newtons, not noise
    assert res.longitudinal_force_front - axle.longitudinal_force_front == pytest.approx(
        shift, rel=0.02)
    assert axle.steer_torque_parts["rolling_resistance"] == pytest.approx(0.0, abs=1e-12)
    part = f_w * w.radius * res.normal_load_front * math.sin(res.roll) * math.cos(venox.caster)
    assert res.steer_torque_parts["rolling_resistance"] == pytest.approx(part, rel=0.03)


# ---------------------------------------------------------------- symmetry

@pytest.mark.parametrize("name", ["venox", "yamaha"])
def test_right_turn_mirrors_left_turn(name):
    bike = load_bike(name)
    left = solve_turn(bike, 40.0, 15.0, turn="left")
    right = solve_turn(bike, 40.0, 15.0, turn="right")
    assert left.turn == "left" and right.turn == "right"
    for f in dataclasses.fields(left):
        a, b = getattr(left, f.name), getattr(right, f.name)
        if isinstance(a, float):
            assert a == pytest.approx(b, abs=1e-9, rel=1e-9), f.name
    for k, v in left.steer_torque_parts.items():
        assert v == pytest.approx(right.steer_torque_parts[k], abs=1e-9)
    # and the internal state really is mirrored, not copied
    bl, br = left.bodies["front"]["com"], right.bodies["front"]["com"]
    assert bl[1] == pytest.approx(-br[1], abs=1e-9) and abs(bl[1]) > 0.1


# ---------------------------------------------------------------- roll input

def test_roll_input_inverts_speed_input(venox):
    a = solve_turn(venox, 60.0, 17.0)
    b = solve_turn(venox, 60.0, roll=a.roll)
    assert b.ok
    assert b.speed == pytest.approx(17.0, rel=1e-8)
    assert b.steer_torque == pytest.approx(a.steer_torque, abs=1e-7)


@pytest.mark.parametrize("name,R,roll", [("motorcycle1", 300.0, 0.6), ("venox", 100.0, 0.8),
                                         ("yamaha", 300.0, 0.8)])
def test_roll_input_reaches_fast_turns(name, R, roll):
    """A turn given by its roll, tens of m/s from the first guess's speed, is found (the speed's
    Newton step was once limited like an angle, 0.2 m/s, and these turns were reported as
    beyond the rear tyre's grip); it is the turn solved at that speed."""
    bike = load_bike(name)
    b = solve_turn(bike, R, roll=roll)
    assert b.ok, b.message()
    a = solve_turn(bike, R, b.speed)
    assert a.ok and a.roll == pytest.approx(roll, abs=1e-10)


# ---------------------------------------------------------------- kinematics vs thesis formulas

@pytest.mark.parametrize("phi_deg,delta_deg", [(0, 10), (30, 2), (45, -3), (20, 25)])
def test_kinematic_steer_and_front_camber_match_thesis_formulas(venox, phi_deg, delta_deg):
    vd = VehicleData.from_bike(venox)
    phi, delta = math.radians(phi_deg), math.radians(delta_deg)
    z = np.zeros(1)
    k = kinematics(vd, z, np.array([phi]), np.array([delta]), z)
    eps = venox.caster
    # Cossalter: tan(Delta) = sin(d) cos(e) / (cos(phi) cos(d) - sin(phi) sin(e) sin(d))
    sd, cd, se, ce = math.sin(delta), math.cos(delta), math.sin(eps), math.cos(eps)
    kin = math.atan2(sd * ce, math.cos(phi) * cd - math.sin(phi) * se * sd)
    fr, ff = k["rc"].forward[0], k["fc"].forward[0]
    ours = math.atan2(fr[0] * ff[1] - fr[1] * ff[0], fr @ ff)
    assert ours == pytest.approx(kin, abs=1e-12)
    # front camber: sin(phi_f) = cos(delta) sin(phi) + cos(phi) sin(delta) sin(eps)
    camber = math.asin(cd * math.sin(phi) + math.cos(phi) * sd * se)
    assert k["fc"].camber[0] == pytest.approx(camber, abs=1e-12)


# ---------------------------------------------------------------- outputs and failures

def test_steering_ratio_class_and_sign(venox):
    low = solve_turn(venox, 30.0, 8.0)
    assert low.steering_ratio > 0
    assert low.steering_class in ("understeer", "oversteer", "neutral")
    assert (low.steering_ratio > 1) == (low.steering_class == "oversteer")
    # at large radius and high speed the Venox counter-steers (negative steer)
    hi = solve_turn(venox, 250.0, 33.0)
    assert hi.ok
    if hi.steer < 0:
        assert hi.steering_ratio < 0 and hi.steering_class == "counter-steering"


def test_infeasible_turn_names_limit_and_max_speed(venox):
    res = solve_turn(venox, 50.0, 30.0)
    assert not res.ok
    assert "tyre" in res.limit and ("grip" in res.limit or "peak" in res.limit)
    vmax = res.max_feasible_speed
    assert 15.0 < vmax < 30.0
    assert f"{vmax:.2f}" in res.message()
    assert solve_turn(venox, 50.0, vmax).ok
    assert not solve_turn(venox, 50.0, vmax * 1.01, find_limit=False).ok


def test_max_feasible_speed_scales_with_radius(venox):
    v1 = max_feasible_speed(venox, 20.0)
    v2 = max_feasible_speed(venox, 80.0)
    assert v2 == pytest.approx(2 * v1, rel=0.1)


def test_outside_tyre_data_is_a_warning_not_a_failure(venox):
    """Close to the grip limit the slip passes lambda_max: flagged, still solved."""
    vmax = max_feasible_speed(venox, 50.0)
    res = solve_turn(venox, 50.0, 0.999 * vmax)
    assert res.ok
    slips = (abs(res.slip_front) > venox.front_wheel.tyre.slip_max_rad,
             abs(res.slip_rear) > venox.rear_wheel.tyre.slip_max_rad)
    assert any(slips) == bool(res.warnings)


@pytest.mark.parametrize("kw", [dict(speed=-1.0), dict(speed=0.0), dict(speed=float("nan")),
                                dict(speed=None)])
def test_bad_inputs_raise_value_error(venox, kw):
    with pytest.raises(ValueError):
        solve_turn(venox, 50.0, **kw)
    with pytest.raises(ValueError):
        solve_turn(venox, -5.0, 10.0)


def test_batch_equals_single(venox):
    R = np.array([20.0, 50.0, 120.0])
    V = np.array([7.0, 15.0, 25.0])
    b, det, *_ = solve_batch(venox, R, speed=V)
    for i in range(3):
        one = solve_turn(venox, R[i], V[i])
        assert b.x[i, IDX["phi"]] == pytest.approx(one.roll, abs=1e-10)
        assert b.x[i, IDX["tau"]] == pytest.approx(one.steer_torque, abs=1e-8)
    assert b.x.shape == (3, N_UNKNOWNS + 1)
    r, _ = evaluate(VehicleData.from_bike(venox), b.x[:, :N_UNKNOWNS], R, V, np.ones(3))
    assert np.max(np.abs(r)) < 1e-10


def test_radial_compliance_lowers_the_wheels_by_load_over_stiffness(venox):
    k = 2e6
    soft = solve_turn(venox, 50.0, 20.0, tyre_stiffness=k)
    assert soft.ok and soft.residual < 1e-8
    w = venox.rear_wheel
    centre = soft.bodies["contacts"]["rear"]["wheel_centre"]
    expected = w.torus_radius * math.cos(soft.roll) + w.crown_radius - soft.normal_load_rear / k
    assert centre[2] == pytest.approx(expected, abs=1e-12)
    # the compliant turn tends to the rigid one as 1/k (first order in the deflection N/k)
    k_stiff = 1e9
    stiff = solve_turn(venox, 50.0, 20.0, tyre_stiffness=k_stiff)
    rigid = solve_turn(venox, 50.0, 20.0)
    for q in ("roll", "steer_torque"):
        d_soft = getattr(soft, q) - getattr(rigid, q)
        d_stiff = getattr(stiff, q) - getattr(rigid, q)
        assert d_stiff == pytest.approx(d_soft * k / k_stiff, rel=0.02)
    # a softer tyre is a thinner one: less roll at high lean (docs/simulation-findings.md §4)
    assert soft.roll < rigid.roll


@pytest.mark.parametrize("name", ["venox", "benchmark_bicycle"])
def test_newton_details_and_first_guesses(name):
    """Newton's details are evaluate's at its solutions; the single turns' first guess (with
    the tyres' slips) reaches the maps' solutions, in fewer full-Newton iterations."""
    bike = load_bike(name)
    R = np.array([15.0, 40.0, 150.0, 30.0])
    V = np.array([6.0, 12.0, 25.0, 9.0])
    for broyden in (True, False):
        for bank in (0.0, 0.08):
            b, det, RR, d, vd = solve_batch(bike, R, speed=V, broyden=broyden, bank=bank)
            _, ref = evaluate(vd, b.x[:, :-1], RR, b.x[:, -1], d, bank)
            assert det["kin"]["fc"].point.shape == ref["kin"]["fc"].point.shape
            for key in ("slip_f", "fy_r", "F_f", "M_r", "drive_torque", "spin_f"):
                np.testing.assert_allclose(det[key], ref[key], rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(det["kin"]["fc"].point, ref["kin"]["fc"].point,
                                       rtol=1e-13, atol=1e-13)
            g, *_ = solve_batch(bike, R, speed=V, broyden=False, bank=bank, slip_guess=True)
            assert b.converged.all() and g.converged.all()
            np.testing.assert_allclose(g.x, b.x, rtol=1e-8, atol=1e-8)
            if not broyden:
                assert np.all(g.iterations <= b.iterations)
