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
from .limits import ROLL_MAX_RAD
from .params import Bike
from .steady import (VehicleData, beyond_grip, evaluate, newton, steering_ratios,
                     tyre_sides)

DEFAULT_RADII = (5.0, 300.0)        # m, as the thesis
DEFAULT_SPEEDS = (1.0, 120.0 / 3.6)  # m/s, up to 120 km/h
DEFAULT_N = 60                       # grid points along each axis
#: What ends the steady turns of a radius: a tyre at its force peak; the roll limit
#: (:data:`cornering.bike.limits.ROLL_MAX_RAD`); a wheel unloaded; another limit (ideal tyres,
#: no peak); every grid speed held; no turn held in the grid.
LIMIT_KINDS = ("grip", "roll", "lift-off", "other", "above grid", "none")
#: A limit turn within this of the roll limit [rad] is the roll limit's.
ROLL_LIMIT_BAND_RAD = np.radians(0.1)
#: A limit turn with a wheel load under this share of its static load has that wheel lifting.
LIFT_OFF_SHARE = 0.02
#: Largest map (grid points, radii × speeds) :func:`compute_map` accepts: about 1.3 GB of
#: solver arrays at the peak, and a minute on one core.
MAX_MAP_POINTS = 1_000_000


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
    #: (n_radius,) True where every grid speed is held, so that ``max_speed`` is only the top of
    #: the grid (a lower bound) and the grip limit lies above the grid.
    limit_capped: np.ndarray | None = None
    #: The turn at the grip limit of each radius: arrays (n_radius,) of the fields above
    #: (``roll``, ``steer``, ... ``lateral_accel``), NaN where there is no limit in the grid.
    at_limit: dict | None = None
    #: Largest slip angle of the tyre data, (front, rear) [rad].
    slip_max: tuple = (np.inf, np.inf)
    #: (n_radius,) what ends the steady turns at each radius (:data:`LIMIT_KINDS`).
    limit_kind: tuple = ()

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


def zero_crossings(m: CorneringMap, z) -> np.ndarray:
    """Speed [m/s] per radius where ``z`` first changes sign going up in speed.

    ``z`` is an (n_speed, n_radius) field of ``m``; the crossing is interpolated linearly
    between grid speeds; NaN where there is none. The zero-steering-torque line is
    ``zero_crossings(m, m.steer_torque)``.
    """
    z = np.asarray(z, dtype=float)
    out = np.full(m.radius.size, np.nan)
    for j in range(m.radius.size):
        col = z[:, j]
        ok = np.nonzero(np.isfinite(col[:-1]) & np.isfinite(col[1:])
                        & (np.sign(col[:-1]) != np.sign(col[1:])))[0]
        if ok.size:
            i = ok[0]
            a, b = col[i], col[i + 1]
            out[j] = m.speed[i] + (m.speed[i + 1] - m.speed[i]) * a / (a - b)
    return out


def _feasible(vd: VehicleData, x, det, d):
    """Vectorised: both tyres loaded, under the ellipse, and on the stable side of the peak.

    As :func:`cornering.bike.steady._feasibility`: a roll beyond ``limits.ROLL_MAX_RAD`` is not
    held either.
    """
    ok = (x[:, 4] > 0) & (x[:, 5] > 0) & (np.abs(x[:, 1]) <= ROLL_MAX_RAD)
    if vd.ideal:
        return ok
    for _, p, load, fx, slip, gam, _fy in tyre_sides(vd, x, det):
        d0 = p.d4 * np.abs(load) / (1.0 + p.d7 * gam ** 2)
        ok &= (load > 0) & (np.abs(fx) < d0)
        peak = tl.peak_slip(p, d * gam, np.maximum(load, 1e-9),
                            np.clip(fx, -0.999 * d0, 0.999 * d0))
        ok &= d * slip <= peak
    return ok


