"""The modes, checked in the multibody simulation (issue 13).

The linearised simulation (cornering.bike.linearsim) is the pybullet step map's Jacobian about the
settled turn; the perturbed turn (cornering.bike.perturb) fits a steering pulse's response; the
harness (cornering.harness.stability) compares both with the dynamic model. A subset of
scenarios/stability/stability.yaml runs here (a turn, a growing weave, a relaxation length); the
whole set is run by hand (README, "The modes in the simulation").
"""

import dataclasses
import math

import numpy as np
import pytest

from cornering import api
from cornering.bike import linearsim as ls
from cornering.bike import perturb as pt
from cornering.bike import simulation as sim
from cornering.bike.params import with_relaxation_length
from cornering.common.pencil import matrix_pencil
from cornering.harness import stability as hs
from cornering.harness.scenario import load_scenarios, scenarios_dir
from cornering.harness.validate import outcome_row, run_scenario, settled_columns

STABILITY = {s.name: s
             for s in load_scenarios(scenarios_dir() / "stability" / "stability.yaml")}


@pytest.fixture(scope="module")
def venox():
    """A stability scenario in a turn: Venox, R = 109 m, 30 m/s, 45 deg of roll.

    The equilibrium's dt/2 continuations are skipped (extrapolate_dt=False): the modes are
    what this file checks, and test_crossval checks equilibria.
    """
    return run_scenario(STABILITY["stab-venox-r109-v30-left"], extrapolate_dt=False)


def test_the_stability_set_covers_what_the_issue_lists():
    s = list(STABILITY.values())
    assert all(x.stability and not x.error for x in s)
    for bike in ("motorcycle1", "grand-king", "venox", "yamaha", "choinori"):
        mine = [x for x in s if x.bike == bike and x.relaxation_length is None]
        assert {x.turn for x in mine} == {"left", "right"}
        assert {x.speed for x in mine} == {12.0, 30.0}
        assert {x.radius for x in mine} >= {100000.0} and len({x.radius for x in mine}) == 5
    assert any(x.bike == "benchmark-bicycle" and x.tyre == "magic-formula" for x in s)
    assert sum(x.relaxation_length is not None for x in s) >= 3


def test_a_turn_agrees_with_the_dynamic_model(venox):
    o = venox
    chk = o.stability
    assert o.passed, chk.failures() if chk else o.reason
    assert not chk.error and len(chk.checks) == 9 and not chk.unresolved
    for c in chk.checks:
        assert c.error is not None and abs(c.error) <= c.tolerance, c.name
        assert c.tolerance > 0 and set(c.terms) >= {"step", "stiffness", "operating point"}
    # the budgets are tight: the wobble's frequency to a few hundredths of a hertz
    wob = next(c for c in chk.checks if c.name == "lin_wobble_frequency_hz")
    assert wob.tolerance < 0.05
    assert all(v.agrees and not v.undecided for v in chk.verdicts)
    # the same names on both sides, and the simulation's fast tyre modes kept apart
    names = {m.name for m in chk.lin.modes}
    assert {"weave", "wobble", "capsize", "castering", "speed", "wheel spin"} <= names
    assert "radial tyre" in {m.name for m in chk.lin.separated}
    # the fit, at the simulation's own step and springs, against the linearisation there
    for name in ("weave", "wobble"):
        assert abs(chk.fit_vs_lin[name]) < 0.05 * abs(chk.lin.mode(name).eigenvalue)


def test_the_csv_row_carries_the_modes(venox):
    row = outcome_row(venox)
    assert set(row) == set(settled_columns())
    assert row["stability"] is True and row["stability_pass"] is True
    for est in ("model", "lin", "fit"):
        assert row[f"{est}_weave_frequency_hz"] == pytest.approx(
            row["model_weave_frequency_hz"], rel=0.01)
    assert row["pass_lin_wobble_damping_ratio"] is True
    assert row["verdicts_agree"] is True and "radial tyre" in row["lin_separated_modes"]


