"""The Whipple benchmark bicycle (Meijaard et al. 2007) against our steady-state solver.

In the benchmark's linearised equations ``M q'' + v C1 q' + (g K0 + v² K2) q = f`` a constant
(roll, steer) is a steady turn. With tyres so stiff that they hardly slip (the benchmark's wheels
roll without slip) and no tyre moments, our nonlinear solver at small angles must reproduce the
benchmark's ratio roll/steer and steering torque/steer at every speed. This tests our kinematics,
mass properties (products of inertia, the axis change from the benchmark's z-down frame) and the
gyroscopic and centrifugal terms against published numbers.
"""

import dataclasses
import math

import numpy as np
import pytest

from cornering.params import load_bike
from cornering.steady import solve_turn

G = 9.81
# published (references.md); benchmark axes, q = (roll, steer)
K0 = np.array([[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]])
K2 = np.array([[0.0, 76.59734589573222], [0.0, 2.65431523794604]])


def _no_slip(bike):
    def stiff(w):
        p = dataclasses.replace(w.tyre, d1=1e4, d2=0.0, camber_ratio=0.0, d6=0.0,
                                twist_coeff_m_per_rad=0.0, trail0_m=0.0, rolling_resistance=0.0)
        return dataclasses.replace(w, tyre=p)
    return dataclasses.replace(bike, front_wheel=stiff(bike.front_wheel),
                               rear_wheel=stiff(bike.rear_wheel))


@pytest.mark.parametrize("v", [2.0, 4.29238253634111, 5.0, 8.0])
def test_steady_turn_matches_benchmark_stiffness(v):
    bike = _no_slip(load_bike("whipple"))
    res = solve_turn(bike, 30000.0, v)   # small angles: the linear regime
    assert res.ok and res.residual < 1e-9
    K = G * K0 + v ** 2 * K2
    roll_per_steer = -K[0, 1] / K[0, 0]              # row 1: no roll torque
    torque_per_steer = K[1, 0] * roll_per_steer + K[1, 1]
    assert res.roll / res.steer == pytest.approx(roll_per_steer, rel=1e-6)
    assert res.steer_torque / res.steer == pytest.approx(torque_per_steer, rel=1e-6)


def test_benchmark_model_loads_with_published_values():
    bike = load_bike("whipple")
    assert bike.mass == pytest.approx(94.0)
    assert bike.ground_trail == pytest.approx(0.08)
    assert math.degrees(bike.caster) == pytest.approx(18.0)
    assert not bike.corrections
    assert bike.rear_frame.inertia[0, 2] == pytest.approx(-2.4)   # z-down 2.4 -> z-up -2.4