def _solve_points(vd, R, V, D, bank=0.0, x0=None):
    """Solve a flat batch of turns; returns (x (n, unknowns), details, converged, feasible).

    Turns that :func:`beyond_grip` rules out are not solved (not converged, not feasible).
    """
    skip = beyond_grip(vd, R, V, bank)
    n = R.size
    x = np.full((n, vd.n_unknowns), np.nan)
    conv = np.zeros(n, dtype=bool)
    solve = np.nonzero(~skip)[0]
    if solve.size:
        bank_s = bank[solve] if np.ndim(bank) else bank
        sol = newton(vd, R[solve], D[solve], V=V[solve], bank=bank_s,
                     x0=None if x0 is None else x0[solve], slip_guess=True)
        x[solve] = sol.x[:, :-1]
        conv[solve] = sol.converged
    xs = np.where(np.isfinite(x), x, 0.0)
    _, det = evaluate(vd, xs, R, V, D, bank)
    ok = conv & _feasible(vd, xs, det, D)
    return x, det, conv, ok


def _side_utilisation(vd: VehicleData, x, det, d):
    """Each tyre's lateral force over its peak at the same camber, load and F_x: (n, 2)."""
    out = []
    for _, p, load, fx, _slip, gam, fy in tyre_sides(vd, x, det):
        peak = tl.peak_force(p, d * gam, np.maximum(load, 1e-9), fx)
        out.append(d * fy / np.maximum(peak, 1e-9))
    return np.column_stack(out)


def _fold_speeds(vd, radii, x_lo, v_lo, D, side, bank):
    """Grip-limit speed where tyre ``side`` reaches its force peak, from the turns ``x_lo``.

    Returns (speed, x, ok): ``ok`` where the augmented Newton converged to a turn whose other
    tyre is still below its peak.
    """
    sol = newton(vd, radii, D, V=v_lo, x0=x_lo, bank=bank, peak=side)
    x, v = sol.x[:, :-1], sol.x[:, -1]
    _, det = evaluate(vd, x, radii, v, D, bank)
    util = _side_utilisation(vd, x, det, D)
    other = util[np.arange(radii.size), 1 - side]
    loads_ok = (x[:, 4] > 0) & (x[:, 5] > 0)
    return v, x, sol.converged & (other <= 1.0) & loads_ok


