"""Text, tables and figures of the car's steady turns (units at this edge: deg, mm, N, g).

* :func:`format_turn`: the solver's turn (``solve --car``);
* :func:`format_outcome`: the settled simulation beside the solver, each quantity's error and
  tolerance and its budget, and the textbook formulas (``simulate --car``);
* :func:`textbook_rows` and :func:`textbook_figure`: the seed's formulas against the solver and
  the simulation (load transfer, roll, steer);
* :func:`map_figures`, :func:`map_rows`: ``map --car``;
* :func:`summary_markdown`: ``validate``'s ``car_turns.md``.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .turns import PARTS, QUANTITIES  # noqa: E402

__all__ = ["format_turn", "format_outcome", "textbook_rows", "textbook_figure", "map_rows",
           "map_figures", "summary_markdown", "turn_record", "TEXTBOOK_COLUMNS",
           "MAP_COLUMNS"]

DEG = 180.0 / math.pi
WHEELS = ("FL", "FR", "RL", "RR")


def _f(x, nd=3):
    return "nan" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


def format_turn(res, wheelbase: float, textbook: dict | None = None) -> str:
    """The solver's turn as a readable table (with the seed's formulas beside it, if given)."""
    if not res.ok:
        return res.message
    L = []
    L.append(f"{res.car}: steady {res.turn} turn, R = {res.radius:g} m, V = {res.speed:.3f} m/s "
             f"({res.speed * 3.6:.1f} km/h), a_y = {res.lateral_accel_g:.3f} g "
             f"(solver: {res.iterations} Newton iterations, residual {res.residual:.1e})")
    L.append(f"  roll {res.roll * DEG:+.3f} deg (toward the outside), pitch "
             f"{res.pitch * DEG:+.3f} deg (nose down), body slip {res.body_slip * DEG:+.3f} deg")
    L.append(f"  steer {res.steer * DEG:.3f} deg road wheels (left {res.steer_wheels[0] * DEG:.3f}"
             f", right {res.steer_wheels[1] * DEG:.3f}), steering wheel "
             f"{res.steering_wheel * DEG:.1f} deg, rack {res.rack * 1e3:+.2f} mm")
    K = res.understeer_gradient(wheelbase)
    L.append(f"  understeer gradient K = {K * DEG:+.3f} deg/g (delta = L/R + K a_y/g, L/R = "
             f"{wheelbase / res.radius * DEG:.3f} deg)")
    lt = res.load_transfer()
    L.append(f"  lateral load transfer {lt[0]:.1f} N front, {lt[1]:.1f} N rear "
             f"({lt[0] / res.lateral_accel_g:.1f} / {lt[1] / res.lateral_accel_g:.1f} N per g)")
    L.append(f"  drive torque {res.drive_torque:.2f} N m ({res.drive_force:.1f} N at the rear)")
    L.append("  wheel     load_N   slip_deg   Fy_N     Fx_N   camber_deg  travel_mm   kappa")
    for i, w in enumerate(WHEELS):
        L.append(f"  {w:<6} {res.normal_loads[i]:8.1f} {res.slip_angles[i] * DEG:9.3f} "
                 f"{res.lateral_forces[i]:8.1f} {res.longitudinal_forces[i]:8.1f} "
                 f"{res.camber[i] * DEG:10.3f} {res.travel[i] * 1e3:10.2f} {res.kappa[i]:9.2e}")
    if textbook:
        tb = textbook
        L.append("  the seed's textbook formulas here, and how far they are from the solver:")
        for label, a, b, unit, f in (
                ("load transfer front", tb["load_transfer_front"], lt[0], "N", 1.0),
                ("load transfer rear", tb["load_transfer_rear"], lt[1], "N", 1.0),
                ("roll", tb["roll"], res.roll, "deg", DEG),
                ("steer", tb["steer"], res.steer, "deg", DEG),
                ("understeer gradient", tb["understeer_gradient"], K, "deg/g", DEG)):
            rel = f" ({100 * (a - b) / b:+.1f} %)" if b else ""
            L.append(f"    {label:<20} {a * f:9.3f} {unit:<5} (solver {b * f:9.3f}): "
                     f"{(a - b) * f:+.3f}{rel}")
        p = {a: [tb[f"load_transfer_{a}_{k}"] for k in ("unsprung", "geometric", "elastic")]
             for a in ("front", "rear")}
        L.append("    load transfer parts (unsprung, geometric, elastic): front "
                 + ", ".join(f"{v:.1f}" for v in p["front"]) + " N; rear "
                 + ", ".join(f"{v:.1f}" for v in p["rear"]) + " N")
    return "\n".join(L)


def format_outcome(o, wheelbase: float) -> str:
    """The settled state beside the solver's, with errors and tolerances (``simulate --car``)."""
    sc = o.scenario
    L = []
    if o.turn is None or not o.turn.ok:
        return f"{sc.name}: {o.reason}"
    t = o.turn
    sim = o.sim
    head = (f"{sc.car}: {sc.turn} turn, R = {sc.radius:g} m, V = {t.speed:.3f} m/s, "
            f"a_y = {t.lateral_accel_g:.3f} g")
    L.append(head)
    if sim is None or not sim.settled:
        L.append(f"  simulation: {o.reason}")
        return "\n".join(L)
    gap = max(sim.max_gap, o.sim_dt.max_gap, o.sim_half_dt.max_gap) if o.sim_dt else sim.max_gap
    L.append(f"  simulation settled at t = {sim.time:.1f} s ({sim.steps} steps of "
             f"{sim.config.dt * 1e3:g} ms; continuations of {sc.continuation:g} s at dt and dt/2); "
             f"largest loop-closure gap {gap * 1e6:.1f} um; {o.wall_time:.0f} s wall")
    L.append(f"  {'quantity':<16}{'unit':>6}{'simulation':>13}{'solver':>13}{'error':>11}"
             f"{'tolerance':>11}  pass  budget (" + ", ".join(PARTS) + ")")
    for c in o.checks:
        label, f, unit = QUANTITIES[c.quantity]
        parts = ", ".join(f"{c.parts[k] * f:.2g}" for k in PARTS)
        L.append(f"  {label:<16}{unit:>6}{c.sim * f:13.5g}{c.solver * f:13.5g}"
                 f"{c.error * f:11.3g}{c.tolerance * f:11.3g}  {'ok  ' if c.passed else 'FAIL'}  "
                 f"{parts}")
    n_ok = sum(c.passed for c in o.checks)
    worst = max(o.checks, key=lambda c: c.ratio)
    L.append(f"  {n_ok}/{len(o.checks)} within tolerance; closest to its tolerance: "
             f"{QUANTITIES[worst.quantity][0]} at {worst.ratio:.2f} of it")
    if o.textbook:
        tb = o.textbook
        lt = t.load_transfer()
        L.append("  textbook formulas (seed) against the solver: load transfer "
                 f"{tb['load_transfer_front']:.1f} / {tb['load_transfer_rear']:.1f} N "
                 f"(solver {lt[0]:.1f} / {lt[1]:.1f}), roll {tb['roll'] * DEG:.3f} deg "
                 f"({t.roll * DEG:.3f}), steer {tb['steer'] * DEG:.3f} deg ({t.steer * DEG:.3f}), "
                 f"K {tb['understeer_gradient'] * DEG:+.3f} deg/g "
                 f"({t.understeer_gradient(wheelbase) * DEG:+.3f})")
    return "\n".join(L)


