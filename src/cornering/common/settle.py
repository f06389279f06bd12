"""Settling detection for the simulated turn: pure functions on sampled histories (no pybullet).

A run is **settled** when its trailing window (default 2 s) is a steady turn on the circle asked
for, judged statistically and on the scale of the turn itself:

* **The path** (absolute, against the target): the mean radius and speed of the rear contact
  within ``radius_error_abs + radius_error_rel·R`` and ``speed_error_abs + speed_error_rel·V``,
  and the mean yaw rate consistent with them, ``|ω̄ r̄ / v̄ − 1| ≤ yaw_consistency_rel`` (on a
  circle yaw rate × radius is the speed; a heading still turning breaks it long before the
  radius error shows at a large radius). Radius and speed must also not drift or spread by more
  than ``path_fraction`` of those limits.
* **Each watched quantity** (roll, steer, steering torque, yaw rate), on the scale ``s`` of
  the cross-validation tolerance at the window's own mean (``abs + rel·|mean|``,
  :data:`cornering.common.compare.TOLERANCES`: what the verdict can resolve at that lean and
  speed). Over the window the samples are fitted with a straight line; the window is steady
  when

  - the **drift**, the fitted change over the window, is at most ``drift_fraction·s``;
  - the **uncertainty of the mean**, the standard error of the window mean from batch means
    of the detrended samples (:data:`BATCHES` blocks, so that an oscillation or a correlated
    jitter counts by its blocks, not by its samples), is at most ``uncertainty_fraction·s``;
  - the **spread**, the detrended standard deviation (the noise floor the run has reached), is
    at most ``spread_fraction·s``: a limit cycle small enough to leave the mean unbiased;
  - the oscillation is **not growing**: the detrended RMS of this window is at most
    ``growth_ratio`` times that of the window before it (when that one exists and the RMS is
    above ``growth_floor·s``, below which it is round-off).

A slow drift shows as drift, a limit cycle as spread (or as drift when it is slower than the
window), a growing oscillation by its growth, a wrong radius by the path; tests feed each of
them to :func:`check_settled` (``tests/test_settle.py``).

It has **failed** when it capsized (|roll| past a limit), diverged (a non-finite value, or the
kinetic energy grew past a multiple of its initial value, or the speed ran away), and it has run
out of time when the duration is reached first. None of these raises: the simulation returns a
result that says which happened.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .compare import TOLERANCES

__all__ = ["SettleThresholds", "Verdict", "WATCHED", "SCALED", "BATCHES", "window_stats",
           "window_statistics", "check_settled", "check_failure"]

#: Quantities whose window decides settling (history keys); ``yaw_rate`` too when recorded.
WATCHED = ("roll", "steer", "steer_torque", "speed", "radius")
#: Watched quantities judged on the scale of their cross-validation tolerance.
SCALED = ("roll", "steer", "steer_torque", "yaw_rate")
#: Blocks of the batch-means estimate of the window mean's standard error.
BATCHES = 8


@dataclass(frozen=True)
class SettleThresholds:
    """Settling and failure thresholds (SI and fractions; see the module docstring).

    Attributes
    ----------
    drift_fraction, uncertainty_fraction, spread_fraction : float
        Largest drift over the window, standard error of the window mean and detrended standard
        deviation of a :data:`SCALED` quantity, as fractions of its tolerance at the window mean.
    growth_ratio : float
        Largest ratio of this window's detrended RMS to the previous window's.
    growth_floor : float
        Detrended RMS (fraction of the tolerance) below which growth is not judged.
    radius_error_abs, radius_error_rel : float
        Largest |mean radius − R| is ``radius_error_abs + radius_error_rel·R`` [m].
    speed_error_abs, speed_error_rel : float
        Largest |mean speed − V| is ``speed_error_abs + speed_error_rel·V`` [m/s].
    path_fraction : float
        Largest drift and detrended standard deviation of radius and speed, as fractions of
        those limits.
    yaw_consistency_rel : float
        Largest |ω̄ r̄ / v̄ − 1| over the window (ω̄ mean yaw rate, r̄ mean radius, v̄ mean speed).
    capsize_roll : float
        |roll| beyond which the run has capsized [rad].
    energy_growth : float
        Kinetic energy over its initial value beyond which the run has diverged.
    speed_growth : float
        Speed over the target beyond which the run has diverged.
    """

    drift_fraction: float = 0.04
    uncertainty_fraction: float = 0.015
    spread_fraction: float = 0.05
    growth_ratio: float = 1.25
    growth_floor: float = 0.002
    radius_error_abs: float = 0.01
    radius_error_rel: float = 2.0e-4
    speed_error_abs: float = 1.0e-3
    speed_error_rel: float = 1.0e-4
    path_fraction: float = 0.5
    yaw_consistency_rel: float = 2.5e-4
    capsize_roll: float = math.radians(75.0)
    energy_growth: float = 4.0
    speed_growth: float = 2.0

    def scale(self, key: str, mean: float) -> float:
        """The scale of a :data:`SCALED` quantity at its window mean: its tolerance there."""
        return TOLERANCES[key].limit(mean)


@dataclass(frozen=True)
class Verdict:
    """Outcome of one check: ``settled`` and a sentence saying why (or why not)."""

    settled: bool
    detail: str


def window_stats(series: dict, start: int, stop: int) -> tuple[dict, dict]:
    """Means and (population) standard deviations of ``series[k][start:stop]`` for every key.

    Parameters
    ----------
    series : dict of str to ndarray
        Sampled histories of equal length.
    start, stop : int
        Sample index range of the window.

    Returns
    -------
    tuple of dict
        ``(means, stds)`` as floats.
    """
    means, stds = {}, {}
    for k, v in series.items():
        w = np.asarray(v[start:stop], dtype=float)
        n = w.size
        if not n:
            means[k] = stds[k] = math.nan
            continue
        with np.errstate(invalid="ignore"):    # an undefined sample gives a NaN, not a warning
            m = float(w.sum()) / n             # np.mean's sum; the dot product is np.std's
            dev = w - m                        # sum of squares to round-off, at a third of
            means[k] = m                       # the cost (this runs every settle check)
            stds[k] = math.sqrt(float(dev.dot(dev)) / n)
    return means, stds


def window_statistics(series: dict, start: int, stop: int, keys=None,
                      before: bool = True) -> dict:
    """Trend statistics of each key over the window ``[start, stop)`` (samples evenly spaced).

    Returns
    -------
    dict of str to dict
        Per key: ``mean``; ``drift``, the change over the window of the fitted straight line
        (slope per sample × samples); ``spread``, the standard deviation about that line;
        ``uncertainty``, the standard error of the mean from :data:`BATCHES` batch means of the
        detrended samples (at least ``spread / sqrt(n)``); ``rms_before``, the detrended RMS of
        the window just before (NaN when the history is shorter, or when ``before`` is False).
        SI units of the key.
    """
    keys = list(series) if keys is None else [k for k in keys if k in series]
    n = stop - start
    out = {}
    if n < 2 or not keys:
        return {k: dict(mean=math.nan, drift=math.nan, spread=math.nan, uncertainty=math.nan,
                        rms_before=math.nan) for k in keys}
    x = np.empty((len(keys), n))
    for i, k in enumerate(keys):
        x[i] = series[k][start:stop]
    tc = np.arange(n) - 0.5 * (n - 1)
    stt = float(tc @ tc)
    with np.errstate(invalid="ignore", over="ignore"):
        mean = x.mean(axis=1)
        slope = (x - mean[:, None]) @ tc / stt
        res = x - mean[:, None] - slope[:, None] * tc
        spread = np.sqrt((res * res).mean(axis=1))
        b = BATCHES if n >= 2 * BATCHES else max(1, n // 2)
        m = n // b
        bm = res[:, n - m * b:].reshape(len(keys), b, m).mean(axis=2)
        se = np.maximum(np.sqrt((bm * bm).sum(axis=1) / (b * max(b - 1, 1))),
                        spread / math.sqrt(n))
        if before and start >= n:
            y = np.empty((len(keys), n))
            for i, k in enumerate(keys):
                y[i] = series[k][start - n:start]
            ym = y.mean(axis=1)
            ys = (y - ym[:, None]) @ tc / stt
            ry = y - ym[:, None] - ys[:, None] * tc
            before = np.sqrt((ry * ry).mean(axis=1))
        else:
            before = np.full(len(keys), math.nan)
    for i, k in enumerate(keys):
        out[k] = dict(mean=float(mean[i]), drift=float(slope[i] * n), spread=float(spread[i]),
                      uncertainty=float(se[i]), rms_before=float(before[i]))
    return out


def check_settled(series: dict, start: int, stop: int, radius: float, speed: float,
                  th: SettleThresholds, full: bool = True) -> Verdict:
    """Say whether the trailing window ``[start, stop)`` is settled on the circle asked for.

    Parameters
    ----------
    series : dict of str to ndarray
        Histories holding at least the :data:`WATCHED` keys (into-turn signs, SI), evenly
        sampled; ``yaw_rate`` is judged too when present.
    start, stop : int
        The window's sample range (the caller sizes it to the trailing window and waits for
        its minimum time). The growth test also reads the window before it when there is one.
    radius, speed : float
        Target radius [m] and speed [m/s] of the rear contact point.
    th : SettleThresholds
        Thresholds.
    full : bool
        Give every reason (True), or return at the first failed path check (the mean radius
        and speed errors, cheap: the step loop's check while a run is far from settled). The
        verdict is the same either way.
    """
    r_lim = th.radius_error_abs + th.radius_error_rel * radius
    v_lim = th.speed_error_abs + th.speed_error_rel * speed
    if not full:
        for k, lim, target in (("radius", r_lim, radius), ("speed", v_lim, speed)):
            w = series[k][start:stop]
            err = float(w.sum()) / len(w) - target
            if not abs(err) <= lim:
                return Verdict(False, f"{k} error {err:+.3g} (limit {lim:.3g})")
    keys = WATCHED + (("yaw_rate",) if "yaw_rate" in series else ())
    # the window before is read only when it can change the verdict (the step loop's check)
    st = window_statistics(series, start, stop, keys, before=full)
    worst = []
    for k, lim, target, unit in (("radius", r_lim, radius, "m"), ("speed", v_lim, speed, "m/s")):
        s = st[k]
        if not abs(s["mean"] - target) <= lim:
            worst.append(f"{k} error {s['mean'] - target:+.3g} {unit} (limit {lim:.3g})")
        for what in ("drift", "spread"):
            if not abs(s[what]) <= th.path_fraction * lim:
                worst.append(f"{what}({k}) = {s[what]:+.3g} {unit} (limit "
                             f"{th.path_fraction * lim:.3g})")
    if worst and not full:
        return Verdict(False, worst[0])
    if "yaw_rate" in st and st["speed"]["mean"] > 0:
        consistency = st["yaw_rate"]["mean"] * st["radius"]["mean"] / st["speed"]["mean"] - 1.0
        if not abs(consistency) <= th.yaw_consistency_rel:
            worst.append(f"yaw rate x radius / speed - 1 = {consistency:+.3g} (limit "
                         f"{th.yaw_consistency_rel:.3g}): the heading is still turning")
    for k in SCALED:
        if worst and not full:
            return Verdict(False, worst[0])
        if k not in st:
            continue
        s = st[k]
        scale = th.scale(k, s["mean"])
        for what, frac in (("drift", th.drift_fraction), ("uncertainty", th.uncertainty_fraction),
                           ("spread", th.spread_fraction)):
            if not abs(s[what]) <= frac * scale:
                worst.append(f"{what}({k}) = {abs(s[what]) / scale:.3g} of its tolerance "
                             f"(limit {frac:g})")
        before = s["rms_before"]
        if (math.isfinite(before) and s["spread"] > th.growth_floor * scale
                and s["spread"] > th.growth_ratio * before):
            worst.append(f"oscillation of {k} growing: RMS {s['spread'] / before:.2f} times "
                         f"the previous window's (limit {th.growth_ratio:g})")
    if not worst and not full:
        return check_settled(series, start, stop, radius, speed, th, full=True)
    if worst:
        return Verdict(False, "; ".join(worst))
    return Verdict(True, "the window is steady on the target circle: path, drift, uncertainty "
                         "of the mean, spread and growth within thresholds")


def check_failure(roll: float, finite: bool, kinetic_energy: float, initial_energy: float,
                  speed: float, target_speed: float,
                  th: SettleThresholds) -> tuple[str, str] | None:
    """Capsize or divergence, or None when neither.

    Parameters
    ----------
    roll : float
        Current roll [rad] (either sign).
    finite : bool
        Whether every sampled quantity is finite.
    kinetic_energy, initial_energy : float
        Current and initial kinetic energy [J].
    speed, target_speed : float
        Current and target speed [m/s].
    th : SettleThresholds
        Thresholds.

    Returns
    -------
    tuple of str or None
        ``(reason, detail)`` with reason "capsized" or "diverged".
    """
    if not finite or not math.isfinite(roll) or not math.isfinite(kinetic_energy):
        return "diverged", "a state or force became non-finite (NaN or infinity)"
    if abs(roll) > th.capsize_roll:
        return "capsized", (f"roll {math.degrees(roll):+.1f} deg is past the capsize limit "
                            f"{math.degrees(th.capsize_roll):.0f} deg")
    if initial_energy > 0.0 and kinetic_energy > th.energy_growth * initial_energy:
        return "diverged", (f"kinetic energy grew to {kinetic_energy / initial_energy:.2f} times "
                            f"its initial value")
    if speed > th.speed_growth * target_speed:
        return "diverged", f"speed {speed:.2f} m/s ran away from the target {target_speed:g} m/s"
    return None
