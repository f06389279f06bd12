"""The Python API: one call for everything the CLI does.

>>> import cornering as cg
>>> bike = cg.load_bike("venox")
>>> res = cg.solve(bike, radius=50, speed=20)          # SI in: m, m/s
>>> round(res.roll * 180 / 3.141592653589793, 2)      # SI out: rad
43.54

``simulate`` runs pybullet (imported lazily), ``compare`` checks a run against the solver,
``write_maps`` computes and plots the cornering maps. Results are plain dataclasses with SI
values; :mod:`cornering.common.report` turns them into unit-suffixed records.
"""

from __future__ import annotations

import math
from pathlib import Path

from .bike import params as _params
from .common.compare import COMPARED, TOLERANCES, compare_states, solver_state
from .common.report import (QUANTITIES, atomic_write_text, csv_text, state_record,
                            steady_record, to_json, write_csv)
from .bike.steady import SteadyResult, solve_turn

DEG = 180.0 / math.pi


def load_bike(name_or_path) -> _params.Bike:
    """Load a bike by name or alias (case-insensitive), or from a YAML file path."""
    return _params.load_bike(name_or_path)


def prepare(bike, turn: str = "left", posture=None, hub_motor=None,
            tyre: str | None = None, rolling_resistance: str | None = None,
            relaxation_length=None) -> _params.Bike:
    """The bike as ridden in this turn: by name or object, with posture and hub motor applied.

    ``posture`` is a :class:`cornering.bike.variants.Posture` (into-turn signs, mirrored for a right
    turn); ``hub_motor`` a :class:`cornering.bike.variants.HubMotor` or a list of them; ``tyre`` a
    tyre model, ``"ideal"`` (rolling without slip) or ``"magic-formula"`` (default: the model
    file's); ``rolling_resistance`` the rolling-resistance model of both tyres,
    ``"shifted-normal"`` (the seed's normal force f_w·r ahead of the contact) or
    ``"axle-moment"`` (a pure moment about the axle) (default: the tyre file's);
    ``relaxation_length`` both tyres' relaxation length [m], or ``(front, rear)`` (default: the
    tyre file's, none for the seed tyres; used by the dynamic model and the simulation).
    """
    from .bike.variants import with_hub_motor, with_posture
    if not isinstance(bike, _params.Bike):
        bike = load_bike(bike)
    if relaxation_length is not None:
        pair = (tuple(relaxation_length) if isinstance(relaxation_length, (tuple, list))
                else (relaxation_length,))
        bike = _params.with_relaxation_length(bike, *pair)
    if tyre is not None:
        bike = _params.with_tyre_model(bike, tyre)
    if rolling_resistance is not None:
        bike = _params.with_rolling_resistance(bike, rolling_resistance)
    motors = hub_motor if isinstance(hub_motor, (list, tuple)) else [hub_motor]
    for m in motors:
        bike = with_hub_motor(bike, m)
    return with_posture(bike, posture, turn)


def solve(bike, radius: float, speed: float | None = None, roll_deg: float | None = None,
          turn: str = "left", roll: float | None = None, bank_deg: float = 0.0,
          posture=None, hub_motor=None, tyre_stiffness: float | None = None,
          tyre: str | None = None, rolling_resistance: str | None = None) -> SteadyResult:
    """Solve one steady turn: radius [m] and either speed [m/s] or roll (``roll_deg`` or rad).

    ``bike`` may be a :class:`Bike` or a name; ``bank_deg`` inclines the road toward the turn
    centre; ``posture`` and ``hub_motor`` as in :func:`prepare`; ``tyre_stiffness`` [N/m] gives
    radially compliant tyres (default rigid); ``tyre`` the tyre model and
    ``rolling_resistance`` the rolling-resistance model as in :func:`prepare`.
    See :func:`cornering.bike.steady.solve_turn`.
    """
    bike = prepare(bike, turn, posture, hub_motor, tyre, rolling_resistance)
    if roll_deg is not None:
        roll = math.radians(roll_deg)
    return solve_turn(bike, float(radius), speed=None if speed is None else float(speed),
                      roll=roll, turn=turn, bank=math.radians(bank_deg),
                      tyre_stiffness=tyre_stiffness)


def simulate(bike, radius: float, speed: float, turn: str = "left", dt: float = 0.0005,
             duration: float = 60.0, init: str = "guess", separate_rider: bool = False,
             gui: bool = False, progress=None, bank_deg: float = 0.0, posture=None,
             hub_motor=None, tyre: str | None = None, rolling_resistance: str | None = None,
             **config):
    """Closed-loop pybullet run of a constant-radius turn; returns a ``SimResult``.

    ``bank_deg`` runs on a cone about the turn axis; ``posture`` and ``hub_motor`` as in
    :func:`prepare` (a non-neutral posture makes the rider a separate link); ``tyre`` the tyre
    model (ideal tyres run as very stiff Magic Formula tyres,
    :func:`cornering.bike.params.sim_counterpart`) and ``rolling_resistance`` the
    rolling-resistance model as in :func:`prepare`. The controller never sees the solver's answer
    (unless ``init="analytic"`` is asked for, which only sets the initial pose: this function
    solves the turn and hands the simulation the attitude).
    """
    from .bike.simulation import SimConfig, simulate_turn
    from .common.surface import Cone
    bike = prepare(bike, turn, posture, hub_motor, tyre, rolling_resistance)
    if posture is not None and not posture.neutral:
        separate_rider = True
    if bank_deg:
        d = 1.0 if turn == "left" else -1.0
        config["surface"] = Cone((0.0, d * float(radius)), float(radius),
                                 math.radians(bank_deg))
    if init == "analytic" and "initial_attitude" not in config and "resume" not in config:
        from .bike.simulation import TYRE_STIFFNESS
        sol = solve_turn(bike, float(radius), float(speed), turn=turn,
                         bank=math.radians(bank_deg), find_limit=False,
                         tyre_stiffness=config.get("tyre_stiffness", TYRE_STIFFNESS))
        if not sol.converged:
            raise ValueError(f"init='analytic': the solver found no steady turn "
                             f"({sol.message()})")
        config["initial_attitude"] = (sol.yaw_offset, sol.roll, sol.steer)
    cfg = SimConfig(dt=dt, duration=duration, init=init, separate_rider=separate_rider,
                    gui=gui, **config)
    run = simulate_turn(bike, float(radius), float(speed), turn=turn, config=cfg,
                        progress=progress)
    run.diagnostics["model"] = bike          # the bike as simulated, for compare()
    return run


class Comparison(list):
    """The checks of :func:`compare`: a list of ``QuantityCheck``, with ``outcome``.

    ``outcome`` is the :class:`cornering.harness.validate.Outcome` holding the held-point solution,
    the budgets and the continuations (None for an explicit reference).
    """

    def __init__(self, checks, outcome=None):
        super().__init__(checks)
        self.outcome = outcome


def compare(run, reference=None, tolerances: dict | None = None,
            dt_check: bool = True) -> Comparison:
    """Quantity-by-quantity checks of a run against the solver: the comparison the CLI makes.

    By default (``reference`` None, or the simulated bike as a :class:`Bike` or name) this is
    ``simulate``'s and ``validate``'s comparison: the run is continued from its settled state
    at dt and at dt/2 (unless ``dt_check`` is False; a few seconds simulated each), and the
    estimate (:mod:`cornering.harness.validate`) is compared with the solver
    given the simulation's radial tyre compliance, solved again at the operating point the run
    held (R = V/Ω of the rear contact), each tolerance from the quantity's error budget
    (:mod:`cornering.common.budget`). ``None`` takes the bike :func:`simulate` ran.

    A :class:`SteadyResult` as ``reference`` compares the run's settled state with exactly that
    solution (e.g. a rigid-tyre ``solve``, to see what the compliance does), with the fixed
    table :data:`TOLERANCES`. ``tolerances`` override either (SI
    :class:`cornering.common.compare.Tolerance` per quantity).
    """
    if isinstance(reference, SteadyResult):
        return Comparison(compare_states(run.state or {}, solver_state(reference), tolerances))
    from .harness.validate import check_run
    if reference is None:
        bike = run.diagnostics.get("model")
        if bike is None:
            raise ValueError("compare: give the simulated bike (this run does not carry it)")
    else:
        bike = reference if isinstance(reference, _params.Bike) else load_bike(reference)
    out = check_run(bike, run, tolerances, dt_check=dt_check)
    if out.error:
        raise ValueError(out.error)
    return Comparison(out.checks, out)


