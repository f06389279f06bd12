"""The whole envelope: random turns the solver holds, simulated and compared, failures classified.

:func:`draw_turns` draws, for each bike, turns at random over radius × roll (radius
log-uniform, roll uniform, left or right with equal chance) and keeps those the steady-state
solver holds (converged and feasible, with the simulation's radial tyre stiffness, as the
cross-validation solves them), until it has ``n`` per bike. Every turn is a
:class:`cornering.harness.scenario.Scenario` given by its roll, run like any scenario
(:func:`cornering.harness.validate.run_scenario`: settle at dt, continue at dt and dt/2,
compare) as one sweep (:mod:`cornering.common.sweep`, local processes or Dask).

Each turn ends in one **class**:

``pass``
    settled and every compared quantity within tolerance;
``outside tyre data``
    a slip angle of the solver's turn is beyond the tyre's λ_max (the hatched region of the
    maps), where the tyre law is extrapolated: refused up front, never simulated, and not
    counted in the pass rate;
``unstable``
    the run did not settle and the turn is unstable: by the stability classifier
    (:data:`STABILITY`, pluggable: the modes of the dynamic model when that is installed), or,
    without one, by the simulation's own evidence: an oscillation of roll or steer faster than
    the rider's loops (:data:`OSCILLATION_MIN_HZ`) whose amplitude grew by
    :data:`GROWTH_FACTOR` or more over the run's last seconds;
``controller``
    the run did not settle, and nothing says the turn is unstable: the rider failed to hold it;
``mismatch``
    the run settled but a compared quantity is outside its tolerance: a disagreement of the two
    models, the finding the harness exists for.

The pass rate is ``pass / (turns inside the tyre data)``.
"""

from __future__ import annotations

import functools
import math
import zlib
from dataclasses import dataclass, field

import numpy as np

from .scenario import Scenario

#: The seed motorcycles, the default bikes of an envelope.
SEED_BIKES = ("motorcycle1", "grand-king", "venox", "yamaha", "choinori")
#: Ranges drawn: radius [m] (log-uniform) and roll [deg] (uniform).
RADIUS_RANGE_M = (8.0, 200.0)
ROLL_RANGE_DEG = (3.0, 48.0)
#: Draws per kept turn before giving up on a bike (most draws at large roll and small radius
#: are beyond the grip limit).
MAX_DRAWS_PER_TURN = 40
#: Simulated time limit of an envelope turn [s].
DURATION_S = 60.0
#: Classes, in the order of the report.
CLASSES = ("pass", "mismatch", "unstable", "controller", "outside tyre data")
#: The simulation's evidence of an unstable turn: an oscillation of at least this frequency
#: [Hz] (faster than the rider's path and speed loops, slower than the tyre's radial modes)...
OSCILLATION_MIN_HZ = 0.7
#: ... whose detrended RMS grew at least this much from the first to the last second of the
#: run's final :data:`GROWTH_SPAN_S` seconds.
GROWTH_FACTOR = 3.0
GROWTH_SPAN_S = 4.0
#: Detrended RMS [rad] below which a signal has no oscillation to judge (round-off).
OSCILLATION_FLOOR_RAD = 1.0e-7

#: Stability classifier: ``STABILITY(bike, steady) -> (unstable: bool | None, detail: str)``
#: for a solver's turn; None: not known. Set by :func:`use_stability` (the modes of
#: ``cornering.bike.modes`` once it is installed).
STABILITY = None


def _modes_stability(bike, steady):
    """``(unstable, detail)`` of a steady turn from the dynamic model's modes.

    An oscillatory mode (weave, wobble) that grows makes the turn unstable for a rider; a
    growing capsize mode does not (the rider's roll loop is there to hold it).
    """
    from ..bike import modes
    try:
        res = modes.stability(bike, steady.radius, steady.speed, turn=steady.turn,
                              bank=steady.bank, steady=steady)
    except ValueError as exc:
        return None, f"modes not available: {exc}"
    grow = [m for m in res.modes if m.name not in modes.NEUTRAL_MODES + ("capsize",)
            and m.oscillatory and not m.stable]
    if grow:
        m = max(grow, key=lambda m: m.real)
        return True, (f"the {m.name} mode grows (real part {m.real:+.3g} 1/s at "
                      f"{m.frequency_hz:.2f} Hz)")
    return False, "every oscillatory mode decays"