def limit_speeds(bike: Bike, radii, v_lo, v_hi, turn: str = "left", rel_tol: float = 2e-3,
                 bank: float = 0.0, x_lo=None, vd=None, states: bool = False):
    """Largest feasible speed [m/s] at each radius, vectorised over radii.

    ``v_lo`` must be feasible and ``v_hi`` infeasible at each radius (arrays); radii where either
    is NaN give ``v_lo``. The steady turns of a radius end where a tyre reaches its force peak,
    in a fold: Newton at a fixed speed is ill-conditioned there, so the limit is solved for
    directly, with the speed as an unknown and that tyre's slip at its peak (the
    ``peak`` mode of :func:`cornering.bike.steady.newton`), from the feasible turn at ``v_lo``
    (``x_lo``, its state, if given). The tyre closer to its peak at ``v_lo`` goes first; if the
    other one is past its peak at that speed, the other one's fold is lower and is taken.

    Radii where that gives no speed (a limit other than grip, such as a wheel lifting off, or a
    fold not reached from ``v_lo``) fall back to a bracket search with warm starts, to
    ``rel_tol``: continuation upward while the top of the bracket holds (up to twice ``v_hi``,
    then the result is a lower bound), then bisection.

    With ``states``, returns ``(speeds, x, capped)``: the turn found at each speed (the fold's,
    or the fastest held turn of the search; NaN rows where none), and where the search stopped
    at twice ``v_hi``, so that the speed is only a lower bound.
    """
    vd = vd or VehicleData.from_bike(bike)
    radii = np.asarray(radii, dtype=float)
    lo = np.asarray(v_lo, dtype=float).copy()
    hi = np.asarray(v_hi, dtype=float).copy()
    n = radii.size
    dd = 1.0 if turn == "left" else -1.0
    D = np.full(n, dd)
    live = np.isfinite(lo) & np.isfinite(hi)
    x_at = np.full((n, vd.n_unknowns), np.nan)
    stopped = np.zeros(n, dtype=bool)
    if not live.any():
        return (lo, x_at, stopped) if states else lo
    idx = np.nonzero(live)[0]
    if x_lo is None:
        x_lo = np.full((n, vd.n_unknowns), np.nan)
        x_lo[idx], *_ = _solve_points(vd, radii[idx], lo[idx], D[idx], bank)
    x_lo = np.array(x_lo, dtype=float)
    x_search = np.where(live[:, None], x_lo, np.nan)
    if not vd.ideal:
        xs = x_lo[idx]
        _, det = evaluate(vd, xs, radii[idx], lo[idx], D[idx], bank)
        first = np.argmax(_side_utilisation(vd, xs, det, D[idx]), axis=1)
        v, xf, ok = _fold_speeds(vd, radii[idx], xs, lo[idx], D[idx], first, bank)
        retry = ~ok
        if retry.any():
            j = np.nonzero(retry)[0]
            v2, x2, ok2 = _fold_speeds(vd, radii[idx[j]], xs[j], lo[idx[j]], D[idx[j]],
                                       1 - first[j], bank)
            v[j], xf[j], ok[j] = v2, x2, ok2
        inside = ok & (v >= lo[idx] * (1.0 - 1e-9))
        # a fold above v_hi is believed only if v_hi itself holds when started from x_lo (the
        # grid's v_hi failed from the cold first guess, which can miss a turn that exists)
        above = np.nonzero(inside & (v > hi[idx] * (1.0 + 1e-9)))[0]
        if above.size:
            k = idx[above]
            *_, held = _solve_points(vd, radii[k], hi[k], D[k], bank, x0=x_lo[k])
            inside[above] = held
        lo[idx[inside]] = v[inside]
        x_at[idx[inside]] = xf[inside]
        live[idx[inside]] = False
    # fallback: bisection with warm starts; the grid's v_hi is first tried warm as well, and the
    # bracket moves up by 10 % steps while its top holds
    probed = ~live
    while live.any():
        live &= (hi - lo) > rel_tol * lo
        if not live.any():
            break
        idx = np.nonzero(live)[0]
        top = ~probed[idx]
        trial = np.where(top, hi[idx], 0.5 * (lo[idx] + hi[idx]))
        x, _, _, ok = _solve_points(vd, radii[idx], trial, D[idx], bank, x0=x_lo[idx])
        lo[idx[ok]], x_lo[idx[ok]], x_search[idx[ok]] = trial[ok], x[ok], x[ok]
        hi[idx[ok & top]] = 1.1 * trial[ok & top]
        # at most twice the grid's v_hi: beyond that the result is a lower bound
        capped = ok & top & (trial >= 2.0 * v_hi[idx])
        live[idx[capped]] = False
        stopped[idx[capped]] = True
        hi[idx[~ok]] = trial[~ok]
        probed[idx[~ok]] = True
    speeds = np.where(np.isfinite(v_lo), lo, np.nan)
    if not states:
        return speeds
    searched = np.all(np.isnan(x_at), axis=1)
    x_at[searched] = x_search[searched]
    return speeds, x_at, stopped


def _fill_holes(vd, radius, speed, d, bank, max_speed, x, conv, ok) -> bool:
    """Re-solve grid turns below the limit line that failed from the first guess (in place).

    Each is started from the held turn one grid speed below it, row by row upward: the
    continuation that :func:`cornering.bike.steady.solve_turn` also falls back to. Returns whether
    any turn was filled in.
    """
    nr, ns = radius.size, speed.size
    filled = False
    for i in range(1, ns):
        rows = i * nr + np.arange(nr)
        below = rows - nr
        hole = ~ok[rows] & ok[below] & np.isfinite(max_speed) & (speed[i] <= max_speed)
        if not hole.any():
            continue
        k = rows[hole]
        xk, _, convk, okk = _solve_points(vd, radius[hole], np.full(k.size, speed[i]),
                                          np.full(k.size, d), bank, x0=x[below[hole]])
        x[k[okk]], conv[k[okk]], ok[k[okk]] = xk[okk], convk[okk], True
        filled |= bool(okk.any())
    return filled


#: Work items of a parallel map: the grid points, and then the radii, are split into this many
#: chunks whatever the number of workers. Every turn (and every radius's limit search) is solved
#: on its own, so chunking does not change a bit of the result (tests/test_sweep.py).
N_CHUNKS = 8
_FIELDS = ("roll", "steer", "steer_torque", "steering_ratio", "slip_front", "slip_rear",
           "normal_load_front", "normal_load_rear", "lateral_accel")