def write_maps(bike, outdir, n_radius: int = 60, n_speed: int = 60, turn: str = "left",
               progress=None, bank_deg: float = 0.0, posture=None, hub_motor=None,
               tyre: str | None = None, jobs: int = 1, scheduler=None,
               rolling_resistance: str | None = None, sensitivity=(), radii=None,
               speeds=None) -> list:
    """Compute the cornering maps and write ``map.csv``, ``grip_limit.csv`` and the PNGs.

    The grid: ``radii`` [m] and ``speeds`` [m/s], increasing arrays of at least 2 values
    (e.g. ``numpy.geomspace(10, 100, 40)``), or by default ``n_radius`` radii log-spaced over
    5–300 m and ``n_speed`` speeds linear over 1 m/s–120 km/h
    (:data:`cornering.bike.maps.DEFAULT_RADII`, :data:`~cornering.bike.maps.DEFAULT_SPEEDS`);
    at most :data:`cornering.bike.maps.MAX_MAP_POINTS` points. ``tyre`` and
    ``rolling_resistance`` as in :func:`prepare`. ``jobs`` local processes or a Dask
    ``scheduler`` (address or client) solve the grid in chunks
    (:func:`cornering.bike.maps.compute_map`); the files are the same either way.
    ``sensitivity`` names parameters whose effect on the zero-steering-torque line is drawn:
    ``"f_w"`` adds ``torque_sensitivity_f_w.png`` and ``torque_sensitivity_f_w.csv``
    (:func:`write_torque_sensitivity`).

    ``grip_limit.csv`` has one row per radius; ``limit_capped`` is true where every grid speed
    is held, so that the speed given is only the grid's top (the limit lies above the grid):
    the maps draw no limit line there. ``limit`` says what ends the turns
    (:data:`cornering.bike.maps.LIMIT_KINDS`: grip, roll, lift-off, other, above grid, none).
    """
    from .bike.maps import check_grid, compute_map
    from .common.files import Outputs
    from .common.plots import map_figures
    sensitivity = (sensitivity,) if isinstance(sensitivity, str) else tuple(sensitivity)
    unknown = [s for s in sensitivity if s not in SENSITIVITIES]
    if unknown:
        raise ValueError(f"unknown sensitivity {unknown[0]!r}; known: {', '.join(SENSITIVITIES)}")
    if radii is not None:
        radii = check_grid(radii, "radius", "m", min_size=2)
    if speeds is not None:
        speeds = check_grid(speeds, "speed", "m/s", min_size=2)
    outputs = Outputs()
    outputs.plan(outdir, "folder")
    bike = prepare(bike, turn, posture, hub_motor, tyre, rolling_resistance)
    m = compute_map(bike, radii=radii, speeds=speeds, n_radius=n_radius, n_speed=n_speed,
                    turn=turn, progress=progress, bank=math.radians(bank_deg), jobs=jobs,
                    scheduler=scheduler)
    outdir = Path(outdir)
    rows = []
    for r in m.rows():
        rows.append({
            "radius_m": r["radius"], "speed_mps": r["speed"], "speed_kmh": r["speed"] * 3.6,
            "converged": r["converged"], "feasible": r["feasible"],
            "outside_tyre_data": r["outside"],
            "roll_deg": r["roll"] * DEG, "steer_deg": r["steer"] * DEG,
            "steer_torque_Nm": r["steer_torque"], "steering_ratio": r["steering_ratio"],
            "slip_front_deg": r["slip_front"] * DEG, "slip_rear_deg": r["slip_rear"] * DEG,
            "normal_load_front_N": r["normal_load_front"],
            "normal_load_rear_N": r["normal_load_rear"],
            "lateral_accel_mps2": r["lateral_accel"]})
    limit_rows = [{"radius_m": r, "max_feasible_speed_mps": v, "max_feasible_speed_kmh": v * 3.6,
                   "limit_capped": bool(c), "limit": k}
                  for r, v, c, k in zip(m.radius, m.max_speed, m.limit_capped, m.limit_kind)]
    options = _bike_options(bike, turn, bank_deg)
    with outputs:
        write_csv(outdir / "map.csv", rows, options=options)
        write_csv(outdir / "grip_limit.csv", limit_rows, options=options)
        map_figures(m, outdir)
        if "f_w" in sensitivity:
            write_torque_sensitivity(bike, outdir, n_radius=n_radius, n_speed=n_speed,
                                     turn=turn, bank_deg=bank_deg, jobs=jobs,
                                     scheduler=scheduler, base=m)
    return outputs.written


#: Parameters ``write_maps(sensitivity=...)`` and ``cornering map --sensitivity`` know.
SENSITIVITIES = ("f_w",)


def write_torque_sensitivity(bike, outdir, n_radius: int = 60, n_speed: int = 60,
                             turn: str = "left", bank_deg: float = 0.0, factors=(0.5, 2.0),
                             band: float = 0.5, jobs: int = 1, scheduler=None,
                             base=None) -> list:
    """The zero-steering-torque line and its sensitivity to f_w: a PNG and a CSV.

    Draws the line of the bike as given with the band where |τ| ≤ ``band`` [N·m], the line with
    the rolling-resistance coefficient f_w of both tyres scaled by each of ``factors`` (the seed
    prints no f_w), and the line with the other rolling-resistance model. ``bike`` is a name or
    a prepared :class:`Bike` (see :func:`prepare`); ``base`` its map if already computed
    (:func:`cornering.bike.maps.compute_map`, same grid). Writes
    ``torque_sensitivity_f_w.png`` and ``torque_sensitivity_f_w.csv`` (per radius, the lowest
    speed of each line, NaN where there is none); returns the paths.
    """
    from .bike.maps import compute_map, zero_crossings
    from .common.plots import torque_sensitivity_figure
    if not isinstance(bike, _params.Bike):
        bike = prepare(bike, turn)
    kw = dict(n_radius=n_radius, n_speed=n_speed, turn=turn, bank=math.radians(bank_deg),
              jobs=jobs, scheduler=scheduler)
    base = base if base is not None else compute_map(bike, **kw)
    kw.update(radii=base.radius, speeds=base.speed)        # every variant on the same grid
    tyre = bike.front_wheel.tyre
    model = tyre.rolling_resistance_model
    other = next(m for m in _params.ROLLING_RESISTANCE_MODELS if m != model)
    variants = [(f"f_w × {f:g} = {f * tyre.rolling_resistance:.4g}",
                 compute_map(_params.with_rolling_resistance_scaled(bike, f), **kw))
                for f in factors]
    variants.append((f"{other} model",
                     compute_map(_params.with_rolling_resistance(bike, other), **kw)))
    cols = {"radius_m": base.radius,
            "zero_torque_kmh": zero_crossings(base, base.steer_torque) * 3.6,
            f"torque_{-band:+g}Nm_kmh": zero_crossings(base, base.steer_torque + band) * 3.6,
            f"torque_{band:+g}Nm_kmh": zero_crossings(base, base.steer_torque - band) * 3.6}
    for f, (_, m) in zip(factors, variants):
        cols[f"zero_torque_fw_x{f:g}_kmh"] = zero_crossings(m, m.steer_torque) * 3.6
    cols[f"zero_torque_{other.replace('-', '_')}_kmh"] = (
        zero_crossings(variants[-1][1], variants[-1][1].steer_torque) * 3.6)
    cols["zero_steer_kmh"] = zero_crossings(base, base.steer) * 3.6
    cols["grip_limit_kmh"] = base.max_speed * 3.6
    rows = [{k: float(v[j]) for k, v in cols.items()} for j in range(base.radius.size)]
    outdir = Path(outdir)
    csv_path = outdir / "torque_sensitivity_f_w.csv"
    write_csv(csv_path, rows, options=_bike_options(bike, turn, bank_deg))
    png = torque_sensitivity_figure(
        base, variants, outdir / "torque_sensitivity_f_w.png", band=band,
        base_label=f"f_w = {tyre.rolling_resistance:.4g}, {model} model",
        title=f"{base.bike}: zero steering torque, its ±{band:g} N·m band and its "
              f"sensitivity to f_w")
    return [csv_path, png]


def validate(scenarios, extrapolate_dt: bool = True, jobs: int = 1, scheduler=None,
             progress=None, on_outcome=None, keep_history: bool = False,
             rolling_resistance: str | None = None, stability: bool = False) -> list:
    """Cross-validate scenarios: an Outcome per scenario, in the order given.

    ``scenarios`` are :class:`cornering.harness.scenario.Scenario` objects or scenario-file
    paths; ``rolling_resistance`` overrides every scenario's rolling-resistance model (as in
    :func:`prepare`); ``stability`` checks every scenario's modes against the dynamic model
    (:mod:`cornering.harness.stability`), not only those with ``stability: true``.
    ``jobs`` local processes or a Dask ``scheduler`` (``"tcp://host:8786"`` or a client) run
    them; the Outcomes are the same whichever runs them (wall times aside). See
    :func:`cornering.harness.validate.run_scenarios` for the other keywords; rows for the CSV come from
    :func:`cornering.harness.validate.outcome_row`.
    """
    from .harness.scenario import Scenario, load_scenario_files
    from .harness.validate import run_scenarios
    if isinstance(scenarios, (str, Path, Scenario)):
        scenarios = [scenarios]
    files = [x for x in scenarios if not isinstance(x, Scenario)]
    loaded = iter(load_scenario_files(files)) if files else iter(())
    by_file = {}
    for sc in loaded:
        by_file.setdefault(sc.source, []).append(sc)
    items = [s for x in scenarios
             for s in ([x] if isinstance(x, Scenario) else by_file.get(str(Path(x)), []))]
    if rolling_resistance is not None:
        import dataclasses
        if rolling_resistance not in _params.ROLLING_RESISTANCE_MODELS:
            raise ValueError(f"unknown rolling-resistance model {rolling_resistance!r}; known: "
                             f"{', '.join(_params.ROLLING_RESISTANCE_MODELS)}")
        items = [dataclasses.replace(s, rolling_resistance=rolling_resistance) for s in items]
    return run_scenarios(items, extrapolate_dt=extrapolate_dt, jobs=jobs, scheduler=scheduler,
                         progress=progress, on_outcome=on_outcome, keep_history=keep_history,
                         stability=stability)


