"""The car turn's error budget on a recorded run (no simulation here: a few solver calls).

``tests/data/car_turn_r30_v5_left.json`` holds the compared windows of ``simulate --car fs-upct
--radius 30 --speed 5`` (0.085 g; :mod:`tests.data.record_car_turn`): the turn the budget once
failed at 1.04 tolerances on one load, because the dt/2 window opened with the switch to dt/2
(a kick of the loops, then the car relaxing to the dt/2 steady state) and the budget took its
spread from the dt window only. The comparison is rebuilt from the recording against the solver
of today's code, part by part.
"""

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from cornering.car import turns as ct
from cornering.car.model import load_car
from cornering.car.multibody import CLOSURE_ROWS
from cornering.car.steady import solve_turn
from cornering.car.vehicle import vehicle

DATA = Path(__file__).resolve().parent / "data" / "car_turn_r30_v5_left.json"


@pytest.fixture(scope="module")
def recorded():
    rec = json.loads(DATA.read_text())
    car = load_car(rec["car"])
    vm = vehicle(car)
    turn = solve_turn(car, rec["radius_m"], rec["speed_mps"], turn=rec["turn"], vm=vm)
    assert turn.ok, turn.message
    runs = {}
    for name, window in rec["windows"].items():
        hist = {q: np.asarray(v) for q, v in window.items()}
        runs[name] = SimpleNamespace(state={q: float(v.mean()) for q, v in hist.items()},
                                     history=hist)
    return SimpleNamespace(rec=rec, car=car, vm=vm, turn=turn, dt=runs["dt"],
                           half=runs["half_dt"],
                           offsets=np.asarray(rec["closure_offsets_m"]))


def _checks(r):
    return ct.compare_turn(r.turn, r.dt, r.half, ct.solver_part(r.car, r.turn, r.vm),
                           ct.closure_part(r.car, r.turn, r.vm, r.offsets),
                           ct.held_part(r.car, r.turn, r.vm, r.half))


def test_the_low_g_turn_passes_its_budget(recorded):
    checks = _checks(recorded)
    assert {c.quantity for c in checks} == set(ct.QUANTITIES)
    failed = {c.quantity: round(c.ratio, 2) for c in checks if not c.passed}
    assert not failed, failed
    for c in checks:
        assert set(c.parts) == set(ct.PARTS)
        assert all(math.isfinite(v) and v >= 0 for v in c.parts.values()), c


def test_each_window_gives_its_own_spread(recorded):
    r = recorded
    for c in _checks(r):
        assert c.parts["spread"] == ct._spread(r.dt.history[c.quantity])
        assert c.parts["spread_half"] == ct._spread(r.half.history[c.quantity])
        assert c.sim == r.half.state[c.quantity]
    # a dt/2 window still settling widens its own tolerance, not the dt run's
    q = "load_rl"
    base = next(c for c in _checks(r) if c.quantity == q)
    drift = r.half.history[q] + np.linspace(-1e-2, 1e-2, r.half.history[q].size)
    half = SimpleNamespace(state=dict(r.half.state), history={**r.half.history, q: drift})
    moved = next(c for c in ct.compare_turn(r.turn, r.dt, half, {}, {}, {}) if c.quantity == q)
    assert moved.parts["spread"] == base.parts["spread"]
    assert moved.parts["spread_half"] > base.parts["spread_half"]


def test_the_closure_part_carries_every_loop(recorded):
    r = recorded
    assert np.any(r.offsets[:, 3:6]) and np.any(r.offsets[:, [6, 8, 9]])
    total = ct.closure_part(r.car, r.turn, r.vm, r.offsets)
    alone = {}
    for loop, rows in CLOSURE_ROWS.items():
        off = np.zeros((4, 10))
        off[:, list(rows)] = r.offsets[:, list(rows)]
        alone[loop] = ct.closure_part(r.car, r.turn, r.vm, off)
    for q in ct.QUANTITIES:
        assert total[q] == pytest.approx(sum(a[q] for a in alone.values()), rel=1e-9, abs=1e-15)
    # the ball joints move the loads (their openings were once not carried)
    assert min(alone["uca"][f"load_{w}"] for w in ("fl", "fr", "rl", "rr")) > 0
    assert all(v == 0.0 for v in ct.closure_part(r.car, r.turn, r.vm, np.zeros((4, 10))).values())