def turn_record(o, wheelbase: float) -> dict:
    """One JSON-ready dict of an outcome (SI, keys with units)."""
    t = o.turn
    rec = {"scenario": o.scenario.name, "car": o.scenario.car, "radius_m": o.scenario.radius,
           "turn": o.scenario.turn, "passed": o.passed, "reason": o.reason,
           "speed_mps": t.speed if t is not None else None,
           "lateral_g": t.lateral_accel_g if t is not None else None}
    if t is not None and t.ok:
        rec["understeer_gradient_deg_per_g"] = t.understeer_gradient(wheelbase) * DEG
    rec["checks"] = [{"quantity": c.quantity, "unit": QUANTITIES[c.quantity][2],
                      "sim": c.sim * QUANTITIES[c.quantity][1],
                      "solver": c.solver * QUANTITIES[c.quantity][1],
                      "error": c.error * QUANTITIES[c.quantity][1],
                      "tolerance": c.tolerance * QUANTITIES[c.quantity][1],
                      "pass": c.passed} for c in o.checks]
    if o.sim is not None:
        rec["settled"] = o.sim.settled
        rec["settle_time_s"] = o.sim.time
    return rec


# --------------------------------------------------------------------------------------------
# The textbook formulas against both paths
# --------------------------------------------------------------------------------------------