def fault_self_test(scenarios=None, faults=None, bisect=None, jobs: int = 1, scheduler=None,
                    progress=None, on_row=None, outdir=None):
    """The fault-injection self-test (``cornering validate --faults``): a ``SelfTest``.

    ``scenarios`` as in :func:`validate` (default: every scenario file); ``faults`` a list of
    :class:`cornering.harness.faults.Fault` or a catalogue file (default: the built-in
    catalogue); ``bisect`` the names of the scenarios of the smallest-size bisection (default:
    the catalogue file's, else :data:`cornering.harness.faults.BISECT_SCENARIOS` when
    selected; ``()`` skips it); ``jobs``/``scheduler`` as in :func:`validate`; ``outdir``
    writes the matrix and summary CSVs, the heat map and the report there
    (:func:`cornering.harness.faults.write_outputs`).
    """
    from .harness import faults as fl
    from .harness.scenario import Scenario, load_scenario_files, scenario_files
    if scenarios is None:
        scenarios = scenario_files()
    if isinstance(scenarios, (str, Path, Scenario)):
        scenarios = [scenarios]
    files = [x for x in scenarios if not isinstance(x, Scenario)]
    by_file = {}
    for sc in (load_scenario_files(files) if files else []):
        by_file.setdefault(sc.source, []).append(sc)
    items = [s for x in scenarios
             for s in ([x] if isinstance(x, Scenario) else by_file.get(str(Path(x)), []))]
    file_bisect = None
    if faults is None:
        faults = fl.default_catalogue()
    elif isinstance(faults, (str, Path)):
        faults, file_bisect = fl.load_catalogue(faults)
    names = {s.name: s for s in items}
    if bisect is None:
        bisect = file_bisect if file_bisect is not None else (
            fl.BISECT_SCENARIOS if all(n in names for n in fl.BISECT_SCENARIOS) else ())
    missing = [n for n in bisect if n not in names]
    if missing:
        raise ValueError(f"bisect: no scenario is named {missing[0]!r}")
    test = fl.run_self_test(items, faults, jobs=jobs, scheduler=scheduler, progress=progress,
                            on_row=on_row)
    params = list(dict.fromkeys(f.parameter for f in faults if f.side == "sim"))
    if bisect and params:
        test.bisection = fl.bisect_smallest([names[n] for n in bisect], params, jobs=jobs,
                                            scheduler=scheduler,
                                            predicted=fl.predicted_sizes(test))
    if outdir is not None:
        fl.write_outputs(test, outdir)
    return test


def envelope(n: int, seed: int = 0, bikes=None, extrapolate_dt: bool = True, jobs: int = 1,
             scheduler=None, progress=None, on_outcome=None) -> list:
    """``validate --envelope``: ``n`` random solver-held turns per bike, run and classified.

    ``bikes``: names or aliases (default the five seed motorcycles). Returns an
    :class:`cornering.harness.envelope.EnvelopeOutcome` per turn (its ``klass`` is pass,
    mismatch, unstable, controller or outside tyre data); see
    :mod:`cornering.harness.envelope` for the draw, ``pass_rates``, ``summary_text``,
    ``envelope_row`` and ``write_envelope_report``.
    """
    from .harness import envelope as env
    turns = env.draw_turns(tuple(bikes) if bikes else env.SEED_BIKES, n, seed)
    return env.run_envelope(turns, extrapolate_dt=extrapolate_dt, jobs=jobs,
                            scheduler=scheduler, progress=progress, on_outcome=on_outcome)


def write_studies(outdir, radius: float = 50.0, bike="grand-king", turn: str = "left",
                  progress=None, speeds=None) -> list:
    """Chapter-5 style comparison figures and their CSV: postures, banks, hub motors, bikes.

    ``bike`` (a name or a :class:`Bike`) is the one the posture, bank and hub-motor studies
    vary; ``speeds`` [m/s] default to 2–30 m/s. A bike without a separable rider body gets no
    posture study (the returned paths say which figures were written).
    """
    from .bike.studies import curve_rows, default_studies
    from .common.files import Outputs
    from .common.plots import study_figure
    outputs = Outputs()
    outputs.plan(outdir, "folder")
    base = bike if isinstance(bike, _params.Bike) else load_bike(bike)
    studies = default_studies(radius=radius, bike=base, turn=turn, progress=progress,
                              speeds=speeds)
    outdir = Path(outdir)
    titles = {"posture": f"{base.name}: rider posture", "bank": f"{base.name}: road inclination",
              "hub motor": f"{base.name}: hub-motor variants", "bikes": "seed motorcycles"}
    with outputs:
        write_csv(outdir / "compare.csv", curve_rows(studies, radius),
                  options={"turn": turn, "tyre_model": base.tyre_model})
        for study, curves in studies.items():
            name = study.replace(" ", "_")
            study_figure(curves, outdir / f"compare_{name}.png",
                         f"{titles[study]} — steady turn of radius {radius:g} m")
    return outputs.written


def write_benchmark(outdir, radius: float = 200.0, speeds=None, tyre: str | None = None,
                    bike="benchmark_bicycle") -> list:
    """A bicycle's steady turns against the linear theory: a CSV and a PNG.

    ``bike`` the benchmark bicycle (default: against its published matrices) or any bicycle of
    the benchmark schema, e.g. a measured one (against its own canonical matrices, with its
    weave and capsize speeds); ``radius`` [m]; ``speeds`` [m/s] (default 0.5–10); ``tyre`` as
    in :func:`prepare` (the bicycle's own is ideal). See :mod:`cornering.bike.benchmark`.
    """
    from .bike.benchmark import CAPSIZE_SPEED, WEAVE_SPEED, compare_linear
    from .bike.bicycleparameters import critical_speeds
    from .common.files import Outputs
    from .common.plots import benchmark_figure
    outputs = Outputs()
    outputs.plan(outdir, "folder")
    b = prepare(bike, tyre=tyre)
    cmp = compare_linear(b, radius, speeds)
    if b.key == "benchmark_bicycle":
        marks = (("weave", WEAVE_SPEED), ("capsize", CAPSIZE_SPEED))
    else:
        cs = critical_speeds(b.benchmark_parameters)
        marks = tuple((k, v) for k, v in cs.items() if v is not None)
    outdir = Path(outdir)
    with outputs:
        write_csv(outdir / "benchmark_linear.csv", cmp.rows(),
                  options={"bike": b.name, "tyre_model": b.tyre_model})
        benchmark_figure(cmp, outdir / "benchmark_linear.png", marks)
    return outputs.written


def _bike_options(bike, turn: str, bank_deg: float) -> dict:
    """The options of a bike's run, as CSV columns."""
    models = {w.tyre.rolling_resistance_model for w in (bike.front_wheel, bike.rear_wheel)}
    return {"bike": bike.name, "turn": turn, "bank_deg": bank_deg,
            "tyre_model": bike.tyre_model, "rolling_resistance": "/".join(sorted(models))}


def _new_model_file(path, overwrite: bool) -> Path:
    """A model file path to write: ``.yaml``, not an existing file unless asked, writable."""
    from .common.files import check_writable
    path = Path(path)
    if path.suffix not in (".yaml", ".yml"):
        raise ValueError(f"the model file must end in .yaml, got {path}")
    if path.exists() and not overwrite:
        raise ValueError(f"{path} exists; give --force (overwrite=True) to replace it")
    return check_writable(path)


def write_bike_template(name: str, path, overwrite: bool = False) -> Path:
    """Write a commented ``cornering-bike/1`` model named ``name`` to ``path``; it loads as is.

    The template (``models/templates/bike.yaml``) carries every key of the schema with its unit
    and meaning (docs/bike-schema.md). Refuses to overwrite an existing file unless asked.
    """
    import re

    from .common.files import write_text
    if not name.strip() or "\n" in name:
        raise ValueError("the bike's name must be one non-empty line")
    path = _new_model_file(path, overwrite)
    text = (_params.models_dir() / "templates" / "bike.yaml").read_text()
    alias = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "my-bike"
    text = text.replace("__NAME__", name.strip().replace('"', "'")).replace("__ALIAS__", alias)
    write_text(path, text)
    load_bike(path)                 # the template must load; a failure here is our bug
    return path


def import_bicycle(source, path, name: str | None = None, overwrite: bool = False) -> Path:
    """Write a BicycleParameters benchmark file (``*Benchmark.txt``) as our model YAML.

    The result is a ``meijaard-benchmark/1`` file (``models/bikes/benchmark_bicycle.yaml``'s
    schema) with the nominal values, their stated uncertainties, the provenance, ideal tyres,
    and the correction policy for the simulation only
    (:func:`cornering.bike.bicycleparameters.benchmark_model`). It loads before it is written.
    """
    import yaml

    from .bike.bicycleparameters import benchmark_model
    from .common.files import write_text
    path = _new_model_file(path, overwrite)
    model = benchmark_model(source, name=name)
    head = (f"# {model['name']} -- a measured bicycle, schema meijaard-benchmark/1, written by\n"
            f"# `cornering import-bicycle {Path(source).name}`. Values in the paper's notation\n"
            "# and axes (x forward, y right, z down), SI; `uncertainties` are one sigma.\n"
            "# Data: BicycleParameters, Copyright (c) 2011-2026, BicycleParameters Authors,\n"
            "# BSD 2-clause licence (models/measured/bicycleparameters/LICENSE.txt).\n")
    text = head + yaml.safe_dump(model, sort_keys=False, width=96)
    write_text(path, text)
    try:
        load_bike(path)
    except Exception:
        path.unlink()
        raise
    return path


