"""The car's turn comparison catches a seeded model fault (issue 15's error budget).

One scenario of ``scenarios/fs_car.yaml`` runs through the whole cross-validation (settle, dt
and dt/2 continuations, budget); its settled runs are then compared with a solver whose front
anti-roll bar is 5 % stiffer. The fault shifts the roll stiffness split, so the load transfer of
both axles and the roll move: measured 18-62 tolerances on the four loads and 45 on the roll
(the travels 2-19). The check must say so; the unperturbed comparison passes. About 45 s.
"""

import dataclasses
from types import MappingProxyType

import pytest

from cornering.car import turns as ct
from cornering.car.model import load_car
from cornering.car.steady import solve_turn
from cornering.car.vehicle import vehicle


@pytest.fixture(scope="module")
def low_g_turn():
    sc = {s.name: s for s in ct.load_turn_scenarios("scenarios/fs_car.yaml")}["fs-r15-0.2g-left"]
    return ct.run_turn(sc)


def test_a_stiffer_front_bar_in_the_solver_is_caught(low_g_turn):
    out = low_g_turn
    assert out.passed, out.reason
    car = load_car(out.scenario.car)
    vm = vehicle(car)
    bars = dict(vm.bar_stiffness)
    bars["front"] *= 1.05
    wrong_vm = dataclasses.replace(vm, bar_stiffness=MappingProxyType(bars))
    t = out.turn
    wrong = solve_turn(car, t.radius, t.speed, turn=t.turn, vm=wrong_vm)
    assert wrong.ok
    checks = ct.compare_turn(wrong, out.sim_dt, out.sim_half_dt,
                             ct.solver_part(car, wrong, wrong_vm),
                             ct.closure_part(car, wrong, wrong_vm,
                                             out.sim_half_dt.closure_offsets),
                             ct.held_part(car, wrong, wrong_vm, out.sim_half_dt))
    failed = {c.quantity: abs(c.error) / c.tolerance for c in checks if not c.passed}
    assert {"load_fl", "load_fr", "load_rl", "load_rr"} <= set(failed), failed
    assert min(failed[k] for k in ("load_fl", "load_fr")) > 10.0, failed
