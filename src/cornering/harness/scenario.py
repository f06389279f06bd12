"""Scenario files (``scenarios/*.yaml``, schema ``cornering-scenarios/1``).

A file holds defaults and a list of scenarios::

    schema: cornering-scenarios/1
    defaults: {dt_s: 0.0005, duration_s: 60, init: guess}
    scenarios:
      - name: venox-r50-v20
        bike: venox
        radius_m: 50
        speed_mps: 20            # or roll_deg: the speed is then the solver's for that roll
        turn: left               # or right
        rider: {offset_m: 0.1, lean_deg: 10, forward_m: 0, up_m: 0}   # optional posture
        bank_deg: 5              # optional road inclination toward the centre
        hub_motor: [rear:12:0.05]                                      # optional
        tyre: ideal              # optional: the tyre model (default: the bike file's)
        rolling_resistance: axle-moment   # optional: or shifted-normal (default: the tyre file's)
        tolerances: {steer_torque: {abs: 0.5, rel: 0.05}}              # optional overrides (SI)
        relaxation_length_m: 0.1 # optional: both tyres' relaxation length, or {front:, rear:}
        stability: true          # optional: also cross-validate the modes (harness.stability)

Every key is checked; errors name the file and the key. A problem with the file as a whole
(not YAML, a duplicate key, a wrong schema) refuses the file; a problem with one scenario (an
unknown key, bike or value) makes that scenario a failed row of the sweep
(:attr:`Scenario.error`), so the others still run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..bike import limits
from ..bike.params import ROLLING_RESISTANCE_MODELS, TYRE_MODELS, models_dir, resolve_bike
from ..bike.variants import Posture, parse_hub_motor
from ..common.compare import TOLERANCES, Tolerance
from ..common.schema import ModelError, Reader, read_yaml

SCHEMA = "cornering-scenarios/1"
KEYS = ("name", "bike", "radius_m", "speed_mps", "roll_deg", "turn", "dt_s", "duration_s",
        "init", "rider", "bank_deg", "hub_motor", "tolerances", "note", "tyre",
        "rolling_resistance", "relaxation_length_m", "stability")
INIT_MODES = ("guess", "upright", "analytic")


@dataclass(frozen=True)
class Scenario:
    """One turn to cross-validate (SI).

    ``error`` is set (and the rest may be defaults) when the scenario's entry in its file is
    invalid: the sweep reports it as a failed row instead of running it.
    """

    name: str
    bike: str
    radius: float
    speed: float | None
    roll: float | None
    turn: str
    dt: float
    duration: float
    init: str
    posture: Posture
    bank: float
    hub_motors: tuple
    tolerances: dict = field(default_factory=dict)
    tyre: str | None = None       # tyre model override; None: the model file's
    rolling_resistance: str | None = None   # rolling-resistance model; None: the tyre file's
    relaxation_length: tuple | None = None   # (front, rear) [m]; None: the tyre file's
    stability: bool = False       # also cross-validate the modes (cornering.harness.stability)
    source: str = ""
    note: str = ""
    error: str = ""


def scenarios_dir() -> Path:
    """The repository's ``scenarios/`` folder."""
    return models_dir().parent / "scenarios"


def scenario_files() -> list[Path]:
    """Scenario files in ``scenarios/`` (the car's own schemas, ``cornering-car-*``, excluded:
    :mod:`cornering.car.turns` runs them)."""
    out = []
    for p in sorted(scenarios_dir().glob("*.yaml")):
        try:
            schema = read_yaml(p).get("schema")
        except (ModelError, OSError, AttributeError):
            schema = None                 # the loader reports what is wrong with it
        if not (isinstance(schema, str) and schema.startswith("cornering-car-")):
            out.append(p)
    return out


def _invalid(name: str, source: Path, error: str) -> Scenario:
    return Scenario(name, "", math.nan, None, None, "left", 0.0, 0.0, "guess", Posture(), 0.0,
                    (), source=str(source), error=error)