# --------------------------------------------------------------------------------------------
# Text, records and files
# --------------------------------------------------------------------------------------------

def describe_bike(bike: _params.Bike) -> str:
    """Readable parameters, derived geometry, as-built mass properties and table flags."""
    import numpy as np
    L = []
    add = L.append
    add(f"{bike.name}  ({bike.source})")
    if bike.aliases:
        add(f"aliases: {', '.join(bike.aliases)}")
    add("")
    add("geometry (printed)")
    add(f"  wheelbase p              {bike.wheelbase:.4f} m")
    add(f"  normal trail a_n         {bike.normal_trail:.4f} m")
    add(f"  caster epsilon           {math.degrees(bike.caster):.3f} deg")
    add("geometry (derived)")
    add(f"  ground trail a_n/cos e   {bike.ground_trail:.4f} m")
    add(f"  fork offset r_f sin e - a_n {bike.fork_offset * 1000:+.1f} mm")
    sp = bike.steer_axis_point
    add(f"  steering axis meets ground at x = {sp[0]:.4f} m, direction "
        f"({bike.steer_axis[0]:+.4f}, {bike.steer_axis[1]:+.4f}, {bike.steer_axis[2]:+.4f})")
    if bike.steering_point_check:
        bq, hq = bike.steering_point_check
        q = bike.axis_point_at_height(hq)
        add(f"  point Q at h_q = {hq:.3f} m: printed b_q = {bq:.4f} m, on the axis "
            f"b_q = {q[0]:.4f} m ({(bq - q[0]) * 1000:+.0f} mm)")
    for side, w in (("front", bike.front_wheel), ("rear", bike.rear_wheel)):
        add(f"  {side} wheel: r = {w.radius:.3f} m, torus rho = {w.torus_radius:.3f} m, crown "
            f"t = {w.crown_radius:.3f} m; spin inertia {w.spin_inertia:.4f} kg m^2; mass "
            f"{w.mass:.2f} kg{' (default)' if w.mass_defaulted else ''}; transverse inertia "
            f"{w.transverse_inertia:.4f} kg m^2; tyre {w.tyre_ref}, "
            f"N0 = {w.tyre.nominal_load_N:.1f} N, rolling resistance f_w = "
            f"{w.tyre.rolling_resistance:g} ({w.tyre.rolling_resistance_model})")
    nf, nr = bike.static_loads
    tot = bike.total
    add(f"  total mass {tot.mass:.3f} kg; CoM x = {tot.com[0]:.4f} m, z = {tot.com[2]:.4f} m; "
        f"static loads front {nf:.1f} N, rear {nr:.1f} N")
    add("  tyre model: " + ("ideal, rolling without slip (the Magic Formula set above serves "
                            "--tyre magic-formula)" if bike.tyre_model == "ideal"
                            else "Magic Formula (--tyre ideal: rolling without slip)"))
    add("")
    add("mass properties: printed table -> as built (the set the solver and the URDF use)")

    def body_line(label, printed, built):
        def fmt(b):
            i = b.inertia
            return (f"m {b.mass:8.3f}  CoM ({b.com[0]:+.4f}, {b.com[2]:+.4f})  I xx {i[0, 0]:.4f}"
                    f" yy {i[1, 1]:.4f} zz {i[2, 2]:.4f} xz {i[0, 2]:+.4f}")
        add(f"  {label} printed  {fmt(printed)}")
        add(f"  {label} as built {fmt(built)}")
    body_line("front assembly", bike.printed_front, bike.front)
    body_line("rear assembly ", bike.printed_rear, bike.rear)
    add("  links as built:")
    for name, b in bike.links(separate_rider=bike.rider is not None).items():
        pm = b.principal_moments()
        add(f"    {name:<12} m {b.mass:8.3f} kg  CoM ({b.com[0]:+.4f}, {b.com[1]:+.4f}, "
            f"{b.com[2]:+.4f}) m  principal moments {pm[0]:.4f}, {pm[1]:.4f}, {pm[2]:.4f}")
    if bike.corrections:
        add("  corrections:")
        for c in bike.corrections:
            add(f"    {c.describe()}")
    else:
        add("  corrections: none")
    if bike.sim_corrections:
        add("  corrections for the simulation only (the solver uses the measured tensor):")
        for c in bike.sim_corrections:
            add(f"    {c.describe()}")
    if bike.uncertainties:
        add("  stated one-sigma uncertainties (paper's notation and axes):")
        for part, vals in bike.uncertainties.items():
            if vals:
                add(f"    {part:<12} " + ", ".join(f"{k} ±{v:.3g}" for k, v in vals.items()))
    rider = f"separable body {bike.rider.name}" if bike.rider else "merged (not separable)"
    add(f"  rider: {rider}")
    add("")
    add("flags:")
    for n in bike.notes or ("none",):
        add(f"  - {n}")
    del np
    return "\n".join(L)


def format_steady(res: SteadyResult) -> str:
    """A readable table of one steady turn (degrees, km/h beside m/s)."""
    L = [f"{res.bike}: steady {res.turn} turn, R = {res.radius:g} m, V = {res.speed:.3f} m/s "
         f"({res.speed * 3.6:.1f} km/h)"
         + (", ideal tyres (rolling without slip)" if res.tyre_model == "ideal" else "")
         + ("" if res.rolling_resistance == "shifted-normal"
            else f", rolling resistance: {res.rolling_resistance}")]
    status = "converged" if res.converged else "NOT converged"
    L.append(f"  {status}, residual {res.residual:.1e}, {res.iterations} iterations"
             + ("" if res.feasible or not res.converged else ", NOT feasible"))
    rec = state_record({k: getattr(res, k) for k, *_ in QUANTITIES})
    for key, name, _, label in QUANTITIES:
        if name in rec:
            L.append(f"  {label:<26} {_f(rec[name]):>11} {_unit(name)}")
    L.append(f"  {'steering ratio':<26} {res.steering_ratio:>11.4f}   ({res.steering_class})")
    L.append("  steering torque parts:")
    for k, v in res.steer_torque_parts.items():
        L.append(f"    {k.replace('_', ' '):<24} {v:>11.4f} N·m")
    L.append(f"    {'sum':<24} {sum(res.steer_torque_parts.values()):>11.4f} N·m")
    for w in res.warnings:
        L.append(f"  warning: {w}")
    return "\n".join(L)


def _unit(name):
    from .common.report import unit_of
    return unit_of(name)


def simulation_record(run, analytic: SteadyResult, comparison, options: dict | None = None
                      ) -> dict:
    """The JSON object of ``simulate --json``: the settled state, the solver's, and per compared
    quantity the error and its tolerance (unit-suffixed names), the options and the version."""
    from .common.version import provenance
    names = {k: (n, f) for k, n, f, _ in QUANTITIES}
    sim = {"bike": analytic.bike, "radius_m": run.state.get("radius") if run.state else None,
           "speed_mps": run.state.get("speed") if run.state else None, "turn": analytic.turn}
    sim.update(state_record(run.state or {}))
    err, tol, passed = {}, {}, {}
    for c in comparison:
        name, factor = names.get(c.quantity, (c.quantity, 1.0))
        err[name] = None if c.error is None or not math.isfinite(c.error) else c.error * factor
        tol[name] = None if c.allowed is None or not math.isfinite(c.allowed) else (
            c.allowed * factor)
        passed[name] = c.passed
    cfg = run.config
    opts = {"dt_s": cfg.dt if cfg else None, "duration_s": cfg.duration if cfg else None,
            "init": cfg.init if cfg else None,
            "substeps": run.diagnostics.get("substeps") if run.diagnostics else None}
    opts.update(options or {})
    rec = {"settled": run.settled, "reason": run.reason, "detail": run.detail,
           "settle_time_s": run.settle_time, "sim_time_s": run.sim_time,
           "wall_time_s": run.wall_time, "sim": sim, "solver": steady_record(analytic),
           "error": err, "tolerance": tol, "passed": passed,
           "all_pass": bool(run.settled and comparison and all(passed.values())),
           "options": opts, **provenance()}
    out = getattr(comparison, "outcome", None)
    if out is not None:
        # the comparison the verdict rests on: the estimate, the solver at the held operating
        # point (``solver`` stays the commanded one), each quantity's error budget
        rec["settled"] = out.settled
        rec["all_pass"] = bool(out.passed)
        rec["estimate"] = out.estimate
        rec["compared"] = state_record(out.state or {})
        rec["held"] = steady_record(out.held) if out.held is not None else None
        rec["budget"] = {
            names[c.quantity][0]: dict(
                {p: _scaled(v, names[c.quantity][1]) for p, v in c.budget.parts().items()},
                uncertainty=_scaled(c.budget.combined, names[c.quantity][1]),
                floor=_scaled(c.budget.floor, names[c.quantity][1]),
                ceiling=_scaled(c.budget.ceiling, names[c.quantity][1]),
                coverage_factor=c.budget.coverage, tolerance_from=c.budget.bound)
            for c in comparison if c.budget is not None}
    return rec


