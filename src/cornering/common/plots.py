"""Figures: cornering-map contours (the seed thesis's figures 4-4 to 4-8) and time histories.

Only this module, ``report`` and ``cli`` touch matplotlib. Every figure is written atomically as
a PNG. Units appear here, at the edge: degrees, km/h.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .report import atomic_save_figure  # noqa: E402

DEG = 180.0 / math.pi
KMH = 3.6


#: |ξ − 1| below which a turn counts as neutral, as in
#: :func:`cornering.bike.steady.steering_class`.
NEUTRAL_BAND = 1e-3
MINUS = "\u2212"
#: Grey of the region above the grip limit, where no steady turn is held.
BEYOND_GRIP_COLOUR = "0.83"


def _signed(v: float, decimals: int) -> str:
    """``v`` with ``decimals`` decimals, a true minus sign, and never "−0"."""
    text = f"{v:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    if float(text) == 0.0:
        text = "0"
    return text.replace("-", MINUS)


def _decimals(levels) -> int:
    """Decimals that tell every pair of neighbouring ``levels`` apart (at most 3)."""
    lv = np.asarray(levels, dtype=float)
    step = np.min(np.diff(lv)) if lv.size > 1 else 1.0
    for dec in range(4):
        if len({_signed(v, dec) for v in lv}) == lv.size and step * 10 ** dec >= 0.999:
            return dec
    return 3


def limit_top(m):
    """Per radius: the grip limit [m/s] where it lies inside the grid, else NaN.

    A capped limit (every grid speed held, :attr:`CorneringMap.limit_capped`) is not a limit and
    is NaN here.
    """
    capped = _capped(m)
    return np.where(np.isfinite(m.max_speed) & ~capped, m.max_speed, np.nan)


def _capped(m):
    c = getattr(m, "limit_capped", None)
    return np.zeros(m.radius.size, dtype=bool) if c is None else np.asarray(c, dtype=bool)


def field_grid(m, z, z_limit=None):
    """A curvilinear grid (X radius [m], Y speed [m/s], Z) whose top follows the grip line.

    Each radius's column keeps the grid speeds below its grip limit; the grid speeds above it
    move onto the limit and take ``z_limit`` there (the value of the turn at the limit), so that
    the filled contours reach the grip line with no gap. Columns without a limit in the grid
    are the plain grid. ``z`` is (n_speed, n_radius), ``z_limit`` (n_radius,).
    """
    X, Y = np.meshgrid(m.radius, m.speed)
    Z = np.array(z, dtype=float)
    if z_limit is None:
        return X, Y, Z
    vlim = limit_top(m)
    z_limit = np.asarray(z_limit, dtype=float)
    use = np.isfinite(vlim) & np.isfinite(z_limit)
    above = (Y >= vlim[None, :]) & use[None, :]
    Y = np.where(above, vlim[None, :], Y)
    Z = np.where(above, z_limit[None, :], Z)
    return X, Y, Z


def _limit_value(m, key, f=1.0):
    lim = getattr(m, "at_limit", None)
    return None if not lim or key not in lim else np.asarray(lim[key], dtype=float) * f


def _data_range(*arrays):
    vals = np.concatenate([np.ravel(a) for a in arrays if a is not None])
    vals = vals[np.isfinite(vals)]
    return (float(vals.min()), float(vals.max())) if vals.size else (0.0, 1.0)


def map_levels(name: str, lo: float, hi: float) -> np.ndarray:
    """Contour levels of map ``name`` that cover the data range [lo, hi] (display units)."""
    from matplotlib.ticker import MaxNLocator
    if name == "steer_angle":
        nice = np.array([-45, -30, -20, -12, -8, -5, -3, -2, -1, -0.5, -0.2, 0, 0.2, 0.5, 1,
                         2, 3, 5, 8, 12, 16, 20, 25, 30, 45, 60, 90], dtype=float)
        if nice[0] <= lo and hi <= nice[-1] and hi > lo:
            i0 = np.nonzero(nice <= lo)[0].max()
            i1 = np.nonzero(nice >= hi)[0].min()
            levels = nice[i0:i1 + 1]
            if levels.size >= 4:
                return levels
    if name == "roll_angle":
        step = 5.0 if hi - lo > 15 else 1.0
        return np.arange(math.floor(lo / step) * step, math.ceil(hi / step) * step + step / 2,
                         step)
    if name == "steer_torque":
        a = max(abs(lo), abs(hi), 1e-3)
        lo, hi = -a, a
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    levels = MaxNLocator(16, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    levels = levels[np.searchsorted(levels, lo, "right") - 1:
                    np.searchsorted(levels, hi, "left") + 1]
    return np.round(levels, 10)


#: Steering-ratio levels ξ, from strong counter-steering through critical (∞) to understeer,
#: drawn in 1/ξ (continuous through the critical line).
XI_LEVELS = (-0.1, -0.2, -0.5, -1.0, -2.0, -5.0, np.inf, 5.0, 3.0, 2.0, 1.5, 1.25, 1.1, 1.0,
             0.9, 0.8, 0.5, 0.2, 0.1)


def _xi_levels(lo: float, hi: float):
    """(levels in 1/ξ, their ξ labels) covering 1/ξ over [lo, hi]."""
    inv = np.array([0.0 if np.isinf(v) else 1.0 / v for v in XI_LEVELS])
    xi = list(XI_LEVELS)
    i0 = np.nonzero(inv <= lo)[0]
    i1 = np.nonzero(inv >= hi)[0]
    a = i0.max() if i0.size else 0
    b = i1.min() if i1.size else inv.size - 1
    levels, labels = list(inv[a:b + 1]), [_xi_text(v) for v in xi[a:b + 1]]
    if lo < levels[0]:                          # beyond ξ = -0.1 or 0.1: one more level
        levels.insert(0, lo)
        labels.insert(0, _xi_text(1.0 / lo))
    if hi > levels[-1]:
        levels.append(hi)
        labels.append(_xi_text(1.0 / hi))
    return np.array(levels), labels


def _xi_colours(levels):
    """Band colours of the steering-ratio map.

    Reds for counter-steering (1/ξ < 0), blues for 1/ξ > 0, darker away from the critical line
    1/ξ = 0, understeer (1/ξ > 1) in green.
    """
    cmap_neg, cmap_pos, cmap_under = (plt.get_cmap("Reds"), plt.get_cmap("Blues"),
                                      plt.get_cmap("Greens"))
    mids = 0.5 * (np.asarray(levels[:-1]) + np.asarray(levels[1:]))
    neg = np.nonzero(mids < 0)[0][::-1]
    pos = np.nonzero((mids > 0) & (mids < 1))[0]
    under = np.nonzero(mids >= 1)[0]
    out = [None] * mids.size
    for group, cmap in ((neg, cmap_neg), (pos, cmap_pos), (under, cmap_under)):
        for k, i in enumerate(group):
            out[i] = cmap(0.15 + 0.7 * (k + 1) / max(len(group), 1))
    return out


def _xi_text(xi: float) -> str:
    if np.isinf(xi):
        return "∞"
    return f"{xi:.4g}".replace("-", MINUS)


def _label_contours(ax, cs, levels, texts=None, avoid=()):
    """Upright contour labels on a light box, placed apart from each other.

    Call after the axes' limits, colour bar and legend are final: labels are placed in display
    coordinates, away from the axes' edges, from each other and from the boxes in ``avoid``
    (display-space Bboxes, e.g. the legend). At most 12 levels are labelled (every other one
    when there are more). Returns the label Text objects.
    """
    levels = np.asarray(levels)
    fmt = (dict(zip(levels, texts)) if texts is not None
           else {lv: _signed(lv, _decimals(levels)) for lv in levels})
    drawn = [(lv, p) for lv, p in zip(cs.levels, cs.get_paths()) if len(p.vertices)]
    if len(drawn) > 12:
        drawn = drawn[::2]
    box = ax.get_window_extent()
    mx, my = 28.0, 14.0
    placed, points, pick = [], [], []
    for b in avoid:
        placed.append(((b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, b))
    for lv, path in drawn:
        xy = ax.transData.transform(path.vertices)
        ok = ((xy[:, 0] > box.x0 + mx) & (xy[:, 0] < box.x1 - mx)
              & (xy[:, 1] > box.y0 + my) & (xy[:, 1] < box.y1 - my))
        if not ok.any():
            continue
        cand = xy[ok]
        score = np.full(len(cand), 150.0)
        for px, py, b in placed:
            if b is not None:       # distance to a box
                dx = np.maximum(np.maximum(b.x0 - cand[:, 0], cand[:, 0] - b.x1), 0.0)
                dy = np.maximum(np.maximum(b.y0 - cand[:, 1], cand[:, 1] - b.y1), 0.0)
                d = np.hypot(dx, dy)
            else:
                d = np.hypot(cand[:, 0] - px, (cand[:, 1] - py) * 2.0)
            score = np.minimum(score, d)
        best = cand[int(np.argmax(score))]
        placed.append((best[0], best[1], None))
        points.append(tuple(ax.transData.inverted().transform(best)))
        pick.append(lv)
    if not pick:
        return []
    labels = ax.clabel(cs, pick, inline=False, fontsize=9, colors="k", manual=points,
                       fmt=lambda v: fmt.get(v, ""))
    for t in labels:
        t.set_rotation(0.0)
        t.set_alpha(1.0)
        t.set_bbox(dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    return labels


def _has_paths(cs) -> bool:
    return any(len(p.vertices) for p in cs.get_paths())


def _map_axes(ax, m, title):
    """Axes of a map: radius (log when it spans a factor 4 or more) × speed [km/h]."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    r0, r1 = float(m.radius[0]), float(m.radius[-1])
    if r1 / r0 >= 4.0:
        ax.set_xscale("log")
        subs = (1.0, 2.0, 5.0)
        n_major = sum(r0 <= k * 10.0 ** e <= r1 for e in range(-3, 7) for k in subs)
        if n_major < 4:
            subs = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0)
        ax.xaxis.set_major_locator(LogLocator(base=10.0, subs=subs))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_locator(LogLocator(base=10.0, subs=np.arange(1.0, 10.0)))
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("Path radius R [m]")
    ax.set_ylabel("Speed V [km/h]")
    ax.set_title(title)
    ax.set_xlim(r0, r1)
    ax.set_ylim(m.speed[0] * KMH, m.speed[-1] * KMH)
    ax.grid(True, which="major", alpha=0.3)
    ax.grid(True, which="minor", alpha=0.1)


