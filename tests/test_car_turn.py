"""The car's multibody turn (cornering.car.simulation, driver), its independence from the solver,
the turn scenarios and the car's CLI (bad input, beyond grip, solve, map)."""

import ast
from pathlib import Path

import pytest

from cornering.car.driver import DriverGains, DriverState, DriverTarget, drive
from cornering.cli import main

SRC = Path(__file__).resolve().parents[1] / "src" / "cornering" / "car"


def _imports(path):
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            out.add(node.module or "")
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_simulation_and_driver_import_no_solver():
    for name in ("simulation.py", "driver.py"):
        mods = _imports(SRC / name)
        assert not any(m.endswith(("steady", "kinematics", "turns", "maps", "textbook"))
                       for m in mods), (name, mods)


def test_driver_steers_back_to_the_circle():
    tgt = DriverTarget(centre=(0.0, 15.0), radius=15.0, speed=10.0, tau=1.0, wheelbase=1.5,
                       steer_ratio=-10.0, mass=385.0, wheel_radius=0.22)
    g = DriverGains()
    on, _, _, sig = drive(g, tgt, DriverState(), (0.0, 0.0), (10.0, 0.0), 5e-4)
    assert sig["radius_error"] == pytest.approx(0.0) and sig["heading_error"] == pytest.approx(0.0)
    assert on == pytest.approx((1.5 / 15.0) / -10.0)        # the feed-forward L/R alone
    out, _, _, _ = drive(g, tgt, DriverState(), (0.0, -0.5), (10.0, 0.0), 5e-4)
    assert abs(out) > abs(on)                               # outside the circle: steer more
    # a right turn is the mirror image
    tr = DriverTarget((0.0, -15.0), 15.0, 10.0, -1.0, 1.5, -10.0, 385.0, 0.22)
    r, _, _, _ = drive(g, tr, DriverState(), (0.0, 0.5), (10.0, 0.0), 5e-4)
    assert r == pytest.approx(-out)
    _, torque, _, _ = drive(g, tgt, DriverState(), (0.0, 0.0), (9.0, 0.0), 5e-4)
    assert torque > 0


def test_car_at_rest_in_the_multibody_sits_where_the_solver_puts_it():
    """A cheap multibody check: on a wide circle at 6 m/s (0.02 g) the loads and travels after
    1.2 s are the solver's (springs, preloads, tyres and masses in both)."""
    from cornering.car.model import load_car
    from cornering.car.simulation import CarSimConfig, CarSimulation
    from cornering.car.steady import solve_turn, steer_ratio
    from cornering.car.vehicle import vehicle
    car = load_car("fs-upct")
    vm = vehicle(car)
    sol = solve_turn(car, 200.0, 6.0)
    cfg = CarSimConfig(dt=5e-4, ramp_time=0.0, window=0.5)
    with CarSimulation(vm, 200.0, 6.0, "left", steer_ratio(car), cfg) as sim:
        res = sim.run(1.2, settle=False)
        gap = sim.gaps()
    st = sol.state()
    for w in ("fl", "fr", "rl", "rr"):
        assert res.state[f"load_{w}"] == pytest.approx(st[f"load_{w}"], abs=1.0)
        assert res.state[f"travel_{w}"] == pytest.approx(st[f"travel_{w}"], abs=2e-5)
    assert gap < 5e-5


def test_turn_scenario_file_errors(tmp_path):
    from cornering.car.turns import load_turn_scenarios
    from cornering.common.schema import ModelError
    f = tmp_path / "t.yaml"
    f.write_text("schema: cornering-car-turns/1\nscenarios:\n"
                 "  - {name: a, car: fs-upct, radius_m: 15, lateral_g: 0.5, speed: 3}\n")
    with pytest.raises(ModelError, match="speed"):
        load_turn_scenarios(f)
    f.write_text("schema: cornering-car-turns/1\nscenarios:\n"
                 "  - {name: a, car: nocar, radius_m: 15, lateral_g: 0.5}\n")
    with pytest.raises(ModelError, match="fs_upct"):
        load_turn_scenarios(f)
    assert [s.name for s in load_turn_scenarios(Path("scenarios/fs_car.yaml"))][:2] == [
        "fs-r15-0.2g-left", "fs-r15-0.6g-left"]


def test_fs_car_scenarios_cover_the_issue():
    from cornering.car.turns import load_turn_scenarios
    scs = load_turn_scenarios(Path(__file__).resolve().parents[1] / "scenarios" / "fs_car.yaml")
    assert {s.lateral_g for s in scs} >= {0.2, 1.4}
    assert {s.turn for s in scs} == {"left", "right"} and len({s.radius for s in scs}) == 2


@pytest.mark.parametrize("argv, text", [
    (["simulate", "--car", "nocar", "--radius", "15", "--speed", "10"], "known cars"),
    (["simulate", "--car", "fs-upct", "--radius", "15", "--roll", "10"], "--roll is for bikes"),
    (["simulate", "--car", "fs-upct", "--bike", "venox", "--radius", "15", "--speed", "10"],
     "not both"),
    (["simulate", "--car", "fs-upct", "--radius", "2", "--speed", "5"], "3 to 1000 m"),
    (["simulate", "--car", "fs-upct", "--radius", "100", "--speed", "1.5"], "time step of at most"),
    (["solve", "--car", "fs-upct", "--radius", "15", "--speed", "16.5"],
     "largest feasible speed at this radius is 14."),
])
def test_car_cli_bad_input(argv, text, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_solve_car_cli(capsys):
    assert main(["solve", "--car", "fs-upct", "--radius", "15", "--speed", "10", "--right"]) == 0
    out = capsys.readouterr().out
    assert "understeer gradient K" in out and "FL" in out and "right turn" in out


def test_map_car_cli(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["map", "--car", "fs-upct", "--out", str(out), "--radii", "10:20",
                 "--n-radius", "2", "--speeds", "6:9", "--n-speed", "2"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"car_map.csv", "grip_limit.csv", "understeer_gradient.png", "roll.png",
            "load_transfer_front.png", "load_transfer_rear.png"} <= names
    rows = (out / "car_map.csv").read_text().splitlines()
    assert len(rows) == 5 and "understeer_gradient_deg_per_g" in rows[0]


def test_validate_finds_the_turn_files_and_keeps_them_from_the_bikes(capsys):
    # the default set: scenarios/fs_car.yaml is a car-turn file, not a bike scenario file
    assert main(["validate", "--only", "no-such-scenario"]) == 2
    err = capsys.readouterr().err
    assert err.count("no scenario matches") == 1 and "schema" not in err