def use_stability(classifier=None):
    """Set :data:`STABILITY`: ``classifier``, or the modes' when importable; returns it."""
    global STABILITY
    if classifier is None:
        try:
            from ..bike import modes  # noqa: F401
        except ImportError:
            classifier = None
        else:
            classifier = _modes_stability
    STABILITY = classifier
    return classifier


@dataclass(frozen=True)
class EnvelopeTurn:
    """One drawn turn: the scenario and what the solver says about it (SI)."""

    scenario: Scenario
    roll: float                      # drawn roll, into the turn [rad]
    speed: float                     # the solver's speed for it [m/s]
    slip_front: float                # the solver's slips, into the turn [rad]
    slip_rear: float
    slip_max: tuple                  # λ_max of (front, rear) [rad]
    max_feasible_speed: float | None = None

    @property
    def in_data(self) -> bool:
        """Every slip within the tyre data, |λ| ≤ λ_max."""
        return (abs(self.slip_front) <= self.slip_max[0]
                and abs(self.slip_rear) <= self.slip_max[1])

    def outside_detail(self) -> str:
        """Which slip is beyond λ_max, as a sentence ('' when in the data)."""
        parts = [f"{side} slip {math.degrees(abs(s)):.2f} deg beyond lambda_max "
                 f"{math.degrees(m):.2f} deg" for side, s, m in
                 (("front", self.slip_front, self.slip_max[0]),
                  ("rear", self.slip_rear, self.slip_max[1])) if abs(s) > m]
        return "; ".join(parts)