def solve_chunk(bike: Bike, R, V, turn: str = "left", bank: float = 0.0) -> dict:
    """Stage 1 of a map, a work item: solve grid points (R [m], V [m/s], arrays (n,)).

    Returns plain arrays: ``x`` (n, unknowns; internal signs), ``converged`` and ``feasible``.
    """
    vd = VehicleData.from_bike(bike)
    d = 1.0 if turn == "left" else -1.0
    R, V = np.asarray(R, dtype=float), np.asarray(V, dtype=float)
    x, _, conv, ok = _solve_points(vd, R, V, np.full(R.size, d), bank)
    return dict(x=x, converged=conv, feasible=ok)


def finish_columns(bike: Bike, radius, speed, turn: str, bank: float, x, converged,
                   feasible) -> dict:
    """Stage 2 of a map, a work item: the grip limit and the reported values of some radii.

    ``radius`` (nr,) and ``speed`` (ns,) span the columns; ``x``, ``converged``, ``feasible``
    are their stage-1 results, flat in speed-major order (ns·nr). The limit line starts from
    the fastest feasible grid speed of each radius (:func:`limit_speeds`); grid turns below it
    that the first guess missed are then re-solved from the turn below (:func:`_fill_holes`).
    Returns arrays (ns, nr) of :data:`_FIELDS`, ``converged``, ``feasible``, ``outside``, and
    arrays (nr,): ``max_speed``, ``limit_capped`` (every grid speed held: ``max_speed`` is a
    lower bound) and ``limit_<field>``, the turn at the grip limit (NaN where capped or none).
    """
    vd = VehicleData.from_bike(bike)
    d = 1.0 if turn == "left" else -1.0
    radius, speed = np.asarray(radius, dtype=float), np.asarray(speed, dtype=float)
    nr, ns = radius.size, speed.size
    x, conv, ok = np.array(x, dtype=float), np.array(converged), np.array(feasible)
    R, V = np.tile(radius, ns), np.repeat(speed, nr)
    D = np.full(R.size, d)
    shape = (ns, nr)
    feas = ok.reshape(shape)
    top = np.array([np.nonzero(feas[:, j])[0].max() if feas[:, j].any() else -1
                    for j in range(nr)])
    has = (top >= 0) & (top < ns - 1)
    v_lo = np.where(top >= 0, speed[np.maximum(top, 0)], np.nan)
    v_hi = np.where(has, speed[np.minimum(top + 1, ns - 1)], np.nan)
    x_lo = x.reshape(ns, nr, vd.n_unknowns)[np.maximum(top, 0), np.arange(nr)]
    max_speed, x_lim, stopped = limit_speeds(bike, radius, v_lo, v_hi, turn, bank=bank,
                                             x_lo=x_lo, vd=vd, states=True)
    _fill_holes(vd, radius, speed, d, bank, max_speed, x, conv, ok)
    vals = _fields(vd, x, R, V, D, bank)
    out = {k: np.where(ok, v, np.nan).reshape(shape) for k, v in vals.items()}
    # held at the top of the grid: the limit is above it, and max_speed only a lower bound
    capped = (top == ns - 1) | stopped
    # the turn at the limit speed on the branch of the grid's turns below it, from the fastest
    # of them; where the limit is that branch's fold (ill-conditioned), the search's own turn
    live = np.nonzero(np.isfinite(max_speed) & ~capped & (top >= 0))[0]
    if live.size:
        xb, _, _, held = _solve_points(vd, radius[live], max_speed[live], np.full(live.size, d),
                                       bank, x0=x_lo[live])
        x_lim[live[held]] = xb[held]
    has_limit = np.isfinite(max_speed) & ~capped & np.all(np.isfinite(x_lim), axis=1)
    lim = _fields(vd, x_lim, radius, np.where(has_limit, max_speed, 1.0), np.full(nr, d), bank)
    for k, v in lim.items():
        out[f"limit_{k}"] = np.where(has_limit, v, np.nan)
    out["limit_capped"] = capped & np.isfinite(max_speed)
    out["converged"] = conv.reshape(shape)
    out["feasible"] = ok.reshape(shape)
    out["outside"] = (((np.abs(vals["slip_front"]) > vd.tyre_f.slip_max_rad)
                       | (np.abs(vals["slip_rear"]) > vd.tyre_r.slip_max_rad)) & ok).reshape(shape)
    out["max_speed"] = max_speed
    return out