def _scaled(v, factor):
    return v * factor if v is not None and math.isfinite(v) else None


def format_comparison(bike, run, analytic: SteadyResult, comparison) -> str:
    """The settled state beside the solver's, with the error and tolerance of each quantity.

    With a :class:`Comparison` from :func:`compare` the columns are the compared estimate, the
    solver at the held operating point, the solver at the commanded one, the error, the
    tolerance and what set it (error budget, floor, ceiling, override).
    """
    out = getattr(comparison, "outcome", None)
    head = (f"{bike.name}: {analytic.turn} turn R = {analytic.radius:g} m, V = {analytic.speed:g}"
            f" m/s ({analytic.speed * 3.6:.1f} km/h)")
    if run.settled:
        status = (f"settled after {run.settle_time:.1f} s simulated ({run.wall_time:.1f} s wall, "
                  f"{run.sim_time / max(run.wall_time, 1e-9):.1f}x real time)")
    else:
        status = f"did NOT settle: {run.reason} ({run.detail})"
    L = [head, status]
    k = getattr(analytic, "tyre_stiffness", None)
    if k:
        L.append(f"solver with the simulation's radial tyre stiffness ({k / 1e6:g} MN/m)")
    state, solver = run.state or {}, analytic
    if out is not None:
        state = out.state or {}
        if out.held is not None and out.held.ok:
            solver = out.held
            L.append(f"compared at the operating point the run held: R = V/yaw rate = "
                     f"{solver.radius:.4f} m, V = {solver.speed:.4f} m/s (commanded "
                     f"{analytic.radius:g} m, {analytic.speed:g} m/s)")
        est = {"dt/2": "its continuation at dt/2 (beside one at dt: "
               f"{out.wall_time:.1f} s wall for both)",
               "raw": "the run at dt (the time step's effect not measured)",
               "extrapolated": "the Richardson extrapolation"}[out.estimate]
        L.append(f"simulation: {est}; tolerances from error budgets (see README)"
                 if out.estimate != "raw" else
                 f"simulation: {est}; tolerances: the fixed ceiling table")
    L.append("")
    cmd = out is not None
    L.append(f"  {'quantity':<24} {'simulation':>11} {'solver':>11}"
             + (f" {'commanded':>11}" if cmd else "")
             + f" {'error':>10} {'tolerance':>10}  " + ("unit  from" if cmd else ""))
    checks = {c.quantity: c for c in comparison}
    for key, name, f, label in QUANTITIES:
        sv = state.get(key)
        a = getattr(solver, key)
        unit = _unit(name)
        extra = f" {_f(getattr(analytic, key), f):>11}" if cmd else ""
        if key in checks:
            c = checks[key]
            mark = "ok" if c.passed else "FAIL"
            err = "" if not math.isfinite(c.error) else _f(c.error, f, sign=True)
            src = f" {c.budget.bound:<8}" if c.budget is not None else ""
            L.append(f"  {label:<24} {_f(sv, f):>11} {_f(a, f):>11}{extra} {err:>10} "
                     f"{'±' + _f(c.allowed, f):>10}  {unit:<5}{src} {mark}")
        else:
            L.append(f"  {label:<24} {_f(sv, f):>11} {_f(a, f):>11}{extra} {'':>10} "
                     f"{'':>10}  {unit}")
    if state:
        L.append(f"  {'radius (rear contact)':<24} {_f(state.get('radius'), 1):>11} "
                 f"{solver.radius:>11.4f}" + (f" {analytic.radius:>11.4f}" if cmd else "")
                 + "   m   (simulation: mean distance from the target circle's centre)")
        L.append(f"  {'speed (rear contact)':<24} {_f(state.get('speed'), 1):>11} "
                 f"{solver.speed:>11.4f}" + (f" {analytic.speed:>11.4f}" if cmd else "")
                 + "   m/s")
    n_fail = sum(not c.passed for c in comparison)
    L.append("")
    L.append(f"  {len(comparison) - n_fail}/{len(comparison)} quantities within tolerance")
    for w in analytic.warnings:
        if "outside the tyre data" in w:
            L.append(f"  verdict outside tyre data: {w}; the tyre law is extrapolated there")
    return "\n".join(L)


def _f(v, factor=1.0, sign: bool = False):
    """A table cell: four decimals, or four significant digits for small values, so that a
    small number never reads as 0."""
    if v is None or not math.isfinite(v):
        return "-"
    x = v * factor
    plus = "+" if sign else ""
    if x == 0 or abs(x) >= 0.1:
        return f"{x:{plus}.4f}"
    return f"{x:{plus}.4g}"


def settled_columns() -> list[str]:
    """Header of the settled-state CSV shared by ``simulate --csv`` and ``validate --csv``."""
    from .harness.validate import settled_columns as cols
    return cols()


def settled_row(bike, run, analytic: SteadyResult, comparison, scenario: str = "",
                posture=None, bank_deg: float = 0.0, hub_motor=(), rigid=None) -> dict:
    """One settled-state CSV row for a single run (estimate "raw").

    ``rigid`` is the rigid-tyre solution for the ``solver_rigid_*`` columns (solved here when
    not given). The ``sim_half_dt_*`` columns stay empty: a single run has no dt/2
    continuation.
    """
    from .bike.variants import Posture
    from .harness.scenario import Scenario
    from .harness.validate import Outcome, outcome_row
    cfg = run.config
    if rigid is None:
        rigid = solve_turn(bike, analytic.radius, analytic.speed, turn=analytic.turn,
                           bank=analytic.bank, find_limit=False)
    sc = Scenario(scenario, getattr(bike, "key", analytic.bike), analytic.radius,
                  analytic.speed, None, analytic.turn, cfg.dt if cfg else math.nan,
                  cfg.duration if cfg else math.nan, cfg.init if cfg else "",
                  posture or Posture(), math.radians(bank_deg), tuple(hub_motor or ()),
                  tyre=getattr(bike, "tyre_model", None))
    done = getattr(comparison, "outcome", None)
    if done is not None:
        # the comparison compare() made: its estimate, held point, budgets and continuations
        import dataclasses
        return outcome_row(dataclasses.replace(done, scenario=sc, analytic=analytic,
                                               rigid=rigid,
                                               wall_time=run.wall_time + done.wall_time))
    out = Outcome(sc, bike=bike, analytic=analytic, rigid=rigid, run=run,
                  state=dict(run.state or {}), estimate="raw", checks=list(comparison),
                  wall_time=run.wall_time)
    return outcome_row(out)


def write_settled_csv(path, rows) -> None:
    """Write settled-state rows atomically with the shared column schema."""
    write_csv(path, rows, settled_columns())


def write_history_csv(path, run) -> None:
    """Write a run's time series whole or not at all: SI, into-turn signs, degrees for angles,
    and a unit in every column name (``t_s``, ``roll_deg``, ``yaw_rate_radps``, ...)."""
    from .common.report import history_columns
    h = run.history
    keys = [k for k in h if len(h[k]) == len(h["t"])]
    cols = history_columns(keys)
    rows = [{name: float(h[k][i]) * f for k, name, f in cols} for i in range(len(h["t"]))]
    cfg = run.config
    options = {"bike": run.bike, "turn": run.turn, "target_radius_m": run.radius,
               "target_speed_mps": run.speed, "dt_s": cfg.dt if cfg else None,
               "init": cfg.init if cfg else None}
    write_csv(path, rows, [name for _, name, _ in cols], options=options)


def plot_history(run, analytic: SteadyResult, path, bike=None, comparison=None):
    """Write the settling-history PNG of a run against the solver.

    The solver's values are dashed with each quantity's tolerance band; the settle time and
    the averaging window are marked; a last panel shows (sim − solver) / tolerance over time.

    ``comparison`` is :func:`compare`'s result (default: computed here with the standard
    tolerances); its allowed errors make the bands.
    """
    from .common.plots import history_figure
    a = solver_state(analytic)
    if comparison is None:
        comparison = compare(run, analytic)
    tol = {c.quantity: c.allowed for c in comparison}
    config = getattr(run, "config", None)
    title = (f"{bike.name if bike else analytic.bike}: R = {analytic.radius:g} m, "
             f"V = {analytic.speed:g} m/s, {analytic.turn} turn — "
             + (f"settled at {run.settle_time:.2f} s" if run.settled
                else f"did not settle ({run.reason})"))
    return history_figure(run.history, a, path, title, tolerances=tol,
                          settle_time=run.settle_time if run.settled else None,
                          window=getattr(config, "settle_window", None),
                          state=run.state)


