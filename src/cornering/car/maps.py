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
    limit_fields: dict = None      #: the fields at the grip limit, per radius (NaN if none)

    def fine(self, name: str, n_radius: int = 80, n_speed: int = 90):
        """``(R, V, Z)`` on a fine grid that reaches the grip limit: each radius's column is
        interpolated in V/V_limit (its grid points and the limit), then across radii in log R."""
        lim = np.where(np.isfinite(self.limit_speed), self.limit_speed, np.nan)
        r_f = np.geomspace(self.radii[0], self.radii[-1], n_radius)
        v_f = np.linspace(self.speeds[0], self.speeds[-1], n_speed)
        Z = np.full((n_radius, n_speed), np.nan)
        # a column whose every speed held ends at the grid's top speed (no limit point)
        top = np.isinf(self.limit_speed)
        end = np.where(top, self.speeds[-1], lim)
        ok = np.isfinite(end)
        if ok.sum() < 2:
            return r_f, v_f, Z
        lr = np.log(self.radii)
        lim_f = np.exp(np.interp(np.log(r_f), lr[ok], np.log(end[ok])))
        cols = []
        for i in range(self.radii.size):
            if not ok[i]:
                cols.append(None)
                continue
            good = np.isfinite(self.fields[name][i])
            u = self.speeds[good] / end[i]
            z = self.fields[name][i][good]
            if not top[i]:
                u = np.append(u, 1.0)
                z = np.append(z, self.limit_fields[name][i])
            cols.append((u, z))
        idx = [i for i in range(self.radii.size) if cols[i] is not None]
        for a, R in enumerate(r_f):
            u = v_f / lim_f[a]
            k = np.searchsorted(lr[idx], math.log(R)) - 1
            k = min(max(k, 0), len(idx) - 2)
            i0, i1 = idx[k], idx[k + 1]
            w = (math.log(R) - lr[i0]) / (lr[i1] - lr[i0])
            z0 = np.interp(u, *cols[i0], right=np.nan)
            z1 = np.interp(u, *cols[i1], right=np.nan)
            Z[a] = np.where(u <= 1.0, (1 - w) * z0 + w * z1, np.nan)
        return r_f, v_f, Z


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
    at_limit = {k: np.full(radii.size, np.nan) for k in FIELDS}
    L = car.wheelbase
    for i, R in enumerate(radii):
        last = None
        failed_at = None
        for j, V in enumerate(speeds):
            t = solve_turn(car, R, V, turn=turn, vm=vm, guess=last,
                           max_iter=12 if last is not None else 25)
            if not t.ok:
                failed_at = V
                break
            last = t
            for k, v in _values(t, L).items():
                f[k][i, j] = v
        if last is not None and failed_at is not None:
            lo, hi = last, failed_at
            while hi - lo.speed > rel_tol * lo.speed:
                mid = 0.5 * (lo.speed + hi)
                t = solve_turn(car, R, mid, turn=turn, vm=vm, guess=lo, max_iter=12)
                if t.ok:
                    lo = t
                else:
                    hi = mid
            limit[i] = lo.speed
            for k, v in _values(lo, L).items():
                at_limit[k][i] = v
        elif last is not None:
            limit[i] = np.inf          # every speed of the grid held
        if progress:
            progress(i + 1, radii.size)
    return CarMap(car.key, turn, radii, speeds, f, limit, rel_tol, at_limit)


def _values(t, wheelbase) -> dict:
    lt = t.load_transfer()
    return {"understeer_gradient": t.understeer_gradient(wheelbase), "roll": t.roll,
            "load_transfer_front": lt[0], "load_transfer_rear": lt[1], "steer": t.steer,
            "lateral_g": t.lateral_accel_g}
