"""The car's four-wheel steady-state solver (cornering.car.steady) and the textbook formulas."""

import numpy as np
import pytest

from cornering.car.model import load_car
from cornering.car.steady import solve_turn
from cornering.car.textbook import seed_load_transfer, textbook_turn
from cornering.car.vehicle import vehicle


@pytest.fixture(scope="module")
def car():
    return load_car("fs-upct")


@pytest.fixture(scope="module")
def left(car):
    return solve_turn(car, 15.0, 10.0)


def test_converges_and_balances(car, left):
    vm = vehicle(car)
    assert left.ok and left.residual < 1e-10
    # vertical balance: the four loads carry the whole car
    assert left.normal_loads.sum() == pytest.approx(vm.total_mass * car.gravity, rel=1e-9)
    # a left turn loads the right wheels, rolls the body out and steers left
    n = left.normal_loads
    assert n[1] > n[0] and n[3] > n[2]
    assert left.roll > 0 and left.steer > car.wheelbase / 15.0
    assert np.all(left.slip_angles > 0) and np.all(left.lateral_forces > 0)
    # the lateral forces carry the centripetal force (to the tyres' small steer and slip angles)
    assert left.lateral_forces.sum() == pytest.approx(vm.total_mass * 100.0 / 15.0, rel=0.02)


def test_right_turn_is_the_mirror(car, left):
    right = solve_turn(car, 15.0, 10.0, turn="right")
    assert right.ok
    for a in ("roll", "steer", "body_slip", "pitch", "drive_torque"):
        assert getattr(right, a) == pytest.approx(getattr(left, a), rel=1e-9, abs=1e-12)
    np.testing.assert_allclose(right.normal_loads, left.normal_loads[[1, 0, 3, 2]], rtol=1e-9)
    np.testing.assert_allclose(right.slip_angles, left.slip_angles[[1, 0, 3, 2]], rtol=1e-7)


def test_lateral_acceleration_input(car, left):
    t = solve_turn(car, 15.0, lateral_accel=100.0 / 15.0, guess=left)
    assert t.speed == pytest.approx(10.0, rel=1e-12)
    assert t.roll == pytest.approx(left.roll, rel=1e-9)


def test_standing_still_holds_the_design_travel(car):
    """The spring preloads (virtual work at design) hold every corner at zero travel."""
    vm = vehicle(car)
    t = solve_turn(car, 1e5, 0.5)
    assert t.ok
    assert np.abs(t.travel).max() < 5e-6
    np.testing.assert_allclose(t.normal_loads[[0, 2]], [vm.static_load["front"],
                                                        vm.static_load["rear"]], atol=0.1)


def test_textbook_formulas_against_the_solver(car, left):
    tb = textbook_turn(car, left.lateral_accel, 15.0)
    lt = left.load_transfer()
    # the seed's load transfer is within 10 % of the solver's here, the roll within 40 %:
    # approximations (no roll-centre migration, no tyre rate, no camber), a result, not a match
    assert tb["load_transfer_front"] == pytest.approx(lt[0], rel=0.10)
    assert tb["load_transfer_rear"] == pytest.approx(lt[1], rel=0.10)
    assert tb["roll"] == pytest.approx(left.roll, rel=0.40)
    parts = sum(tb[f"load_transfer_front_{k}"] for k in ("unsprung", "geometric", "elastic"))
    assert parts == pytest.approx(tb["load_transfer_front"])


def test_seed_load_transfer_not_reproduced_and_why(car):
    s = seed_load_transfer(car)
    assert s["printed"] == {"front": 454.81, "rear": 447.89}
    # with the 300 mm CoG the formula gives 2.6 % and 6.5 % more than printed
    assert s["model"]["front"] == pytest.approx(466.6, abs=0.5)
    assert s["model"]["rear"] == pytest.approx(477.1, abs=0.5)
    # each printed value needs its own CoG height: one car cannot have both
    h = s["cg_height_needed"]
    assert abs(h["front"] - h["rear"]) > 0.005
    # and no single (mass, height) with the hardpoints' roll centres is a car
    assert s["joint"]["mass"] < 200