def snapshot(bike, run, path, turn="left", radius=None, camera: str = "behind",
             azimuth_deg: float | None = None, elevation_deg: float | None = None,
             distance_m: float | None = None, width: int = 960, height: int = 720,
             caption: str | bool | None = None):
    """Write a rendered PNG of the bike in its settled (or last) pose.

    The picture shows the bike's shadow, marks the tyre contacts and has a caption (bike,
    turn, R, V, roll, steer).

    ``run`` is a simulation result, or a state dict (``roll``, ``steer`` [rad], into-turn;
    ``turn`` and ``radius`` [m] taken from the arguments when missing). ``camera``: "behind",
    "side" (from the inside of the turn), "front" or "top"; ``azimuth_deg`` (about the
    vertical from the heading toward the outside of the turn: 0 front, 180 behind),
    ``elevation_deg`` and ``distance_m`` override it (default distance: the bike fills the
    frame). ``width`` × ``height`` [px] is the whole PNG, caption included; ``caption`` None
    for the automatic one, False for none, or a text. See
    :func:`cornering.bike.simulation.render_snapshot`.
    """
    from .bike.simulation import render_snapshot
    from .bike.snapshot import Camera
    cam = Camera.named(camera, azimuth_deg, elevation_deg, distance_m)
    if isinstance(run, dict):
        run = dict(run)
        run.setdefault("turn", turn)
        if radius is not None:
            run.setdefault("radius", float(radius))
    bike = load_bike(bike) if not isinstance(bike, _params.Bike) else bike
    return render_snapshot(bike, run, path, width=width, height=height, camera=cam,
                           caption=caption)


__all__ = ["load_bike", "solve", "simulate", "compare", "Comparison", "write_maps", "validate",
           "fault_self_test", "write_torque_sensitivity", "describe_bike",
           "format_steady", "format_comparison", "settled_row", "settled_columns",
           "write_settled_csv", "write_history_csv", "plot_history", "snapshot", "to_json",
           "csv_text", "atomic_write_text", "write_csv", "COMPARED", "TOLERANCES"]


# --------------------------------------------------------------------------------------------
# Modes of steady turns (issue 12): the dynamic model's linearisation
# --------------------------------------------------------------------------------------------

def stability(bike, radius: float, speed: float, turn: str = "left", bank_deg: float = 0.0,
              posture=None, hub_motor=None, tyre: str | None = None, roll_deg=None,
              lateral_accel=None):
    """The modes of one steady turn: a :class:`cornering.bike.modes.StabilityResult`.

    ``radius`` [m] (``math.inf`` or ``float("inf")``: straight running) and ``speed`` [m/s];
    instead of the radius, ``roll_deg`` (the radius is solved for) or ``lateral_accel``
    [m/s², R = V²/a] may be given with ``radius=None``. ``bank_deg``, ``posture``,
    ``hub_motor`` and ``tyre`` as in :func:`solve`. Raises ``StabilityError`` (a ValueError)
    when no steady turn is held there (with the solver's message) or the linearisation is
    singular.
    """
    from .bike.handsfree import solve_at_roll_and_speed
    from .bike.modes import StabilityError
    from .bike.modes import stability as _stability
    bike = prepare(bike, turn, posture, hub_motor, tyre)
    bank = math.radians(bank_deg)
    given = sum(x is not None for x in (radius, roll_deg, lateral_accel))
    if given != 1:
        raise StabilityError("give exactly one of a radius, a roll and a lateral acceleration")
    steady = None
    if roll_deg is not None:
        steady = solve_at_roll_and_speed(bike, float(speed), math.radians(roll_deg), turn,
                                         bank)[0]
        if not steady.ok:
            raise StabilityError(steady.message() or f"no steady turn at {speed:g} m/s and "
                                 f"{roll_deg:g} deg of roll")
        radius = steady.radius
    elif lateral_accel is not None:
        if not (lateral_accel > 0 and math.isfinite(lateral_accel)):
            raise StabilityError(f"lateral acceleration must be positive, got {lateral_accel}")
        radius = float(speed) ** 2 / float(lateral_accel)
    return _stability(bike, float(radius), float(speed), turn=turn, bank=bank, steady=steady)


def root_locus(bike, speeds, radius: float = math.inf, roll_deg: float | None = None,
               lateral_accel: float | None = None, turn: str = "left", bank_deg: float = 0.0,
               posture=None, hub_motor=None, tyre: str | None = None, refine: bool = True):
    """Modes over ``speeds`` [m/s]: a :class:`cornering.bike.modes.RootLocus`.

    Straight running (default), at ``radius`` [m], at ``roll_deg`` or at ``lateral_accel``
    [m/s²]. ``refine``: the speeds where weave, wobble and capsize change stability by root
    finding on the model (``locus.crossings``), not by interpolation between ``speeds``.
    """
    from .bike.modes import root_locus as _locus
    bike = prepare(bike, turn, posture, hub_motor, tyre)
    return _locus(bike, speeds, radius=float(radius),
                  roll=None if roll_deg is None else math.radians(roll_deg),
                  lateral_accel=lateral_accel, turn=turn, bank=math.radians(bank_deg),
                  refine=refine)


def write_root_locus(bike, outdir, speeds, locus=None, **kw) -> list:
    """A root locus as ``root_locus.csv`` and ``root_locus.png`` in ``outdir``.

    Keywords as :func:`root_locus` (or ``locus``, one already computed). Returns the paths.
    """
    from .common.mode_plots import root_locus_figure
    locus = locus if locus is not None else root_locus(bike, speeds, **kw)
    outdir = Path(outdir)
    rows = locus.rows()
    cols = ["speed_mps", "radius_m", "roll_deg", "mode", "mode_at_speed", "real_1ps",
            "imag_1ps", "frequency_hz", "damping_ratio", "time_to_half_or_double_s", "stable"]
    paths = [outdir / "root_locus.csv", outdir / "root_locus.png"]
    write_csv(paths[0], rows, cols)
    root_locus_figure(locus, paths[1])
    return paths


def stability_map(bike, n_radius: int = 60, n_speed: int = 60, turn: str = "left",
                  bank_deg: float = 0.0, posture=None, hub_motor=None, tyre: str | None = None):
    """Modes over the cornering map's grid: a :class:`cornering.bike.modes.StabilityMap`."""
    from .bike.modes import stability_map as _smap
    bike = prepare(bike, turn, posture, hub_motor, tyre)
    return _smap(bike, n_radius=n_radius, n_speed=n_speed, turn=turn,
                 bank=math.radians(bank_deg))


def write_stability_map(bike, outdir, **kw) -> list:
    """``stability_map.csv`` and ``stability_map.png`` in ``outdir``.

    The least-damped oscillation's damping ratio and where weave, wobble and capsize turn
    unstable, over the cornering map. Keywords as :func:`stability_map`.
    """
    from .common.mode_plots import stability_map_figure
    smap = stability_map(bike, **kw)
    outdir = Path(outdir)
    paths = [outdir / "stability_map.csv", outdir / "stability_map.png"]
    write_csv(paths[0], smap.rows())
    stability_map_figure(smap, paths[1])
    return paths


def solve_hands_free(bike, radius: float, steer_torque: float = 0.0, turn: str = "left",
                     branch: str = "forward", steer_guess_deg: float | None = None,
                     bank_deg: float = 0.0, posture=None, hub_motor=None,
                     tyre: str | None = None) -> list:
    """Steady turns of ``radius`` [m] held with ``steer_torque`` [N·m]; the speed unknown.

    Zero torque: hands-free. Returns a list of SteadyResult, by speed (see
    :func:`cornering.bike.handsfree.solve_given_torque`). ``branch`` "forward" or "reversed"
    (handlebar turned round), or a first guess ``steer_guess_deg`` of the steer.
    """
    from .bike.handsfree import solve_given_torque
    bike = prepare(bike, turn, posture, hub_motor, tyre)
    return solve_given_torque(bike, float(radius), float(steer_torque), turn=turn,
                              branch=branch, steer_guess=None if steer_guess_deg is None
                              else math.radians(steer_guess_deg),
                              bank=math.radians(bank_deg))


