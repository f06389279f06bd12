"""The multibody simulation: engine invariants, every model for a short run, one full settle
against the steady-state solver, the mirror image, and the pure controller and settle modules.

Durations on the 2-core project machine (measured): the free-flight checks ~1 s, the short runs
~0.3 s per model, the full Venox settle ~2 s, the mirror check ~0.5 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cornering.controller import RiderController, default_gains
from cornering.params import known_bikes, load_bike
from cornering.settle import SettleThresholds, check_failure, check_settled
from cornering.simulation import (MAX_DT, STATE_KEYS, SimConfig, SimResult, free_flight,
                                  render_snapshot, simulate_turn)
from cornering.steady import solve_turn

pytest.importorskip("pybullet")

# ---- cross-validation tolerances (model.md, "Cross-validation"): absolute + relative ----------
TOLERANCES = {
    "roll": (math.radians(0.15), 0.01),
    "steer": (math.radians(0.03), 0.03),
    "steer_torque": (0.5, 0.05),
    "slip_front": (math.radians(0.03), 0.05),
    "slip_rear": (math.radians(0.03), 0.05),
    "normal_load_front": (0.0, 0.01),
    "normal_load_rear": (0.0, 0.01),
    "lateral_force_front": (0.0, 0.02),
    "lateral_force_rear": (0.0, 0.02),
}

#: Free flight (no tyres, zero gravity), 3 s at dt = 0.5 ms with the wheels at 100 rad/s: bounds
#: on the relative drift of kinetic energy and angular momentum (measured 1.8e-4 and 2.3e-3 over
#: 5 s; both halve with dt).
FREE_FLIGHT_ENERGY_DRIFT = 1e-3
FREE_FLIGHT_MOMENTUM_DRIFT = 5e-3


def _drift(run):
    e, h = run["kinetic_energy"], run["angular_momentum"]
    return (float(np.max(np.abs(e / e[0] - 1.0))),
            float(np.max(np.linalg.norm(h - h[0], axis=1)) / np.linalg.norm(h[0])))


def test_free_flight_energy_and_momentum_drift_bounded():
    bike = load_bike("venox")
    coarse = free_flight(bike, 3.0, dt=MAX_DT, spin=100.0, yaw_rate=0.5)
    e_drift, h_drift = _drift(coarse)
    assert e_drift < FREE_FLIGHT_ENERGY_DRIFT
    assert h_drift < FREE_FLIGHT_MOMENTUM_DRIFT
    fine = free_flight(bike, 3.0, dt=MAX_DT / 2, spin=100.0, yaw_rate=0.5)
    e_fine, h_fine = _drift(fine)
    assert h_fine < 0.7 * h_drift, "the momentum drift is an integration error: it falls with dt"
    assert e_fine < e_drift


def test_time_step_above_half_a_millisecond_is_refused():
    with pytest.raises(ValueError, match="larger than"):
        SimConfig(dt=1e-3)
    with pytest.raises(ValueError):
        free_flight(load_bike("venox"), 0.1, dt=1e-3)


@pytest.mark.parametrize("key", known_bikes())
def test_every_model_runs_briefly(key):
    """A short run of every model: no crash, no capsize, no divergence, finite state."""
    bike = load_bike(key)
    res = simulate_turn(bike, 50.0, 10.0, config=SimConfig(duration=1.5))
    assert isinstance(res, SimResult)
    assert res.reason == "time limit", res.detail
    assert set(res.state) == set(STATE_KEYS)
    assert all(math.isfinite(v) for v in res.state.values())
    assert len(res.history["t"]) == pytest.approx(1.5 / 0.01 + 1, abs=1)
    assert abs(res.history["roll"][-1]) < math.radians(30.0)
    assert res.diagnostics["kinetic_energy_final"] == pytest.approx(
        res.diagnostics["kinetic_energy_initial"], rel=0.05)


def test_separate_rider_is_the_same_vehicle():
    """The rider as its own link changes nothing: the same assemblies, the same motion."""
    bike = load_bike("venox")
    a = simulate_turn(bike, 50.0, 10.0, config=SimConfig(duration=0.5))
    b = simulate_turn(bike, 50.0, 10.0, config=SimConfig(duration=0.5, separate_rider=True))
    # the rider link changes how pybullet diagonalises the rear body's tensor: round-off only
    for k in ("roll", "steer", "normal_load_front", "steer_torque"):
        scale = float(np.max(np.abs(a.history[k])))
        np.testing.assert_allclose(b.history[k], a.history[k], rtol=0, atol=1e-4 * scale,
                                   err_msg=k)


def test_right_turn_is_the_mirror_of_the_left():
    bike = load_bike("venox")
    cfg = SimConfig(duration=1.0)
    left = simulate_turn(bike, 50.0, 20.0, "left", cfg)
    right = simulate_turn(bike, 50.0, 20.0, "right", cfg)
    for k in ("roll", "steer", "steer_torque", "slip_front", "lateral_force_rear",
              "normal_load_front", "radius", "speed"):
        scale = float(np.max(np.abs(left.history[k])))
        np.testing.assert_allclose(right.history[k], left.history[k], rtol=0,
                                   atol=1e-6 * scale + 1e-9, err_msg=k)


@pytest.fixture(scope="module")
def venox_settled():
    bike = load_bike("venox")
    return bike, simulate_turn(bike, 50.0, 20.0, config=SimConfig())


def test_venox_settles_and_agrees_with_the_solver(venox_settled):
    bike, res = venox_settled
    assert res.settled, f"{res.reason}: {res.detail}"
    assert res.settle_time < 60.0
    sol = solve_turn(bike, 50.0, 20.0)
    assert sol.ok
    for key, (absolute, relative) in TOLERANCES.items():
        want = getattr(sol, key)
        got = res.state[key]
        assert abs(got - want) <= absolute + relative * abs(want), (
            f"{key}: simulation {got:.6g}, solver {want:.6g}")
    assert res.state["radius"] == pytest.approx(50.0, abs=0.02)
    assert res.state["speed"] == pytest.approx(20.0, abs=0.003)
    assert res.stds["roll"] < math.radians(0.01)


def test_render_snapshot_writes_a_png(venox_settled, tmp_path):
    bike, res = venox_settled
    out = render_snapshot(bike, res, tmp_path / "venox.png", width=160, height=120)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image as mpimg
    img = mpimg.imread(out)
    assert img.shape[:2] == (120, 160)
    assert float(np.std(img[..., :3])) > 0.02, "the image shows something"
    assert [p.name for p in tmp_path.iterdir()] == ["venox.png"]


# ---- pure modules ----------------------------------------------------------------------------

def _gains():
    return default_gains(radius=50.0, speed=20.0, wheelbase=1.62, mass=254.0, rear_radius=0.31,
                         spin_inertia_sum=2.0, rolling_resistance=0.015, gravity=9.81,
                         steer_inertia=0.58)


def test_controller_steers_into_the_fall():
    g = _gains()
    ctrl = RiderController(50.0, 20.0, g)
    base = ctrl.update(g.roll_ff, 0.0, g.steer_ff, 0.0, 50.0, 0.0, 20.0, 1e-3)
    ctrl2 = RiderController(50.0, 20.0, g)
    ctrl2.update(g.roll_ff, 0.0, g.steer_ff, 0.0, 50.0, 0.0, 20.0, 1e-3)
    falling = ctrl2.update(g.roll_ff + 0.01, 0.1, g.steer_ff, 0.0, 50.0, 0.0, 20.0, 1e-3)
    assert falling[0] > base[0], "leaning further in must steer further in"
    slow = RiderController(50.0, 20.0, g).update(g.roll_ff, 0.0, g.steer_ff, 0.0, 50.0, 0.0,
                                                 19.0, 1e-3)
    assert slow[1] > base[1], "too slow: more drive torque"


def test_settle_checks():
    th = SettleThresholds()
    n = 200
    steady = {"roll": np.full(n, 0.7), "steer": np.full(n, 0.005), "steer_torque": np.full(n, 3.0),
              "speed": np.full(n, 20.0), "radius": np.full(n, 50.0)}
    assert check_settled(steady, 0, n, 50.0, 20.0, th).settled
    drifting = dict(steady, roll=np.linspace(0.7, 0.71, n))
    verdict = check_settled(drifting, 0, n, 50.0, 20.0, th)
    assert not verdict.settled and "roll" in verdict.detail
    off = dict(steady, radius=np.full(n, 50.5))
    assert "radius error" in check_settled(off, 0, n, 50.0, 20.0, th).detail
    assert check_failure(math.radians(80), True, 1.0, 1.0, 20.0, 20.0, th)[0] == "capsized"
    assert check_failure(0.1, False, 1.0, 1.0, 20.0, 20.0, th)[0] == "diverged"
    assert check_failure(0.1, True, 10.0, 1.0, 20.0, 20.0, th)[0] == "diverged"
    assert check_failure(0.1, True, 1.0, 1.0, 20.0, 20.0, th) is None
