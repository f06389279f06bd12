"""Steady-state cornering maps over path radius × speed (the seed thesis's figures 4-4 to 4-8).

The whole grid is solved at once: the solver's Newton iteration is vectorised over turns, so a
60 × 60 map costs about as much as a few dozen single solves. Points where no steady turn is held
(Newton fails, or a tyre is past its force peak) are NaN in the arrays and blank in the plots,
and ``feasible`` says which.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import tyre as tl
from .params import Bike
from .steady import N_UNKNOWNS, VehicleData, evaluate, newton, steering_ratio

DEFAULT_RADII = (5.0, 300.0)        # m, as the thesis
DEFAULT_SPEEDS = (1.0, 120.0 / 3.6)  # m/s, up to 120 km/h


@dataclass(frozen=True)
class CorneringMap:
    """Solved grid. Arrays have shape (n_speed, n_radius); angles [rad], torque [N·m]."""

    bike: str
    radius: np.ndarray          # (n_radius,) [m]
    speed: np.ndarray           # (n_speed,) [m/s]
    converged: np.ndarray
    feasible: np.ndarray
    outside_data: np.ndarray
    roll: np.ndarray
    steer: np.ndarray
    steer_torque: np.ndarray
    steering_ratio: np.ndarray
    slip_front: np.ndarray
    slip_rear: np.ndarray
    normal_load_front: np.ndarray
    normal_load_rear: np.ndarray
    lateral_accel: np.ndarray
    max_speed: np.ndarray       # (n_radius,) grip-limit speed per radius [m/s], NaN if none

    def rows(self):
        """One dict per grid point (SI), for CSV export."""
        out = []
        for i, v in enumerate(self.speed):
            for j, r in enumerate(self.radius):
                out.append(dict(
                    radius=r, speed=v, converged=bool(self.converged[i, j]),
                    feasible=bool(self.feasible[i, j]), outside=bool(self.outside_data[i, j]),
                    **{k: float(getattr(self, k)[i, j]) for k in
                       ("roll", "steer", "steer_torque", "steering_ratio", "slip_front",
                        "slip_rear", "normal_load_front", "normal_load_rear", "lateral_accel")}))
        return out


def _feasible(vd: VehicleData, x, det):
    """Vectorised: both tyres loaded, under the ellipse, and on the stable side of the peak."""
    ok = np.ones(x.shape[0], dtype=bool)
    for p, load, fx, slip, gam in ((vd.tyre_f, x[:, 4], x[:, 7], det["slip_f"], det["camber_f"]),
                                   (vd.tyre_r, x[:, 5], x[:, 6], det["slip_r"], det["camber_r"])):
        d0 = p.d4 * np.abs(load) / (1.0 + p.d7 * gam ** 2)
        ok &= (load > 0) & (np.abs(fx) < d0)
        peak = tl.peak_slip(p, gam, np.maximum(load, 1e-9), np.clip(fx, -0.999 * d0, 0.999 * d0))
        ok &= slip <= peak
    return ok


def _solve_points(vd, R, V, D, progress=None, bank=0.0):
    """Solve a flat batch of turns; returns (Newton batch, details, feasible mask)."""
    if progress:
        progress(0, 1)
    sol = newton(vd, R, D, V=V, bank=bank)
    x = sol.x[:, :N_UNKNOWNS]
    _, det = evaluate(vd, x, R, V, D, bank)
    ok = sol.converged & _feasible(vd, x, det)
    if progress:
        progress(1, 1)
    return sol, det, ok


def limit_speeds(bike: Bike, radii, v_lo, v_hi, turn: str = "left", rel_tol: float = 2e-3,
                 bank: float = 0.0):
    """Largest feasible speed [m/s] at each radius, by bisection vectorised over radii.

    ``v_lo`` must be feasible and ``v_hi`` infeasible at each radius (arrays); radii where
    ``v_lo`` is NaN give NaN.
    """
    vd = VehicleData.from_bike(bike)
    radii = np.asarray(radii, dtype=float)
    lo = np.asarray(v_lo, dtype=float).copy()
    hi = np.asarray(v_hi, dtype=float).copy()
    live = np.isfinite(lo) & np.isfinite(hi)
    D = np.full(radii.size, 1.0 if turn == "left" else -1.0)
    while live.any() and np.max((hi - lo)[live] / lo[live]) > rel_tol:
        idx = np.nonzero(live)[0]
        mid = 0.5 * (lo[idx] + hi[idx])
        _, _, ok = _solve_points(vd, radii[idx], mid, D[idx], bank=bank)
        lo[idx] = np.where(ok, mid, lo[idx])
        hi[idx] = np.where(ok, hi[idx], mid)
        live &= (hi - lo) > rel_tol * np.where(np.isfinite(lo), lo, 1.0)
    return np.where(np.isfinite(v_lo), lo, np.nan)


#: Work items of a parallel map: the grid points (and the radii of the grip-limit line) are split
#: into this many chunks whatever the number of workers, so the chunking cannot change results.
N_CHUNKS = 8
_FIELDS = ("roll", "steer", "steer_torque", "steering_ratio", "slip_front", "slip_rear",
           "normal_load_front", "normal_load_rear", "lateral_accel")


def solve_chunk(bike: Bike, R, V, turn: str = "left", bank: float = 0.0) -> dict:
    """Solve a flat batch of grid points (R [m], V [m/s], arrays (n,)): a map's work item.

    Returns plain arrays (n,): ``converged``, ``feasible``, ``outside`` (bool) and the solved
    quantities of :class:`CorneringMap` (into-turn signs, SI), NaN where not feasible.
    """
    vd = VehicleData.from_bike(bike)
    d = 1.0 if turn == "left" else -1.0
    R, V = np.asarray(R, dtype=float), np.asarray(V, dtype=float)
    sol, det, ok = _solve_points(vd, R, V, np.full(R.size, d), bank=bank)
    x = sol.x[:, :N_UNKNOWNS]
    xi = np.array([steering_ratio(det, i, R[i], d)[0] if ok[i] else np.nan
                   for i in range(R.size)])
    vals = dict(roll=d * x[:, 1], steer=d * x[:, 2], steer_torque=d * x[:, 8],
                steering_ratio=xi, slip_front=d * det["slip_f"], slip_rear=d * det["slip_r"],
                normal_load_front=x[:, 4], normal_load_rear=x[:, 5], lateral_accel=V ** 2 / R)
    out = {k: np.where(ok, v, np.nan) for k, v in vals.items()}
    out["converged"] = np.asarray(sol.converged, dtype=bool)
    out["feasible"] = ok
    out["outside"] = ((np.abs(det["slip_f"]) > vd.tyre_f.slip_max_rad)
                      | (np.abs(det["slip_r"]) > vd.tyre_r.slip_max_rad)) & ok
    return out


def _solve_chunk_item(item) -> dict:
    return solve_chunk(*item)


def _limit_item(item) -> np.ndarray:
    bike, radii, v_lo, v_hi, turn, bank = item
    return limit_speeds(bike, radii, v_lo, v_hi, turn, bank=bank)


def _chunks(n: int) -> list:
    return [c for c in np.array_split(np.arange(n), min(N_CHUNKS, n)) if c.size]


def compute_map(bike: Bike, radii=None, speeds=None, n_radius: int = 60, n_speed: int = 60,
                turn: str = "left", progress=None, bank: float = 0.0, jobs: int = 1,
                scheduler=None) -> CorneringMap:
    """Solve the steady turn on a grid of radius [m] × speed [m/s].

    By default the radii are log-spaced over 5–300 m and the speeds linear up to 120 km/h,
    as in the seed thesis's contour plots. ``progress(done, total)`` is called per speed row.
    ``max_speed`` is the grip limit per radius, refined between grid speeds by bisection.

    ``jobs`` > 1 or a Dask ``scheduler`` (address or client) solves the grid in
    :data:`N_CHUNKS` chunks of points (:func:`solve_chunk`) and the grip limit in chunks of
    radii on that executor (:mod:`cornering.sweep`); ``progress`` then counts chunks. The
    result is the same as the one-batch solve of ``jobs=1``: every point is solved on its own.
    """
    if jobs != 1 or scheduler is not None:
        return _compute_map_chunked(bike, radii, speeds, n_radius, n_speed, turn, progress,
                                    bank, jobs, scheduler)
    radius = (np.geomspace(*DEFAULT_RADII, n_radius) if radii is None
              else np.asarray(radii, dtype=float))
    speed = (np.linspace(*DEFAULT_SPEEDS, n_speed) if speeds is None
             else np.asarray(speeds, dtype=float))
    vd = VehicleData.from_bike(bike)
    d = 1.0 if turn == "left" else -1.0
    nr, ns = radius.size, speed.size
    R = np.tile(radius, ns)
    V = np.repeat(speed, nr)
    D = np.full(R.size, d)
    sol, det, ok = _solve_points(vd, R, V, D, progress, bank)
    x = sol.x[:, :N_UNKNOWNS]
    xi = np.array([steering_ratio(det, i, R[i], d)[0] if ok[i] else np.nan
                   for i in range(R.size)])
    vals = dict(roll=d * x[:, 1], steer=d * x[:, 2], steer_torque=d * x[:, 8],
                steering_ratio=xi, slip_front=d * det["slip_f"], slip_rear=d * det["slip_r"],
                normal_load_front=x[:, 4], normal_load_rear=x[:, 5], lateral_accel=V ** 2 / R)
    shape = (ns, nr)
    fields = {k: np.where(ok, v, np.nan).reshape(shape) for k, v in vals.items()}
    conv = sol.converged.reshape(shape)
    feas = ok.reshape(shape)
    outside = (((np.abs(det["slip_f"]) > vd.tyre_f.slip_max_rad)
                | (np.abs(det["slip_r"]) > vd.tyre_r.slip_max_rad)) & ok).reshape(shape)
    v_lo = np.array([speed[feas[:, j]].max() if feas[:, j].any() else np.nan
                     for j in range(nr)])
    above = [speed[speed > v] for v in v_lo]
    v_hi = np.array([a.min() if np.isfinite(v) and a.size else np.nan
                     for v, a in zip(v_lo, above)])
    max_speed = limit_speeds(bike, radius, v_lo, v_hi, turn, bank=bank)
    # radii feasible up to the top of the grid keep the grid's top speed as a lower bound
    max_speed = np.where(np.isnan(v_hi) & np.isfinite(v_lo), v_lo, max_speed)
    return CorneringMap(bike.name, radius, speed, conv, feas, outside, max_speed=max_speed,
                        **fields)


def _compute_map_chunked(bike, radii, speeds, n_radius, n_speed, turn, progress, bank, jobs,
                         scheduler) -> CorneringMap:
    """:func:`compute_map` with the grid and the grip limit solved in chunks on an executor."""
    from .sweep import Sweep
    radius = (np.geomspace(*DEFAULT_RADII, n_radius) if radii is None
              else np.asarray(radii, dtype=float))
    speed = (np.linspace(*DEFAULT_SPEEDS, n_speed) if speeds is None
             else np.asarray(speeds, dtype=float))
    nr, ns = radius.size, speed.size
    R, V = np.tile(radius, ns), np.repeat(speed, nr)
    grid, lims = _chunks(R.size), _chunks(nr)
    total = len(grid) + len(lims)

    def step(offset):
        return (lambda done, _n: progress(offset + done, total)) if progress else None
    with Sweep(jobs, scheduler) as sweep:
        parts = sweep.map(_solve_chunk_item, [(bike, R[c], V[c], turn, bank) for c in grid],
                          progress=step(0), label="map chunk")
        pts = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        shape = (ns, nr)
        feas = pts["feasible"].reshape(shape)
        v_lo = np.array([speed[feas[:, j]].max() if feas[:, j].any() else np.nan
                         for j in range(nr)])
        above = [speed[speed > v] for v in v_lo]
        v_hi = np.array([a.min() if np.isfinite(v) and a.size else np.nan
                         for v, a in zip(v_lo, above)])
        limit = sweep.map(_limit_item, [(bike, radius[c], v_lo[c], v_hi[c], turn, bank)
                                        for c in lims],
                          progress=step(len(grid)), label="grip-limit chunk")
    max_speed = np.concatenate(limit)
    max_speed = np.where(np.isnan(v_hi) & np.isfinite(v_lo), v_lo, max_speed)
    return CorneringMap(bike.name, radius, speed, pts["converged"].reshape(shape), feas,
                        pts["outside"].reshape(shape), max_speed=max_speed,
                        **{k: pts[k].reshape(shape) for k in _FIELDS})