@dataclass
class EnvelopeOutcome:
    """One envelope turn's verdict: its class, a sentence why, and the validation outcome."""

    turn: EnvelopeTurn
    klass: str
    detail: str
    outcome: object = None           # cornering.harness.validate.Outcome, None when refused
    evidence: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Settled and within every tolerance."""
        return self.klass == "pass"


def _rng(seed: int, bike: str) -> np.random.Generator:
    """The random stream of one bike: the same turns whichever other bikes are drawn."""
    return np.random.default_rng([int(seed), zlib.crc32(bike.encode())])


def draw_turns(bikes=SEED_BIKES, n: int = 200, seed: int = 0,
               radius_range=RADIUS_RANGE_M, roll_range_deg=ROLL_RANGE_DEG,
               duration: float = DURATION_S) -> list:
    """``n`` solver-held turns per bike, drawn at random; a list of :class:`EnvelopeTurn`.

    Parameters
    ----------
    bikes : sequence of str
        Bike names or aliases.
    n : int
        Turns per bike.
    seed : int
        Seed of the draw (each bike's stream also depends on its name).
    radius_range : (float, float)
        Radius range [m], drawn log-uniformly.
    roll_range_deg : (float, float)
        Roll range [deg], drawn uniformly.
    duration : float
        Simulated time limit of each turn [s].

    Raises
    ------
    ValueError
        A bike holds fewer than ``n`` turns in ``MAX_DRAWS_PER_TURN · n`` draws, or a range is
        invalid.
    """
    from ..bike.params import physical, resolve_bike
    from ..bike.simulation import TYRE_STIFFNESS
    from ..bike.steady import solve_turn
    from ..bike.variants import Posture
    from .. import api
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"the envelope needs a whole number of turns >= 1, got {n!r}")
    (r0, r1), (p0, p1) = radius_range, roll_range_deg
    if not (0 < r0 < r1 and 0 < p0 < p1 < 80):
        raise ValueError(f"invalid envelope ranges: radius {radius_range}, roll {roll_range_deg}")
    out = []
    for name in bikes:
        key = resolve_bike(name).stem
        rng = _rng(seed, key)
        prepared = {t: physical(api.prepare(key, t)) for t in ("left", "right")}
        kept = draws = 0
        while kept < n:
            if draws >= MAX_DRAWS_PER_TURN * n:
                raise ValueError(f"{key}: only {kept} of {draws} random turns are held by the "
                                 f"solver; the envelope needs {n}")
            draws += 1
            radius = float(math.exp(rng.uniform(math.log(r0), math.log(r1))))
            roll = math.radians(float(rng.uniform(p0, p1)))
            turn = "left" if rng.random() < 0.5 else "right"
            radius, roll = round(radius, 3), round(roll, 6)
            bike = prepared[turn]
            res = solve_turn(bike, radius, roll=roll, turn=turn, tyre_stiffness=TYRE_STIFFNESS)
            if not res.ok:
                continue
            kept += 1
            sc = Scenario(name=f"envelope-{key}-{seed}-{kept:03d}", bike=key, radius=radius,
                          speed=None, roll=roll, turn=turn, dt=5.0e-4, duration=duration,
                          init="guess", posture=Posture(), bank=0.0, hub_motors=(),
                          source=f"envelope (seed {seed})",
                          note=f"drawn: R = {radius:g} m, roll {math.degrees(roll):.2f} deg")
            out.append(EnvelopeTurn(sc, roll, res.speed, res.slip_front, res.slip_rear,
                                    (bike.front_wheel.tyre.slip_max_rad,
                                     bike.rear_wheel.tyre.slip_max_rad)))
    return out


def oscillation_evidence(history: dict, span: float = GROWTH_SPAN_S) -> dict:
    """The simulation's evidence of a growing oscillation over a run's last ``span`` seconds.

    Roll and steer are detrended (a straight line) over the span; ``growth`` is the ratio of
    their RMS over its last second to that over its first, ``frequency`` the dominant frequency
    [Hz] from the detrended signal's zero crossings. Returns the larger of the two signals'
    growths with its quantity; empty when the history is shorter than the span.
    """
    t = np.asarray(history.get("t", ()), dtype=float)
    if t.size < 10 or t[-1] - t[0] < span:
        return {}
    best = {}
    sel = t >= t[-1] - span
    ts = t[sel]
    for key in ("roll", "steer"):
        x = np.asarray(history[key], dtype=float)[sel]
        if not np.all(np.isfinite(x)):
            continue
        res = x - np.polyval(np.polyfit(ts - ts[0], x, 1), ts - ts[0])
        first = res[ts <= ts[0] + 1.0]
        last = res[ts >= ts[-1] - 1.0]
        rms0 = math.sqrt(float(np.mean(first * first)))
        rms1 = math.sqrt(float(np.mean(last * last)))
        growth = rms1 / rms0 if rms0 > 0 else math.inf
        if rms1 < OSCILLATION_FLOOR_RAD:
            continue
        crossings = int(np.count_nonzero(np.diff(np.signbit(res))))
        freq = crossings / (2.0 * (ts[-1] - ts[0]))
        if not best or growth > best["growth"]:
            best = dict(quantity=key, growth=growth, frequency=freq, rms_last=rms1)
    return best


def classify(turn: EnvelopeTurn, outcome, stability=None, evidence=None) -> tuple[str, str]:
    """``(class, detail)`` of one simulated envelope turn (see the module docstring)."""
    if outcome.passed:
        return "pass", "settled; every quantity within tolerance"
    if outcome.error:
        return "controller", outcome.error
    if outcome.settled:
        fails = [f"{c.quantity} {c.error:+.3g} (tolerance {c.allowed:.3g})"
                 for c in outcome.checks if not c.passed]
        return "mismatch", "settled, outside tolerance: " + ", ".join(fails)
    why = outcome.reason
    if stability is not None and outcome.analytic is not None:
        unstable, text = stability(outcome.bike, outcome.analytic)
        if unstable:
            return "unstable", f"{text}; the run: {why}"
    ev = evidence or {}
    if (ev.get("growth", 0.0) >= GROWTH_FACTOR and ev.get("frequency", 0.0) >= OSCILLATION_MIN_HZ):
        return "unstable", (f"a {ev['frequency']:.2f} Hz oscillation of {ev['quantity']} grew "
                            f"{ev['growth']:.1f}-fold over the last {GROWTH_SPAN_S:g} s of the "
                            f"run; the run: {why}")
    return "controller", why


def envelope_outcome(turn: EnvelopeTurn, extrapolate_dt: bool = True,
                     stability=None) -> EnvelopeOutcome:
    """The work item of an envelope sweep: refuse outside the data, else run and classify.

    A top-level function of its arguments, never raising; the runs come back without their
    time series (as :func:`cornering.harness.validate.scenario_outcome`).
    """
    from .validate import Outcome, _slim, run_scenario
    if not turn.in_data:
        return EnvelopeOutcome(turn, "outside tyre data",
                               f"refused, not simulated: {turn.outside_detail()}")
    try:
        out = run_scenario(turn.scenario, extrapolate_dt=extrapolate_dt)
    except Exception as exc:      # a worker must answer for every turn
        text = str(exc).strip().splitlines()
        out = Outcome(turn.scenario, error=f"{type(exc).__name__}: {text[0] if text else ''}")
    failed = [r for r in (out.run, out.run_cont, out.run_half) if r is not None and not r.settled]
    evidence = oscillation_evidence(failed[0].history) if failed else {}
    klass, detail = classify(turn, out, stability, evidence)
    out.run, out.run_cont, out.run_half = (_slim(r) for r in (out.run, out.run_cont,
                                                                 out.run_half))
    return EnvelopeOutcome(turn, klass, detail, out, evidence)


def run_envelope(turns, extrapolate_dt: bool = True, jobs: int = 1, scheduler=None,
                 progress=None, on_outcome=None, stability="auto") -> list:
    """Run envelope turns as one sweep; :class:`EnvelopeOutcome` per turn, in input order.

    ``stability``: a classifier as :data:`STABILITY`, None for the simulation's evidence alone,
    or "auto" for the modes when installed. ``jobs``, ``scheduler``, ``progress`` and
    ``on_outcome`` as in :func:`cornering.harness.validate.run_scenarios`.
    """
    from ..common.sweep import run as sweep_run
    if stability == "auto":
        stability = use_stability()
    fn = functools.partial(envelope_outcome, extrapolate_dt=extrapolate_dt, stability=stability)
    return sweep_run(fn, list(turns), jobs=jobs, scheduler=scheduler, progress=progress,
                     on_result=on_outcome, label="turn")


# --------------------------------------------------------------------------------------------
# Summary, CSV, report
# --------------------------------------------------------------------------------------------

def pass_rates(outcomes) -> dict:
    """Per bike (and ``"all"``): counts per class, in-data turns and the pass rate."""
    out = {}
    for o in outcomes:
        for key in (o.turn.scenario.bike, "all"):
            d = out.setdefault(key, dict({c: 0 for c in CLASSES}, turns=0, in_data=0))
            d[o.klass] += 1
            d["turns"] += 1
            d["in_data"] += o.turn.in_data
    if "all" in out:
        out["all"] = out.pop("all")             # the bikes first, the total last
    for d in out.values():
        d["pass_rate"] = d["pass"] / d["in_data"] if d["in_data"] else math.nan
    return out


ENVELOPE_COLUMNS = ("envelope_class", "envelope_detail", "drawn_roll_deg", "in_tyre_data",
                    "slip_front_over_max", "slip_rear_over_max", "oscillation_growth",
                    "oscillation_hz")


def envelope_row(o: EnvelopeOutcome) -> dict:
    """One CSV row of an envelope turn.

    The validation row (:func:`cornering.harness.validate.outcome_row`) and the envelope's
    columns (:data:`ENVELOPE_COLUMNS`).
    """
    from .validate import Outcome, outcome_row
    t = o.turn
    base = o.outcome if o.outcome is not None else Outcome(t.scenario, error=o.detail)
    row = outcome_row(base)
    if o.outcome is None:
        row["speed_mps"] = t.speed
        row["reason"] = o.detail
    row.update(envelope_class=o.klass, envelope_detail=o.detail,
               drawn_roll_deg=math.degrees(t.roll), in_tyre_data=t.in_data,
               slip_front_over_max=abs(t.slip_front) / t.slip_max[0],
               slip_rear_over_max=abs(t.slip_rear) / t.slip_max[1],
               oscillation_growth=o.evidence.get("growth"),
               oscillation_hz=o.evidence.get("frequency"))
    return row


def envelope_columns() -> list:
    """Header of the envelope CSV."""
    from .validate import settled_columns
    cols = settled_columns()
    i = cols.index("all_pass") + 1
    return cols[:i] + list(ENVELOPE_COLUMNS) + cols[i:]


def summary_text(outcomes) -> list:
    """Lines for the terminal: the pass rate per bike, then every failure with its class."""
    rates = pass_rates(outcomes)
    lines = []
    order = [b for b in rates if b != "all"] + (["all"] if len(rates) > 2 else [])
    for bike in order:
        d = rates[bike]
        counts = ", ".join(f"{d[c]} {c}" for c in CLASSES if d[c] and c != "pass")
        lines.append(f"{bike}: {d['pass']}/{d['in_data']} in-data turns pass "
                     f"({100 * d['pass_rate']:.1f} %); {d['turns']} drawn"
                     f"{'; ' + counts if counts else ''}")
    for o in outcomes:
        if o.klass != "pass":
            sc = o.turn.scenario
            lines.append(f"  {o.klass.upper()} {sc.name}: {sc.turn} R = {sc.radius:g} m, roll "
                         f"{math.degrees(o.turn.roll):.1f} deg, V = {o.turn.speed:.2f} m/s: "
                         f"{o.detail}")
    return lines


def map_figure(bike_name: str, outcomes, n: int = 60):
    """The bike's combined cornering map with the envelope's turns drawn over it.

    Passes as green dots, failures as red crosses (by class: unstable, controller, mismatch),
    refused turns outside the tyre data as grey squares; left and right turns on one map (the
    maps are mirror images).
    """
    from matplotlib.lines import Line2D

    from ..bike.maps import compute_map
    from ..bike.params import load_bike, physical
    from ..common.plots import KMH, combined_map_figure
    mine = [o for o in outcomes if o.turn.scenario.bike == bike_name]
    radii = [o.turn.scenario.radius for o in mine]
    bike = physical(load_bike(bike_name))
    m = compute_map(bike, radii=np.geomspace(min(RADIUS_RANGE_M[0], *radii),
                                             max(RADIUS_RANGE_M[1], *radii), n),
                    speeds=np.linspace(1.0, max(5.0, 1.1 * max(o.turn.speed for o in mine)), n))
    fig = combined_map_figure(m)
    ax = fig.axes[0]
    styles = {"pass": dict(marker="o", color="#1a9641", ms=4, mec="white", mew=0.4),
              "mismatch": dict(marker="D", color="#7b3294", ms=6, mec="k", mew=0.6),
              "unstable": dict(marker="X", color="#d7191c", ms=8, mec="k", mew=0.6),
              "controller": dict(marker="P", color="#fdae61", ms=8, mec="k", mew=0.6),
              "outside tyre data": dict(marker="s", color="#969696", ms=4, mec="k", mew=0.3)}
    handles = list(ax.get_legend().legend_handles) if ax.get_legend() else []
    rates = pass_rates(mine).get(bike_name, {})
    for klass in CLASSES:
        pts = [o for o in mine if o.klass == klass]
        if not pts:
            continue
        st = styles[klass]
        ax.plot([o.turn.scenario.radius for o in pts], [o.turn.speed * KMH for o in pts],
                ls="none", zorder=6, **st)
        handles.append(Line2D([], [], ls="none", label=f"{klass} ({len(pts)})", **st))
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.9)
    ax.set_title(f"{bike_name}: {rates.get('pass', 0)}/{rates.get('in_data', 0)} in-data "
                 f"random turns pass ({len(mine)} drawn, both directions)")
    return fig


def report_sections(outcomes):
    """The report sections of an envelope (``write_report(..., sections=...)``)."""
    def envelope_summary(page, _outcomes, _rows):
        from ..common.htmlreport import Cell
        page.add_section("The envelope: random turns")
        rates = pass_rates(outcomes)
        page.add_text("Turns drawn at random over radius × roll, both directions, kept when the "
                      "solver holds them. Outside the tyre data (a slip beyond λ_max) a turn is "
                      "refused, not simulated. Pass rate = passes / in-data turns. Classes: "
                      "mismatch (settled, outside tolerance), unstable (modes or a growing "
                      "oscillation), controller (the rider did not hold it).")
        body = [[bike, d["turns"], d["in_data"], Cell(f"{100 * d['pass_rate']:.1f} %", "num")]
                + [d[c] for c in CLASSES[1:]] for bike, d in rates.items()]
        page.add_table(["bike", "drawn", "in data", "pass rate"] + list(CLASSES[1:]), body,
                       caption="Pass rate per bike")
        fails = [[o.turn.scenario.name, o.klass, f"{o.turn.scenario.radius:g}",
                  f"{math.degrees(o.turn.roll):.1f}", f"{o.turn.speed:.2f}", o.detail]
                 for o in outcomes if o.klass not in ("pass", "outside tyre data")]
        if fails:
            page.add_table(["turn", "class", "R [m]", "roll [deg]", "V [m/s]", "why"], fails,
                           caption="Every failure inside the tyre data")

    def envelope_maps(page, _outcomes, _rows):
        import matplotlib.pyplot as plt
        page.add_section("The envelope over each bike's cornering map")
        for bike in dict.fromkeys(o.turn.scenario.bike for o in outcomes):
            fig = map_figure(bike, outcomes)
            try:
                page.add_figure(fig, f"{bike}: the drawn turns over its combined map.",
                                alt=f"{bike} envelope map", name=f"envelope_{bike}.png")
            finally:
                plt.close(fig)
    return [envelope_summary, envelope_maps]


def write_envelope_report(outcomes, outdir, total_wall: float) -> list:
    """Write ``envelope.md``, ``summary.md``, the figures and ``report.html`` of an envelope run.

    The simulated turns fill the standard sections; the envelope's summary and maps follow.
    Returns the paths written.
    """
    from pathlib import Path

    from ..common.report import atomic_write_text
    from .validate import write_report
    simulated = [o.outcome for o in outcomes if o.outcome is not None]
    paths = write_report(simulated, outdir, total_wall, sections=report_sections(outcomes))
    text = ["# The envelope: random turns", ""] + [
        ("- " if not line.startswith("  ") else "  - ") + line.strip()
        for line in summary_text(outcomes)]
    paths.insert(0, Path(outdir) / "envelope.md")
    atomic_write_text(paths[0], "\n".join(text) + "\n")
    return paths


__all__ = ["draw_turns", "run_envelope", "envelope_outcome", "classify", "oscillation_evidence",
           "pass_rates", "envelope_row", "envelope_columns", "summary_text", "map_figure",
           "write_envelope_report", "use_stability", "EnvelopeTurn", "EnvelopeOutcome",
           "SEED_BIKES", "CLASSES", "STABILITY"]
