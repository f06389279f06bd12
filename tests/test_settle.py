"""The settle test is not fooled: slow drifts, limit cycles, growing oscillations, a wrong
radius, a heading still turning; and it accepts a steady window with a noise floor.

Synthetic histories sampled every 10 ms, a 2 s window preceded by the window before it (the
growth test reads both), as the simulation records them.
"""

import math

import numpy as np
import pytest

from cornering.common.compare import TOLERANCES
from cornering.common.settle import SettleThresholds, check_settled, window_statistics

DT = 0.01
N = 200                     # samples in the 2 s window
R, V = 50.0, 20.0
ROLL = math.radians(43.5)
TH = SettleThresholds()


def _steady(n=2 * N, radius=R, speed=V):
    t = np.arange(n) * DT
    return t, {"t": t, "roll": np.full(n, ROLL), "steer": np.full(n, 0.0047),
               "steer_torque": np.full(n, 4.0), "speed": np.full(n, speed),
               "radius": np.full(n, radius), "yaw_rate": np.full(n, speed / radius)}


def _verdict(series):
    n = len(series["t"])
    return check_settled(series, n - N, n, R, V, TH)


def _tol(key, value):
    return TOLERANCES[key].limit(value)


def test_a_steady_window_settles():
    assert _verdict(_steady()[1]).settled


def test_a_noise_floor_far_below_the_tolerance_settles():
    """The envelope's unsettled case: std(roll) 1.25e-4 rad, fast jitter, every mean exact."""
    t, s = _steady()
    rng = np.random.default_rng(1)
    s["roll"] = ROLL + 1.25e-4 * np.sqrt(2) * np.sin(2 * np.pi * 7.3 * t) \
        + 2e-5 * rng.standard_normal(t.size)
    s["steer_torque"] = 4.0 + 0.01 * rng.standard_normal(t.size)
    v = _verdict(s)
    assert v.settled, v.detail
    assert np.std(s["roll"][-N:]) > 7e-5, "the old fixed threshold (7e-5 rad) refused it"


def test_a_slow_drift_is_not_settled():
    t, s = _steady()
    # roll creeping by 6 % of its tolerance per window: the mean still moving
    s["roll"] = ROLL + 0.06 * _tol("roll", ROLL) * t / (N * DT)
    v = _verdict(s)
    assert not v.settled and "drift(roll)" in v.detail
    # steering torque on an exponential tail (time constant 20 s) still 0.6 tolerances away;
    # the detection limit of one window: a tail of time constant tau is seen while it is more
    # than drift_fraction * tau / window tolerances away (0.4 at 20 s)
    t, s = _steady()
    s["steer_torque"] = 4.0 + 0.6 * _tol("steer_torque", 4.0) * np.exp(-(t - t[-1]) / 20.0)
    v = _verdict(s)
    assert not v.settled and "drift(steer_torque)" in v.detail


def test_a_limit_cycle_is_not_settled():
    t, s = _steady()
    s["roll"] = ROLL + 0.1 * _tol("roll", ROLL) * np.sin(2 * np.pi * 0.6 * t)
    v = _verdict(s)
    assert not v.settled and "roll" in v.detail
    # slower than the window (0.2 Hz): seen as a drift or a spread at most phases; where a
    # window near an extreme passes, its mean is within the cycle's amplitude of its centre
    tol = _tol("steer", 0.0047)
    accepted = []
    for phase in np.linspace(0.0, 2 * np.pi, 40, endpoint=False):
        t, s = _steady()
        s["steer"] = 0.0047 + 0.1 * tol * np.sin(2 * np.pi * 0.2 * t + phase)
        if _verdict(s).settled:
            accepted.append(abs(np.mean(s["steer"][-N:]) - 0.0047) / tol)
    assert len(accepted) <= 6, f"{len(accepted)} of 40 phases pass"
    assert max(accepted, default=0.0) < 0.1


def test_a_growing_oscillation_is_not_settled():
    """Small (a fiftieth of the tolerance) but growing 3-fold a window: not settled."""
    t, s = _steady()
    amp = 0.02 * _tol("steer_torque", 4.0) * np.exp(0.55 * (t - t[-1]))
    s["steer_torque"] = 4.0 + amp * np.sin(2 * np.pi * 2.1 * t)
    v = _verdict(s)
    assert not v.settled and "growing" in v.detail
    # the same oscillation decaying settles
    s["steer_torque"] = 4.0 + amp[::-1] * np.sin(2 * np.pi * 2.1 * t)
    assert _verdict(s).settled


def test_a_wrong_radius_is_not_settled():
    _, s = _steady(radius=R + 0.5)
    v = _verdict(s)
    assert not v.settled and "radius error" in v.detail
    # the issue-16 case: the radius exactly the target but the path not a circle about it
    _, s = _steady()
    s["yaw_rate"] = np.full(2 * N, 1.002 * V / R)
    v = _verdict(s)
    assert not v.settled and "heading is still turning" in v.detail


def test_a_heading_still_turning_at_a_large_radius_is_not_settled():
    big = 5000.0
    t, s = _steady(radius=big)
    s["yaw_rate"] = np.full(t.size, V / big * (1 + 1e-3))
    v = check_settled(s, N, 2 * N, big, V, TH)
    assert not v.settled and "heading" in v.detail


def test_window_statistics_of_a_line_and_a_sine():
    n = 400
    x = 2.0 + 0.01 * np.arange(n)
    st = window_statistics({"x": x}, 200, 400)["x"]
    assert st["drift"] == pytest.approx(0.01 * 200)
    assert st["spread"] == pytest.approx(0.0, abs=1e-9)
    y = np.sin(2 * np.pi * np.arange(n) / 20.0)          # 10 whole periods a window
    st = window_statistics({"y": y}, 200, 400)["y"]
    assert st["spread"] == pytest.approx(1 / math.sqrt(2), rel=0.02)
    # whole periods: the batch means vanish and the floor spread/sqrt(n) is left
    assert st["uncertainty"] == pytest.approx(st["spread"] / math.sqrt(200), rel=0.01)
    assert st["rms_before"] == pytest.approx(st["spread"], rel=1e-6)