def _fields(vd, x, R, V, D, bank) -> dict:
    """The reported values (:data:`_FIELDS`, public signs) of solved turns ``x`` (n, unknowns)."""
    d = np.asarray(D, dtype=float)
    _, det = evaluate(vd, np.where(np.isfinite(x), x, 0.0), R, V, D, bank)
    xi = steering_ratios(det, R, D)
    return dict(roll=d * x[:, 1], steer=d * x[:, 2], steer_torque=d * x[:, 8],
                steering_ratio=xi, slip_front=d * det["slip_f"], slip_rear=d * det["slip_r"],
                normal_load_front=x[:, 4], normal_load_rear=x[:, 5], lateral_accel=V ** 2 / R)


def _solve_chunk_item(item) -> dict:
    return solve_chunk(*item)


def _finish_item(item) -> dict:
    return finish_columns(*item)


def _chunks(n: int) -> list:
    return [c for c in np.array_split(np.arange(n), min(N_CHUNKS, n)) if c.size]


def grid_axis(lo: float, hi: float, n: int, spacing: str = "linear", name: str = "radius",
              unit: str = "m") -> np.ndarray:
    """``n`` grid values from ``lo`` to ``hi`` (both included), ``spacing`` "log" or "linear".

    Raises ValueError (one line, naming ``name`` and ``unit``) unless 0 < lo < hi, both finite,
    and 2 <= n <= :data:`MAX_MAP_POINTS`.
    """
    if spacing not in ("log", "linear"):
        raise ValueError(f"{name} spacing must be 'log' or 'linear', got {spacing!r}")
    if not (isinstance(n, (int, np.integer)) and not isinstance(n, bool)) or n < 2:
        raise ValueError(f"the {name} grid needs a whole number of at least 2 points, got {n!r}")
    if n > MAX_MAP_POINTS:
        raise ValueError(f"the {name} grid has {n} points, more than the map's limit of "
                         f"{MAX_MAP_POINTS:,}")
    lo, hi = float(lo), float(hi)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo < hi):
        raise ValueError(f"the {name} range must satisfy 0 < min < max (finite, {unit}), got "
                         f"{lo:g} to {hi:g} {unit}")
    return np.geomspace(lo, hi, n) if spacing == "log" else np.linspace(lo, hi, n)


def check_grid(values, name: str = "radius", unit: str = "m", min_size: int = 1) -> np.ndarray:
    """The grid ``values`` as a float array, checked.

    ValueError (one line) unless they are finite, positive and strictly increasing, with at
    least ``min_size`` of them.
    """
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"the {name} grid must be a list of numbers [{unit}]") from None
    if a.ndim != 1 or a.size < min_size:
        raise ValueError(f"the {name} grid needs a list of at least {min_size} value"
                         f"{'s' if min_size > 1 else ''} [{unit}]")
    if not np.all(np.isfinite(a)) or a[0] <= 0.0:
        raise ValueError(f"the {name} grid values must be finite and positive [{unit}], got "
                         f"{a.min():g} to {a.max():g}")
    if np.any(np.diff(a) <= 0.0):
        raise ValueError(f"the {name} grid values must increase strictly [{unit}]")
    return a


def limit_kinds(bike: Bike, ideal: bool, max_speed, capped, at_limit) -> tuple:
    """What ends the turns at each radius (:data:`LIMIT_KINDS`), from the turn at the limit."""
    nf, nr = bike.static_loads
    out = []
    for j, v in enumerate(np.asarray(max_speed, dtype=float)):
        roll = at_limit["roll"][j]
        if not np.isfinite(v):
            out.append("none")
        elif capped[j]:
            out.append("above grid")
        elif not np.isfinite(roll):
            out.append("other")
        elif abs(roll) >= ROLL_MAX_RAD - ROLL_LIMIT_BAND_RAD:
            out.append("roll")
        elif min(at_limit["normal_load_front"][j] / nf,
                 at_limit["normal_load_rear"][j] / nr) < LIFT_OFF_SHARE:
            out.append("lift-off")
        else:
            out.append("other" if ideal else "grip")
    return tuple(out)


