"""Maps of the car's steady turns over radius × speed, up to the grip limit (the solver's).

For each radius the speeds are solved in ascending order, each turn continued from the last;
the first speed without a steady turn ends the column, and the grip limit between the last turn
held and that one is found by bisection (:func:`cornering.car.steady.max_speed`'s rule). Fields:
the understeer gradient K of δ = L/R + K·a_y/g (deg per g), the body roll (deg, toward the
outside), the lateral load transfer of each axle (N, per wheel) and the steer (deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import Car
from .steady import solve_turn
from .vehicle import vehicle

__all__ = ["CarMap", "compute_car_map", "DEFAULT_RADII", "DEFAULT_SPEEDS", "FIELDS"]

DEFAULT_RADII = (8.0, 60.0, 12)
DEFAULT_SPEEDS = (3.0, 25.0, 14)
DEG = 180.0 / math.pi
#: Field → (label with unit, SI-to-display factor).
FIELDS = {"understeer_gradient": ("understeer gradient K [deg/g]", DEG),
          "roll": ("body roll toward the outside [deg]", DEG),
          "load_transfer_front": ("front lateral load transfer [N]", 1.0),
          "load_transfer_rear": ("rear lateral load transfer [N]", 1.0),
          "steer": ("road-wheel steer [deg]", DEG),
          "lateral_g": ("lateral acceleration [g]", 1.0)}


@dataclass
class CarMap:
    """Fields on the grid (``fields[name]`` shape (n_radius, n_speed), SI, NaN beyond grip),
    and the grip limit: ``limit_speed[i]`` [m/s] at ``radii[i]``."""

    car: str
    turn: str
    radii: np.ndarray
    speeds: np.ndarray
    fields: dict
    limit_speed: np.ndarray
    rel_tol: float


def compute_car_map(car: Car, radii=None, speeds=None, turn: str = "left", *,
                    rel_tol: float = 5e-3, progress=None) -> CarMap:
    """Solve the grid (radii [m] × speeds [m/s]) and the grip-limit speed of every radius."""
    vm = vehicle(car)
    radii = np.asarray(radii if radii is not None else
                       np.geomspace(*DEFAULT_RADII[:2], DEFAULT_RADII[2]), dtype=float)
    speeds = np.asarray(speeds if speeds is not None else
                        np.linspace(*DEFAULT_SPEEDS[:2], DEFAULT_SPEEDS[2]), dtype=float)
    shape = (radii.size, speeds.size)
    f = {k: np.full(shape, np.nan) for k in FIELDS}
    limit = np.full(radii.size, np.nan)
    L = car.wheelbase
    for i, R in enumerate(radii):
        last = None
        failed_at = None
        for j, V in enumerate(speeds):
            t = solve_turn(car, R, V, turn=turn, vm=vm, guess=last)
            if not t.ok and last is not None:
                t = solve_turn(car, R, V, turn=turn, vm=vm)
            if not t.ok:
                failed_at = V
                break
            last = t
            f["understeer_gradient"][i, j] = t.understeer_gradient(L)
            f["roll"][i, j] = t.roll
            lt = t.load_transfer()
            f["load_transfer_front"][i, j], f["load_transfer_rear"][i, j] = lt
            f["steer"][i, j] = t.steer
            f["lateral_g"][i, j] = t.lateral_accel_g
        if last is not None and failed_at is not None:
            lo, hi = last, failed_at
            while hi - lo.speed > rel_tol * lo.speed:
                mid = 0.5 * (lo.speed + hi)
                t = solve_turn(car, R, mid, turn=turn, vm=vm, guess=lo)
                if t.ok:
                    lo = t
                else:
                    hi = mid
            limit[i] = lo.speed
        elif last is not None:
            limit[i] = np.inf          # every speed of the grid held
        if progress:
            progress(i + 1, radii.size)
    return CarMap(car.key, turn, radii, speeds, f, limit, rel_tol)
