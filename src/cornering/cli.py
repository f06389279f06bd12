"""Command line: ``cornering`` (bikes, show, new-bike, solve, map, compare, benchmark, validate,
urdf, simulate, stability, kinematics) and ``simulate``.

Every command is a thin layer over one documented API call (see :mod:`cornering.api`). The
exit status says what happened (:data:`EXIT_CODES`): 0 when everything asked for was done and
held, 1 when a simulation did not settle or a validation scenario failed, 2 for bad input (one
clear line on stderr, never a traceback: unknown names list the known ones, files and keys are
named, an impossible turn names its limit and the largest feasible speed), 3 when ``simulate``
settled but a quantity is outside its tolerance, 4 when a sweep stopped part-way (a worker or
the scheduler died; the finished rows are written), 130 on Ctrl-C.
Output paths are checked before any work starts and written as one set at the end.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

EXIT_OK, EXIT_UNSETTLED, EXIT_USAGE = 0, 1, 2
#: ``simulate``: settled, but at least one quantity outside its tolerance.
EXIT_OUT_OF_TOLERANCE = 3
EXIT_SWEEP_STOPPED, EXIT_INTERRUPTED, EXIT_BROKEN_PIPE = 4, 130, 141
#: The exit statuses of every command.
EXIT_CODES = {
    EXIT_OK: "done: every turn held, every simulation settled, every quantity within tolerance",
    EXIT_UNSETTLED: "a simulation did not settle, or a validation scenario failed",
    EXIT_USAGE: "bad input or an impossible turn (one line on stderr says which)",
    EXIT_OUT_OF_TOLERANCE: "simulate: the run settled, but a quantity is outside its "
                           "tolerance (stderr names them)",
    EXIT_SWEEP_STOPPED: "a sweep stopped part-way (a worker or the scheduler died); the "
                        "finished rows are written and the sweep can be resumed",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C); finished rows are written, nothing partial",
    EXIT_BROKEN_PIPE: "the reader of stdout went away (e.g. '| head'); nothing is printed",
}
DEG = 180.0 / math.pi


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


# --------------------------------------------------------------------------------------------
# Argument types
# --------------------------------------------------------------------------------------------

def _number(kind: str, unit: str, positive: bool):
    """An argparse type: a finite number, positive if asked, with a message naming the option."""
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number of {unit}, got {text!r}")
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{kind} must be finite, got {text}")
        if positive and v <= 0:
            raise argparse.ArgumentTypeError(f"{kind} must be positive ({unit}), got {text}")
        return v
    return parse


def _positive(kind: str, unit: str):
    return _number(kind, unit, positive=True)


def _finite(kind: str, unit: str):
    return _number(kind, unit, positive=False)


def _count(kind: str, lo: int, hi: int):
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a whole number, got {text!r}")
        if not lo <= n <= hi:
            raise argparse.ArgumentTypeError(f"{kind} must be between {lo} and {hi}, got {n}")
        return n
    return parse


def _range(kind: str, unit: str):
    """``MIN:MAX`` of positive numbers with MIN < MAX."""
    def parse(text: str) -> tuple:
        parts = text.split(":")
        if len(parts) != 2:
            raise argparse.ArgumentTypeError(f"{kind} must read MIN:MAX ({unit}), got {text!r}")
        lo, hi = (_positive(kind, unit)(p) for p in parts)
        if not lo < hi:
            raise argparse.ArgumentTypeError(f"{kind}: MIN must be below MAX, got {text!r}")
        return lo, hi
    return parse


def _address(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("--scheduler needs an address such as "
                                         "tcp://host:8786, got an empty string")
    return text.strip()


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"error: {message} (see '{self.prog} --help')", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


class _VersionAction(argparse.Action):
    """``--version``: the version and the git commit, looked up only when asked for."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="print the version and the git commit, then exit"):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(_version())
        parser.exit()


def _version() -> str:
    from .common.version import __version__, git_commit
    return f"cornering {__version__} (commit {git_commit()})"


# --------------------------------------------------------------------------------------------
# Shared options
# --------------------------------------------------------------------------------------------

class _Lazy:
    """A help-string value computed only when the help is printed (argparse formats it with
    ``%``): listing the models reads every model file, which a plain run should not pay for."""

    def __init__(self, fn):
        self.fn = fn

    def __str__(self) -> str:
        return str(self.fn())


def _lazy_help(action, **values):
    """Give ``action`` the attributes its help string names as ``%(name)s``."""
    for k, v in values.items():
        setattr(action, k, _Lazy(v))
    return action


def _bike_names() -> str:
    from .bike.params import bike_registry
    return ", ".join(bike_registry())


def _default_jobs() -> int:
    from .common.sweep import default_jobs
    return default_jobs()


def _add_bike(p, positional=False):
    if positional:
        _lazy_help(p.add_argument("bike", help="bike or car name or alias (bikes: %(bikes)s) "
                                  "or a YAML path"), bikes=_bike_names)
    else:
        g = p.add_mutually_exclusive_group()
        _lazy_help(g.add_argument("--bike", default=None,
                                  help="bike name or alias, case-insensitive (%(bikes)s)"),
                   bikes=_bike_names)
        g.add_argument("--model-file", default=None, metavar="PATH",
                       help="load any bike YAML of the cornering-bike/1 or "
                            "meijaard-benchmark/1 schema (docs/bike-schema.md), or a "
                            "BicycleParameters *Benchmark.txt file")


def _load(args):
    from . import api
    from .bike.params import with_tyre_model
    if getattr(args, "model_file", None):
        bike = api.load_bike(Path(args.model_file))
    elif getattr(args, "bike", None):
        bike = api.load_bike(args.bike)
    else:
        raise CliError(f"give --bike NAME or --model-file PATH; known bikes: {_bike_names()}")
    if getattr(args, "tyre", None):
        bike = with_tyre_model(bike, args.tyre)
    if getattr(args, "rolling_resistance", None):
        from .bike.params import with_rolling_resistance
        bike = with_rolling_resistance(bike, args.rolling_resistance)
    if getattr(args, "relaxation_length", None) is not None:
        from .bike.params import with_relaxation_length
        bike = with_relaxation_length(bike, *args.relaxation_length)
    return bike


def _turn_args(p, simulation: bool = False):
    from .bike import limits
    top = limits.SIM_RADIUS_MAX_M if simulation else limits.SOLVER_RADIUS_MAX_M
    low = limits.SIM_SPEED_MIN_MPS if simulation else limits.SOLVER_SPEED_MIN_MPS
    p.add_argument("--radius", type=_positive("radius", "m"), required=True,
                   help=f"path radius of the rear contact point [m], {limits.RADIUS_MIN_M:g} "
                        f"to {top:g}")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--speed", type=_positive("speed", "m/s"),
                   help=f"speed of the rear contact point [m/s], {low:g} to "
                        f"{limits.SPEED_MAX_MPS:g}")
    g.add_argument("--roll", type=_positive("roll", "deg"), metavar="DEG",
                   help=f"roll angle [deg], below {math.degrees(limits.ROLL_MAX_RAD):g}; the "
                        "speed is the solver's for that roll")
    if not simulation:
        g.add_argument("--steer-torque", type=_finite("steering torque", "N·m"), metavar="NM",
                       help="steering torque into the turn [N·m] (0: hands-free); the speed "
                       "and roll are solved for (see --branch, --steer-guess)")
    p.add_argument("--right", action="store_true", help="right turn (default: left)")


def _variant_args(p):
    from .bike import limits
    from .bike.limits import ROLLING_RESISTANCE_MODELS, TYRE_MODELS
    g = p.add_argument_group("rider posture, road, hub motor and tyres")
    g.add_argument("--rider-offset", type=_finite("rider offset", "m"), default=0.0,
                   metavar="M", help="rider body shifted toward the inside of the turn [m] "
                   f"(default 0, at most {limits.POSTURE_OFFSET_MAX_M:g})")
    g.add_argument("--rider-lean", type=_finite("rider lean", "deg"), default=0.0,
                   metavar="DEG", help="rider leaned into the turn relative to the frame [deg] "
                   f"(default 0, at most {math.degrees(limits.POSTURE_LEAN_MAX_RAD):g})")
    g.add_argument("--rider-forward", type=_finite("rider forward shift", "m"), default=0.0,
                   metavar="M", help="rider body shifted forward [m] (default 0, at most "
                   f"{limits.POSTURE_FORWARD_MAX_M:g})")
    g.add_argument("--rider-up", type=_finite("rider height shift", "m"), default=0.0,
                   metavar="M", help="rider body shifted up [m] (default 0, at most "
                   f"{limits.POSTURE_UP_MAX_M:g})")
    g.add_argument("--bank", type=_finite("bank", "deg"), default=0.0, metavar="DEG",
                   help="road inclination toward the turn centre [deg] (default 0, at most "
                        f"{math.degrees(limits.BANK_MAX_RAD):g})")
    g.add_argument("--hub-motor", action="append", default=[], metavar="SPEC",
                   help="WHEEL:MASS_KG:INERTIA_KGM2[:GEAR], e.g. rear:12:0.05 (repeatable; "
                        "default none)")
    g.add_argument("--tyre", choices=TYRE_MODELS, default=None,
                   help="tyre model: the seed's Magic Formula, or ideal tyres that roll without "
                        "slip (default: the model file's)")
    g.add_argument("--rolling-resistance", choices=ROLLING_RESISTANCE_MODELS, default=None,
                   help="rolling resistance: the seed's normal force shifted f_w·r ahead of the "
                        "contact (shifted-normal), or a pure moment about the axle "
                        "(axle-moment) (default: the tyre file's, shifted-normal for the seed "
                        "tyres)")


def _variants(args):
    """(posture, hub motors, bank_deg) from the command line, range-checked."""
    from .bike import limits
    from .bike.variants import Posture, parse_hub_motor
    posture = Posture(offset=args.rider_offset, lean=math.radians(args.rider_lean),
                      forward=args.rider_forward, up=args.rider_up)
    limits.check_posture(posture)
    motors = [parse_hub_motor(t) for t in args.hub_motor]
    limits.check_bank(math.radians(args.bank))
    return posture, motors, args.bank