def format_stability(res) -> str:
    """A readable table of the modes of one turn."""
    where = ("straight running" if math.isinf(res.radius) else
             f"steady {res.turn} turn R = {res.radius:.4g} m")
    L = [f"{res.bike}: modes of {where}, V = {res.speed:.4g} m/s ({res.speed * 3.6:.1f} km/h); "
         f"roll {res.roll * DEG:.3f} deg, steer {res.steer * DEG:.3f} deg, steering torque "
         f"{res.steer_torque:.3f} N·m" + (f", bank {res.bank * DEG:g} deg" if res.bank else "")
         + f"; {res.tyre_model} tyres"]
    L.append(f"  {'mode':<16} {'Re λ [1/s]':>11} {'Im λ [1/s]':>11} {'freq [Hz]':>9} "
             f"{'damping':>8} {'t½ / t2 [s]':>12}  shape: roll, steer [deg/deg], yaw rate "
             "[deg/s/deg], lat. vel. [m/s/rad], phase [deg]")
    for m in res.modes:
        lam = m.eigenvalue
        t = (f"{'double' if lam.real > 0 else 'half'} {m.time_s:6.3g}" if math.isfinite(m.time_s)
             else "neutral")
        zeta = f"{m.damping_ratio:8.3f}" if math.isfinite(m.damping_ratio) else f"{'-':>8}"
        freq = f"{m.frequency_hz:9.3f}" if m.oscillatory else f"{'-':>9}"
        if m.shape_reference == "none":
            shape = "(no lateral motion)"
        else:
            sh = m.shape
            shape = (f"per {m.shape_reference.split('_')[0]}: roll {sh['roll_rad'][0]:.3g}"
                     f"@{sh['roll_rad'][1]:.0f}, steer {sh['steer_rad'][0]:.3g}"
                     f"@{sh['steer_rad'][1]:.0f}, yaw rate {sh['yaw_rate_radps'][0]:.3g}"
                     f"@{sh['yaw_rate_radps'][1]:.0f}, lat. vel. "
                     f"{sh['lateral_velocity_mps'][0]:.3g}@{sh['lateral_velocity_mps'][1]:.0f}")
        mark = "" if lam.real < 0 or m.name in ("speed", "path") else "  UNSTABLE"
        L.append(f"  {m.name:<16} {lam.real:>11.4f} {lam.imag:>11.4f} {freq} {zeta} {t:>12}  "
                 f"{shape}{mark}")
    lead, osc = res.least_damped, res.least_damped_oscillatory
    verdict = "stable (every mode but speed and path decays)" if res.stable else "UNSTABLE"
    L.append(f"  {verdict}; largest real part: {lead.name if lead else '-'}"
             + (f"; least-damped oscillation: {osc.name}, damping ratio {osc.damping_ratio:.3f}"
                if osc else ""))
    L.append(f"  the turn is an equilibrium of the dynamic model to {res.equilibrium_residual:.1e}"
             f" (relative); eigenvector condition {res.eigvec_condition:.1e}")
    for w in res.warnings:
        L.append(f"  warning: {w}")
    return "\n".join(L)


__all__ += ["stability", "root_locus", "write_root_locus", "stability_map",
            "write_stability_map", "solve_hands_free", "format_stability"]


# --------------------------------------------------------------------------------------------
# The modes in the simulation (issue 13): the linearised simulation and perturbed turns
# --------------------------------------------------------------------------------------------

def linearise_simulation(bike, run, **kw):
    """The modes of a settled simulated turn from its linearised step map.

    ``bike`` is the model ``run`` simulated (a :class:`Bike` as :func:`simulate` ran it, or a
    name); ``run`` a settled :class:`~cornering.bike.simulation.SimResult` on a flat road.
    Returns a :class:`cornering.bike.linearsim.LinearisedSim`: the open-loop bike with the
    settled steering and drive torques held, linearised by central differences about the
    settled state, its eigenvalues ln μ / h extrapolated to continuous time and rigid tyres,
    named as the dynamic model names its own. Keywords go to
    :func:`cornering.bike.linearsim.linearise`.
    """
    from .bike.linearsim import linearise
    if not isinstance(bike, _params.Bike):
        bike = load_bike(bike)
    return linearise(bike, run, **kw)


def perturb(bike, run, perturbation=None, response_time: float = 3.0):
    """A steering pulse on a settled simulated turn, and the weave and wobble fitted to it.

    ``perturbation`` is ``"steer-pulse:N·m:s"`` (amplitude into the turn, duration), a
    :class:`cornering.bike.perturb.SteerPulse`, or None (a small pulse for the bike,
    :func:`cornering.bike.perturb.default_pulse`). The controller's steering and drive torques
    are held at their settled values (the rider lets go, so the free response shows), and the
    response to +pulse and −pulse is fitted by the matrix pencil on roll and steer.
    Returns a :class:`cornering.bike.perturb.PerturbResult`; a growing mode is fitted as
    growth (positive real part).
    """
    from .bike import perturb as _pt
    if not isinstance(bike, _params.Bike):
        bike = load_bike(bike)
    pulse = (_pt.parse_perturbation(perturbation) if isinstance(perturbation, str)
             else perturbation)
    return _pt.perturb(bike, run, pulse, response_time=response_time)


def plot_perturbation(result, path, reference=None):
    """Write the PNG of a :func:`perturb` result: the response with the fitted modes over it.

    ``reference`` optionally maps weave and wobble to ``(frequency_hz, damping_ratio)`` of
    another estimate (the dynamic model's), shown in the legend.
    """
    from .common.mode_plots import perturbation_figure
    return perturbation_figure(result, path, reference=reference)


def write_perturbation_csv(path, result) -> None:
    """Write the perturbed response as CSV.

    Columns ``t_s, roll_response_deg, steer_response_deg, steer_torque_Nm``; the response is
    half the difference of the +pulse and −pulse runs.
    """
    rows = [{"t_s": float(t), "roll_response_deg": float(r) * DEG,
             "steer_response_deg": float(st) * DEG, "steer_torque_Nm": float(q)}
            for t, r, st, q in zip(result.t, result.roll, result.steer, result.steer_torque)]
    write_csv(path, rows, ["t_s", "roll_response_deg", "steer_response_deg",
                           "steer_torque_Nm"],
              options={"perturbation": result.pulse.describe(), "bike": result.bike})


def format_linearised(lin) -> str:
    """A readable table of the linearised simulation's modes."""
    springs = ", x".join(f"{f:g}" for f in lin.stiffness_factors)
    L = [f"{lin.bike}: linearised simulation of the settled {lin.turn} turn R = {lin.radius:.4g}"
         f" m, V = {lin.speed:.4g} m/s (open loop: steering {lin.steer_torque:.3f} N·m and "
         f"drive {lin.drive_torque:.3f} N·m held); holds {lin.holds[0] * 1e3:g} and "
         f"{lin.holds[1] * 1e3:g} ms, tyre springs x{springs} of {lin.stiffness:.3g} N/m",
         f"  {'mode':<16} {'Re λ [1/s]':>11} {'Im λ [1/s]':>11} {'freq [Hz]':>9} "
         f"{'damping':>8}  {'±Δλ [1/s]: fd, step, stiffness':>32}  (tyre springs as run)"]
    for i, m in enumerate(lin.modes):
        lam = m.eigenvalue
        e = lin.errors[i]
        own = lin.at_run_stiffness[i].eigenvalue
        freq = f"{m.frequency_hz:9.3f}" if m.oscillatory else f"{'-':>9}"
        zeta = f"{m.damping_ratio:8.3f}" if math.isfinite(m.damping_ratio) else f"{'-':>8}"
        tag = "  (separated)" if m in lin.separated else (
            "" if lam.real < 0 or m.name == "speed" else "  UNSTABLE")
        L.append(f"  {m.name:<16} {lam.real:>11.4f} {lam.imag:>11.4f} {freq} {zeta}  "
                 f"{abs(e['fd']):9.1e} {abs(e['step']):9.1e} {abs(e['stiffness']):9.1e}  "
                 f"({own.real:.4f}{own.imag:+.4f}j){tag}")
    L.append(f"  {'stable' if lin.stable else 'UNSTABLE'} (speed aside); the settled state is a "
             f"fixed point of the step map to {lin.residual:.1e} (scaled rates); "
             f"{lin.wall_time:.2f} s")
    return "\n".join(L)


def format_perturbation(res, model=None) -> str:
    """A readable table of a :func:`perturb` result (and the dynamic model's modes, if given)."""
    L = [f"{res.bike}: {res.pulse.describe()} on the settled {res.turn} turn R = "
         f"{res.radius:.4g} m, V = {res.speed:.4g} m/s (steering and drive torques held); "
         f"fit over {res.window[0]:.2f}-{res.window[1]:.2f} s at a {res.h * 1e3:g} ms step, "
         f"residual {max(res.residual):.1e}",
         f"  {'mode':<9} {'Re λ [1/s]':>11} {'Im λ [1/s]':>11} {'freq [Hz]':>9} "
         f"{'damping':>8} {'±|Δλ|':>8}  roll, steer amplitude [deg]"
         + ("   model: freq [Hz], damping" if model is not None else "")]
    for m in res.modes:
        if m.name == "other":
            continue
        lam = m.eigenvalue
        freq = f"{m.frequency_hz:9.3f}" if abs(lam.imag) > 0 else f"{'-':>9}"
        grow = "  GROWS" if m.growing else ""
        ref = ""
        if model is not None and model.mode(m.name) is not None:
            mm = model.mode(m.name)
            ref = (f"   {mm.frequency_hz:.3f}, {mm.damping_ratio:.3f}" if mm.oscillatory
                   else f"   Re λ {mm.real:.4f}")
        L.append(f"  {m.name:<9} {lam.real:>11.4f} {lam.imag:>11.4f} {freq} "
                 f"{m.damping_ratio:8.3f} {m.spread:8.1e}  {m.amplitude[0] * DEG:.3g}, "
                 f"{m.amplitude[1] * DEG:.3g}{ref}{grow}")
    L.append("  (the fit sees the simulation as it runs: its radial tyre springs and its step; "
             "cornering validate brings it to rigid tyres and continuous time)")
    return "\n".join(L)


__all__ += ["linearise_simulation", "perturb", "plot_perturbation", "write_perturbation_csv",
            "format_linearised", "format_perturbation"]


# --------------------------------------------------------------------------------------------
# The car: suspension kinematics from hardpoints, two paths (cornering.car)
# --------------------------------------------------------------------------------------------