def compute_map(bike: Bike, radii=None, speeds=None, n_radius: int = DEFAULT_N,
                n_speed: int = DEFAULT_N, turn: str = "left", progress=None, bank: float = 0.0,
                jobs: int = 1, scheduler=None) -> CorneringMap:
    """Solve the steady turn on a grid of radius [m] × speed [m/s].

    By default the radii are log-spaced over 5–300 m and the speeds linear up to 120 km/h,
    as in the seed thesis's contour plots; ``radii`` and ``speeds`` give the grid instead
    (finite, positive, strictly increasing: :func:`check_grid`; :func:`grid_axis` spaces a
    range). A grid of more than :data:`MAX_MAP_POINTS` points is refused (ValueError).
    ``max_speed`` is the grip limit per radius, refined between the grid speeds
    (:func:`limit_speeds`); radii feasible up to the top of the grid keep the top speed, a
    lower bound, and are flagged in ``limit_capped``. ``progress(done, total)`` is called after
    each stage (after each chunk on an executor).

    ``jobs`` > 1 or a Dask ``scheduler`` (address or client) solves the grid points in
    :data:`N_CHUNKS` chunks (:func:`solve_chunk`), then the radii in chunks
    (:func:`finish_columns`), on that executor (:mod:`cornering.common.sweep`). The result is
    the same to the bit as the one-batch solve of ``jobs=1``.
    """
    radius = (grid_axis(*DEFAULT_RADII, n_radius, "log", "radius", "m") if radii is None
              else check_grid(radii, "radius", "m"))
    speed = (grid_axis(*DEFAULT_SPEEDS, n_speed, "linear", "speed", "m/s") if speeds is None
             else check_grid(speeds, "speed", "m/s"))
    nr, ns = radius.size, speed.size
    if nr * ns > MAX_MAP_POINTS:
        raise ValueError(f"a map of {nr} radii × {ns} speeds = {nr * ns:,} points is more than "
                         f"the limit of {MAX_MAP_POINTS:,}")
    R, V = np.tile(radius, ns), np.repeat(speed, nr)
    if jobs == 1 and scheduler is None:
        if progress:
            progress(0, 2)
        pts = solve_chunk(bike, R, V, turn, bank)
        if progress:
            progress(1, 2)
        out = finish_columns(bike, radius, speed, turn, bank, pts["x"], pts["converged"],
                             pts["feasible"])
        if progress:
            progress(2, 2)
    else:
        out = _map_on_executor(bike, radius, speed, R, V, turn, bank, progress, jobs, scheduler)
    vd = VehicleData.from_bike(bike)
    lim = {k: out[f"limit_{k}"] for k in _FIELDS}
    return CorneringMap(bike.name, radius, speed, out["converged"], out["feasible"],
                        out["outside"], max_speed=out["max_speed"],
                        limit_capped=out["limit_capped"],
                        at_limit=lim,
                        slip_max=(vd.tyre_f.slip_max_rad, vd.tyre_r.slip_max_rad),
                        limit_kind=limit_kinds(bike, vd.ideal, out["max_speed"],
                                               out["limit_capped"], lim),
                        **{k: out[k] for k in _FIELDS})


def _map_on_executor(bike, radius, speed, R, V, turn, bank, progress, jobs, scheduler) -> dict:
    """Both stages of :func:`compute_map` in chunks on a :class:`cornering.common.sweep.Sweep`."""
    from ..common.sweep import Sweep
    nr, ns = radius.size, speed.size
    grid, cols = _chunks(R.size), _chunks(nr)
    total = len(grid) + len(cols)

    def step(offset):
        return (lambda done, _n: progress(offset + done, total)) if progress else None
    with Sweep(jobs, scheduler) as sweep:
        parts = sweep.map(_solve_chunk_item, [(bike, R[c], V[c], turn, bank) for c in grid],
                          progress=step(0), label="map chunk")
        pts = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        x = pts["x"].reshape(ns, nr, -1)
        conv = pts["converged"].reshape(ns, nr)
        ok = pts["feasible"].reshape(ns, nr)
        items = [(bike, radius[c], speed, turn, bank, x[:, c].reshape(ns * c.size, -1),
                  conv[:, c].ravel(), ok[:, c].ravel()) for c in cols]
        done = sweep.map(_finish_item, items, progress=step(len(grid)),
                         label="grip-limit chunk")
    return {k: np.concatenate([p[k] for p in done], axis=-1) for k in done[0]}