def _sweep_args(p, what: str):
    g = p.add_argument_group("where the sweep runs (results are the same on every executor)")
    x = g.add_mutually_exclusive_group()
    if what == "map":
        jobs_help = ("local worker processes (default: every usable core, here %(cores)s, "
                     f"but a map of under {MAP_POINTS_PER_EXTRA_PROCESS} points per extra "
                     "process runs in this process; 1 runs in this process)")
    else:
        jobs_help = ("local worker processes, one scenario each at a time (default: every "
                     "usable core, here %(cores)s; 1 runs in this process)")
    _lazy_help(x.add_argument("--jobs", type=_count("--jobs", 1, 1024), default=None,
                              metavar="N", help=jobs_help), cores=_default_jobs)
    x.add_argument("--scheduler", type=_address, default=None, metavar="ADDRESS",
                   help="run on a Dask distributed cluster, e.g. tcp://host:8786 (start it "
                   "with 'dask scheduler' and 'dask worker ADDRESS')")
    g.add_argument("--quiet", action="store_true",
                   help="no progress bar" + (" and no per-scenario lines"
                                             if what == "validate" else ""))


#: Grid points below which a map without an explicit ``--jobs`` runs in this process: one core
#: solves about 15,000 points a second, and starting a process pool costs about 0.6 s.
MAP_POINTS_PER_EXTRA_PROCESS = 20000
#: Largest map grid accepted (points): 1e6 points is about a minute on one core and 1 GB.
#: The same number as :data:`cornering.bike.maps.MAX_MAP_POINTS`, which the API refuses above
#: (tests/test_figures.py checks that they agree; here to keep ``--help`` free of the solver).
MAP_MAX_POINTS = 1_000_000
#: Largest grid size along one axis of a map.
MAP_MAX_AXIS = 2000


def _map_grid_args(s):
    """``map``'s grid: ranges, sizes and spacings (the defaults of cornering.bike.maps)."""
    # the defaults of cornering.bike.maps (DEFAULT_RADII, DEFAULT_SPEEDS, DEFAULT_N), written
    # out so that --help needs no solver import; tests/test_figures.py checks that they agree
    r0, r1, v0, v1, n = 5.0, 300.0, 1.0, 120.0 / 3.6, 60
    g = s.add_argument_group(f"grid (radii × speeds, at most {MAP_MAX_POINTS:,} points, "
                             f"{MAP_MAX_AXIS} along an axis)")
    g.add_argument("--radii", type=_range("--radii", "m"), default=(r0, r1),
                   metavar="MIN:MAX", help=f"path radius range [m] (default {r0:g}:{r1:g})")
    g.add_argument("--speeds", type=_range("--speeds", "m/s"), default=(v0, v1),
                   metavar="MIN:MAX", help=f"speed range [m/s] (default {v0:g}:{v1:.4g}, "
                   f"i.e. {v0 * 3.6:.1f} to {v1 * 3.6:.0f} km/h)")
    g.add_argument("--n-radius", type=_count("--n-radius", 2, MAP_MAX_AXIS), default=n,
                   metavar="N", help=f"grid points in radius (default {n})")
    g.add_argument("--n-speed", type=_count("--n-speed", 2, MAP_MAX_AXIS), default=n,
                   metavar="N", help=f"grid points in speed (default {n})")
    g.add_argument("--radius-spacing", choices=("log", "linear"), default="log",
                   help="spacing of the radii (default log)")
    g.add_argument("--speed-spacing", choices=("log", "linear"), default="linear",
                   help="spacing of the speeds (default linear)")


def _map_grid(args):
    """(radii [m], speeds [m/s]) of ``map``'s grid options (ValueError: one line)."""
    from .bike.maps import grid_axis
    return (grid_axis(*args.radii, args.n_radius, args.radius_spacing, "radius", "m"),
            grid_axis(*args.speeds, args.n_speed, args.speed_spacing, "speed", "m/s"))


def _camera_args(s):
    g = s.add_argument_group("snapshot camera (--snapshot)")
    g.add_argument("--camera", choices=("behind", "side", "front", "top"), default="behind",
                   help="view: behind (default), side (from the inside of the turn), front "
                        "or top")
    g.add_argument("--camera-azimuth", type=_finite("camera azimuth", "deg"), default=None,
                   metavar="DEG", help="about the vertical from the heading toward the outside "
                   "of the turn (0 front, 90 outside, 180 behind; default: the view's)")
    g.add_argument("--camera-elevation", type=_finite("camera elevation", "deg"),
                   default=None, metavar="DEG",
                   help="above the road, -5 to 90 (default: the view's)")
    g.add_argument("--camera-distance", type=_positive("camera distance", "m"), default=None,
                   metavar="M", help="from the bike [m] (default: the bike fills the frame)")


def _camera(args) -> dict:
    """The camera keywords of :func:`cornering.api.snapshot`, checked (CliError)."""
    from .bike.snapshot import Camera
    kw = dict(azimuth_deg=args.camera_azimuth, elevation_deg=args.camera_elevation,
              distance_m=args.camera_distance)
    try:
        Camera.named(args.camera, **kw)
    except ValueError as exc:
        raise CliError(f"--camera: {exc}") from None
    return dict(camera=args.camera, **kw)