def test_a_wrong_model_fails(venox):
    """A relaxation length given to the dynamic model only, or a fork 5 % heavier: the wobble
    moves outside its budget, and the check says so.

    The fork's inertia moves the wobble by about 0.0044 Hz a per cent here, against a budget of
    0.014 Hz (its tyre-stiffness term mostly): a change below about 3.5 % is not resolved, so 3 %
    sat on the edge (1.1 tolerances with the settle test before issue 20, 0.8 with it).
    """
    from cornering.bike.modes import stability
    chk = venox.stability
    sc = venox.scenario
    wrong = stability(with_relaxation_length(venox.bike, 0.15), sc.radius, venox.run.speed,
                      turn=sc.turn)
    bad = hs.StabilityCheck(model=wrong, lin=chk.lin, fit=chk.fit)
    hs.compare(bad, None, venox.run.config.dt)
    assert not bad.passed
    failed = {c.name for c in bad.checks if not c.passed}
    assert {"lin_wobble_frequency_hz", "fit_wobble_frequency_hz"} <= failed
    # a 5 % heavier fork about the steering axis: still caught on the wobble
    b = venox.bike
    heavier = dataclasses.replace(b, fork=dataclasses.replace(b.fork,
                                                              inertia=b.fork.inertia * 1.05))
    wrong = stability(heavier, sc.radius, venox.run.speed, turn=sc.turn)
    bad = hs.StabilityCheck(model=wrong, lin=chk.lin, fit=chk.fit)
    hs.compare(bad, None, venox.run.config.dt)
    assert "lin_wobble_frequency_hz" in {c.name for c in bad.checks if not c.passed}


def test_the_step_map_is_the_simulations(venox):
    """Iterating the linearisation's step map reproduces the simulation's own open-loop run."""
    run, bike = venox.run, venox.bike
    h, n = 5e-4, 40
    st = run.state
    cfg = dataclasses.replace(run.config, resume=run, dt=h, substeps=1, duration=n * h,
                              torque_input=sim.TorqueInput(st["steer_torque"],
                                                           st["drive_torque"]))
    cont = sim.simulate_turn(bike, run.radius, run.speed, run.turn, cfg)
    with ls.StepMap(bike, run, h, equilibrate=False) as step:
        x = step.x0
        for _ in range(n):
            x = step(x)
        s = ls.scales(step.bike, run.speed, step.stiffness, len(step.filters))
    with ls.StepMap(bike, cont, h, equilibrate=False) as after:
        assert np.max(np.abs(after.x0 - x) / s) < 1e-9


def test_a_growing_weave_is_fitted_as_growth():
    """The benchmark bicycle on Magic Formula tyres below its weave speed (4 m/s, upright):
    the weave grows in the model, the linearised simulation and the pulse's response, and the
    fit reports growth. (The harness's whole path runs on the Venox above; here its parts, on
    the run's own tyre springs, which for an upright bicycle move the weave by 1e-7.)"""
    from cornering.bike.modes import stability
    sc = STABILITY["stab-bmf-upright-v4-left"]
    bike = api.prepare(sc.bike, tyre=sc.tyre)
    run = api.simulate(bike, sc.radius, sc.speed, init="analytic")
    assert run.settled
    fit = pt.perturb(bike, run)
    weave = fit.mode("weave")
    assert weave.growing and weave.damping_ratio < -0.2
    model = stability(bike, sc.radius, sc.speed).mode("weave")
    lin = ls.linearise(bike, run, stiffness_factors=(1.0,), extra_holds=(run.config.dt,))
    raw = lin.raw(lin.mode("weave"), run.config.dt)
    assert model.real > 0 and lin.mode("weave").real > 0
    assert abs(weave.eigenvalue - raw) < 0.01 * abs(raw)
    assert lin.mode("weave").eigenvalue == pytest.approx(model.eigenvalue, rel=1e-3)