def load_car(name_or_path):
    """Load a car by name or alias (``"fs-upct"``), or from a ``cornering-car/1`` file path.

    See :func:`cornering.car.model.load_car`.
    """
    from .car.model import load_car as _load_car
    return _load_car(name_or_path)


def describe_car(car) -> str:
    """The text of ``cornering show`` for a car: geometry, assumptions, seed values, flaws."""
    from .car.describe import describe_car as _describe
    return _describe(car if not isinstance(car, (str, Path)) else load_car(car))


def kinematics(car, outdir=None, *, axles=("front", "rear"), sweeps=("parallel", "roll", "steer"),
               points: int | None = None, multibody: bool = True, closed_form: bool = True,
               settings=None, progress=None):
    """Suspension kinematics of a car by both paths, compared output by output.

    Path 1 solves each corner's loop-closure equations by Newton–Raphson; path 2 drives the
    pybullet multibody through the same sweeps (parallel wheel travel ±30 mm, roll ±2°, the
    rack's travel); the closed-form construction is a third check. Tolerances come from each
    run's error budget (:mod:`cornering.car.crossval`).

    Parameters
    ----------
    car : Car or str
        A loaded car or its name (``"fs-upct"``).
    outdir : path, optional
        Write the CSV files, ``agreement.csv``, ``summary.md`` and the PNG curves there.
    axles, sweeps : sequence of str
        Which axles and which of ``"parallel"``, ``"roll"``, ``"steer"`` (steer only on a
        steered axle).
    points : int, optional
        Points per sweep (default 61, 41 and 51: 1 mm, 0.1° and 1 mm apart).
    multibody, closed_form : bool
        Run path 2 and the closed-form check.
    settings : cornering.car.multibody.RigSettings, optional
    progress : callable, optional
        ``progress(done, total)`` after each sweep.

    Returns
    -------
    cornering.car.report.KinematicsReport
        ``.outcomes`` (one :class:`cornering.car.crossval.SweepOutcome` per sweep), ``.passed``,
        ``.max_gap`` [m], ``.paths`` (files written).
    """
    from .car.report import run_kinematics, write_kinematics as _write
    from .car.sweeps import standard_sweeps
    if isinstance(car, (str, Path)):
        car = load_car(car)
    chosen = standard_sweeps(car, axles=tuple(axles), points=points, kinds=tuple(sweeps))
    if not chosen:
        raise ValueError("no sweep to run (a steer sweep needs a steered axle)")
    kw = dict(multibody=multibody, closed_form=closed_form, settings=settings,
              progress=progress)
    if outdir is None:
        return run_kinematics(car, chosen, **kw)
    return _write(car, outdir, chosen, **kw)


def write_kinematics(car, outdir, **kw):
    """:func:`kinematics` with its files written to ``outdir`` (the CLI's ``cornering kinematics``)."""
    return kinematics(car, outdir, **kw)


# --------------------------------------------------------------------------------------------
# The car in a steady turn (issue 15): solver, multibody, maps, validation
# --------------------------------------------------------------------------------------------

def _car(car):
    return load_car(car) if isinstance(car, (str, Path)) else car


def solve_car(car, radius: float, speed: float | None = None, *,
              lateral_accel: float | None = None, turn: str = "left", limit: bool = True):
    """The car's steady turn at radius [m] and speed [m/s] (or V²/R [m/s²]): the nonlinear
    four-wheel solver (:func:`cornering.car.steady.solve_turn`).

    Returns a :class:`cornering.car.steady.TurnResult`. A turn beyond grip comes back with
    ``ok`` False and, with ``limit``, a ``message`` naming the largest feasible speed at that
    radius (:func:`cornering.car.steady.max_speed`).
    """
    from .car.steady import max_speed, solve_turn
    car = _car(car)
    res = solve_turn(car, radius, speed, lateral_accel=lateral_accel, turn=turn,
                     continuation=not limit)
    if not res.ok and limit:
        v, t = max_speed(car, radius, turn)
        if t is not None and res.speed <= v:
            # Newton from the design pose missed a turn that exists: continue from the limit's
            res = solve_turn(car, radius, res.speed, turn=turn, guess=t)
            if res.ok:
                return res
        if t is not None and res.speed > v:
            res.message = (f"no steady turn at R = {radius:g} m, V = {res.speed:.3g} m/s "
                           f"({res.lateral_accel_g:.2f} g): beyond the tyres' grip; the "
                           f"largest feasible speed at this radius is {v:.2f} m/s "
                           f"({v * v / radius / car.gravity:.2f} g)")
        elif t is None:
            res.message += "; no steady turn found even at 0.2 g"
    return res


def simulate_car(car, radius: float, speed: float | None = None, *,
                 lateral_accel: float | None = None, turn: str = "left", dt: float = 5e-4,
                 duration: float = 60.0, continuation: float = 4.0, progress=None):
    """The car's turn in pybullet, settled, against the solver (``simulate --car``).

    Solves the turn, runs the multibody with the driver until it settles, then two
    continuations (dt and dt/2) for the error budget, and compares every quantity
    (:func:`cornering.car.turns.run_turn`). Returns a :class:`cornering.car.turns.TurnOutcome`:
    ``.turn`` (solver), ``.sim`` (settling run), ``.checks`` (error, tolerance, budget),
    ``.textbook`` (the seed's formulas), ``.passed``.
    """
    from .car.turns import TurnScenario, run_turn
    car = _car(car)
    if speed is None:
        if lateral_accel is None:
            raise ValueError("give speed or lateral_accel")
        speed = math.sqrt(lateral_accel * radius)
    from .car.model import resolve_car
    try:
        name = car.key if Path(resolve_car(car.key)).resolve() == Path(car.source).resolve() \
            else car.source
    except KeyError:
        name = car.source
    sc = TurnScenario(name="cli", car=name, radius=float(radius), speed=float(speed),
                      lateral_g=None, turn=turn, dt=dt, duration=duration,
                      continuation=continuation)
    return run_turn(sc, progress=progress)


def format_car_turn(res, car) -> str:
    """``solve --car``'s table."""
    from .car.textbook import textbook_turn
    from .car.turn_report import format_turn
    car = _car(car)
    tb = textbook_turn(car, res.lateral_accel, res.radius) if res.ok else None
    return format_turn(res, car.wheelbase, tb)


def format_car_comparison(outcome, car) -> str:
    """``simulate --car``'s table: settled state, solver, error, tolerance and budget."""
    from .car.turn_report import format_outcome
    return format_outcome(outcome, _car(car).wheelbase)


def write_car_maps(car, outdir, radii=None, speeds=None, turn: str = "left",
                   progress=None) -> list:
    """``map --car``: understeer gradient, roll and lateral load transfer over radius × speed,
    up to the grip limit (CSV and PNGs in ``outdir``; :func:`cornering.car.maps.compute_car_map`).
    """
    from .car.maps import compute_car_map
    from .car.turn_report import MAP_COLUMNS, map_figures, map_rows
    from .common.files import Outputs
    car = _car(car)
    outputs = Outputs()
    outputs.plan(outdir, "folder")
    m = compute_car_map(car, radii, speeds, turn, progress=progress)
    out = Path(outdir)
    with outputs:
        opts = {"car": car.key, "turn": turn}
        write_csv(out / "car_map.csv", map_rows(m), MAP_COLUMNS, options=opts)
        lim = [{"radius_m": r, "max_speed_mps": v, "max_lateral_g": v * v / r / car.gravity}
               for r, v in zip(m.radii, m.limit_speed)]
        write_csv(out / "grip_limit.csv", lim, ["radius_m", "max_speed_mps", "max_lateral_g"],
                  options=opts)
        map_figures(car, m, out)
    return outputs.written


def validate_car_turns(scenarios, jobs: int = 1, on_outcome=None) -> list:
    """Cross-validate car turns: scenario files (``cornering-car-turns/1``) or
    :class:`cornering.car.turns.TurnScenario` objects; outcomes in input order."""
    from .car.turns import TurnScenario, load_turn_scenarios, run_turn
    from .common.sweep import run
    items = []
    for s in scenarios:
        items.extend([s] if isinstance(s, TurnScenario) else load_turn_scenarios(s))
    return run(run_turn, items, jobs=jobs, on_result=on_outcome, label="car turn")


def write_car_turn_report(outcomes, outdir, car="fs-upct", total_s: float | None = None) -> list:
    """``car_turns.md``, ``car_textbook.csv`` and ``car_textbook.png`` in ``outdir``."""
    from .car.turn_report import TEXTBOOK_COLUMNS, summary_markdown, textbook_figure, textbook_rows
    car = _car(car)
    out = Path(outdir)
    L = car.wheelbase
    atomic_write_text(out / "car_turns.md", summary_markdown(outcomes, L, total_s))
    write_csv(out / "car_textbook.csv", textbook_rows(outcomes, L), TEXTBOOK_COLUMNS)
    radii = tuple(sorted({o.scenario.radius for o in outcomes})) or (15.0, 30.0)
    textbook_figure(car, outcomes, out / "car_textbook.png", radii=radii)
    return [out / "car_turns.md", out / "car_textbook.csv", out / "car_textbook.png"]


__all__ += ["solve_car", "simulate_car", "format_car_turn", "format_car_comparison",
            "write_car_maps", "validate_car_turns", "write_car_turn_report"]