def _grip(ax, m):
    """Draw the grip line, the region beyond it and the marks of limits above the grid.

    The grip line only where the limit lies in the grid; the grey region beyond it; marks at
    the top edge where every grid speed is held. Returns legend handles of what was drawn.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    handles = []
    vlim = limit_top(m)
    capped = _capped(m)
    top = m.speed[-1]
    # upper edge of the held turns: the limit, the grid's top (capped), or nothing held
    edge = np.where(np.isfinite(vlim), vlim, np.where(capped, top, m.speed[0]))
    if np.any(edge < top):
        ax.fill_between(m.radius, edge * KMH, top * KMH, color=BEYOND_GRIP_COLOUR, lw=0,
                        zorder=0.5)
        handles.append(Patch(color=BEYOND_GRIP_COLOUR, label="no steady turn held"))
    if np.isfinite(vlim).any():
        kinds = np.array(getattr(m, "limit_kind", ()) or ["grip"] * m.radius.size)
        for kind, style, label in LIMIT_STYLES:
            on = np.isfinite(vlim) & (kinds == kind)
            if not on.any():
                continue
            if kind == "roll":
                lim = getattr(m, "at_limit", None) or {}
                roll = np.abs(np.asarray(lim.get("roll", [np.nan]), dtype=float))
                label = f"roll limit ({np.nanmax(np.where(on, roll, np.nan)) * DEG:.0f}°)"
            # the segment from a radius to the next takes the first one's kind, so that the
            # line stays joined where the kind changes
            on_line = on | (np.roll(on, 1) & np.isfinite(vlim) & (np.arange(on.size) > 0))
            y = np.where(on_line, vlim, np.nan)
            ax.plot(m.radius, y * KMH, color="k", lw=2.2, ls=style, zorder=4,
                    solid_capstyle="butt", gid=f"limit-{kind}",
                    marker="o" if on_line.sum() == 1 else None, ms=3)
            handles.append(Line2D([], [], color="k", lw=2.2, ls=style, label=label))
    if capped.any():
        ax.plot(m.radius[capped], np.full(capped.sum(), top * KMH), ls="none", marker="^",
                ms=5, color="k", clip_on=False, zorder=5, gid="held-above-grid")
        handles.append(Line2D([], [], ls="none", marker="^", ms=5, color="k",
                              label=f"held up to {top * KMH:.0f} km/h (limit above the grid)"))
    return handles


#: The limit line by what ends the turns (:data:`cornering.bike.maps.LIMIT_KINDS`).
LIMIT_STYLES = (("grip", "-", "grip limit"), ("roll", "--", "roll limit (80°)"),
                ("lift-off", "-.", "a wheel lifts off"), ("other", ":", "limit of steady turns"))


def _zero_line(ax, X, Y, Z, colour, style, label, lw=2.0):
    """The zero contour of Z, if Z changes sign; a legend handle if anything was drawn."""
    from matplotlib.lines import Line2D
    if not (np.nanmin(Z) < 0.0 < np.nanmax(Z)):
        return []
    cs = ax.contour(X, Y, Z, levels=[0.0], colors=colour, linewidths=lw, linestyles=style,
                    zorder=3)
    if not _has_paths(cs):
        return []
    return [Line2D([], [], color=colour, lw=lw, ls=style, label=label)]


#: name, field, colour-bar label, colour map, title
MAP_SPECS = (
    ("steer_torque", "steer_torque", 1.0, "Steering torque τ [N·m]", "RdBu_r",
     "steering torque"),
    ("steer_angle", "steer", DEG, "Steer angle δ [deg]", "viridis", "steer angle"),
    ("roll_angle", "roll", DEG, "Roll angle φ [deg]", "magma_r", "roll angle"),
)


def contour_map_figure(m, name: str):
    """One contour map (``steer_torque``, ``steer_angle``, ``roll_angle``) as a Figure."""
    spec = {s[0]: s for s in MAP_SPECS}[name]
    _, key, f, label, cmap, what = spec
    z = getattr(m, key) * f
    z_lim = _limit_value(m, key, f)
    X, Y, Z = field_grid(m, z, z_lim)
    Y = Y * KMH
    fig, ax = plt.subplots(figsize=(8, 5.5), dpi=120)
    handles = _grip(ax, m)
    cs = None
    if np.isfinite(Z).any():
        lo, hi = _data_range(Z)
        levels = map_levels(name, lo, hi)
        cf = ax.contourf(X, Y, Z, levels=levels, cmap=cmap, zorder=1)
        cs = ax.contour(X, Y, Z, levels=levels, colors="k", linewidths=0.4, alpha=0.6,
                        linestyles="solid", zorder=2)
        handles = _zero_line(ax, X, Y, Z, "crimson", "-", f"zero {what}") + handles
        cb = fig.colorbar(cf, ax=ax, ticks=levels)
        cb.ax.set_yticklabels([_signed(v, _decimals(levels)) for v in levels])
        cb.set_label(label)
    else:
        ax.text(0.5, 0.5, "no steady turn held in this grid", transform=ax.transAxes,
                ha="center", va="center")
    _map_axes(ax, m, f"{m.bike}: {what} in steady-state cornering")
    _finish_map(ax, handles, cs, levels if cs is not None else None)
    return fig


def _finish_map(ax, handles, cs, levels, texts=None):
    """Legend (only of what was drawn), then the contour labels clear of it."""
    avoid = []
    if handles:
        leg = ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
        avoid.append(leg.get_window_extent(ax.figure.canvas.get_renderer()))
    if cs is not None:
        _label_contours(ax, cs, levels, texts, avoid)


def steering_ratio_figure(m):
    """The steering-ratio map as a Figure.

    ξ = R_O/R_C jumps from +∞ to −∞ where the steer crosses zero, so the colour field is its
    inverse R_C/R_O (continuous there), labelled in ξ.
    """
    with np.errstate(divide="ignore"):
        inv = 1.0 / m.steering_ratio
        lim = _limit_value(m, "steering_ratio")
        inv_lim = None if lim is None else 1.0 / lim
    X, Y, Z = field_grid(m, inv, inv_lim)
    Y = Y * KMH
    fig, ax = plt.subplots(figsize=(8, 5.5), dpi=120)
    handles = _grip(ax, m)
    cs = levels = texts = None
    if np.isfinite(Z).any():
        lo, hi = _data_range(Z)
        colours = None
        if max(abs(lo - 1.0), abs(hi - 1.0)) <= NEUTRAL_BAND:
            # neutral everywhere (ideal tyres): one band, no contours of rounding noise
            Z = np.where(np.isfinite(Z), 1.0, np.nan)
            levels = np.array([1.0 - NEUTRAL_BAND, 1.0 + NEUTRAL_BAND])
            texts = [_xi_text(1.0 / v) for v in levels]
            colours = [REGION_COLOURS["neutral"]]
            ax.text(0.5, 0.5, f"neutral everywhere: |ξ − 1| ≤ {NEUTRAL_BAND:g}",
                    transform=ax.transAxes, ha="center", va="center", zorder=6,
                    bbox=dict(fc="white", ec="none", alpha=0.8))
        else:
            levels, texts = _xi_levels(lo, hi)
        cf = ax.contourf(X, Y, Z, levels=levels, colors=colours or _xi_colours(levels),
                         zorder=1)
        cs = ax.contour(X, Y, Z, levels=levels, colors="k", linewidths=0.4,
                        linestyles="solid", zorder=2)
        sx, sy, sz = field_grid(m, m.steer, _limit_value(m, "steer"))
        handles = _zero_line(ax, sx, sy * KMH, sz, "darkgreen", "--",
                             "zero steer (ξ = ∞, critical)") + handles
        if np.nanmax(np.abs(Z - 1.0)) > NEUTRAL_BAND:
            handles = _zero_line(ax, X, Y, Z - 1.0, "k", "-", "neutral (ξ = 1)") + handles
        cb = fig.colorbar(cf, ax=ax, ticks=levels)
        cb.ax.set_yticklabels(texts)
        cb.set_label("Steering ratio ξ = R_O / R_C [–]")
    _map_axes(ax, m, f"{m.bike}: steering ratio in steady-state cornering")
    _finish_map(ax, handles, cs, levels, texts)
    fig.text(0.01, 0.005, "ξ > 1 oversteer, ξ = 1 neutral, 0 < ξ < 1 understeer, ξ = ∞ "
             "critical (zero steer), ξ < 0 counter-steering", fontsize=8, color="0.3",
             ha="left", va="bottom")
    return fig


#: Regions of the combined map: (key, colour, legend label).
REGIONS = (
    ("oversteer_neg", "#ffe3c2", "oversteer, τ < 0"),
    ("oversteer_pos", "#ffc4c4", "oversteer, τ > 0"),
    ("neutral", "#fff3c4", "neutral (ξ = 1)"),
    ("understeer", "#cfe8ff", "understeer (0 < ξ < 1)"),
    ("counter", "#d9f2d0", "counter-steering (δ < 0)"),
)
REGION_COLOURS = {k: c for k, c, _ in REGIONS}


def map_regions(m) -> dict:
    """Boolean (n_speed, n_radius) masks of the held grid turns in each of :data:`REGIONS`.

    The same rules as the drawn regions: counter-steering where δ < 0, else understeer where
    1/ξ > 1 + :data:`NEUTRAL_BAND`, neutral within the band, else oversteer by the sign of τ.
    """
    feas = np.asarray(m.feasible, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / m.steering_ratio
    counter = feas & (m.steer < 0)
    under = feas & ~counter & (inv > 1.0 + NEUTRAL_BAND)
    neutral = feas & ~counter & (np.abs(inv - 1.0) <= NEUTRAL_BAND)
    over = feas & ~counter & ~under & ~neutral
    return dict(oversteer_neg=over & (m.steer_torque < 0), oversteer_pos=over &
                (m.steer_torque >= 0), neutral=neutral, understeer=under, counter=counter)


def limit_regions(m) -> dict:
    """The region masks of :func:`map_regions` for the turns at the grip limit (n_radius,)."""
    lim = getattr(m, "at_limit", None)
    if not lim:
        return {k: np.zeros(m.radius.size, dtype=bool) for k, *_ in REGIONS}
    from types import SimpleNamespace
    ok = np.isfinite(limit_top(m)) & np.isfinite(lim["steer"])
    one = SimpleNamespace(feasible=ok[None, :], steer=lim["steer"][None, :],
                          steer_torque=lim["steer_torque"][None, :],
                          steering_ratio=lim["steering_ratio"][None, :])
    return {k: v[0] for k, v in map_regions(one).items()}


def combined_map_figure(m):
    """The thesis's combined map as a Figure.

    Regions, zero-torque, zero-steer (ξ = ∞), ξ = 1 and grip lines. Only what is drawn has a
    legend entry.
    """
    from matplotlib.patches import Patch
    fig, ax = plt.subplots(figsize=(8.5, 6), dpi=120)
    grip = _grip(ax, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / m.steering_ratio
        lim = _limit_value(m, "steering_ratio")
        inv_lim = None if lim is None else 1.0 / lim
    X, Y, TAU = field_grid(m, m.steer_torque, _limit_value(m, "steer_torque"))
    Y = Y * KMH
    _, _, STEER = field_grid(m, m.steer, _limit_value(m, "steer"))
    _, _, INV = field_grid(m, inv, inv_lim)
    colours = {k: c for k, c, _ in REGIONS}
    regions = []
    if np.isfinite(TAU).any():
        big = 1e30
        held = np.where(np.isfinite(TAU) & np.isfinite(INV) & np.isfinite(STEER), 1.0, np.nan)
        # layered: each layer paints over the one before it (the precedence of map_regions)
        layers = [("oversteer_neg", held, (0.5, 1.5)),
                  ("oversteer_pos", np.where(held == 1, TAU, np.nan), (0.0, big)),
                  ("neutral", np.where(held == 1, INV, np.nan),
                   (1.0 - NEUTRAL_BAND, 1.0 + NEUTRAL_BAND)),
                  ("understeer", np.where(held == 1, INV, np.nan), (1.0 + NEUTRAL_BAND, big)),
                  ("counter", np.where(held == 1, STEER, np.nan), (-big, 0.0))]
        present = {k for k, mask in map_regions(m).items() if mask.any()}
        present |= {k for k, v in limit_regions(m).items() if v.any()}
        for key, Z, (a, b) in layers:
            if key not in present:
                continue
            cs = ax.contourf(X, Y, Z, levels=[a, b], colors=[colours[key]], zorder=1)
            if _has_paths(cs):
                regions.append(key)
    lines = []
    lines += _zero_line(ax, X, Y, TAU, "crimson", "-", "zero steering torque", 2.2)
    lines += _zero_line(ax, X, Y, STEER, "darkgreen", "--", "zero steer (ξ = ∞, critical)",
                        2.2)
    if np.nanmax(np.abs(INV - 1.0)) > NEUTRAL_BAND:
        lines += _zero_line(ax, X, Y, INV - 1.0, "navy", ":", "neutral (ξ = 1)", 1.6)
    sf, sr = getattr(m, "slip_max", (np.inf, np.inf))
    if np.isfinite(sf) or np.isfinite(sr):
        _, _, SF = field_grid(m, np.abs(m.slip_front) / sf, _abs(_limit_value(m, "slip_front"),
                                                                 sf))
        _, _, SR = field_grid(m, np.abs(m.slip_rear) / sr, _abs(_limit_value(m, "slip_rear"),
                                                                sr))
        excess = np.fmax(SF, SR)
        if np.nanmax(excess) > 1.0:
            cs = ax.contourf(X, Y, excess, levels=[1.0, max(np.nanmax(excess), 1.0) + 1.0],
                             colors="none", hatches=["////"], zorder=2)
            if _has_paths(cs):
                lines.append(Patch(facecolor="none", edgecolor="k", hatch="////",
                                   label="slip beyond λ_max (outside tyre data)"))
    handles = lines + grip + [Patch(color=c, label=lab) for k, c, lab in REGIONS
                              if k in regions]
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    _map_axes(ax, m, f"{m.bike}: steady-state cornering characteristics")
    return fig


def _abs(a, scale):
    return None if a is None else np.abs(a) / scale


def map_figures(m, outdir) -> list:
    """Write the map PNGs into ``outdir``; returns the paths written."""
    from pathlib import Path
    outdir = Path(outdir)
    figures = [(name, lambda name=name: contour_map_figure(m, name)) for name, *_ in MAP_SPECS]
    figures += [("steering_ratio", lambda: steering_ratio_figure(m)),
                ("combined", lambda: combined_map_figure(m))]
    paths = []
    for name, build in figures:
        fig = build()
        p = outdir / f"{name}.png"
        try:
            atomic_save_figure(fig, p, bbox_inches="tight")
        finally:
            plt.close(fig)
        paths.append(p)
    return paths


def combined_figure(m, path):
    """Write the combined map (:func:`combined_map_figure`) to ``path``."""
    fig = combined_map_figure(m)
    try:
        atomic_save_figure(fig, path, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path


#: Panels of the settling plot: history key, label, factor from SI.
HISTORY_PANELS = (("roll", "Roll φ [deg]", DEG), ("steer", "Steer δ [deg]", DEG),
                  ("steer_torque", "Steering torque τ [N·m]", 1.0),
                  ("speed", "Speed V [m/s]", 1.0), ("radius", "Radius R [m]", 1.0))
#: The radius panel shows at most this factor either side of the target radius.
RADIUS_PANEL_SPAN = 1.5
#: The error panel's y axis is linear within ± this many tolerances, logarithmic beyond.
ERROR_PANEL_LINEAR = 1.0


def history_plot(history: dict, analytic: dict | None, title: str = "",
                 tolerances: dict | None = None, settle_time: float | None = None,
                 window: float | None = None, state: dict | None = None):
    """The settling history as a Figure (see :func:`history_figure`)."""
    from .report import QUANTITIES
    labels = {k: lab for k, _, _, lab in QUANTITIES}
    t = np.asarray(history["t"], dtype=float)
    analytic = analytic or {}
    tolerances = {k: v for k, v in (tolerances or {}).items()
                  if v is not None and np.isfinite(v) and v > 0}
    errors = [k for k in tolerances if k in history and analytic.get(k) is not None]
    n = len(HISTORY_PANELS) + bool(errors)
    fig, axes = plt.subplots(n, 1, figsize=(10, 2.0 * n + 1.2), dpi=110, sharex=True,
                             gridspec_kw=dict(height_ratios=[1] * len(HISTORY_PANELS)
                                              + [1.6] * bool(errors)))
    t_end = float(t[-1]) if t.size else 0.0
    win = (max(t_end - window, float(t[0])), t_end) if window and t.size else None

    def mark(ax, first):
        if win is not None:
            ax.axvspan(*win, color="0.85", alpha=0.6, lw=0, zorder=0,
                       label=f"averaging window ({window:g} s)" if first else None)
        if settle_time is not None:
            ax.axvline(settle_time, color="tab:green", lw=1.4, zorder=3, gid="settle-time",
                       label=f"settled at {settle_time:.2f} s" if first else None)

    for i, (ax, (key, label, f)) in enumerate(zip(axes, HISTORY_PANELS)):
        mark(ax, i == 0)
        a = analytic.get(key)
        if a is not None and key in tolerances:
            ax.axhspan((a - tolerances[key]) * f, (a + tolerances[key]) * f, color="tab:red",
                       alpha=0.18, lw=0, zorder=1, gid=f"band-{key}",
                       label="solver ± tolerance" if i == 0 else None)
        if key in history:
            ax.plot(t, np.asarray(history[key], dtype=float) * f, lw=1.2, color="tab:blue",
                    zorder=2, label="simulation" if i == 0 else None)
        if a is not None:
            ax.axhline(a * f, color="crimson", ls="--", lw=1.1, zorder=2,
                       label="solver" if i == 0 else None)
        if key == "radius" and a is not None and key in history and a > 0:
            # the path's radius is huge while the bike runs nearly straight (an upright
            # start): keep the axis on the target's neighbourhood and say so
            r = np.asarray(history[key], dtype=float)
            r = r[np.isfinite(r)]
            lo, hi = (min(r.min(), a), max(r.max(), a)) if r.size else (a, a)
            top, bottom = RADIUS_PANEL_SPAN * a, a / RADIUS_PANEL_SPAN
            if hi > top or lo < bottom:
                lo, hi = max(lo, bottom), min(hi, top)
                pad = 0.08 * max(hi - lo, 1e-6 * a)
                ax.set_ylim(lo - pad, hi + pad)
                label = (f"{label}\n(clipped to R/{RADIUS_PANEL_SPAN:g}"
                         f"–{RADIUS_PANEL_SPAN:g}R)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    if errors:
        ax = axes[-1]
        mark(ax, False)
        ax.axhspan(-1.0, 1.0, color="tab:green", alpha=0.15, lw=0, zorder=1, gid="band-error",
                   label="within tolerance")
        cmap = plt.get_cmap("tab20")
        for i, k in enumerate(errors):
            e = (np.asarray(history[k], dtype=float) - analytic[k]) / tolerances[k]
            c = cmap(i / max(len(errors) - 1, 1))
            ax.plot(t, e, lw=1.0, color=c, label=labels.get(k, k), gid=f"error-{k}", zorder=2)
            if state and state.get(k) is not None and win is not None:
                ax.plot([0.5 * (win[0] + win[1])], [(state[k] - analytic[k]) / tolerances[k]],
                        "o", ms=4, color=c, zorder=4)
        ax.set_yscale("symlog", linthresh=ERROR_PANEL_LINEAR)
        from matplotlib.ticker import FuncFormatter
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: _signed(v, 0)))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel("(sim − solver) / tolerance [–]")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False,
                  title="dots: window means", title_fontsize=7)
        ax.grid(alpha=0.3, which="major")
    axes[-1].set_xlabel("Time t [s]")
    if t.size:
        span = max(t_end - float(t[0]), 1e-9)
        axes[-1].set_xlim(float(t[0]), t_end + 0.03 * span)   # room for the settle mark
    if settle_time is not None:
        axes[0].annotate(f"settled\n{settle_time:.2f} s", (settle_time, 1.0),
                         xycoords=("data", "axes fraction"), xytext=(-4, -4),
                         textcoords="offset points", ha="right", va="top", fontsize=8,
                         color="tab:green")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def history_figure(history: dict, analytic: dict | None, path, title: str = "",
                   tolerances: dict | None = None, settle_time: float | None = None,
                   window: float | None = None, state: dict | None = None):
    """Write the settling history: roll, steer, steering torque, speed, radius and the errors.

    Parameters
    ----------
    history : dict of array
        ``t`` [s] and the simulation's series (SI, into-turn signs).
    analytic : dict, optional
        The solver's values (SI), drawn dashed.
    path : str or Path
        Output PNG (written atomically).
    title : str
        Figure title.
    tolerances : dict, optional
        Allowed error of each compared quantity (SI). Each panel then shows the band
        solver ± tolerance, and a last panel shows (sim − solver) / tolerance over time for
        every quantity with a tolerance, with the band ±1 (linear within ±1, logarithmic
        beyond).
    settle_time : float, optional
        Time the run settled [s], marked in every panel.
    window : float, optional
        Length of the averaging window at the end of the run [s], shaded.
    state : dict, optional
        The window means (SI), dotted in the error panel.
    """
    fig = history_plot(history, analytic, title, tolerances, settle_time, window, state)
    try:
        atomic_save_figure(fig, path, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path


def study_figure(curves, path, title: str):
    """Roll, steer and steering torque against speed, one line per variant, side by side."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), dpi=110)
    panels = [("roll", "Roll angle [deg]", DEG), ("steer", "Steer angle [deg]", DEG),
              ("steer_torque", "Steering torque [N·m]", 1.0)]
    for ax, (key, label, f) in zip(axes, panels):
        for c in curves:
            ax.plot(c.speed * KMH, getattr(c, key) * f, lw=1.8, label=c.label)
        ax.set_xlabel("Velocity [km/h]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if key == "steer_torque":
            ax.axhline(0.0, color="k", lw=0.8)
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle(title)
    fig.tight_layout()
    atomic_save_figure(fig, path)
    plt.close(fig)
    return path


def error_pairs(rows: list) -> list:
    """Public names ``X`` that have both an ``error_X`` and a ``tolerance_X`` column.

    In the rows' column order: every compared quantity, whatever added it. A quantity no row
    has a value of (the modes' columns of a sweep without stability scenarios) is left out,
    unless no quantity has one (every scenario failed: the strips then count them).
    """
    seen = {}
    for r in rows:
        for k in r:
            if k.startswith("error_") and f"tolerance_{k[6:]}" in r:
                seen.setdefault(k[6:], None)
    valued = [n for n in seen if any(_ratio(r, n) is not None for r in rows)]
    return valued or list(seen)


#: Unit suffixes of public column names, and how a label shows them.
_UNIT_SUFFIXES = (("_radps", "rad/s"), ("_mps", "m/s"), ("_1ps", "1/s"), ("_hz", "Hz"),
                  ("_deg", "deg"), ("_Nm", "N·m"), ("_N", "N"), ("_m", "m"))


def _quantity_label(name: str) -> str:
    from .report import QUANTITIES
    known = {n: lab for _, n, _, lab in QUANTITIES}
    if name in known:
        return known[name]
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return f"{name[:-len(suffix)].replace('_', ' ')} [{unit}]"
    return name.replace("_", " ")


def _ratio(r, name):
    e, t = r.get(f"error_{name}"), r.get(f"tolerance_{name}")
    if e is None or t is None or not t or not (np.isfinite(e) and np.isfinite(t)):
        return None
    return e / t


BIKE_MARKERS = "osD^vP*Xh<>p"


def _ratio_axis(ax, values, axis: str = "x") -> None:
    """A symmetric-log axis for error / tolerance that resolves the errors there are.

    Logarithmic from the smallest errors (a power of ten below their 5th percentile, at least
    1e-6) out to the largest and past ±1 on both sides, linear within that smallest value: an
    error of a thousandth of its tolerance is as readable as one of ten tolerances.
    """
    from matplotlib.ticker import FuncFormatter, SymmetricalLogLocator
    v = np.abs(np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float))
    nz = v[v > 0]
    small = float(np.percentile(nz, 5)) if nz.size else 0.1
    thresh = 10.0 ** math.floor(math.log10(min(max(small, 1e-6), 0.1)))
    big = max(float(v.max()) if v.size else 1.0, 1.0)
    lim = 10.0 ** math.ceil(math.log10(big * 1.5))
    scale = dict(linthresh=thresh, linscale=0.5)
    if axis == "x":
        ax.set_xscale("symlog", **scale)
        ax.set_xlim(-lim, lim)
        sub = ax.xaxis
    else:
        ax.set_yscale("symlog", **scale)
        ax.set_ylim(-lim, lim)
        sub = ax.yaxis
    sub.set_major_locator(SymmetricalLogLocator(base=10.0, linthresh=thresh))
    sub.set_major_formatter(FuncFormatter(lambda x, _: _ratio_text(x)))