def _scenario(path: Path, where: str, item: dict) -> Scenario:
    r = Reader(path, item, where + ".")
    name = r.raw("name")
    if not isinstance(name, (str, int, float)) or isinstance(name, bool) or str(name) == "":
        r.fail("name", "missing key" if name is None else "must be a string")
    name = str(name)
    bike = r.text("bike")
    try:
        resolve_bike(bike)
    except KeyError as exc:
        r.fail("bike", exc.args[0])
    try:
        radius = limits.check_radius(r.num("radius_m"), simulation=True)
    except ValueError as exc:
        r.fail("radius_m", str(exc))
    if r.has("speed_mps") == r.has("roll_deg"):
        raise ModelError(path, where, "give exactly one of speed_mps and roll_deg")
    speed = roll = None
    try:
        if r.has("speed_mps"):
            speed = limits.check_speed(r.num("speed_mps"), simulation=True)
        else:
            roll = limits.check_roll(math.radians(r.num("roll_deg")))
    except ValueError as exc:
        r.fail("speed_mps" if r.has("speed_mps") else "roll_deg", str(exc))
    turn = r.text("turn", "left", choices=("left", "right"))
    dt = r.num("dt_s", 0.0005, positive=True)
    duration = r.num("duration_s", 60.0, positive=True)
    try:
        limits.check_sim_time(dt, duration)
    except ValueError as exc:
        r.fail("dt_s" if str(exc).startswith("dt ") else "duration_s", str(exc))
    init = r.text("init", "guess", choices=INIT_MODES)
    rider = r.sub("rider", optional=True)
    posture = Posture()
    if rider is not None:
        posture = Posture(offset=rider.num("offset_m", 0.0),
                          lean=math.radians(rider.num("lean_deg", 0.0)),
                          forward=rider.num("forward_m", 0.0), up=rider.num("up_m", 0.0))
        try:
            limits.check_posture(posture)
        except ValueError as exc:
            r.fail("rider", str(exc))
    try:
        bank = limits.check_bank(math.radians(r.num("bank_deg", 0.0)))
    except ValueError as exc:
        r.fail("bank_deg", str(exc))
    motors = r.raw("hub_motor") or []
    if isinstance(motors, str):
        motors = [motors]
    if not isinstance(motors, list):
        r.fail("hub_motor", "must be a list of WHEEL:MASS_KG:INERTIA_KGM2[:GEAR] strings")
    try:
        motors = tuple(parse_hub_motor(str(m)) for m in motors)
    except ValueError as exc:
        r.fail("hub_motor", str(exc))
    tyre = r.text("tyre", "") or None
    if tyre is not None and tyre not in TYRE_MODELS:
        r.fail("tyre", f"must be one of {', '.join(TYRE_MODELS)}, got {tyre!r}")
    rolling = r.text("rolling_resistance", "", choices=("",) + ROLLING_RESISTANCE_MODELS) or None
    tols = {}
    tr = r.sub("tolerances", optional=True)
    if tr is not None:
        for q in list(tr.data):
            if q not in TOLERANCES:
                tr.fail(q, f"not a compared quantity; known: {', '.join(TOLERANCES)}")
            spec = tr.sub(q)
            base = TOLERANCES[q]
            tol = Tolerance(spec.num("abs", base.abs, nonneg=True),
                            spec.num("rel", base.rel, nonneg=True))
            if tol.abs == 0 and tol.rel == 0:
                spec.fail("abs", "a tolerance of zero can never pass")
            tols[q] = tol
    relax = None
    if r.has("relaxation_length_m"):
        raw = r.raw("relaxation_length_m")
        if isinstance(raw, dict):
            sub = r.sub("relaxation_length_m")
            relax = tuple(sub.num(side, 0.0, nonneg=True, hi_incl=2.0)
                          for side in ("front", "rear"))
            sub.finish(known="front, rear")
        else:
            sigma = r.num("relaxation_length_m", nonneg=True, hi_incl=2.0)
            relax = (sigma, sigma)
    stability = r.flag("stability", False)
    note = r.raw("note", "")
    r.finish(known=", ".join(KEYS))
    return Scenario(name=name, bike=bike, radius=radius, speed=speed, roll=roll, turn=turn,
                    dt=dt, duration=duration, init=init, posture=posture, bank=bank,
                    hub_motors=motors, tolerances=tols, source=str(path), tyre=tyre,
                    rolling_resistance=rolling, relaxation_length=relax, stability=stability,
                    note=str(note))


def load_scenarios(path) -> list[Scenario]:
    """Read and check one scenario file.

    Raises
    ------
    ModelError
        The file as a whole is unusable (unreadable, not YAML, duplicate keys, wrong schema, no
        scenario list, two scenarios of one name). An invalid scenario entry instead comes back
        as a :class:`Scenario` with ``error`` set.
    """
    path = Path(path)
    data = read_yaml(path)
    top = Reader(path, data)
    top.mark("schema", "defaults", "scenarios", "note", "provenance")
    if data.get("schema") != SCHEMA:
        top.fail("schema", f"must be {SCHEMA!r}, got {data.get('schema')!r}")
    top.finish(known="schema, defaults, scenarios, note")
    defaults = data.get("defaults") or {}
    if not isinstance(defaults, dict):
        top.fail("defaults", "must be a mapping")
    items = data.get("scenarios")
    if not isinstance(items, list) or not items:
        top.fail("scenarios", "must be a non-empty list")
    out = []
    names = {}
    for i, raw in enumerate(items):
        where = f"scenarios[{i}]"
        label = (str(raw.get("name")) if isinstance(raw, dict) and raw.get("name") is not None
                 else f"{path.stem}[{i}]")
        if label in names:
            raise ModelError(path, f"{where}.name", f"duplicate scenario name {label!r} (also "
                             f"scenarios[{names[label]}])")
        names[label] = i
        if not isinstance(raw, dict):
            out.append(_invalid(label, path, str(ModelError(path, where, "must be a mapping"))))
            continue
        try:
            out.append(_scenario(path, where, {**defaults, **raw}))
        except ModelError as exc:
            out.append(_invalid(label, path, str(exc)))
    return out


def load_scenario_files(paths) -> list[Scenario]:
    """Scenarios of several files, in order; refuses a file given twice or a name used twice."""
    seen_files = {}
    seen_names = {}
    out = []
    for p in paths:
        p = Path(p)
        key = p.resolve()
        if key in seen_files:
            raise ModelError(p, "", f"is given twice (as {seen_files[key]} and {p})")
        seen_files[key] = p
        for sc in load_scenarios(p):
            if sc.name in seen_names:
                raise ModelError(p, "", f"scenario name {sc.name!r} is also used in "
                                 f"{seen_names[sc.name]}; names must be unique across files")
            seen_names[sc.name] = p
            out.append(sc)
    return out