TEXTBOOK_COLUMNS = ["scenario", "radius_m", "lateral_g", "turn", "quantity", "unit",
                    "textbook", "solver", "simulation", "textbook_minus_solver",
                    "textbook_error_pct", "simulation_minus_solver"]
_TB = (("load_transfer_front", "N"), ("load_transfer_rear", "N"), ("roll", "deg"),
       ("steer", "deg"), ("understeer_gradient", "deg/g"))


def _tb_values(o, wheelbase):
    t, tb = o.turn, o.textbook
    lt = t.load_transfer()
    solver = {"load_transfer_front": lt[0], "load_transfer_rear": lt[1], "roll": t.roll * DEG,
              "steer": t.steer * DEG,
              "understeer_gradient": t.understeer_gradient(wheelbase) * DEG}
    book = {"load_transfer_front": tb["load_transfer_front"],
            "load_transfer_rear": tb["load_transfer_rear"], "roll": tb["roll"] * DEG,
            "steer": tb["steer"] * DEG, "understeer_gradient": tb["understeer_gradient"] * DEG}
    sim = {}
    if o.sim_half_dt is not None:
        s = o.sim_half_dt.state
        inner_outer = ((s["load_fr"] - s["load_fl"]) / 2, (s["load_rr"] - s["load_rl"]) / 2)
        if o.scenario.turn == "right":
            inner_outer = (-inner_outer[0], -inner_outer[1])
        sim = {"load_transfer_front": inner_outer[0], "load_transfer_rear": inner_outer[1],
               "roll": s["roll"] * DEG, "steer": s["steer"] * DEG,
               "understeer_gradient": (s["steer"] - wheelbase / o.scenario.radius)
               / t.lateral_accel_g * DEG}
    return solver, book, sim


def textbook_rows(outcomes, wheelbase: float) -> list:
    """The seed's formulas against the solver and the simulation, per scenario and quantity."""
    rows = []
    for o in outcomes:
        if o.turn is None or not o.turn.ok or not o.textbook:
            continue
        solver, book, sim = _tb_values(o, wheelbase)
        for q, unit in _TB:
            d = book[q] - solver[q]
            rows.append({"scenario": o.scenario.name, "radius_m": o.scenario.radius,
                         "lateral_g": o.turn.lateral_accel_g, "turn": o.scenario.turn,
                         "quantity": q, "unit": unit, "textbook": book[q],
                         "solver": solver[q], "simulation": sim.get(q),
                         "textbook_minus_solver": d,
                         "textbook_error_pct": 100 * d / solver[q] if solver[q] else None,
                         "simulation_minus_solver": (sim[q] - solver[q]) if q in sim else None})
    return rows