def _executor(args, points: int | None = None) -> dict:
    """The ``jobs`` / ``scheduler`` keywords of the sweep API from the command line.

    Without ``--jobs``: every usable core, except for a map of fewer than
    :data:`MAP_POINTS_PER_EXTRA_PROCESS` points per extra process (``points``), which the
    process pool would only slow down.
    """
    from .common.sweep import default_jobs
    if args.scheduler:
        # distributed logs a lost scheduler as tracebacks, during and after the sweep; the
        # sweep reports the cause itself in one line
        import distributed  # noqa: F401  (its loggers exist once it is imported)

        from .common.sweep import silence_dask_logs
        silence_dask_logs()
        return {"scheduler": args.scheduler}
    if args.jobs:
        return {"jobs": args.jobs}
    jobs = default_jobs()
    if points is not None:
        jobs = max(1, min(jobs, 1 + points // MAP_POINTS_PER_EXTRA_PROCESS))
    return {"jobs": jobs}


def build_parser(prog: str = "cornering") -> argparse.ArgumentParser:
    """The ``cornering`` argument parser."""
    from .bike import limits
    from .bike.limits import TYRE_MODELS
    p = _Parser(prog=prog, description="Motorcycle steady-state cornering: solver, "
                "multibody simulation and their cross-validation. SI units (m, m/s) in.",
                epilog="exit status: " + "; ".join(f"{k} {v}" for k, v in EXIT_CODES.items()))
    p.add_argument("--version", action=_VersionAction)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sub.add_parser("bikes", help="list the bike models")
    sub.add_parser("cars", help="list the car models")

    s = sub.add_parser("show", help="parameters, derived geometry, as-built corrections")
    _add_bike(s, positional=True)

    s = sub.add_parser("new-bike", help="write a commented bike-model template that loads")
    s.add_argument("name", help="display name of the new bike")
    s.add_argument("-o", "--output", required=True, metavar="FILE.yaml",
                   help="the model file to write (refused if it exists, unless --force)")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")

    s = sub.add_parser("import-bicycle", help="a BicycleParameters benchmark file "
                       "(*Benchmark.txt) as a model YAML")
    s.add_argument("file", metavar="FILE.txt", help="the BicycleParameters benchmark file")
    s.add_argument("-o", "--output", required=True, metavar="FILE.yaml",
                   help="the model file to write (refused if it exists, unless --force)")
    s.add_argument("--name", default=None, help="display name (default: from the file name)")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")

    s = sub.add_parser("solve", help="solve one steady turn")
    _add_bike(s)
    _car_option(s, "the nonlinear four-wheel steady-state solver (R and V at the sprung "
                "centre of mass)")
    _turn_args(s)
    _variant_args(s)
    lo, hi = limits.TYRE_STIFFNESS_RANGE
    s.add_argument("--tyre-stiffness", type=_positive("tyre stiffness", "N/m"), default=None,
                   metavar="N_PER_M", help=f"radially compliant tyres, {lo:g} to {hi:g} N/m "
                   "(the simulation uses 2e6); default rigid")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    _hands_free_args(s)

    s = sub.add_parser("map", help="steady-state cornering maps over radius × speed")
    _add_bike(s)
    _car_option(s, "understeer gradient, roll and lateral load transfer over radius × speed up "
                "to the grip limit (grid defaults for a car: radii 8:60 m, speeds 3:25 m/s, "
                "12 x 14 points)")
    s.add_argument("--out", required=True, metavar="DIR", help="output folder (CSV and PNGs)")
    _map_grid_args(s)
    s.add_argument("--right", action="store_true", help="right turn (default: left)")
    s.add_argument("--stability", action="store_true",
                   help="also the modes over the grid: stability_map.csv and .png (the "
                   "least-damped oscillation's damping ratio, where weave, wobble and capsize "
                   "turn unstable)")
    _variant_args(s)
    s.add_argument("--sensitivity", action="append", default=[], choices=("f_w",),
                   help="also draw the zero-steering-torque line's sensitivity: f_w adds "
                        "torque_sensitivity_f_w.png/.csv (the line, its ±0.5 N·m band, the line "
                        "at f_w × 0.5 and × 2 and with the other rolling-resistance model)")
    _sweep_args(s, "map")

    _stability_parser(sub)

    s = sub.add_parser("compare", help="chapter-5 style comparisons against speed (PNG, CSV)")
    s.add_argument("--radius", type=_positive("radius", "m"), default=50.0,
                   help="path radius [m] (default 50)")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--bike", default=None,
                   help="bike for the posture, bank and hub-motor studies (default grand-king; "
                        "a bike without a separable rider gets no posture study)")
    g.add_argument("--model-file", default=None, metavar="PATH",
                   help="the same from any bike YAML")
    s.add_argument("--speeds", type=_range("--speeds", "m/s"), default=(2.0, 30.0),
                   metavar="MIN:MAX", help="speed range [m/s] (default 2:30)")
    s.add_argument("--out", required=True, metavar="DIR", help="output folder")
    s.add_argument("--right", action="store_true", help="right turn (default: left)")

    s = sub.add_parser("benchmark", help="a bicycle's steady turns against the linear theory "
                       "of Meijaard et al. 2007 (PNG, CSV)")
    s.add_argument("--bike", default="benchmark_bicycle",
                   help="the benchmark bicycle (default, against its published matrices) or any "
                        "bicycle of the benchmark schema, e.g. a measured one (bp_browser)")
    s.add_argument("--radius", type=_positive("radius", "m"), default=200.0,
                   help="path radius [m] (default 200)")
    s.add_argument("--max-speed", type=_positive("speed", "m/s"), default=10.0,
                   help="top of the speed range [m/s] (default 10)")
    s.add_argument("--tyre", choices=TYRE_MODELS, default=None,
                   help="tyre model (default the bicycle's: ideal)")
    s.add_argument("--out", required=True, metavar="DIR", help="output folder")

    s = sub.add_parser("validate", help="cross-validate scenarios: simulation against solver")
    s.add_argument("files", nargs="*", metavar="SCENARIO_FILE",
                   help="scenario YAML files (default: every file in scenarios/)")
    s.add_argument("--bike", default=None, help="only the scenarios of this bike")
    s.add_argument("--only", default=None, metavar="NAME",
                   help="only scenarios whose name contains NAME")
    s.add_argument("--csv", metavar="FILE", help="results, one row per scenario")
    s.add_argument("--report", metavar="DIR", help="summary table and plots")
    s.add_argument("--resume", metavar="CSV",
                   help="skip the scenarios that already have a row in this CSV (of an earlier, "
                        "interrupted run) and write all rows, old and new, to --csv (default: "
                        "back to this file)")
    s.add_argument("--no-extrapolate", action="store_true",
                   help="compare the raw run at dt (skip the dt/2 run)")
    s.add_argument("--stability", action="store_true",
                   help="also cross-validate every scenario's modes (weave, wobble, capsize: "
                        "the dynamic model against the linearised simulation and a steering "
                        "pulse's fit), not only those with 'stability: true'")
    s.add_argument("--faults", nargs="?", const="", default=None, metavar="FILE",
                   help="fault-injection self-test: run every scenario with each fault of FILE "
                   "(default: the built-in catalogue) in the simulated model or the solver, "
                   "and write the detection matrix (CSV, heat map, report) into --report DIR "
                   "(default: faults)")
    s.add_argument("--bisect", default=None, metavar="NAMES",
                   help="with --faults: the scenarios of the smallest-detected-size bisection, "
                   "comma-separated (default: venox-r15-v3.5-left and venox-r50-v20-left when "
                   "selected, else none); 'none' skips it")
    s.add_argument("--envelope", type=_count("--envelope", 1, 100000), default=None, metavar="N",
                   help="instead of scenario files: N random turns per bike that the solver "
                        "holds, over radius 8-200 m x roll 3-48 deg, both directions (the five "
                        "seed motorcycles, or --bike NAME[,NAME...]); failures classified")
    s.add_argument("--seed", type=_count("--seed", 0, 2 ** 32 - 1), default=0, metavar="S",
                   help="seed of the --envelope draw (default 0)")
    _variant_args(s)
    _relaxation_arg(s)
    _sweep_args(s, "validate")

    s = sub.add_parser("urdf", help="write the bike's URDF")
    _add_bike(s)
    s.add_argument("-o", "--output", required=True, metavar="FILE.urdf",
                   help="the URDF file to write")
    s.add_argument("--rider", action="store_true",
                   help="rider as a separate link (default: merged into the rear frame)")

    s = sub.add_parser("simulate", help="closed-loop pybullet run of a constant-radius turn")
    _simulate_args(s)

    _kinematics_args(sub.add_parser(
        "kinematics", help="a car's suspension kinematics from its hardpoints, by the constraint "
        "solver and the pybullet multibody, compared (CSV, PNG)"))
    return p


def _car_names() -> str:
    from .car.model import car_registry
    return ", ".join(car_registry()) or "none"


def _kinematics_args(s):
    _lazy_help(s.add_argument("--car", required=True,
                              help="car name or alias (%(cars)s) or a YAML path"),
               cars=_car_names)
    s.add_argument("--out", required=True, metavar="DIR", help="output folder (CSV, PNG)")
    s.add_argument("--axle", choices=("front", "rear", "both"), default="both",
                   help="which axle (default both)")
    s.add_argument("--sweep", choices=("parallel", "roll", "steer", "all"), default="all",
                   help="parallel wheel travel +/-30 mm, roll +/-2 deg, steer over the rack "
                   "travel, or all (default)")
    s.add_argument("--points", type=_count("--points", 3, 1001), default=None, metavar="N",
                   help="points per sweep, 3 to 1001 (default 61, 41 and 51: 1 mm, 0.1 deg and "
                   "1 mm apart)")
    s.add_argument("--no-multibody", action="store_true",
                   help="the constraint solver only (no pybullet comparison)")
    s.add_argument("--no-closed-form", action="store_true",
                   help="skip the closed-form construction's check")
    s.add_argument("--quiet", action="store_true", help="no progress line")


def _car_option(s, what: str):
    """``--car NAME``: the command for a car instead of a bike (issue 15)."""
    from .car.model import car_registry
    cars = ", ".join(car_registry()) or "none"
    s.add_argument("--car", default=None, metavar="NAME",
                   help=f"a car instead of a bike ({cars}, or a cornering-car/1 YAML): {what}")


def _simulate_args(s):
    from .bike import limits
    _add_bike(s)
    _car_option(s, "the whole car in pybullet with a driver, its settled state against the "
                "four-wheel solver with error-budget tolerances (R and V at the sprung centre "
                "of mass; --dt, --duration, --right, --json, --csv apply)")
    _turn_args(s, simulation=True)
    s.add_argument("--duration", type=_positive("duration", "s"), default=60.0,
                   help=f"simulated time limit [s] (default 60, at most "
                        f"{limits.DURATION_MAX_S:g})")
    s.add_argument("--dt", type=_positive("dt", "s"), default=0.0005,
                   help=f"time step [s] (default 0.0005; {limits.DT_MIN_S:g} to "
                        f"{limits.DT_MAX_S:g})")
    s.add_argument("--init", choices=("guess", "upright", "analytic"), default="guess",
                   help="initial state: simple guess (default), upright, or the solver's")
    s.add_argument("--rider", action="store_true",
                   help="rider as a separate link (default: merged, unless a posture is given)")
    s.add_argument("--gui", action="store_true", help="open pybullet's window (needs a display)")
    s.add_argument("--csv", metavar="FILE", help="one row: the settled state, both sides")
    s.add_argument("--history", metavar="FILE.csv", help="the time series")
    s.add_argument("--plot", metavar="FILE.png", help="settling history plot")
    s.add_argument("--snapshot", metavar="FILE.png", help="rendered image of the bike")
    _camera_args(s)
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--quiet", action="store_true", help="no progress line")
    s.add_argument("--no-dt-check", action="store_true",
                   help="skip the continuations at dt and dt/2 (about a third of the cost): the "
                   "time step's effect is then not measured and the tolerances are the fixed "
                   "ceiling table")
    _variant_args(s)
    _relaxation_arg(s)
    _modes_in_simulation_args(s)


def _relaxation_arg(s):
    s.add_argument("--relaxation-length", type=_relaxation, default=None, metavar="M[:M]",
                   help="tyre relaxation length [m], both tyres or FRONT:REAR (0 to 2; default "
                        "the tyre file's, none for the seed tyres): a first-order lag of each "
                        "lateral force, in the dynamic model and the simulation")


def _relaxation(text: str):
    parts = text.split(":")
    try:
        nums = tuple(float(p) for p in parts)
    except ValueError:
        nums = ()
    if len(nums) not in (1, 2) or not all(math.isfinite(x) and 0 <= x <= 2 for x in nums):
        raise argparse.ArgumentTypeError(f"--relaxation-length must read M or FRONT:REAR, 0 to 2 "
                                         f"m, got {text!r}")
    return nums if len(nums) == 2 else (nums[0], nums[0])


def _modes_in_simulation_args(s):
    g = s.add_argument_group("the modes of the settled turn, in the simulation (issue 13)")
    g.add_argument("--perturb", metavar="steer-pulse:NM:S", default=None,
                   help="after settling, a steering-torque pulse of NM N·m (into the turn) for "
                        "S s with the steering and drive torques otherwise held; the weave "
                        "and wobble are fitted to the response (e.g. steer-pulse:0.5:0.02)")
    g.add_argument("--perturb-plot", metavar="FILE.png",
                   help="the pulse's response with the fitted modes laid over it")
    g.add_argument("--perturb-history", metavar="FILE.csv", help="the pulse's response")
    g.add_argument("--linearise", action="store_true",
                   help="also the linearised simulation's modes (the step map's Jacobian "
                        "about the settled state, open loop)")


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------

def _wrote(paths, to_stderr: bool = False) -> None:
    """Say which files were written (stderr when stdout carries JSON)."""
    stream = sys.stderr if to_stderr else sys.stdout
    for p in paths:
        print(f"wrote {p}", file=stream)


def _on_terminal() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def _progress(label: str, unit: str = "", quiet: bool = False):
    """A progress line on stderr, rewritten in place: only on a terminal and unless quiet."""
    if quiet or not _on_terminal():
        return None

    def report(done, total, *_):
        frac = done / total if total else 1.0
        text = (f"{label}: {done:.0f}/{total:.0f} {unit}" if unit
                else f"{label}: {100 * frac:.0f}%")
        end = "\r" if done < total else "\n"
        print(text.ljust(40), end=end, file=sys.stderr, flush=True)
    return report


def _line(text: str) -> None:
    """One progress line on stderr, the text and its newline in one write: ``print`` writes
    them apart, and a Ctrl-C between the two left the interrupt's error line glued to it."""
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


class _Bar:
    """A tqdm progress bar on stderr, only on a terminal and unless ``quiet``.

    Call it as ``progress(done, total)``; :meth:`write` prints a line above the bar (or plainly
    when there is no bar), so per-item lines stay readable in logs.
    """

    def __init__(self, label: str, unit: str, quiet: bool = False):
        self.label, self.unit = label, unit
        self.enabled = _on_terminal() and not quiet
        self._bar = None

    def __call__(self, done, total, *_):
        if not self.enabled:
            return
        if self._bar is None:
            from tqdm import tqdm
            self._bar = tqdm(total=total, desc=self.label, unit=self.unit, file=sys.stderr,
                             dynamic_ncols=True, leave=False)
        self._bar.total = total
        self._bar.update(done - self._bar.n)

    def write(self, line: str) -> None:
        if self._bar is not None:
            self._bar.write(line, file=sys.stderr)
        else:
            _line(line)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


# --------------------------------------------------------------------------------------------
# Commands
# --------------------------------------------------------------------------------------------

def cmd_bikes(args) -> int:
    """List the models."""
    from .bike.params import bike_registry
    reg = bike_registry()
    w1 = max(len("key"), *(len(s) for s in reg)) + 1
    w2 = max(len("name"), *(len(n) for n, _, _ in reg.values())) + 1
    print(f"{'key':<{w1}} {'name':<{w2}} aliases")
    for stem, (name, aliases, _) in reg.items():
        print(f"{stem:<{w1}} {name:<{w2}} {', '.join(aliases)}")
    return EXIT_OK


def cmd_cars(args) -> int:
    """List the car models."""
    from .common.registry import registry
    reg = registry("cars")
    print(f"{'key':<12} {'name':<40} aliases")
    for stem, (name, aliases, _) in reg.items():
        print(f"{stem:<12} {name:<40} {', '.join(aliases)}")
    return EXIT_OK


def cmd_show(args) -> int:
    """Print parameters, derived geometry and corrections (of a bike or a car)."""
    from . import api
    car = _car_named(args.bike)
    if car is not None:
        print(api.describe_car(car))
        return EXIT_OK
    try:
        bike = api.load_bike(args.bike)
    except KeyError as exc:
        from .car.model import car_registry
        cars = ", ".join(f"{k} ({', '.join(al[:3])})" if al else k
                         for k, (_, al, _) in car_registry().items())
        raise KeyError(f"{exc.args[0]}; known cars: {cars or 'none'}") from None
    print(api.describe_bike(bike))
    return EXIT_OK


def _car_named(name: str):
    """The car of that name or car file, or None when it is not one."""
    from . import api
    from .car.model import SCHEMA, resolve_car
    from .common.schema import read_yaml
    p = Path(name)
    if p.suffix.lower() in (".yaml", ".yml") and p.is_file():
        return api.load_car(p) if read_yaml(p).get("schema") == SCHEMA else None
    try:
        return api.load_car(resolve_car(name))
    except KeyError:
        return None


def cmd_new_bike(args) -> int:
    """Write a commented model template."""
    from . import api
    path = api.write_bike_template(args.name, args.output, overwrite=args.force)
    _wrote([path])
    print(f"edit it, then: cornering show {path}")
    return EXIT_OK


def cmd_import_bicycle(args) -> int:
    """Write a BicycleParameters file as our model YAML."""
    from . import api
    path = api.import_bicycle(Path(args.file), args.output, name=args.name,
                              overwrite=args.force)
    _wrote([path])
    return EXIT_OK


def _car_arg(args):
    """The car of ``--car`` (KeyError listing the known cars, ModelError naming the file)."""
    from . import api
    if getattr(args, "bike", None) or getattr(args, "model_file", None):
        raise CliError("give --car or --bike/--model-file, not both")
    if getattr(args, "roll", None) is not None:
        raise CliError("--roll is for bikes; give the car's --speed")
    return api.load_car(args.car)


def _solve_car(args) -> int:
    from . import api
    car = _car_arg(args)
    res = api.solve_car(car, args.radius, args.speed, turn="right" if args.right else "left")
    if not res.ok:
        raise CliError(res.message)
    if args.json:
        from .car.turn_report import DEG as _D
        rec = {"car": car.key, "radius_m": res.radius, "speed_mps": res.speed,
               "turn": res.turn, "lateral_g": res.lateral_accel_g, "roll_deg": res.roll * _D,
               "pitch_deg": res.pitch * _D, "steer_deg": res.steer * _D,
               "steering_wheel_deg": res.steering_wheel * _D,
               "body_slip_deg": res.body_slip * _D,
               "understeer_gradient_deg_per_g": res.understeer_gradient(car.wheelbase) * _D,
               "drive_torque_Nm": res.drive_torque}
        for i, w in enumerate(("fl", "fr", "rl", "rr")):
            rec[f"load_{w}_N"] = res.normal_loads[i]
            rec[f"slip_{w}_deg"] = res.slip_angles[i] * _D
            rec[f"lateral_force_{w}_N"] = res.lateral_forces[i]
        from .common.version import provenance
        rec.update(provenance())
        print(api.to_json(rec))
    else:
        print(api.format_car_turn(res, car))
    return EXIT_OK


def cmd_solve(args) -> int:
    """Solve one turn and print it; an impossible turn is one line on stderr."""
    from . import api
    if getattr(args, "car", None):
        return _solve_car(args)
    bike = _load(args)
    turn = "right" if args.right else "left"
    posture, motors, bank = _variants(args)
    if args.steer_torque is not None:
        return _solve_hands_free(args, bike, turn, posture, motors, bank)
    if args.branch or args.steer_guess is not None:
        raise CliError("--branch and --steer-guess go with --steer-torque")
    res = api.solve(bike, args.radius, speed=args.speed, roll_deg=args.roll, turn=turn,
                    bank_deg=bank, posture=posture, hub_motor=motors,
                    tyre_stiffness=args.tyre_stiffness)
    if not res.ok:
        raise CliError(res.message())
    if args.json:
        from .common.report import steady_record, to_json
        print(to_json(steady_record(res)))
    else:
        print(api.format_steady(res))
    return EXIT_OK


def _map_car(args) -> int:
    import numpy as np

    from . import api
    from .bike.maps import grid_axis
    from .car.maps import DEFAULT_RADII, DEFAULT_SPEEDS
    car = _car_arg(args)
    bike_grid = (args.radii == (5.0, 300.0) and args.speeds == (1.0, 120.0 / 3.6)
                 and args.n_radius == 60 and args.n_speed == 60)
    if bike_grid:                  # the bike defaults: take the car's
        radii = np.geomspace(*DEFAULT_RADII[:2], DEFAULT_RADII[2])
        speeds = np.linspace(*DEFAULT_SPEEDS[:2], DEFAULT_SPEEDS[2])
    else:
        if args.n_radius * args.n_speed > 2500:
            raise CliError(f"a car map of {args.n_radius} x {args.n_speed} points is more than "
                           "the 2500 accepted (about 0.1 s a point on one core)")
        radii = grid_axis(*args.radii, args.n_radius, args.radius_spacing, "radius", "m")
        speeds = grid_axis(*args.speeds, args.n_speed, args.speed_spacing, "speed", "m/s")
        if radii[0] < 3.0:
            raise CliError(f"--radii: the car's smallest radius is 3 m, got {radii[0]:g}")
    t0 = time.perf_counter()
    paths = api.write_car_maps(car, args.out, radii=radii, speeds=speeds,
                               turn="right" if args.right else "left",
                               progress=_progress("car map", quiet=args.quiet))
    print(f"map of {car.name}: {len(radii) * len(speeds)} turns and {len(radii)} grip limits "
          f"in {time.perf_counter() - t0:.1f} s")
    _wrote(paths)
    return EXIT_OK


def cmd_map(args) -> int:
    """Compute and write the maps."""
    from . import api
    if getattr(args, "car", None):
        return _map_car(args)
    points = args.n_radius * args.n_speed
    if points > MAP_MAX_POINTS:
        raise CliError(f"a map of {args.n_radius} x {args.n_speed} = {points} points is more "
                       f"than the {MAP_MAX_POINTS} accepted (about a minute on one core and "
                       "1 GB of memory); use fewer points or several maps")
    radii, speeds = _map_grid(args)
    bike = _load(args)
    t0 = time.perf_counter()
    posture, motors, bank = _variants(args)
    bar = _Bar("map", "chunk", args.quiet)
    try:
        paths = api.write_maps(bike, args.out, radii=radii, speeds=speeds,
                               turn="right" if args.right else "left",
                               progress=bar if bar.enabled else None,
                               bank_deg=bank, posture=posture, hub_motor=motors,
                               sensitivity=args.sensitivity, **_executor(args, points))
    finally:
        bar.close()
    if args.stability:
        paths += api.write_stability_map(bike, args.out, n_radius=args.n_radius,
                                         n_speed=args.n_speed,
                                         turn="right" if args.right else "left",
                                         bank_deg=bank, posture=posture, hub_motor=motors)
    print(f"map of {bike.name}: {points} turns in {time.perf_counter() - t0:.1f} s")
    _wrote(paths)
    return EXIT_OK


def cmd_compare(args) -> int:
    """Write the comparison figures."""
    import numpy as np

    from . import api
    if args.model_file:
        bike = api.load_bike(Path(args.model_file))
    else:
        bike = api.load_bike(args.bike or "grand-king")
    lo, hi = args.speeds
    paths = api.write_studies(args.out, radius=args.radius, bike=bike,
                              turn="right" if args.right else "left",
                              progress=_progress("compare"),
                              speeds=np.linspace(lo, hi, 57))
    if bike.rider is None:
        print(f"{bike.name} has no separable rider body: no posture study", file=sys.stderr)
    _wrote(paths)
    return EXIT_OK


def cmd_benchmark(args) -> int:
    """Write the benchmark bicycle's comparison with the linear theory."""
    import numpy as np

    from . import api
    speeds = np.linspace(min(0.5, args.max_speed / 2), args.max_speed, 39)
    paths = api.write_benchmark(args.out, radius=args.radius, speeds=speeds, tyre=args.tyre,
                                bike=args.bike)
    _wrote(paths)
    return EXIT_OK


def _read_resume(path) -> tuple[list, list]:
    """Header and rows (dicts of text) of an earlier validation CSV."""
    import csv

    from .harness.validate import settled_columns
    p = Path(path)
    if not p.is_file():
        raise CliError(f"--resume: {path} is not a file")
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames or []
            rows = list(reader)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise CliError(f"--resume: cannot read {path}: {exc}") from None
    if header != settled_columns():
        raise CliError(f"--resume: {path} has other columns than this version writes (written by "
                       "another version of cornering?); run the sweep afresh")
    return header, rows


def _stopped(what: str, stopped, n: int, noun: str, csv_path, resume: bool = False) -> int:
    """One line for a sweep that stopped part-way (Ctrl-C, a dying cluster); its exit status.

    ``n`` finished ``noun``s were kept in ``csv_path`` (when given); ``resume``: say how to go on.
    """
    from .common.errors import SweepInterrupted
    are = f"{n} finished {noun}{' is' if n == 1 else 's are'}"
    where = ("" if not n else f"; give --csv FILE to keep finished {noun}s" if not csv_path
             else f"; the {are} in {csv_path}" + (f": resume with --resume {csv_path}"
                                                  if resume else ""))
    interrupted = isinstance(stopped, SweepInterrupted)
    print(f"error: {what} {'' if interrupted else 'stopped: '}{stopped}{where}", file=sys.stderr)
    return EXIT_INTERRUPTED if interrupted else EXIT_SWEEP_STOPPED


def cmd_validate(args) -> int:
    """Run scenarios, compare, write CSV and report; exit 1 if any fails."""
    if getattr(args, "faults", None) is not None:
        return cmd_validate_faults(args)

    if args.envelope is not None:
        return cmd_validate_envelope(args)
    car_status, car_only, n_car = _validate_car_kinematics(args)
    if car_only:
        return car_status
    from . import api
    from .common.files import Outputs
    from .common.errors import SweepError
    from .harness.validate import outcome_row, run_scenarios, settled_columns, write_report
    scenarios = _selected_scenarios(args)
    if not scenarios and n_car:
        return car_status
    if not scenarios:
        raise CliError("no scenario matches")
    old_rows = []
    csv_path = args.csv
    if args.resume:
        _, old_rows = _read_resume(args.resume)
        done = {r["scenario"] for r in old_rows}
        before = len(scenarios)
        scenarios = [s for s in scenarios if s.name not in done]
        csv_path = csv_path or args.resume
        print(f"resuming from {args.resume}: {before - len(scenarios)} of {before} scenarios "
              f"already done", file=sys.stderr)
    outputs = Outputs()
    if csv_path:
        outputs.plan(csv_path)
    if args.report:
        outputs.plan(args.report, "folder")

    t0 = time.perf_counter()
    bar = _Bar("validate", "scenario", args.quiet)
    done = [0]

    def report(i, o):
        done[0] += 1
        if args.quiet:
            return
        sc = o.scenario
        n_ok = sum(c.passed for c in o.checks)
        verdict = "PASS" if o.passed else "FAIL"
        fails = ", ".join(c.quantity for c in o.checks if not c.passed)
        bar.write(f"[{done[0]}/{len(scenarios)}] {sc.name}: {sc.bike or '?'} {sc.turn} "
                  f"R = {sc.radius:g} m: {verdict}: {o.reason}; {n_ok}/{len(o.checks)} within "
                  f"tolerance{' (failing: ' + fails + ')' if fails else ''}"
                  f"{_modes_verdict(o)}; {o.wall_time:.0f} s wall")

    stopped = None
    try:
        outcomes = run_scenarios(scenarios, extrapolate_dt=not args.no_extrapolate,
                                 progress=bar if bar.enabled else None, on_outcome=report,
                                 stability=args.stability, **_executor(args))
    except SweepError as exc:
        if not exc.results:         # it never started (no scheduler, no workers): bad input
            raise
        stopped = exc
        outcomes = [o for o in exc.results if o is not None]
    finally:
        bar.close()
    total = time.perf_counter() - t0
    rows = [outcome_row(o) for o in outcomes]
    all_rows = old_rows + rows
    with outputs:
        if csv_path and all_rows:
            api.write_csv(csv_path, all_rows, settled_columns())
        if args.report and stopped is None and not old_rows:
            write_report(outcomes, args.report, total)
    if stopped is not None:
        return _stopped("validation", stopped, len(rows), "row", csv_path, resume=True)
    if args.report and old_rows:
        print("note: no report for a resumed run (its earlier rows are CSV only); run "
              "'cornering validate' afresh for one", file=sys.stderr)
    n_pass = sum(o.passed for o in outcomes)
    old_pass = sum(r.get("all_pass") == "true" for r in old_rows)
    print(f"{n_pass + old_pass}/{len(outcomes) + len(old_rows)} scenarios pass "
          f"({total:.0f} s wall)")
    for o in outcomes:
        if not o.passed:
            fails = [f"{c.quantity} {c.error:+.3g} (tol {c.allowed:.3g})" for c in o.checks
                     if not c.passed]
            print(f"  FAIL {o.scenario.name}: {o.reason}"
                  f"{'; ' + ', '.join(fails) if fails else ''}")
    _wrote(outputs.written)
    ok = n_pass == len(outcomes) and old_pass == len(old_rows)
    return max(car_status, EXIT_OK if ok else EXIT_UNSETTLED)


def _selected_scenarios(args) -> list:
    """The motorcycle scenarios ``validate`` selects (and the fault self-test runs).

    Files (default: every ``scenarios/*.yaml`` of the motorcycles), ``--bike``, ``--only``, the
    variants, ``--tyre``, ``--rolling-resistance`` and ``--relaxation-length``. May be empty.
    """
    import dataclasses

    from .bike.params import resolve_bike
    from .harness.scenario import load_scenario_files, scenario_files
    files = [Path(f) for f in args.files] or scenario_files()
    for f in files:
        if not f.is_file():
            raise CliError(f"scenario file not found: {f}")
    scenarios = load_scenario_files(files)
    if args.bike:
        stem = resolve_bike(args.bike).stem
        scenarios = [s for s in scenarios if not s.error and resolve_bike(s.bike).stem == stem]
    if args.only:
        scenarios = [s for s in scenarios if args.only in s.name]
    posture, motors, bank = _variants(args)
    if not posture.neutral or motors or bank:
        scenarios = [dataclasses.replace(
            s, posture=posture if not posture.neutral else s.posture,
            hub_motors=tuple(motors) or s.hub_motors, bank=math.radians(bank) or s.bank)
            for s in scenarios]
    if args.tyre:
        scenarios = [dataclasses.replace(s, tyre=args.tyre) for s in scenarios]
    if args.rolling_resistance:
        scenarios = [dataclasses.replace(s, rolling_resistance=args.rolling_resistance)
                     for s in scenarios]
    if getattr(args, "relaxation_length", None) is not None:
        scenarios = [dataclasses.replace(s, relaxation_length=args.relaxation_length)
                     for s in scenarios]
    return scenarios


def cmd_validate_faults(args) -> int:
    """``validate --faults``: the fault-injection self-test.

    Exit 1 on a false alarm or a fault flagged in fewer than 90 % of the turns where it is
    visible.
    """
    from .common.files import Outputs
    from .harness import faults as fl
    if args.resume:
        raise CliError("--resume does not apply to --faults")
    scenarios = _selected_scenarios(args)
    if not scenarios:
        raise CliError("no scenario matches")
    if args.faults:
        if not Path(args.faults).is_file():
            raise CliError(f"fault catalogue not found: {args.faults}")
        catalogue, bis = fl.load_catalogue(args.faults)
    else:
        catalogue, bis = fl.default_catalogue(), None
    names = {s.name: s for s in scenarios}
    if args.bisect is not None:
        bis = () if args.bisect.strip().lower() == "none" else tuple(
            n.strip() for n in args.bisect.split(",") if n.strip())
    if bis is None:
        bis = fl.BISECT_SCENARIOS if all(n in names for n in fl.BISECT_SCENARIOS) else ()
    unknown = [n for n in bis if n not in names]
    if unknown:
        raise CliError(f"--bisect: no selected scenario is named {unknown[0]!r}")
    outdir = Path(args.report or "faults")
    outputs = Outputs()
    outputs.plan(outdir, "folder")
    bar = _Bar("faults", "case", args.quiet)
    done = [0]
    n_cases = len(scenarios) * (1 + sum(f.side == "sim" for f in catalogue))

    def report(row):
        if row.fault is None or row.fault.side == "sim":
            done[0] += 1
        if args.quiet:
            return
        what = row.fault.name if row.fault else "unperturbed"
        if row.failed:
            verdict = ("not applicable: " if row.inapplicable else "FAILED CASE: ") + (
                row.error.removeprefix("not applicable: "))
        else:
            q, worst = row.worst
            e_q, eff = row.strongest
            verdict = (("FLAGGED" if row.flagged else "passed") + f" (worst {q} "
                       f"{worst:.2g}x tolerance" + (f"; true effect {eff:.2g}x on {e_q}"
                                                    if row.fault else "") + ")")
        bar.write(f"[{done[0]}/{n_cases}] {what} at {row.scenario}: {verdict}")
    t0 = time.perf_counter()
    try:
        test = fl.run_self_test(scenarios, catalogue, progress=bar if bar.enabled else None,
                                on_row=report, **_executor(args))
        if bis and any(f.side == "sim" for f in catalogue):
            bar.close()
            bar = _Bar("bisection", "case", args.quiet)
            params = list(dict.fromkeys(f.parameter for f in catalogue if f.side == "sim"))

            def probe(chain, row):
                if not args.quiet:
                    verdict = ("FAILED CASE: " + row.error if row.failed else
                               "flagged" if row.flagged else "passed")
                    bar.write(f"[bisection] {row.fault.name} at {row.scenario}: {verdict}")
            test.bisection = fl.bisect_smallest(
                [names[n] for n in bis], params, progress=bar if bar.enabled else None,
                predicted=fl.predicted_sizes(test), on_probe=probe, **_executor(args))
    finally:
        bar.close()
    test.wall_time = time.perf_counter() - t0
    with outputs:
        fl.write_outputs(test, outdir)
    clean = test.clean()
    false = [r for r in clean if r.flagged or r.failed]
    print(f"fault self-test: {len(catalogue)} faults x {len(scenarios)} scenarios "
          f"({test.wall_time:.0f} s wall)")
    print(f"unperturbed: {len(clean) - len(false)}/{len(clean)} pass"
          + (f"; FALSE ALARMS: {', '.join(r.scenario for r in false)}" if false else ""))
    short = []
    for srow in test.summary():
        rate = srow["detection_rate"]
        flag = "" if srow["meets_target"] in (True, None) else "  BELOW TARGET"
        short.append(srow["meets_target"] is False)
        print(f"  {srow['fault']:<34} visible at {srow['visible']:>2}/{srow['scenarios']}, "
              f"flagged at {srow['flagged_where_visible']:>2}"
              + ("" if math.isnan(rate) else f" ({rate:.0%})") + flag)
    for line in fl.smallest_lines(test.bisection):
        print(f"  {line}")
    _wrote(outputs.written)
    return EXIT_OK if not false and not any(short) else EXIT_UNSETTLED


def cmd_validate_envelope(args) -> int:
    """``validate --envelope N``: random solver-held turns per bike, run, classified, reported."""
    from . import api
    from .bike.params import resolve_bike
    from .common.errors import SweepError
    from .common.files import Outputs
    from .harness import envelope as env
    if args.files or args.only or args.resume:
        raise CliError("--envelope draws its own turns: give no scenario files, --only or "
                       "--resume with it")
    posture, motors, bank = _variants(args)
    if not posture.neutral or motors or bank or args.tyre or args.rolling_resistance:
        raise CliError("--envelope runs the bikes as modelled, on a flat road: the rider, "
                       "bank, hub-motor, tyre and rolling-resistance options do not apply")
    bikes = env.SEED_BIKES
    if args.bike:
        try:
            bikes = tuple(dict.fromkeys(resolve_bike(b.strip()).stem
                                        for b in args.bike.split(",") if b.strip()))
        except KeyError as exc:
            raise CliError(exc.args[0]) from None
    outputs = Outputs()
    if args.csv:
        outputs.plan(args.csv)
    if args.report:
        outputs.plan(args.report, "folder")
    t0 = time.perf_counter()
    try:
        turns = env.draw_turns(bikes, args.envelope, args.seed)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    n_in = sum(t.in_data for t in turns)
    print(f"envelope: {len(turns)} solver-held turns ({len(bikes)} bike"
          f"{'s' if len(bikes) > 1 else ''}, seed {args.seed}); {len(turns) - n_in} outside the "
          f"tyre data (refused)", file=sys.stderr)
    bar = _Bar("envelope", "turn", args.quiet)
    done = [0]

    def report(i, o):
        done[0] += 1
        if not args.quiet:
            sc = o.turn.scenario
            bar.write(f"[{done[0]}/{len(turns)}] {sc.name}: {sc.turn} R = {sc.radius:g} m, "
                      f"roll {math.degrees(o.turn.roll):.1f} deg: {o.klass.upper()}: {o.detail}")
    stopped = None
    try:
        outcomes = env.run_envelope(turns, extrapolate_dt=not args.no_extrapolate,
                                    progress=bar if bar.enabled else None, on_outcome=report,
                                    **_executor(args))
    except SweepError as exc:
        if not exc.results:         # it never started (no scheduler, no workers): bad input
            raise
        stopped = exc               # Ctrl-C or a dying cluster: keep what has finished
        outcomes = [o for o in exc.results if o is not None]
    finally:
        bar.close()
    total = time.perf_counter() - t0
    with outputs:
        if args.csv and outcomes:
            api.write_csv(args.csv, [env.envelope_row(o) for o in outcomes],
                          env.envelope_columns(),
                          options={"envelope_turns_per_bike": args.envelope,
                                   "envelope_seed": args.seed, "envelope_bikes": ",".join(bikes),
                                   "dt_extrapolated": not args.no_extrapolate})
        if args.report and stopped is None:
            env.write_envelope_report(outcomes, args.report, total)
    if stopped is not None:
        _wrote(outputs.written)
        return _stopped("envelope", stopped, len(outcomes), "turn", args.csv)
    for line in env.summary_text(outcomes):
        print(line)
    print(f"({total:.0f} s wall)")
    _wrote(outputs.written)
    ok = all(o.klass in ("pass", "outside tyre data") for o in outcomes)
    return EXIT_OK if ok else EXIT_UNSETTLED


def _validate_car_kinematics(args) -> tuple[int, bool, int]:
    """The car kinematics part of ``validate``: (exit status, whether only car files were given,
    how many car scenarios ran).

    Files of the ``cornering-car-kinematics/1`` schema among the arguments (or, without
    arguments and without ``--bike``, every file in ``scenarios/car/``) run here; the rest is
    left in ``args.files`` for the motorcycles. ``--csv FILE`` puts the car's rows in
    ``FILE``'s sibling ``<stem>.car_kinematics.csv``; ``--report DIR`` adds ``car_kinematics.md``.
    """
    from . import api
    from .car import scenarios as car_scenarios
    from .car import turns as car_turns
    from .common.files import Outputs
    given = [Path(f) for f in args.files]
    if given:
        car_files = [f for f in given if f.is_file() and car_scenarios.is_kinematics_file(f)]
        turn_files = [f for f in given if f.is_file() and car_turns.is_turn_file(f)]
        args.files = [str(f) for f in given if f not in car_files and f not in turn_files]
        car_only = bool(car_files or turn_files) and not args.files
    else:
        from .harness.scenario import scenario_files
        car_files = [] if args.bike else car_scenarios.scenario_files()
        all_turn_files = car_turns.turn_files()
        turn_files = [] if args.bike else all_turn_files
        # the motorcycles' default set: scenarios/*.yaml less the car-turn files
        args.files = [str(f) for f in scenario_files() if f not in all_turn_files]
        car_only = False
    turn_status, n_turns = _validate_car_turns(args, turn_files)
    scs = [s for f in car_files for s in car_scenarios.load_scenarios(f)]
    if args.only:
        scs = [s for s in scs if args.only in s.name]
    if not scs:
        if car_only and not n_turns:
            raise CliError("no scenario matches")
        return turn_status, car_only, n_turns
    outputs = Outputs()
    csv_path = None
    if args.csv:
        p = Path(args.csv)
        csv_path = outputs.plan(p.with_name(f"{p.stem}.car_kinematics.csv"))
    if args.report:
        outputs.plan(args.report, "folder")
    t0 = time.perf_counter()

    def report(i, o):
        if args.quiet:
            return
        gap = (f"; largest closure gap {o.multibody.info['max_gap'] * 1e9:.2g} nm"
               if o.multibody is not None else "")
        worst = max(o.checks, key=lambda c: c.worst_ratio, default=None)
        tail = (f"; closest to its tolerance: {worst.output.name} at "
                f"{worst.worst_ratio:.2f} of it" if worst is not None else "")
        _line(f"[car {i + 1}/{len(scs)}] {o.name}: {'PASS' if o.passed else 'FAIL'}: "
              f"{o.reason}{gap}{tail}; {o.wall_time:.1f} s wall")
    outcomes = car_scenarios.run_scenarios(scs, on_outcome=report)
    with outputs:
        if csv_path:
            api.write_csv(csv_path, car_scenarios.outcome_rows(outcomes),
                          car_scenarios.row_columns())
        if args.report:
            car_scenarios.write_report(outcomes, args.report)
    n_pass = sum(o.passed for o in outcomes)
    print(f"{n_pass}/{len(outcomes)} car kinematics scenarios pass "
          f"({time.perf_counter() - t0:.0f} s wall)")
    for o in outcomes:
        if not o.passed:
            fails = [f"{c.label} {c.error[c.worst] * c.output.factor:+.3g} {c.output.unit} "
                     f"(tol {c.tolerance[c.worst] * c.output.factor:.3g})" for c in o.failing]
            print(f"  FAIL {o.name}: {o.reason}{'; ' + ', '.join(fails) if fails else ''}")
    _wrote(outputs.written)
    status = EXIT_OK if n_pass == len(outcomes) else EXIT_UNSETTLED
    return max(status, turn_status), car_only, len(outcomes) + n_turns


def _validate_car_turns(args, files) -> tuple[int, int]:
    """The car's steady turns in ``validate`` (files of ``cornering-car-turns/1``): (exit
    status, how many ran). ``--csv FILE`` puts their rows in ``<stem>.car_turns.csv``;
    ``--report DIR`` adds ``car_turns.md``, ``car_textbook.csv`` and ``car_textbook.png``."""
    from . import api
    from .car import turns as car_turns
    from .common.files import Outputs
    scs = [s for f in files for s in car_turns.load_turn_scenarios(f)]
    if args.only:
        scs = [s for s in scs if args.only in s.name]
    if not scs:
        return EXIT_OK, 0
    outputs = Outputs()
    csv_path = None
    if args.csv:
        p = Path(args.csv)
        csv_path = outputs.plan(p.with_name(f"{p.stem}.car_turns.csv"))
    if args.report:
        outputs.plan(args.report, "folder")
    t0 = time.perf_counter()
    done = [0]

    def report(i, o):
        done[0] += 1
        if args.quiet:
            return
        worst = max(o.checks, key=lambda c: c.ratio, default=None)
        tail = (f"; closest to its tolerance: {car_turns.QUANTITIES[worst.quantity][0]} at "
                f"{worst.ratio:.2f} of it" if worst is not None else "")
        _line(f"[car turn {done[0]}/{len(scs)}] {o.name}: {'PASS' if o.passed else 'FAIL'}: "
              f"{o.reason}{tail}; {o.wall_time:.0f} s wall")
    jobs = 1 if args.scheduler else (args.jobs or None)
    if jobs is None:
        from .common.sweep import default_jobs
        jobs = min(default_jobs(), len(scs))
    outcomes = api.validate_car_turns(scs, jobs=jobs, on_outcome=report)
    total = time.perf_counter() - t0
    with outputs:
        if csv_path:
            api.write_csv(csv_path, car_turns.outcome_rows(outcomes), car_turns.row_columns())
        if args.report:
            car = outcomes[0].scenario.car if outcomes else "fs-upct"
            api.write_car_turn_report(outcomes, args.report, car, total)
    n_pass = sum(o.passed for o in outcomes)
    print(f"{n_pass}/{len(outcomes)} car turn scenarios pass ({total:.0f} s wall)")
    for o in outcomes:
        if not o.passed:
            fails = [f"{car_turns.QUANTITIES[c.quantity][0]} {c.error * car_turns.QUANTITIES[c.quantity][1]:+.3g} "
                     f"{car_turns.QUANTITIES[c.quantity][2]} (tol "
                     f"{c.tolerance * car_turns.QUANTITIES[c.quantity][1]:.3g})"
                     for c in o.checks if not c.passed]
            print(f"  FAIL {o.name}: {o.reason}{'; ' + ', '.join(fails) if fails else ''}")
    _wrote(outputs.written)
    return (EXIT_OK if n_pass == len(outcomes) else EXIT_UNSETTLED), len(outcomes)


def _modes_verdict(o) -> str:
    """``; modes: ...`` for a scenario whose modes were checked (issue 13), else nothing."""
    chk = getattr(o, "stability", None)
    if chk is None:
        return ""
    note = (f" (the fit does not resolve: {', '.join(chk.unresolved)})"
            if chk.unresolved else "")
    if chk.passed:
        n = sum(c.resolved and c.error is not None for c in chk.checks)
        return f"; modes agree ({n} compared, verdicts agree){note}"
    return note                         # the failures are in the outcome's reason


def cmd_urdf(args) -> int:
    """Write a URDF."""
    from urdf_gen import write_urdf

    from .common.files import check_writable
    bike = _load(args)
    check_writable(args.output)
    try:
        write_urdf(bike, args.output, separate_rider=args.rider)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    _wrote([args.output])
    return EXIT_OK


def _display_available() -> bool:
    return not sys.platform.startswith("linux") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _simulate_car(args) -> int:
    from . import api
    from .common.files import Outputs
    car = _car_arg(args)
    turn = "right" if args.right else "left"
    if not 3.0 <= args.radius <= 1000.0:
        raise CliError(f"radius {args.radius:g} m is outside the car's 3 to 1000 m")
    if not 1.0e-4 <= args.dt <= 2.0e-3:
        raise CliError(f"--dt {args.dt:g} s is outside the car's 0.0001 to 0.002 s")
    if args.duration > 600:
        raise CliError(f"--duration {args.duration:g} s is more than the car's 600 s")
    for flag in ("gui", "history", "plot", "snapshot"):
        if getattr(args, flag, None):
            raise CliError(f"--{flag} is not available with --car yet")
    outputs = Outputs()
    if args.csv:
        outputs.plan(args.csv)
    from .car.simulation import CarSimConfig, check_step
    from .car.vehicle import vehicle
    check_step(vehicle(car), args.speed, args.radius, CarSimConfig(dt=args.dt))
    res = api.solve_car(car, args.radius, args.speed, turn=turn)
    if not res.ok:
        raise CliError(res.message)
    o = api.simulate_car(car, args.radius, args.speed, turn=turn, dt=args.dt,
                         duration=args.duration,
                         progress=_progress("simulate", unit="s",
                                            quiet=args.quiet or args.json))
    if args.json:
        from .car.turn_report import turn_record
        from .common.version import provenance
        print(api.to_json({**turn_record(o, car.wheelbase), **provenance()}))
    else:
        print(api.format_car_comparison(o, car))
    with outputs:
        if args.csv:
            from .car.turns import outcome_rows, row_columns
            api.write_csv(args.csv, outcome_rows([o]), row_columns())
    _wrote(outputs.written, to_stderr=args.json)
    if o.sim is None or not o.sim.settled:
        print(f"error: did not settle: {o.reason}", file=sys.stderr)
        return EXIT_UNSETTLED
    if not o.passed:
        print("error: " + ", ".join(c.quantity for c in o.checks if not c.passed)
              + " outside tolerance", file=sys.stderr)
        return EXIT_UNSETTLED
    return EXIT_OK


def cmd_simulate(args) -> int:
    """Run a simulation and compare it with the solver."""
    from . import api
    from .bike import limits
    from .common.files import Outputs
    if getattr(args, "car", None):
        return _simulate_car(args)
    bike = _load(args)
    camera = _camera(args) if args.snapshot else {}     # refused before the run, not after
    turn = "right" if args.right else "left"
    posture, motors, bank = _variants(args)
    from .bike.params import physical
    # the bodies the simulation runs, also for the solver it is compared with
    bike = physical(api.prepare(bike, turn, posture, motors))
    if args.gui and not _display_available():
        raise CliError("--gui needs a display and none is set (DISPLAY is empty); run without "
                       "--gui, or under a virtual display such as xvfb-run")
    limits.check_sim_time(args.dt, args.duration)
    pulse = _perturbation(args, bank)          # refused before the run, not after
    outputs = Outputs()
    for path in (args.csv, args.history, args.plot, args.snapshot, args.perturb_plot,
                 args.perturb_history):
        if path:
            outputs.plan(path)
    from .bike.simulation import TYRE_STIFFNESS
    analytic = api.solve(bike, args.radius, speed=args.speed, roll_deg=args.roll, turn=turn,
                         bank_deg=bank, tyre_stiffness=TYRE_STIFFNESS)
    if not analytic.ok:
        raise CliError(analytic.message())
    speed = analytic.speed
    limits.check_speed(speed, simulation=True)
    limits.check_radius(args.radius, simulation=True)
    progress = _progress("simulate", unit="s", quiet=args.quiet or args.json)
    run = api.simulate(bike, args.radius, speed, turn=turn, dt=args.dt,
                       duration=args.duration, init=args.init,
                       separate_rider=args.rider or not posture.neutral, gui=args.gui,
                       progress=progress, bank_deg=bank)
    if run.settled and not (args.quiet or args.json or args.no_dt_check):
        print("simulate: continuing at dt and dt/2 for the time step's effect",
              file=sys.stderr)
    comparison = api.compare(run, dt_check=not args.no_dt_check)
    options = {"bank_deg": bank, "rider_offset_m": posture.offset,
               "rider_lean_deg": math.degrees(posture.lean), "rider_forward_m": posture.forward,
               "rider_up_m": posture.up,
               "hub_motor": "; ".join(m.describe() for m in motors),
               "tyre_model": bike.tyre_model}
    modes = _simulated_modes(args, bike, run, pulse, turn, bank)
    if args.json:
        record = api.simulation_record(run, analytic, comparison, options)
        record.update({k: v.record() for k, v in modes.items() if k != "model"})
        print(api.to_json(record))
    else:
        print(api.format_comparison(bike, run, analytic, comparison))
        if "linearised" in modes:
            print()
            print(api.format_linearised(modes["linearised"]))
        if "perturbation" in modes:
            print()
            print(api.format_perturbation(modes["perturbation"], modes.get("model")))
    with outputs:
        if args.csv:
            api.write_settled_csv(args.csv, [api.settled_row(
                bike, run, analytic, comparison, scenario="cli", posture=posture,
                bank_deg=bank, hub_motor=motors)])
        if args.history:
            api.write_history_csv(args.history, run)
        if args.plot:
            api.plot_history(run, analytic, args.plot, bike, comparison)
        if args.snapshot:
            api.snapshot(bike, run, args.snapshot, turn=turn, radius=args.radius, **camera)
        res = modes.get("perturbation")
        if args.perturb_plot and res is not None:
            model = modes.get("model")
            ref = {n: (model.mode(n).frequency_hz, model.mode(n).damping_ratio)
                   for n in ("weave", "wobble")
                   if model is not None and model.mode(n) is not None} or None
            api.plot_perturbation(res, args.perturb_plot, reference=ref)
        if args.perturb_history and res is not None:
            api.write_perturbation_csv(args.perturb_history, res)
    _wrote(outputs.written, to_stderr=args.json)
    if not run.settled:
        print(f"error: did not settle: {run.reason} ({run.detail})", file=sys.stderr)
        return EXIT_UNSETTLED
    outcome = comparison.outcome
    if outcome is not None and not outcome.settled:
        print(f"error: did not settle: {outcome.reason}", file=sys.stderr)
        return EXIT_UNSETTLED
    fails = [c for c in comparison if not c.passed]
    if fails:
        print(f"error: settled, but {len(fails)} of {len(comparison)} quantities are outside "
              f"their tolerance: {', '.join(c.quantity for c in fails)}", file=sys.stderr)
        return EXIT_OUT_OF_TOLERANCE
    return EXIT_OK


def _perturbation(args, bank: float):
    """The ``--perturb`` pulse (or None), refused with one line before any run."""
    if (args.perturb_plot or args.perturb_history) and not args.perturb:
        raise CliError("--perturb-plot and --perturb-history need --perturb steer-pulse:NM:S")
    if (args.perturb or args.linearise) and bank:
        raise CliError("--perturb and --linearise need a flat road: on a banked road the "
                       "path coordinates do not drop out of the linearisation")
    if not args.perturb:
        return None
    from .bike.perturb import PerturbError, parse_perturbation
    try:
        pulse = parse_perturbation(args.perturb)
    except PerturbError as exc:
        raise CliError(str(exc)) from None
    if pulse.duration < args.dt:
        raise CliError(f"the pulse ({pulse.duration:g} s) is shorter than the time step "
                       f"({args.dt:g} s)")
    return pulse


def _simulated_modes(args, bike, run, pulse, turn, bank) -> dict:
    """``--linearise`` and ``--perturb``: the simulation's modes, with the dynamic model's."""
    from . import api
    out = {}
    if not (pulse or args.linearise) or not run.settled:
        return out
    from .bike.linearsim import LinearisationError
    from .bike.modes import StabilityError
    from .bike.perturb import PerturbError
    try:
        if args.linearise:
            out["linearised"] = api.linearise_simulation(bike, run)
        if pulse is not None:
            out["perturbation"] = api.perturb(bike, run, pulse)
    except (LinearisationError, PerturbError) as exc:
        raise CliError(str(exc)) from None
    try:
        rigid = api.solve(bike, args.radius, speed=run.speed, turn=turn, bank_deg=bank)
        if rigid.ok:
            from .bike.modes import stability as modes_of_turn
            out["model"] = modes_of_turn(bike, args.radius, run.speed, turn=turn,
                                         bank=math.radians(bank), steady=rigid)
    except (StabilityError, ValueError):
        pass
    return out


# --------------------------------------------------------------------------------------------
# Modes (issue 12): cornering stability, and hands-free turns for cornering solve
# --------------------------------------------------------------------------------------------

def _radius_or_inf(text: str) -> float:
    """A positive radius [m], or ``inf`` for straight running."""
    if text.strip().lower() in ("inf", "infinity", "straight"):
        return math.inf
    return _positive("radius", "m (or inf)")(text)


def _speed_range(text: str):
    """``A:B`` or ``A:B:N`` [m/s]: N (default 100) speeds from A to B."""
    import numpy as np
    parts = text.split(":")
    try:
        nums = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--speeds must read A:B or A:B:N (m/s), got {text!r}")
    if len(nums) not in (2, 3) or not all(math.isfinite(x) for x in nums):
        raise argparse.ArgumentTypeError(f"--speeds must read A:B or A:B:N (m/s), got {text!r}")
    a, b = nums[0], nums[1]
    n = 100 if len(nums) == 2 else nums[2]
    if a < 0 or b <= a:
        raise argparse.ArgumentTypeError(f"--speeds needs 0 <= A < B, got {text!r}")
    if n != int(n) or not 2 <= n <= 10000:
        raise argparse.ArgumentTypeError(f"--speeds: N must be a whole number from 2 to 10000, "
                                         f"got {parts[2]!r}")
    return np.linspace(a, b, int(n))


def _hands_free_args(s):
    g = s.add_argument_group("with --steer-torque: which family of turns")
    x = g.add_mutually_exclusive_group()
    x.add_argument("--branch", choices=("forward", "reversed"), default=None,
                   help="handlebar forward (default) or turned round (reversed; ideal tyres)")
    x.add_argument("--steer-guess", type=_finite("steer guess", "deg"), metavar="DEG",
                   default=None, help="first guess of the steer into the turn [deg]")


def _stability_parser(sub):
    s = sub.add_parser("stability", help="modes of a steady turn (weave, wobble, capsize, ...)"
                       ", or a root locus over speed with --speeds")
    _add_bike(s)
    s.add_argument("--radius", type=_radius_or_inf, default=None, metavar="R",
                   help="path radius of the rear contact [m], or inf for straight running")
    s.add_argument("--roll", type=_positive("roll", "deg"), metavar="DEG", default=None,
                   help="instead of --radius: a fixed roll [deg] (the radius is solved for)")
    s.add_argument("--lateral-accel", type=_positive("lateral acceleration", "m/s^2"),
                   metavar="MPS2", default=None,
                   help="instead of --radius: a fixed lateral acceleration V²/R [m/s²]")
    g = s.add_mutually_exclusive_group(required=True)
    g.add_argument("--speed", type=_positive("speed", "m/s"), help="speed [m/s]: one turn")
    g.add_argument("--speeds", type=_speed_range, metavar="A:B[:N]",
                   help="a root locus over N (default 100) speeds from A to B [m/s]; needs --out")
    s.add_argument("--out", metavar="DIR", help="output folder of the root locus (CSV, PNG)")
    s.add_argument("--right", action="store_true", help="right turn (default left)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    _variant_args(s)
    _relaxation_arg(s)


def cmd_stability(args) -> int:
    """Modes of one turn, or a root locus."""
    import numpy as np

    from . import api
    bike = _load(args)
    turn = "right" if args.right else "left"
    posture, motors, bank = _variants(args)
    given = sum(x is not None for x in (args.radius, args.roll, args.lateral_accel))
    if given > 1:
        raise CliError("give one of --radius, --roll and --lateral-accel")
    kw = dict(turn=turn, bank_deg=bank, posture=posture, hub_motor=motors)
    if args.speeds is not None:
        if not args.out:
            raise CliError("--speeds writes a root locus: give --out DIR")
        radius = math.inf if args.radius is None else args.radius
        locus = api.root_locus(bike, args.speeds, radius=radius if given else math.inf,
                               roll_deg=args.roll, lateral_accel=args.lateral_accel, **kw)
        paths = api.write_root_locus(bike, args.out, args.speeds, locus=locus)
        if args.json:
            print(api.to_json({"bike": locus.bike, "condition": locus.condition,
                               "crossings_mps": {n: locus.crossings(n) for n in
                                                 ("weave", "wobble", "capsize")},
                               "failures": [{"speed_mps": v, "message": m}
                                            for v, m in locus.failures],
                               "files": [str(p) for p in paths]}))
            return EXIT_OK
        print(f"{locus.bike}: modes over {len(locus.speeds)} speeds, {locus.condition} "
              f"({locus.tyre_model} tyres)")
        for name in ("weave", "wobble", "capsize"):
            cr = locus.crossings(name)
            if cr:
                print(f"  {name} changes stability at " + ", ".join(f"{v:.6g} m/s"
                                                                    for v in cr))
            elif locus.series(name).shape[1]:
                re = locus.series(name).real
                print(f"  {name}: " + ("stable" if np.nanmax(re) < 0 else "unstable")
                      + " over the whole range")
        if locus.failures:
            vs = [v for v, _ in locus.failures]
            print(f"  no steady turn at {len(vs)} speeds ({min(vs):.3g}-{max(vs):.3g} m/s): "
                  f"{locus.failures[0][1]}")
        _wrote(paths)
        return EXIT_OK
    if args.out:
        raise CliError("--out goes with --speeds (a root locus)")
    if given == 0:
        raise CliError("give --radius R (or inf), --roll DEG or --lateral-accel MPS2")
    res = api.stability(bike, args.radius, args.speed, roll_deg=args.roll,
                        lateral_accel=args.lateral_accel, **kw)
    if args.json:
        print(api.to_json(res.record()))
    else:
        print(api.format_stability(res))
    return EXIT_OK


def _solve_hands_free(args, bike, turn, posture, motors, bank) -> int:
    """``cornering solve --steer-torque``: the speeds at which the torque holds the radius."""
    from . import api
    branch = args.branch or "forward"
    found = api.solve_hands_free(bike, args.radius, args.steer_torque, turn=turn, branch=branch,
                                 steer_guess_deg=args.steer_guess, bank_deg=bank,
                                 posture=posture, hub_motor=motors)
    which = (f"steer guess {args.steer_guess:g} deg" if args.steer_guess is not None
             else f"handlebar {branch}")
    if not found:
        raise CliError(f"no steady turn of R = {args.radius:g} m is held with a steering torque "
                       f"of {args.steer_torque:g} N·m ({which}) between 0.2 and 60 m/s")
    from .bike.modes import StabilityError
    from .common.report import steady_record
    out = []
    for res in found:
        try:
            modes = _modes_of(bike, res, turn, posture, motors)
        except StabilityError as exc:
            modes = exc
        out.append((res, modes))
    if args.json:
        print(api.to_json([{"turn": steady_record(r), "modes": (m.record() if not isinstance(
            m, Exception) else {"error": str(m)})} for r, m in out]))
    else:
        print(f"{len(found)} steady turn{'s' if len(found) > 1 else ''} of R = {args.radius:g} m "
              f"with a steering torque of {args.steer_torque:g} N·m ({which}):")
        for r, m in out:
            print()
            print(api.format_steady(r))
            print(api.format_stability(m) if not isinstance(m, Exception)
                  else f"  modes: {m}")
    bad = [r for r, _ in out if not r.ok]
    if len(bad) == len(out):
        raise CliError(bad[0].message())
    return EXIT_OK


def _modes_of(bike, res, turn, posture, motors):
    """The modes of a solved turn (the solver's result is reused)."""
    from . import api
    from .bike.modes import stability as modes_of_turn
    return modes_of_turn(api.prepare(bike, turn, posture, motors), res.radius, res.speed,
                         turn=turn, bank=res.bank, steady=res)


def cmd_kinematics(args) -> int:
    """A car's kinematics by both paths; CSV and PNG; exit 1 if the paths disagree."""
    from . import api
    from .car.report import worst_by_output
    car = api.load_car(args.car)
    axles = ("front", "rear") if args.axle == "both" else (args.axle,)
    sweeps = ("parallel", "roll", "steer") if args.sweep == "all" else (args.sweep,)
    if sweeps == ("steer",) and not any(car.axle(a).steered for a in axles):
        raise CliError(f"the {' and '.join(axles)} axle{'s are' if len(axles) > 1 else ' is'} "
                       "not steered: no steer sweep")
    t0 = time.perf_counter()
    rep = api.write_kinematics(car, args.out, axles=axles, sweeps=sweeps, points=args.points,
                               multibody=not args.no_multibody,
                               closed_form=not args.no_closed_form,
                               progress=_progress("kinematics", quiet=args.quiet))
    for o in rep.outcomes:
        gap = (f", largest closure gap {o.multibody.info['max_gap'] * 1e9:.2g} nm"
               if o.multibody is not None else "")
        print(f"{o.sweep.describe()}: {'PASS' if o.passed else 'FAIL: ' + o.reason}{gap}")
    worst = worst_by_output(rep.outcomes)
    for name in ("camber_deg", "toe_deg", "roll_centre_height_mm", "motion_ratio"):
        if name in worst:
            e, where, tol, unit, _ = worst[name]
            print(f"  worst {name} difference {e:.2g} {unit} ({where}; tolerance {tol:.2g})")
    print(f"{car.name}: {len(rep.outcomes)} sweeps in {time.perf_counter() - t0:.1f} s")
    _wrote(rep.paths)
    for o in rep.outcomes:
        if o.error:
            print(f"error: {o.sweep.name}: {o.error}", file=sys.stderr)
            return EXIT_USAGE
    return EXIT_OK if rep.passed else EXIT_UNSETTLED


COMMANDS = {"bikes": cmd_bikes, "cars": cmd_cars, "show": cmd_show, "new-bike": cmd_new_bike,
            "import-bicycle": cmd_import_bicycle, "solve": cmd_solve,
            "map": cmd_map, "urdf": cmd_urdf, "compare": cmd_compare,
            "benchmark": cmd_benchmark, "validate": cmd_validate, "simulate": cmd_simulate,
            "kinematics": cmd_kinematics, "stability": cmd_stability}


def _stdout_to_stderr_from_now() -> None:
    """Send anything printed after our output to stderr.

    pybullet's C library may print from its stdio buffer when the process exits; on stdout it
    would spoil ``--json`` and CSV-to-stdout use.
    """
    try:
        sys.stdout.flush()
        if "pybullet" in sys.modules and sys.stdout.fileno() == 1:
            os.dup2(2, 1)
    except (OSError, ValueError, AttributeError):
        pass


def _silence_stdout() -> None:
    """After a broken pipe: nothing more goes to stdout, not even at exit."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _entry(parse) -> int:
    """Run the command ``parse()`` returns: Ctrl-C and a closed pipe end without a traceback."""
    try:
        return _run_command(parse())
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    finally:
        _stdout_to_stderr_from_now()


def main(argv=None) -> int:
    """Entry point of ``cornering``."""
    return _entry(lambda: build_parser().parse_args(argv))


def _run_command(args) -> int:
    from .common.schema import ModelError
    from .common.errors import SweepError, SweepInterrupted
    try:
        return COMMANDS[args.command](args)
    except BrokenPipeError:
        raise
    except SweepInterrupted as exc:
        print(f"error: {exc}; nothing was written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (CliError, ModelError, SweepError) as exc:
        print(f"error: {exc}", file=sys.stderr)
    except KeyError as exc:
        print(f"error: {exc.args[0] if exc.args else exc}", file=sys.stderr)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
    except OSError as exc:
        name = getattr(exc, "user_path", None) or exc.filename
        print(f"error: {exc}" if getattr(exc, "user_path", None) else
              f"error: {name or ''}: {exc.strerror or exc}", file=sys.stderr)
    return EXIT_USAGE


def simulate_main(argv=None) -> int:
    """Entry point of ``simulate`` (the same as ``cornering simulate``)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    return _simulate_entry(argv)


def _simulate_entry(argv) -> int:
    def parse():
        p = _Parser(prog="simulate", description="Closed-loop pybullet run of a constant-radius "
                    "turn, compared with the steady-state solver. SI units (m, m/s) in.",
                    epilog="exit status: " + "; ".join(f"{k} {v}"
                                                       for k, v in EXIT_CODES.items()))
        p.add_argument("--version", action=_VersionAction)
        _simulate_args(p)
        args = p.parse_args(argv)
        args.command = "simulate"
        return args
    return _entry(parse)


if __name__ == "__main__":
    sys.exit(main())
