"""Car kinematics scenarios (``scenarios/car/*.yaml``, schema ``cornering-car-kinematics/1``).

A file holds defaults and a list of sweeps to cross-validate (multibody against the constraint
solver, and the closed form against it)::

    schema: cornering-car-kinematics/1
    defaults: {car: fs-upct, points: 13, closed_form: true}
    scenarios:
      - {name: fs-upct-front-parallel, axle: front, sweep: parallel, travel_mm: 30}
      - {name: fs-upct-front-roll, axle: front, sweep: roll, roll_deg: 2}
      - {name: fs-upct-front-steer, axle: front, sweep: steer, rack_mm: 25}
      - {name: fs-upct-front-ground0, axle: front, sweep: parallel, ground_z_mm: 0}

``travel_mm`` / ``roll_deg`` / ``rack_mm`` give the sweep's half-range (default: the standard
sweeps' ±30 mm, ±2°, the axle's rack travel); ``ground_z_mm`` overrides the model's ground
height. Every key is checked; errors name the file and the key. ``cornering validate`` runs
these files beside the motorcycles' (:func:`run_scenarios`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ..common.registry import models_dir
from ..common.schema import ModelError, Reader, declares_schema, scenario_list
from .sweeps import DEFAULT_EXTENT, KINDS, Sweep

__all__ = ["KinematicsScenario", "SCHEMA", "load_scenarios", "is_kinematics_file",
           "scenario_files", "run_scenario", "run_scenarios", "outcome_rows", "row_columns",
           "write_report"]

SCHEMA = "cornering-car-kinematics/1"
KEYS = ("name", "car", "axle", "sweep", "travel_mm", "roll_deg", "rack_mm", "points",
        "closed_form", "ground_z_mm", "note")


@dataclass(frozen=True)
class KinematicsScenario:
    """One sweep to cross-validate (SI inside; ``extent`` None for the default range)."""

    name: str
    car: str
    axle: str
    kind: str
    extent: float | None
    points: int
    closed_form: bool = True
    ground_z: float | None = None
    source: str = ""
    note: str = ""

    def sweep(self, car) -> Sweep:
        """The :class:`Sweep` on a loaded car."""
        if self.extent is not None:
            extent = self.extent
        elif self.kind == "steer":
            extent = car.axle(self.axle).rack_travel
        else:
            extent = DEFAULT_EXTENT[self.kind]
        return Sweep(self.axle, self.kind, extent, self.points)


def scenario_files() -> list[Path]:
    """The repository's car kinematics scenario files (``scenarios/car/*.yaml``)."""
    return sorted((models_dir().parent / "scenarios" / "car").glob("*.yaml"))


def is_kinematics_file(path) -> bool:
    """Whether a file declares the car kinematics schema (False for anything unreadable)."""
    return declares_schema(path, SCHEMA)


def load_scenarios(path) -> list[KinematicsScenario]:
    """Read and check one scenario file."""
    from .model import resolve_car
    path = Path(path)
    defaults, items = scenario_list(path, SCHEMA, KEYS)
    out, names = [], set()
    for i, raw in enumerate(items):
        where = f"scenarios[{i}]."
        if not isinstance(raw, dict):
            raise ModelError(path, f"scenarios[{i}]", "must be a mapping")
        r = Reader(path, {**defaults, **raw}, where)
        name = r.text("name")
        if name in names:
            r.fail("name", f"duplicate scenario name {name!r}")
        names.add(name)
        car = r.text("car")
        try:
            resolve_car(car)
        except KeyError as exc:
            r.fail("car", exc.args[0])
        axle = r.text("axle", choices=("front", "rear"))
        kind = r.text("sweep", choices=KINDS)
        extent = None
        for key, k_kind, factor in (("travel_mm", "parallel", 1e-3), ("roll_deg", "roll",
                                                                     math.pi / 180),
                                    ("rack_mm", "steer", 1e-3)):
            if r.has(key):
                if kind != k_kind:
                    r.fail(key, f"belongs to a {k_kind} sweep, not a {kind} sweep")
                extent = r.num(key, positive=True, hi=200.0) * factor
        points = r.num("points", 13, lo_incl=3, hi_incl=401)
        if points != int(points):
            r.fail("points", f"must be a whole number, got {points:g}")
        out.append(KinematicsScenario(
            name=name, car=car, axle=axle, kind=kind, extent=extent, points=int(points),
            closed_form=r.flag("closed_form", True),
            ground_z=(r.num("ground_z_mm") * 1e-3 if r.has("ground_z_mm") else None),
            source=str(path), note=r.text("note", "")))
        r.finish(", ".join(KEYS))
    return out


def _car_for(sc: KinematicsScenario):
    from .model import load_car, with_ground
    car = load_car(sc.car)
    if sc.ground_z is not None:
        car = with_ground(car, sc.ground_z, f"set by scenario {sc.name}")
    return car


def run_scenario(sc: KinematicsScenario, settings=None):
    """Cross-validate one scenario; a :class:`cornering.car.crossval.SweepOutcome` (never raises
    for a kinematic or model failure: it becomes the outcome's ``error``)."""
    from .crossval import SweepOutcome, cross_validate
    try:
        car = _car_for(sc)
        sweep = sc.sweep(car)
    except (ValueError, KeyError) as exc:
        return SweepOutcome(Sweep(sc.axle, sc.kind, 1.0, max(sc.points, 3)), name=sc.name,
                            error=str(exc.args[0] if exc.args else exc))
    return cross_validate(car, sweep, settings=settings, closed_form=sc.closed_form,
                          name=sc.name)


def run_scenarios(scenarios, settings=None, on_outcome=None) -> list:
    """Run scenarios in order; ``on_outcome(index, outcome)`` after each."""
    out = []
    for i, sc in enumerate(scenarios):
        o = run_scenario(sc, settings)
        out.append(o)
        if on_outcome:
            on_outcome(i, o)
    return out


def outcome_rows(outcomes) -> list:
    """Rows (public units) of every compared output: scenario, sweep, error, tolerance, pass."""
    from .report import agreement_rows
    rows = []
    for o in outcomes:
        if o.error:
            rows.append({"scenario": o.name, "sweep": o.sweep.name, "pass": False,
                         "error_message": o.error})
            continue
        for r in agreement_rows([o]):
            rows.append({"scenario": o.name, **r,
                         "max_closure_gap_nm": (o.multibody.info["max_gap"] * 1e9
                                                if o.multibody is not None else None)})
    return rows


def row_columns() -> list:
    """The columns of :func:`outcome_rows`."""
    from .report import AGREEMENT_COLUMNS
    return ["scenario"] + AGREEMENT_COLUMNS + ["max_closure_gap_nm", "error_message"]


def write_report(outcomes, outdir) -> Path:
    """``car_kinematics.md`` in ``outdir``: the summary of :func:`cornering.car.report.summary_text`."""
    from ..common.report import atomic_write_text
    from .report import KinematicsReport, summary_text
    p = Path(outdir) / "car_kinematics.md"
    atomic_write_text(p, summary_text(KinematicsReport(None, list(outcomes)),
                                      title="Car kinematics scenarios"))
    return p
