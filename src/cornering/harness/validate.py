"""Cross-validation: run scenarios in the simulation and the solver, compare, report.

For every scenario the simulation runs at its time step dt until it settles. From that settled
state (the simulation's own, never the solver's) two continuations run side by side over the
same stretch of simulated time, one at dt and one at dt/2, so that their difference is the
effect of the time step alone and not of a slow settling tail. The best estimate of the
continuous-time settled state is then:

* ``dt/2``: the run at dt/2 itself, when halving the step changed no compared quantity by more
  than a tenth of its tolerance (the step is small enough);
* ``extrapolated``: otherwise the Richardson extrapolation ``2·X(dt/2) − X(dt)``, which removes a
  bias first-order in dt (docs/simulation-findings.md §5).

Extrapolating when there is no bias left would only double the runs' settling noise, hence the
rule. That estimate is compared with the solver; both raw states are kept in the CSV and the
report beside it.

The solver is given the simulation's radial tyre stiffness (its crowns compress by N/k, as the
simulation's spring does: docs/simulation-findings.md §4), so both sides model the same tyre; the
rigid-tyre solution is kept in the CSV as ``solver_rigid_*`` to show the size of that effect.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass, field

from ..common.compare import COMPARED, TOLERANCES, compare_states, solver_state
from ..bike.params import physical
from ..common.version import provenance
from .scenario import Scenario

ESTIMATES = ("dt/2", "extrapolated", "raw")
#: Halving dt must change no quantity by more than this fraction of its tolerance for the run
#: at dt/2 to count as converged in the time step.
DT_CONVERGED_FRACTION = 0.1


@dataclass
class Outcome:
    """Everything measured for one scenario."""

    scenario: Scenario
    bike: object = None
    analytic: object = None     # solver with the simulation's radial tyre stiffness
    rigid: object = None        # solver with rigid tyres, for the record
    run: object = None          # at dt, from the start until settled
    run_cont: object = None     # at dt, continued from ``run``
    run_half: object = None     # at dt/2, continued from ``run``
    state: dict = field(default_factory=dict)   # best estimate (SI)
    estimate: str = "raw"
    checks: list = field(default_factory=list)
    wall_time: float = 0.0
    error: str = ""

    @property
    def settled(self) -> bool:
        """Both runs settled."""
        return bool(self.run and self.run.settled
                    and all(r is None or r.settled for r in (self.run_cont, self.run_half)))

    @property
    def passed(self) -> bool:
        """Settled and every quantity within tolerance."""
        return not self.error and self.settled and all(c.passed for c in self.checks)

    @property
    def reason(self) -> str:
        """Why it did not pass, or 'settled'."""
        if self.error:
            return self.error
        for r in (self.run, self.run_cont, self.run_half):
            if r is not None and not r.settled:
                return f"{r.reason}: {r.detail}"
        return "settled"


def extrapolate(coarse: dict, fine: dict) -> dict:
    """Richardson extrapolation of a first-order bias: ``2·fine − coarse`` per key."""
    out = {}
    for k, v in fine.items():
        c = coarse.get(k)
        if v is None or c is None:
            out[k] = v
        else:
            out[k] = 2.0 * v - c
    return out


def dt_converged(coarse: dict, fine: dict, analytic, tolerances: dict | None = None) -> bool:
    """True when halving dt moved no compared quantity by more than a tenth of its tolerance."""
    tol = dict(TOLERANCES)
    tol.update(tolerances or {})
    ref = solver_state(analytic)
    for q in COMPARED:
        a, b = coarse.get(q), fine.get(q)
        if a is None or b is None or abs(b - a) > DT_CONVERGED_FRACTION * tol[q].limit(ref[q]):
            return False
    return True


def best_estimate(coarse: dict, fine: dict, analytic, tolerances=None) -> tuple[dict, str]:
    """The continuous-time estimate from runs at dt and dt/2, and how it was made."""
    if dt_converged(coarse, fine, analytic, tolerances):
        return dict(fine), "dt/2"
    return extrapolate(coarse, fine), "extrapolated"


def run_scenario(sc: Scenario, extrapolate_dt: bool = True, progress=None) -> Outcome:
    """Solve and simulate one scenario; never raises for a physics failure."""
    from .. import api
    t0 = time.perf_counter()
    out = Outcome(sc)
    if sc.error:
        out.error = f"invalid scenario: {sc.error}"
        return out
    try:
        # the bodies the simulation runs (a measured tensor corrected for its rigid link), so
        # that both sides model the same bike
        bike = physical(api.prepare(sc.bike, sc.turn, sc.posture, list(sc.hub_motors),
                                    sc.tyre, sc.rolling_resistance))
        out.bike = bike
        from ..bike.simulation import TYRE_STIFFNESS
        analytic = api.solve(bike, sc.radius, speed=sc.speed, roll=sc.roll, turn=sc.turn,
                             bank_deg=math.degrees(sc.bank), tyre_stiffness=TYRE_STIFFNESS)
        out.analytic = analytic
        out.rigid = api.solve(bike, sc.radius, speed=analytic.speed, turn=sc.turn,
                              bank_deg=math.degrees(sc.bank))
        if not analytic.ok:
            out.error = f"solver: {analytic.message()}"
            return out
        outside = outside_tyre_data(bike, analytic)
        if outside:
            # the tyre law is extrapolated there: refused up front, never run to a capsize
            out.error = f"outside tyre data: {outside} (refused, not simulated)"
            return out
        extra = dict(bank_deg=math.degrees(sc.bank),
                     separate_rider=bike.rider is not None and not sc.posture.neutral)
        run = api.simulate(bike, sc.radius, analytic.speed, turn=sc.turn, dt=sc.dt,
                           duration=sc.duration, init=sc.init, progress=progress, **extra)
        out.run = run
        out.state, out.estimate = dict(run.state or {}), "raw"
        if run.settled and extrapolate_dt:
            cont, half = (api.simulate(bike, sc.radius, analytic.speed, turn=sc.turn, dt=step,
                                       duration=sc.duration, init=sc.init, progress=progress,
                                       resume=run, **extra) for step in (sc.dt, sc.dt / 2))
            out.run_cont, out.run_half = cont, half
            if cont.settled and half.settled:
                out.state, out.estimate = best_estimate(cont.state, half.state, analytic,
                                                        sc.tolerances)
        out.checks = compare_states(out.state, solver_state(analytic), sc.tolerances)
    except (ValueError, KeyError) as exc:
        out.error = str(exc.args[0] if exc.args else exc)
    finally:
        out.wall_time = time.perf_counter() - t0
    return out


def outside_tyre_data(bike, analytic) -> str:
    """Which slip of a solver's turn is beyond its tyre's λ_max, as a sentence ('' if none)."""
    parts = []
    for side, slip, tyre in (("front", analytic.slip_front, bike.front_wheel.tyre),
                             ("rear", analytic.slip_rear, bike.rear_wheel.tyre)):
        if abs(slip) > tyre.slip_max_rad:
            parts.append(f"{side} slip {math.degrees(abs(slip)):.2f} deg beyond lambda_max "
                         f"{math.degrees(tyre.slip_max_rad):.2f} deg")
    return "; ".join(parts)


def _slim(run):
    """A run without its time series and resume states (what a sweep sends back).

    A continuation's config holds the run it resumed, history and all: that link goes too.
    """
    if run is None:
        return None
    config = run.config
    if getattr(config, "resume", None) is not None:
        config = dataclasses.replace(config, resume=None)
    return dataclasses.replace(run, history={}, final_state=None, config=config)


def scenario_outcome(sc: Scenario, extrapolate_dt: bool = True,
                     keep_history: bool = False) -> Outcome:
    """The work item of a validation sweep: :func:`run_scenario`, never raising.

    A top-level function of its arguments alone, so a sweep can run it in another process or on
    a Dask worker and get the same Outcome back. An unexpected exception becomes the outcome's
    ``error`` (one line). Unless ``keep_history``, the runs' time series and resume states are
    dropped (0.6 MB of a 20 kB Outcome; nothing in the CSV or the report uses them).
    """
    try:
        out = run_scenario(sc, extrapolate_dt=extrapolate_dt)
    except Exception as exc:    # a worker must answer for every scenario
        text = str(exc).strip().splitlines()
        return Outcome(sc, error=f"{type(exc).__name__}: {text[0] if text else ''}")
    if not keep_history:
        out.run, out.run_cont, out.run_half = (_slim(r) for r in
                                               (out.run, out.run_cont, out.run_half))
    return out


def run_scenarios(scenarios, extrapolate_dt: bool = True, jobs: int = 1, scheduler=None,
                  progress=None, on_outcome=None, keep_history: bool = False) -> list:
    """Run scenarios (see :func:`scenario_outcome`) and return their Outcomes in input order.

    Parameters
    ----------
    scenarios : sequence of Scenario
        One work item each.
    extrapolate_dt : bool
        Continue each settled run at dt and dt/2 (see the module docstring).
    jobs : int
        Local worker processes (1: in this process).
    scheduler : str or distributed.Client, optional
        A Dask scheduler's address (``tcp://host:8786``) or client; overrides ``jobs``.
    progress : callable, optional
        ``progress(done, total)`` as scenarios complete.
    on_outcome : callable, optional
        ``on_outcome(index, outcome)`` as each scenario completes (completion order).
    keep_history : bool
        Keep the runs' time series in the Outcomes.

    The Outcomes are the same whichever executor ran them, except for the wall times.
    """
    from ..common.sweep import run as sweep_run
    fn = functools.partial(scenario_outcome, extrapolate_dt=extrapolate_dt,
                           keep_history=keep_history)
    return sweep_run(fn, list(scenarios), jobs=jobs, scheduler=scheduler, progress=progress,
                     on_result=on_outcome, label="scenario")


def outcome_row(o: Outcome) -> dict:
    """One row of the settled-state CSV (the schema of :func:`settled_columns`)."""
    from ..common.report import QUANTITIES
    sc = o.scenario
    tyre_model = sc.tyre or (o.bike.tyre_model if o.bike is not None else None)
    row = {"scenario": sc.name, "bike": sc.bike, "turn": sc.turn, "radius_m": sc.radius,
           "speed_mps": o.analytic.speed if o.analytic else sc.speed,
           "tyre_model": tyre_model, "init": sc.init, "dt_s": sc.dt,
           "duration_s": sc.duration, "estimate": o.estimate, "bank_deg": math.degrees(sc.bank),
           "rider_offset_m": sc.posture.offset, "rider_lean_deg": math.degrees(sc.posture.lean),
           "rider_forward_m": sc.posture.forward, "rider_up_m": sc.posture.up,
           "hub_motor": "; ".join(m.describe() for m in sc.hub_motors),
           "settled": o.settled, "reason": o.reason,
           "settle_time_s": o.run.settle_time if o.run else None, "wall_time_s": o.wall_time}
    checks = {c.quantity: c for c in o.checks}
    for key, name, f, _ in QUANTITIES:
        v = o.state.get(key)
        row[f"sim_{name}"] = None if v is None else v * f
        row[f"solver_{name}"] = getattr(o.analytic, key) * f if o.analytic else None
        if key in checks:
            c = checks[key]
            row[f"error_{name}"] = c.error * f if math.isfinite(c.error) else None
            row[f"tolerance_{name}"] = c.allowed * f if math.isfinite(c.allowed) else None
            row[f"pass_{name}"] = c.passed
    row["sim_radius_m"] = o.state.get("radius")
    row["sim_speed_mps"] = o.state.get("speed")
    for key, name, f, _ in QUANTITIES:
        v = getattr(o.rigid, key) if o.rigid is not None and o.rigid.ok else None
        row[f"solver_rigid_{name}"] = None if v is None else v * f
    for tag, r in (("dt", o.run_cont or o.run), ("half_dt", o.run_half)):
        st = (r.state or {}) if r is not None else {}
        for key, name, f, _ in QUANTITIES:
            v = st.get(key)
            row[f"sim_{tag}_{name}"] = None if v is None else v * f
    row["all_pass"] = o.passed
    row.update(provenance())
    return row


def settled_columns() -> list[str]:
    """Header of the settled-state CSV shared by ``simulate --csv`` and ``validate --csv``."""
    from ..common.report import QUANTITIES
    cols = ["scenario", "bike", "turn", "radius_m", "speed_mps", "tyre_model", "init", "dt_s",
            "duration_s", "estimate", "bank_deg", "rider_offset_m", "rider_lean_deg",
            "rider_forward_m", "rider_up_m", "hub_motor", "settled", "reason",
            "settle_time_s", "wall_time_s"]
    for key, name, *_ in QUANTITIES:
        cols += [f"sim_{name}", f"solver_{name}"]
        if key in TOLERANCES:
            cols += [f"error_{name}", f"tolerance_{name}", f"pass_{name}"]
    cols += ["sim_radius_m", "sim_speed_mps"]
    cols += [f"solver_rigid_{name}" for _, name, *_ in QUANTITIES]
    for tag in ("dt", "half_dt"):
        cols += [f"sim_{tag}_{name}" for _, name, *_ in QUANTITIES]
    cols += ["all_pass", "cornering_version", "git_commit"]
    return cols


__all__ = ["run_scenario", "run_scenarios", "scenario_outcome", "outcome_row",
           "settled_columns", "extrapolate", "Outcome", "COMPARED", "TOLERANCES"]


def _cell(text) -> str:
    """Text safe inside a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def summary_markdown(outcomes: list, rows: list, total_wall: float) -> str:
    """The report's summary tables (Markdown); see :mod:`cornering.harness.validation_report`."""
    from .validation_report import summary_markdown as md
    return md(outcomes, rows, total_wall)


def write_report(outcomes: list, outdir, total_wall: float, sections=()) -> list:
    """Write the summary Markdown, figures and self-contained ``report.html`` into ``outdir``.

    Returns the paths. ``sections``: extra HTML sections, ``section(page, outcomes, rows)``
    (:mod:`cornering.harness.validation_report`).
    """
    from .validation_report import write_report as write
    return write(outcomes, outdir, total_wall, sections)