def test_relaxation_length_in_the_simulation_and_through_resume():
    """A relaxation length lags the simulated lateral forces (the steady state is the same),
    is carried through resume like the stiff tyres' filter, and gives the linearised
    simulation the dynamic model's relaxation modes."""
    base = api.prepare("motorcycle1")
    bike = with_relaxation_length(base, 0.15)
    run = api.simulate(bike, 80, 20, duration=60)
    ref = api.simulate(base, 80, 20, duration=60)
    assert run.settled and ref.settled
    for k in ("roll", "steer", "lateral_force_front", "steer_torque"):
        assert run.state[k] == pytest.approx(ref.state[k], rel=5e-4, abs=1e-6), k
    lag = run.final_state["tyre_lag"]
    assert lag is not None and all(math.isfinite(v) for v in lag)
    # resumed: the same as one run of the whole length (the filters continue)
    a = api.simulate(bike, 80, 20, resume=run, duration=0.5)
    b = api.simulate(bike, 80, 20, resume=a, duration=0.5)
    whole = api.simulate(bike, 80, 20, resume=run, duration=1.0)
    assert b.final_state["joints"]["steer"] == pytest.approx(
        whole.final_state["joints"]["steer"], abs=1e-12)
    assert b.final_state["tyre_lag"] == pytest.approx(whole.final_state["tyre_lag"], abs=1e-9)
    lin = ls.linearise(bike, run, stiffness_factors=(1.0,))
    assert sum(m.name == "tyre relaxation" for m in lin.modes) == 2
    assert {"fy_front", "fy_rear"} <= set(lin.names)
    from cornering.bike.modes import stability
    model = stability(bike, 80, 20)
    for name in ("weave", "wobble"):
        assert lin.mode(name).eigenvalue == pytest.approx(model.mode(name).eigenvalue, rel=0.02)


def test_matrix_pencil_recovers_damped_exponentials():
    ts = 2e-3
    t = np.arange(1500) * ts
    lam = (-4.3 + 14.5j, -21.0 + 42.0j, 0.16, -16.0)
    roll = (np.real(0.5 * np.exp(lam[0] * t)) + np.real(0.02 * np.exp(lam[1] * t))
            + 0.3 * np.exp(lam[2] * t) + 0.1 * np.exp(lam[3] * t))
    steer = (np.real(0.7j * np.exp(lam[0] * t)) + np.real(0.9 * np.exp(lam[1] * t))
             + 0.01 * np.exp(lam[2] * t) - 0.2 * np.exp(lam[3] * t))
    fit = matrix_pencil(np.vstack([roll, steer]), ts, order=6)
    for target in lam:
        assert np.min(np.abs(fit.eigenvalues - target)) < 1e-6 * abs(target)
    assert max(fit.residual) < 1e-9


@pytest.mark.parametrize("text, msg", [
    ("pulse:5:0.02", "must read steer-pulse"), ("steer-pulse:0:0.02", "non-zero"),
    ("steer-pulse:5:5", "duration must be"), ("steer-pulse:a:b", "two numbers")])
def test_bad_perturbation_specs(text, msg):
    with pytest.raises(pt.PerturbError, match=msg):
        pt.parse_perturbation(text)


def test_scenario_keys(tmp_path):
    from cornering.harness.scenario import load_scenarios as load
    p = tmp_path / "s.yaml"
    p.write_text("schema: cornering-scenarios/1\nscenarios:\n"
                 "  - {name: a, bike: venox, radius_m: 50, speed_mps: 20, stability: true,\n"
                 "     relaxation_length_m: {front: 0.1, rear: 0.2}}\n"
                 "  - {name: b, bike: venox, radius_m: 50, speed_mps: 20, stability: 1}\n"
                 "  - {name: c, bike: venox, radius_m: 50, speed_mps: 20,\n"
                 "     relaxation_length_m: -1}\n", encoding="utf-8")
    a, b, c = load(p)
    assert a.stability and a.relaxation_length == (0.1, 0.2) and not a.error
    assert "stability" in b.error and "true or false" in b.error
    assert "relaxation_length_m" in c.error


def test_cli_perturb_bad_input_is_one_line(capsys):
    from cornering.cli import main
    for argv, msg in ((["--perturb", "steer-pulse:1"], "must read steer-pulse"),
                      (["--perturb-plot", "x.png"], "need --perturb"),
                      (["--perturb", "steer-pulse:1:0.02", "--bank", "5"], "flat road")):
        code = main(["simulate", "--bike", "venox", "--radius", "50", "--speed", "20"] + argv)
        err = capsys.readouterr().err
        assert code == 2 and msg in err and len(err.strip().splitlines()) == 1, err