def textbook_figure(car, outcomes, path, radii=(15.0, 30.0), g_max: float = 1.45):
    """Load transfer, roll and steer against lateral acceleration: textbook lines, solver
    curves (a sweep of solves), simulation markers (left turns), one colour per radius."""
    from ..common.report import atomic_save_figure
    from .steady import solve_turn
    from .textbook import textbook_inputs, textbook_turn
    from .vehicle import vehicle
    vm = vehicle(car)
    inp = textbook_inputs(car, vm)
    L = car.wheelbase
    gs = np.unique(np.concatenate([np.linspace(0.05, 1.2, 12), np.linspace(1.2, g_max, 12)]))
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 7.5))
    colours = ("#1f5fa8", "#d4661c", "#2a9d5c")
    panels = (("load_transfer_front", "front lateral load transfer [N]", 1.0),
              ("load_transfer_rear", "rear lateral load transfer [N]", 1.0),
              ("roll", "body roll toward the outside [deg]", DEG),
              ("steer", "road-wheel steer [deg]", DEG))
    for k, R in enumerate(radii):
        col = colours[k % len(colours)]
        curves = {p[0]: [] for p in panels}
        g_ok = []
        last = None
        for gg in gs:
            t = solve_turn(car, R, lateral_accel=gg * car.gravity, vm=vm, guess=last)
            if not t.ok:
                break
            last = t
            g_ok.append(gg)
            lt = t.load_transfer()
            for key, v in (("load_transfer_front", lt[0]), ("load_transfer_rear", lt[1]),
                           ("roll", t.roll), ("steer", t.steer)):
                curves[key].append(v)
        g_ok = np.array(g_ok)
        for ax, (key, label, f) in zip(axes.flat, panels):
            ax.plot(g_ok, np.array(curves[key]) * f, "-", color=col, lw=2,
                    label=f"solver, R = {R:g} m")
            tb = [textbook_turn(car, gg * car.gravity, R, vm, inp)[key] * f for gg in gs]
            ax.plot(gs, tb, "--", color=col, lw=1.3, label=f"textbook, R = {R:g} m")
        for o in outcomes:
            if (o.sim_half_dt is None or o.scenario.radius != R or o.turn is None):
                continue
            _, _, sim = _tb_values(o, L)
            for ax, (key, label, f) in zip(axes.flat, panels):
                v = sim[key] / (DEG if key in ("roll", "steer") else 1.0) * f
                ax.plot(o.turn.lateral_accel_g, v, "o", mfc="none", mec=col, mew=1.5, ms=7,
                        label=None)
    for ax, (key, label, f) in zip(axes.flat, panels):
        if key != "steer" and len(radii) > 1:
            ax.set_title("(the radii's curves coincide)", fontsize=8, color="0.35")
        ax.set_xlabel("lateral acceleration [g]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    h, lab = axes.flat[0].get_legend_handles_labels()
    h.append(plt.Line2D([], [], ls="none", marker="o", mfc="none", mec="k", ms=7))
    lab.append("simulation (settled)")
    fig.legend(h, lab, loc="lower center", ncol=5, fontsize=9, frameon=False)
    fig.suptitle(f"{car.name}: the seed's textbook formulas against the nonlinear solver and the "
                 "multibody", fontsize=11)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------------------------
# Maps
# --------------------------------------------------------------------------------------------

MAP_COLUMNS = ["radius_m", "speed_mps", "lateral_g", "understeer_gradient_deg_per_g",
               "roll_deg", "load_transfer_front_N", "load_transfer_rear_N", "steer_deg"]


def map_rows(m) -> list:
    """One row per grid point that holds a steady turn."""
    rows = []
    for i, R in enumerate(m.radii):
        for j, V in enumerate(m.speeds):
            if not math.isfinite(m.fields["roll"][i, j]):
                continue
            rows.append({"radius_m": R, "speed_mps": V, "lateral_g": m.fields["lateral_g"][i, j],
                         "understeer_gradient_deg_per_g":
                             m.fields["understeer_gradient"][i, j] * DEG,
                         "roll_deg": m.fields["roll"][i, j] * DEG,
                         "load_transfer_front_N": m.fields["load_transfer_front"][i, j],
                         "load_transfer_rear_N": m.fields["load_transfer_rear"][i, j],
                         "steer_deg": m.fields["steer"][i, j] * DEG})
    return rows


def map_figures(car, m, outdir) -> list:
    """Contour maps of K, roll and both axles' load transfer, filled up to the grip-limit line
    (:meth:`cornering.car.maps.CarMap.fine`), with lines of constant lateral acceleration."""
    from pathlib import Path

    from matplotlib.colors import BoundaryNorm
    from matplotlib.ticker import FixedLocator, MaxNLocator, NullFormatter, ScalarFormatter

    from ..common.report import atomic_save_figure
    from .maps import FIELDS
    outdir = Path(outdir)
    paths = []
    lim = np.where(np.isfinite(m.limit_speed), m.limit_speed, np.nan)
    for name, fname in (("understeer_gradient", "understeer_gradient.png"),
                        ("roll", "roll.png"), ("load_transfer_front", "load_transfer_front.png"),
                        ("load_transfer_rear", "load_transfer_rear.png")):
        label, f = FIELDS[name]
        r_f, v_f, Z = m.fine(name)
        Z = Z * f
        R, V = np.meshgrid(r_f, v_f, indexing="ij")
        fig, ax = plt.subplots(figsize=(7.5, 5.5))
        finite = Z[np.isfinite(Z)]
        if finite.size >= 4 and np.ptp(finite) > 0:
            norm = None
            if name == "understeer_gradient":
                # K rises steeply at the limit: levels at its quantiles, so that the broad
                # plateau below shows its structure too
                levels = np.unique(np.round(np.quantile(finite, np.linspace(0, 1, 14)), 3))
                norm = BoundaryNorm(levels, 256)
            else:
                levels = MaxNLocator(nbins=12).tick_values(finite.min(), finite.max())
            cs = ax.contourf(R, V, Z, levels=levels, cmap="viridis", extend="both", norm=norm)
            ln = ax.contour(R, V, Z, levels=levels[1::2], colors="k", linewidths=0.5,
                            alpha=0.6)
            ax.clabel(ln, fmt="%g", fontsize=7)
            fig.colorbar(cs, ax=ax, label=label)
        ax.plot(m.radii, lim, "r-", lw=2.2, label="grip limit (largest steady speed)")
        for gg in (0.5, 1.0):
            vv = np.sqrt(gg * car.gravity * r_f)
            ax.plot(r_f, vv, ":", color="0.25", lw=1.1)
            inside = np.nonzero(vv <= m.speeds[-1] * 0.97)[0]
            if inside.size:
                k = inside[-1]
                ax.text(r_f[k], vv[k], f"{gg:g} g ", fontsize=8, color="0.2", ha="right",
                        va="bottom")
        ax.set_xscale("log")
        ticks = [t for t in (5, 8, 10, 15, 20, 30, 40, 60, 100, 150, 200, 300)
                 if m.radii[0] <= t <= m.radii[-1]]
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("path radius of the sprung centre of mass [m]")
        ax.set_ylabel("speed [m/s]")
        ax.set_ylim(m.speeds[0], m.speeds[-1])
        ax.set_xlim(m.radii[0], m.radii[-1])
        ax.set_title(f"{car.name}: {label.split(' [')[0]} ({m.turn} turns)", fontsize=11)
        ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.25, which="major")
        p = outdir / fname
        atomic_save_figure(fig, p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def summary_markdown(outcomes, wheelbase: float, total_s: float | None = None) -> str:
    """``car_turns.md``: the verdict per scenario, the worst error of each quantity, the
    textbook formulas' error."""
    L = ["# Car steady turns: the multibody against the solver", ""]
    n_ok = sum(o.passed for o in outcomes)
    L.append(f"{n_ok}/{len(outcomes)} scenarios pass"
             + (f" ({total_s:.0f} s wall)" if total_s else "") + ".")
    L.append("")
    L.append("| scenario | a_y [g] | verdict | settled at [s] | closest quantity (ratio) |")
    L.append("|---|---|---|---|---|")
    for o in outcomes:
        worst = max(o.checks, key=lambda c: c.ratio) if o.checks else None
        L.append(f"| {o.name} | {o.turn.lateral_accel_g:.2f} |" if o.turn is not None else
                 f"| {o.name} | - |")
        closest = (QUANTITIES[worst.quantity][0] + f" ({worst.ratio:.2f})") if worst else "-"
        L[-1] += (f" {'PASS' if o.passed else 'FAIL: ' + o.reason} | "
                  f"{_f(o.sim.time, 1) if o.sim is not None else '-'} | {closest} |")
    L.append("")
    L.append("## Worst error of each quantity")
    L.append("")
    L.append("| quantity | unit | worst error | tolerance there | ratio | scenario |")
    L.append("|---|---|---|---|---|---|")
    for q, (label, f, unit) in QUANTITIES.items():
        best = None
        for o in outcomes:
            for c in o.checks:
                if c.quantity == q and (best is None or abs(c.error) > abs(best[0].error)):
                    best = (c, o.name)
        if best:
            c, name = best
            L.append(f"| {label} | {unit} | {c.error * f:+.3g} | {c.tolerance * f:.3g} | "
                     f"{c.ratio:.2f} | {name} |")
    rows = textbook_rows(outcomes, wheelbase)
    if rows:
        L.append("")
        L.append("## The textbook formulas against the solver (and the simulation)")
        L.append("")
        L.append("| scenario | a_y [g] | quantity | textbook | solver | simulation | "
                 "textbook error |")
        L.append("|---|---|---|---|---|---|---|")
        for r in rows:
            pct = r["textbook_error_pct"]
            L.append(f"| {r['scenario']} | {r['lateral_g']:.2f} | {r['quantity']} [{r['unit']}] | "
                     f"{r['textbook']:.4g} | {r['solver']:.4g} | "
                     f"{r['simulation']:.4g} | " if r["simulation"] is not None else
                     f"| {r['scenario']} | {r['lateral_g']:.2f} | {r['quantity']} [{r['unit']}] | "
                     f"{r['textbook']:.4g} | {r['solver']:.4g} | - | ")
            L[-1] += f"{r['textbook_minus_solver']:+.3g} ({_f(pct, 1)} %) |"
    return "\n".join(L) + "\n"
