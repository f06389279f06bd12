"""The car's steady turns cross-validated: the simulation's settled state against the solver.

Scenario files (``scenarios/fs_car.yaml``, schema ``cornering-car-turns/1``)::

    schema: cornering-car-turns/1
    defaults: {car: fs-upct, dt_s: 0.0005, duration_s: 60, continuation_s: 4}
    scenarios:
      - {name: fs-r15-0.6g-left, radius_m: 15, lateral_g: 0.6, turn: left}
      - {name: fs-r30-v12, radius_m: 30, speed_mps: 12, turn: right}

For each scenario :func:`run_turn` solves the turn (:mod:`cornering.car.steady`), runs the
simulation until it settles (:mod:`cornering.car.simulation`), then two continuations from the
settled state over the same stretch of time, at dt and at dt/2 (each past a lead-in that is not
recorded: the switch to dt/2 kicks the loops and the car relaxes toward the dt/2 steady state,
:data:`cornering.car.simulation.CONTINUATION_LEAD`), and compares quantity by quantity with a
tolerance from an error budget (:func:`compare_turn`):

``dt``
    the time step's effect: |X(dt) − X(dt/2)| of the two continuations;
``spread``
    the uncertainty of the window's mean over the continuation at dt (:func:`_spread`: the
    larger of the batch-means standard error and half the difference of the two halves' means);
``spread_half``
    the same of the continuation at dt/2, the compared estimate's own window: a run that is
    still relaxing after the switch to dt/2 shows here, not in the dt run;
``solver``
    the solver's residual carried to the quantity: the change one more Newton step makes;
``closure``
    the multibody's loop-closure gaps carried to the quantity (:func:`closure_part`): for each
    loop (upper ball joint, tie rod, pushrod, drop link) the solver rerun with that loop held
    open at every corner by the signed opening the compared run held on average; the
    changes' magnitudes add (a bound to first order, whatever the signs do);
``held``
    the operating point the run held: the solver at the window's mean radius and speed against
    the solver at the target (the driver holds the circle to millimetres, not exactly).

Tolerance = ``COVERAGE`` × √(Σ parts²) + the floor of :data:`FLOORS` (round-off of the two
implementations' arithmetic, far below any physical effect). The estimate compared is the
dt/2 continuation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..common.registry import models_dir
from ..common.schema import ModelError, Reader, declares_schema, scenario_list

__all__ = ["SCHEMA", "TurnScenario", "TurnOutcome", "QUANTITIES", "FLOORS", "COVERAGE", "PARTS",
           "load_turn_scenarios", "is_turn_file", "turn_files", "run_turn", "run_turns",
           "compare_turn", "Check", "outcome_rows", "row_columns"]

SCHEMA = "cornering-car-turns/1"
KEYS = ("name", "car", "radius_m", "speed_mps", "lateral_g", "turn", "dt_s", "duration_s",
        "continuation_s", "note")
COVERAGE = 3.0
#: The budget's parts (the module docstring), in the order of the CSV's ``part_*`` columns.
PARTS = ("dt", "spread", "spread_half", "solver", "closure", "held")
W = ("fl", "fr", "rl", "rr")
#: Compared quantities: key → (label, display factor, display unit).
QUANTITIES = {"roll": ("roll", 180 / math.pi, "deg"), "pitch": ("pitch", 180 / math.pi, "deg"),
              "steer": ("steer", 180 / math.pi, "deg"), "rack": ("rack", 1e3, "mm"),
              "body_slip": ("body slip", 180 / math.pi, "deg")}
for _w in W:
    QUANTITIES[f"load_{_w}"] = (f"load {_w.upper()}", 1.0, "N")
for _w in W:
    QUANTITIES[f"slip_{_w}"] = (f"slip {_w.upper()}", 180 / math.pi, "deg")
for _w in W:
    QUANTITIES[f"lateral_force_{_w}"] = (f"Fy {_w.upper()}", 1.0, "N")
for _w in W:
    QUANTITIES[f"travel_{_w}"] = (f"travel {_w.upper()}", 1e3, "mm")
QUANTITIES["drive_torque"] = ("drive torque", 1.0, "N m")
QUANTITIES["yaw_rate"] = ("yaw rate", 1.0, "rad/s")
#: Floors (absolute SI, relative): the arithmetic's round-off, not a physical allowance.
FLOORS = {k: (1e-9, 1e-7) for k in QUANTITIES}


@dataclass(frozen=True)
class TurnScenario:
    """One car turn to cross-validate (SI)."""

    name: str
    car: str
    radius: float
    speed: float | None
    lateral_g: float | None
    turn: str
    dt: float = 5e-4
    duration: float = 60.0
    continuation: float = 4.0
    source: str = ""
    note: str = ""
    error: str = ""

    def target_speed(self, g: float = 9.81) -> float:
        """[m/s]."""
        return self.speed if self.speed is not None else math.sqrt(self.lateral_g * g * self.radius)


def turn_files() -> list[Path]:
    """Scenario files of the turn schema in ``scenarios/``."""
    return [p for p in sorted((models_dir().parent / "scenarios").glob("*.yaml"))
            if is_turn_file(p)]


def is_turn_file(path) -> bool:
    """Whether a file declares ``cornering-car-turns/1`` (False for anything unreadable)."""
    return declares_schema(path, SCHEMA)


def load_turn_scenarios(path) -> list[TurnScenario]:
    """Read one turn-scenario file (strict: keys are checked, file and key named)."""
    from .model import resolve_car
    path = Path(path)
    defaults, items = scenario_list(path, SCHEMA, KEYS, free=("note",))
    out, names = [], set()
    for i, raw in enumerate(items):
        if not isinstance(raw, dict):
            raise ModelError(path, f"scenarios[{i}]", "must be a mapping")
        r = Reader(path, {**defaults, **raw}, f"scenarios[{i}].")
        name = r.text("name")
        if name in names:
            r.fail("name", f"duplicate scenario name {name!r}")
        names.add(name)
        car = r.text("car")
        try:
            resolve_car(car)
        except KeyError as exc:
            r.fail("car", exc.args[0])
        radius = r.num("radius_m", positive=True)
        if not 3.0 <= radius <= 1000.0:
            r.fail("radius_m", f"must be 3 to 1000 m for the car, got {radius:g}")
        if r.has("speed_mps") == r.has("lateral_g"):
            raise ModelError(path, f"scenarios[{i}]", "give exactly one of speed_mps and "
                             "lateral_g")
        speed = r.num("speed_mps", positive=True, hi=60.0) if r.has("speed_mps") else None
        lat = r.num("lateral_g", positive=True, hi=3.0) if r.has("lateral_g") else None
        turn = r.text("turn", "left", choices=("left", "right"))
        dt = r.num("dt_s", 5e-4, positive=True, hi=2e-3)
        duration = r.num("duration_s", 60.0, positive=True, hi=600.0)
        cont = r.num("continuation_s", 4.0, nonneg=True, hi=60.0)
        note = r.text("note", "")
        r.finish(", ".join(KEYS))
        out.append(TurnScenario(name, car, radius, speed, lat, turn, dt, duration, cont,
                                str(path), note))
    return out


@dataclass(frozen=True)
class Check:
    """One compared quantity (SI): values, error, tolerance and its budget parts."""

    quantity: str
    sim: float
    solver: float
    error: float
    tolerance: float
    parts: dict
    passed: bool

    @property
    def ratio(self) -> float:
        """|error| / tolerance."""
        return abs(self.error) / self.tolerance if self.tolerance > 0 else math.inf


@dataclass
class TurnOutcome:
    """A scenario's result: the solver's turn, the runs, the checks, the verdict."""

    scenario: TurnScenario
    turn: object = None
    sim: object = None
    sim_dt: object = None
    sim_half_dt: object = None
    checks: list = field(default_factory=list)
    textbook: dict = field(default_factory=dict)
    reason: str = ""
    wall_time: float = 0.0

    @property
    def passed(self) -> bool:
        """Settled and every quantity within its tolerance."""
        return bool(self.checks) and self.sim is not None and self.sim.settled and all(
            c.passed for c in self.checks)

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self.scenario.name


def _spread(x, nb: int = 8) -> float:
    """The uncertainty of a window's mean: the larger of the batch-means standard error (8
    batches) and half the difference of the two halves' means (which a slow oscillation of a
    few periods in the window leaves, and batch means, correlated, would miss)."""
    x = np.asarray(x, dtype=float)
    if x.size < 2 * nb:
        return float(np.std(x)) if x.size else math.nan
    m = np.array([b.mean() for b in np.array_split(x, nb)])
    h = x.size // 2
    return max(float(np.std(m, ddof=1) / math.sqrt(nb)),
               0.5 * float(abs(x[h:].mean() - x[:h].mean())))


def solver_part(car, turn, vm) -> dict:
    """Change of every compared quantity that one more Newton step makes (SI)."""
    from .steady import N_UNKNOWNS, _FD, _evaluate, _finish
    tau = 1.0 if turn.turn == "left" else -1.0
    X = np.repeat(turn.x[None], N_UNKNOWNS + 1, axis=0)
    X[1:] += np.diag(_FD)
    Rr = _evaluate(vm, X, turn.radius, turn.speed, tau)
    J = (Rr[1:] - Rr[0]).T / _FD
    dx = -np.linalg.solve(J, Rr[0])
    import copy
    t2 = copy.copy(turn)
    t2.x = turn.x + dx
    _finish(vm, t2, turn.radius, turn.speed, tau)
    a, b = turn.state(), t2.state()
    return {k: abs(b[k] - a[k]) for k in QUANTITIES}


def closure_part(car, turn, vm, closure_offsets) -> dict:
    """Change of every quantity with the loops held open as the run held them (SI).

    ``closure_offsets`` (4, 10) [m] are the multibody's signed loop openings, corners FL..RR
    in the constraint solver's rows, averaged over its window
    (:meth:`cornering.car.simulation.CarSimulation.closure_offsets`). For each loop of
    :data:`cornering.car.multibody.CLOSURE_ROWS` the solver is rerun with that loop's rows
    offset by them at all four corners; the magnitudes of the changes add.
    """
    from .multibody import CLOSURE_ROWS
    from .steady import solve_turn
    a = turn.state()
    offsets = np.asarray(closure_offsets, dtype=float).reshape(4, 10)
    out = {k: 0.0 for k in QUANTITIES}
    for rows in CLOSURE_ROWS.values():
        off = np.zeros((4, 10))
        off[:, list(rows)] = offsets[:, list(rows)]
        if not np.any(off):
            continue
        t = solve_turn(car, turn.radius, turn.speed, turn=turn.turn, vm=vm, guess=turn.x,
                       offsets=off)
        if not t.ok:
            return {k: math.nan for k in QUANTITIES}
        b = t.state()
        for k in QUANTITIES:
            out[k] += abs(b[k] - a[k])
    return out


def held_part(car, turn, vm, sim) -> dict:
    """Change of every quantity between the solver's turn at the target (R, V) and at the
    radius and speed the run held on average (the settled window's means)."""
    from .steady import solve_turn
    r, v = sim.state["radius"], sim.state["speed"]
    if not (math.isfinite(r) and math.isfinite(v)):
        return {k: math.nan for k in QUANTITIES}
    t = solve_turn(car, r, v, turn=turn.turn, vm=vm, guess=turn.x)
    if not t.ok:
        return {k: math.nan for k in QUANTITIES}
    a, b = turn.state(), t.state()
    return {k: abs(b[k] - a[k]) for k in QUANTITIES}


def compare_turn(turn, sim_dt, sim_half, solver_parts: dict, closure: dict,
                 held: dict | None = None) -> list:
    """Checks of the dt/2 continuation's state against the solver's turn, with the budget.

    ``sim_dt`` and ``sim_half`` are the continuations at dt and dt/2 (their ``state``, the
    window's means, and ``history``, its samples); the other parts are dicts by quantity (SI)
    from :func:`solver_part`, :func:`closure_part` and :func:`held_part`.
    """
    ref = turn.state()
    out = []
    for q in QUANTITIES:
        x = sim_half.state[q]
        a = ref[q]
        parts = {"dt": abs(sim_half.state[q] - sim_dt.state[q]),
                 "spread": _spread(sim_dt.history[q]),
                 "spread_half": _spread(sim_half.history[q]),
                 "solver": solver_parts.get(q, 0.0), "closure": closure.get(q, 0.0),
                 "held": (held or {}).get(q, 0.0)}
        comb = math.sqrt(sum(v * v for v in parts.values()))
        fa, fr = FLOORS[q]
        tol = COVERAGE * comb + fa + fr * abs(a)
        err = x - a
        ok = bool(math.isfinite(err) and math.isfinite(tol) and abs(err) <= tol)
        out.append(Check(q, x, a, err, tol, parts, ok))
    return out


def run_turn(sc: TurnScenario, progress=None) -> TurnOutcome:
    """Cross-validate one scenario (never raises for a model or turn problem: ``reason``)."""
    from .model import load_car
    from .simulation import CarSimConfig, simulate_turn
    from .steady import solve_turn, steer_ratio
    from .textbook import textbook_turn
    from .vehicle import vehicle
    t0 = time.perf_counter()
    out = TurnOutcome(sc)
    if sc.error:
        out.reason = sc.error
        return out
    try:
        car = load_car(sc.car)
        vm = vehicle(car)
        speed = sc.target_speed(car.gravity)
        turn = solve_turn(car, sc.radius, speed, turn=sc.turn, vm=vm)
    except (ModelError, KeyError, ValueError) as exc:
        out.reason = str(exc.args[0] if exc.args else exc)
        return out
    out.turn = turn
    if not turn.ok:
        out.reason = turn.message
        out.wall_time = time.perf_counter() - t0
        return out
    out.textbook = textbook_turn(car, turn.lateral_accel, sc.radius, vm)
    cfg = CarSimConfig(dt=sc.dt, duration=sc.duration)
    try:
        sim, extra = simulate_turn(vm, sc.radius, speed, sc.turn, steer_ratio=steer_ratio(car),
                                   config=cfg, continuation=sc.continuation, progress=progress)
    except ValueError as exc:
        out.reason = str(exc)
        out.wall_time = time.perf_counter() - t0
        return out
    out.sim = sim
    if not sim.settled:
        out.reason = f"did not settle: {sim.reason} ({sim.detail}) at t = {sim.time:.1f} s"
        out.wall_time = time.perf_counter() - t0
        return out
    out.sim_dt, out.sim_half_dt = extra.get("dt"), extra.get("half_dt")
    if out.sim_dt is None:
        out.reason = "settled, but no continuation ran (continuation_s is 0): nothing compared"
        out.wall_time = time.perf_counter() - t0
        return out
    out.checks = compare_turn(turn, out.sim_dt, out.sim_half_dt, solver_part(car, turn, vm),
                              closure_part(car, turn, vm, out.sim_half_dt.closure_offsets),
                              held_part(car, turn, vm, out.sim_half_dt))
    n_fail = sum(not c.passed for c in out.checks)
    out.reason = (f"settled at {sim.time:.1f} s" if not n_fail
                  else f"settled at {sim.time:.1f} s; {n_fail} quantities outside tolerance")
    out.wall_time = time.perf_counter() - t0
    return out


def run_turns(scenarios, on_outcome=None) -> list:
    """Run scenarios in order; ``on_outcome(index, outcome)`` after each."""
    out = []
    for i, sc in enumerate(scenarios):
        o = run_turn(sc)
        out.append(o)
        if on_outcome:
            on_outcome(i, o)
    return out


def row_columns() -> list:
    """Columns of :func:`outcome_rows` (public units in the names)."""
    return ["scenario", "radius_m", "speed_mps", "lateral_g", "turn", "settled", "reason",
            "quantity", "unit", "sim", "solver", "error", "tolerance", "ratio", "pass",
            *(f"part_{k}" for k in PARTS), "settle_time_s",
            "max_closure_gap_um", "wall_time_s"]


def outcome_rows(outcomes) -> list:
    """One row per scenario and compared quantity (display units), or one for a failure."""
    rows = []
    for o in outcomes:
        sc = o.scenario
        base = {"scenario": sc.name, "radius_m": sc.radius,
                "speed_mps": o.turn.speed if o.turn is not None else sc.speed,
                "lateral_g": (o.turn.lateral_accel_g if o.turn is not None else sc.lateral_g),
                "turn": sc.turn, "settled": bool(o.sim is not None and o.sim.settled),
                "reason": o.reason,
                "settle_time_s": o.sim.time if o.sim is not None else None,
                "max_closure_gap_um": (max(o.sim.max_gap, o.sim_dt.max_gap,
                                           o.sim_half_dt.max_gap) * 1e6
                                       if o.sim_dt is not None else None),
                "wall_time_s": o.wall_time}
        if not o.checks:
            rows.append({**base, "pass": False})
            continue
        for c in o.checks:
            label, f, unit = QUANTITIES[c.quantity]
            rows.append({**base, "quantity": c.quantity, "unit": unit, "sim": c.sim * f,
                         "solver": c.solver * f, "error": c.error * f,
                         "tolerance": c.tolerance * f, "ratio": c.ratio, "pass": c.passed,
                         **{f"part_{k}": v * f for k, v in c.parts.items()}})
    return rows