def _ratio_text(x: float) -> str:
    if x == 0:
        return "0"
    e = math.log10(abs(x))
    text = f"{abs(x):g}" if -3 <= e <= 3 else f"1e{round(e)}"
    return (MINUS if x < 0 else "") + text


def bike_styles(rows: list) -> dict:
    """{bike: (colour, marker)}, in the order the bikes first appear."""
    bikes = list(dict.fromkeys(str(r.get("bike", "")) for r in rows))
    cmap = plt.get_cmap("tab10")
    return {b: (cmap(i % 10), BIKE_MARKERS[i % len(BIKE_MARKERS)]) for i, b in enumerate(bikes)}


#: Scenarios outside their tolerance named in the strips (the worst ones).
STRIP_NAMES = 12


def error_strips_figure(rows: list, names: list | None = None, title: str = ""):
    """Error over tolerance, one strip per quantity, one point per scenario, bikes told apart.

    ``rows`` are settled-state CSV rows (public names); ``names`` the quantities (default:
    :func:`error_pairs`). x is (sim − solver) / tolerance: linear within ±1 (the band where a
    quantity passes), logarithmic beyond. Scenarios that did not settle are hollow (their last
    window), those without a value (failed) counted at the right of their strip, and the worst
    points outside the tolerance are named.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    names = list(names) if names is not None else error_pairs(rows)
    styles = bike_styles(rows)
    nb = max(len(styles), 1)
    fig, ax = plt.subplots(figsize=(11, 0.5 * max(len(names), 1) + 1.8), dpi=110)
    ax.axvspan(-1.0, 1.0, color="tab:green", alpha=0.13, lw=0, zorder=0)
    for x in (-1.0, 1.0):
        ax.axvline(x, color="tab:green", lw=0.9, ls="--", zorder=1)
    ax.axvline(0.0, color="k", lw=0.6, zorder=1)
    every, outside = [], []
    for i, name in enumerate(names):
        y0 = len(names) - 1 - i
        missing = 0
        for k, (bike, (colour, marker)) in enumerate(styles.items()):
            pts = {True: [], False: []}         # settled or not: filled or hollow markers
            for r in rows:
                if str(r.get("bike", "")) != bike:
                    continue
                v = _ratio(r, name)
                if v is None:
                    missing += 1
                    continue
                pts[r.get("settled", True) is not False].append(v)
                if abs(v) > 1.0:
                    outside.append((abs(v), v, r.get("scenario", ""), y0))
            y = y0 + (k - (nb - 1) / 2) * min(0.6 / nb, 0.15)
            for settled, xs in pts.items():
                if not xs:
                    continue
                ax.scatter(xs, np.full(len(xs), y), s=30, marker=marker, zorder=3,
                           facecolors=colour if settled else "none",
                           edgecolors="k" if settled else colour,
                           linewidths=0.4 if settled else 1.2,
                           gid=f"strip-{name}-{bike}" + ("" if settled else "-unsettled"))
                every += xs
        if missing:
            ax.annotate(f"{missing} without a value", (1.0, y0), xycoords=("axes fraction",
                        "data"), xytext=(4, 0), textcoords="offset points", va="center",
                        fontsize=7, color="0.4")
        if i % 2:
            ax.axhspan(y0 - 0.5, y0 + 0.5, color="0.5", alpha=0.06, lw=0, zorder=0)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels([_quantity_label(n) for n in reversed(names)])
    ax.set_ylim(-0.6, len(names) - 0.4)
    _ratio_axis(ax, every, "x")
    ax.set_xlabel(f"(simulation − solver) / tolerance [–]   (|·| ≤ 1 passes; logarithmic "
                  f"beyond ±{_ratio_text(ax.xaxis.get_transform().linthresh)})")
    ax.grid(axis="x", alpha=0.3)
    # the scenarios outside their tolerance, by name (the worst first, at most a dozen)
    per_strip: dict = {}
    for _, v, scen, y0 in sorted(outside, key=lambda o: o[0], reverse=True)[:STRIP_NAMES]:
        k = per_strip.setdefault(y0, 0)
        per_strip[y0] += 1
        dy = (8 + 8 * (k // 2)) * (1 if k % 2 == 0 else -1)     # above, below, further...
        ax.annotate(scen, (v, y0), xytext=(0, dy), textcoords="offset points", ha="center",
                    va="bottom" if dy > 0 else "top", fontsize=6.5, color="firebrick",
                    zorder=5)
    handles = [Line2D([], [], ls="none", marker=mk, color=c, markeredgecolor="k",
                      markeredgewidth=0.4, ms=6, label=b) for b, (c, mk) in styles.items()]
    if any(r.get("settled", True) is False and any(_ratio(r, n) is not None for n in names)
           for r in rows):
        handles.append(Line2D([], [], ls="none", marker="o", markerfacecolor="none",
                              markeredgecolor="0.3", markeredgewidth=1.2, ms=6,
                              label="hollow: not settled (last window)"))
    handles.append(Patch(color="tab:green", alpha=0.25, label="within tolerance"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.12, 1.0), fontsize=8,
              frameon=False, title="bike", title_fontsize=8)
    ax.set_title(title or "Simulation against solver, per quantity, in units of its tolerance")
    fig.tight_layout()
    return fig


def error_vs_accel_figure(rows: list, names: list | None = None):
    """Error over tolerance against the lateral acceleration V²/R, one marker per quantity."""
    names = list(names) if names is not None else error_pairs(rows)
    fig, ax = plt.subplots(figsize=(10, 6), dpi=110)
    markers = "os^vD<>pP*hX"
    cmap = plt.get_cmap("tab20")
    every = []
    for i, name in enumerate(names):
        xs, ys = [], []
        for r in rows:
            v = _ratio(r, name)
            a = r.get("solver_lateral_accel_mps2")
            if v is None or a is None:
                continue
            xs.append(a)
            ys.append(v)
        if xs:
            every += ys
            ax.scatter(xs, ys, marker=markers[i % len(markers)], s=26,
                       label=_quantity_label(name),
                       color=cmap(i / max(len(names) - 1, 1)), zorder=3)
    ax.axhspan(-1, 1, color="tab:green", alpha=0.1, lw=0)
    ax.axhline(1, color="tab:green", lw=0.9, ls="--")
    ax.axhline(-1, color="tab:green", lw=0.9, ls="--")
    _ratio_axis(ax, every, "y")
    ax.set_xlabel("Lateral acceleration V²/R (solver) [m/s²]")
    ax.set_ylabel("(simulation − solver) / tolerance [–]")
    ax.set_title("Error over tolerance against lateral acceleration (|·| ≤ 1 passes)")
    ax.grid(alpha=0.3)
    if names:
        ax.legend(fontsize=7, ncol=1, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  frameon=False)
    fig.tight_layout()
    return fig


def save_figure(fig, path):
    """Write ``fig`` to ``path`` atomically and close it; returns the path."""
    try:
        atomic_save_figure(fig, path, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path


def figure_png(fig, dpi: int = 100) -> bytes:
    """The PNG bytes of ``fig`` (left open)."""
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


def validation_figures(rows: list, outdir) -> list:
    """Write ``error_strips.png`` and ``error_vs_lateral_accel.png`` into ``outdir``.

    ``rows`` are settled-state CSV rows (public names); every ``error_X``/``tolerance_X`` pair
    is plotted.
    """
    from pathlib import Path
    outdir = Path(outdir)
    return [save_figure(error_strips_figure(rows), outdir / "error_strips.png"),
            save_figure(error_vs_accel_figure(rows), outdir / "error_vs_lateral_accel.png")]


def benchmark_figure(cmp, path, critical_speeds=()):
    """The benchmark bicycle: solver (dots) against the linear theory (lines) over speed."""
    v = cmp.speed
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for ax, key, label, unit, scale in (
            (axes[0], "roll", "roll angle", "deg", DEG),
            (axes[1], "steer_torque", "steering torque", "N·m", 1.0)):
        ax.plot(v, cmp.linear[key] * scale, color="tab:blue", lw=2, label="linear theory "
                "(g K0 + v² K2) q = (0, T)")
        ax.plot(v, cmp.solver[key] * scale, "o", ms=4, color="tab:red",
                label=f"nonlinear solver, {cmp.tyre_model} tyres")
        ax.set_xlabel("speed [m/s]")
        ax.set_ylabel(f"{label} [{unit}]")
        ax.set_title(f"{label}, steady turn of radius {cmp.radius:g} m")
    axes[1].axhline(0.0, color="0.5", lw=0.8)
    rel = {k: np.abs(cmp.solver[k] / cmp.linear[k] - 1.0) for k in ("roll", "steer")}
    axes[2].semilogy(v, rel["roll"], "o-", ms=3, label="roll")
    axes[2].semilogy(v, rel["steer"], "s-", ms=3, label="steer")
    t_scale = np.max(np.abs(cmp.linear["steer_torque"]))
    axes[2].semilogy(v, np.abs(cmp.solver["steer_torque"] - cmp.linear["steer_torque"])
                     / t_scale, "^-", ms=3, label="torque error / max |T|")
    axes[2].set_xlabel("speed [m/s]")
    axes[2].set_ylabel("relative difference")
    axes[2].set_title("solver against linear theory")
    for ax in axes:
        for i, (name, vc) in enumerate(sorted(critical_speeds, key=lambda m: m[1])):
            ax.axvline(vc, color="0.6", ls="--", lw=0.9)
            # staggered, so that two close speeds (weave and capsize) stay legible
            ax.text(vc, 0.98 - 0.11 * i, f" {name} {vc:.2f} m/s",
                    transform=ax.get_xaxis_transform(), va="top", fontsize=8, color="0.3",
                    bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.5))
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8, loc="lower right" if ax is not axes[2] else "upper left")
    who = getattr(cmp, "bike", "Whipple benchmark bicycle")
    fig.suptitle(f"{who}: steady turns against the linear theory of Meijaard et al. (2007)",
                 fontsize=12)
    fig.tight_layout()
    atomic_save_figure(fig, path)
    plt.close(fig)
    return path


def torque_sensitivity_figure(base, variants, path, band: float = 0.5, base_label: str = "",
                              title: str = ""):
    """The zero-steering-torque line with its sensitivity, on the radius × speed map.

    ``base`` is a cornering map (:class:`cornering.bike.maps.CorneringMap`); the figure shades
    where its steering torque lies within ±``band`` [N·m] (the line's width for a torque
    resolution of ``band``), draws its zero line (labelled ``base_label``), faint torque
    contours for scale, its zero-steer line and grip limit, and the zero-torque line of each
    ``(label, map)`` in ``variants`` (the same bike with one parameter changed).
    """
    X, Y = np.meshgrid(base.radius, base.speed * KMH)
    tau = base.steer_torque
    fig, ax = plt.subplots(figsize=(8.5, 6), dpi=120)
    handles = []
    if np.nanmin(tau) < band and np.nanmax(tau) > -band:
        ax.contourf(X, Y, tau, levels=[-band, band], colors=["#f4a3a3"], alpha=0.55)
        handles.append(plt.matplotlib.patches.Patch(
            color="#f4a3a3", alpha=0.55, label=f"|τ| ≤ {band:g} N·m"))
    scale_levels = [lv for lv in (-10, -5, -2, -1, 1, 2, 5, 10)
                    if np.nanmin(tau) < lv < np.nanmax(tau)]
    if scale_levels:
        cs = ax.contour(X, Y, tau, levels=scale_levels, colors="0.55", linewidths=0.6)
        ax.clabel(cs, fmt="%g N·m", fontsize=7)
        handles.append(plt.Line2D([], [], color="0.55", lw=0.6, label="steering torque τ"))
    if np.nanmin(tau) < 0 < np.nanmax(tau):
        ax.contour(X, Y, tau, levels=[0.0], colors="crimson", linewidths=2.4)
        handles.append(plt.Line2D([], [], color="crimson", lw=2.4,
                                  label=f"τ = 0{', ' + base_label if base_label else ''}"))
    styles = [("tab:blue", "--"), ("darkorange", "-."), ("tab:purple", ":"), ("0.3", "--")]
    for (label, m), (color, ls) in zip(variants, styles):
        z = m.steer_torque
        if np.nanmin(z) < 0 < np.nanmax(z):
            Xm, Ym = np.meshgrid(m.radius, m.speed * KMH)
            ax.contour(Xm, Ym, z, levels=[0.0], colors=color, linewidths=1.8, linestyles=ls)
            handles.append(plt.Line2D([], [], color=color, lw=1.8, ls=ls,
                                      label=f"τ = 0, {label}"))
    steer = base.steer
    if np.nanmin(steer) < 0 < np.nanmax(steer):
        ax.contour(X, Y, steer, levels=[0.0], colors="darkgreen", linewidths=1.4,
                   linestyles=[(0, (6, 3))])
        handles.append(plt.Line2D([], [], color="darkgreen", lw=1.4, ls=(0, (6, 3)),
                                  label="zero steer (ξ infinite)"))
    handles += _grip(ax, base)       # the limit only where it lies in the grid
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    _map_axes(ax, base, title or f"{base.bike}: zero steering torque and its sensitivity")
    atomic_save_figure(fig, path, bbox_inches="tight")
    plt.close(fig)
    return path
