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

The estimate is compared with the solver **at the operating point the simulation held**
(:func:`held_comparison`), not at the commanded one: the controller holds radius and speed only
to its own accuracy, and that offset is not a model error. Each quantity's tolerance comes from
its error budget (:mod:`cornering.common.budget`); the commanded solution is kept beside it.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass, field

import numpy as np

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
    held: object = None         # solver at the held operating point: what ``checks`` compare
    budgets: dict = field(default_factory=dict)   # quantity -> common.budget.Budget
    stability: object = None    # cornering.harness.stability.StabilityCheck, when asked for

    @property
    def settled(self) -> bool:
        """Both runs settled."""
        return bool(self.run and self.run.settled
                    and all(r is None or r.settled for r in (self.run_cont, self.run_half)))

    @property
    def passed(self) -> bool:
        """Settled, every quantity within tolerance, and the modes' check passed if made."""
        return (not self.error and self.settled and all(c.passed for c in self.checks)
                and (self.stability is None or self.stability.passed))

    @property
    def reason(self) -> str:
        """Why it did not pass, or 'settled'."""
        if self.error:
            return self.error
        for r in (self.run, self.run_cont, self.run_half):
            if r is not None and not r.settled:
                return f"{r.reason}: {r.detail}"
        if self.stability is not None and not self.stability.passed:
            return "settled; modes: " + "; ".join(self.stability.failures())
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


def run_scenario(sc: Scenario, extrapolate_dt: bool = True, progress=None,
                 perturb_sim=None, stability: bool = False) -> Outcome:
    """Solve and simulate one scenario; never raises for a physics failure.

    ``perturb_sim`` (a function Bike → Bike) changes the simulated model only, the solver
    keeping the original: the fault-injection self-test (:mod:`cornering.harness.faults`).
    With ``stability`` (or the scenario's ``stability: true``) the settled run's modes are also
    checked against the dynamic model's (:func:`_check_modes`).
    """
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
                                    sc.tyre, sc.rolling_resistance, sc.relaxation_length))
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
        sim_bike = bike if perturb_sim is None else perturb_sim(bike)
        run = api.simulate(sim_bike, sc.radius, analytic.speed, turn=sc.turn, dt=sc.dt,
                           duration=sc.duration, init=sc.init, progress=progress, **extra)
        out.run = run
        out.state, out.estimate = dict(run.state or {}), "raw"
        if run.settled and extrapolate_dt:
            cont, half = (api.simulate(sim_bike, sc.radius, analytic.speed, turn=sc.turn,
                                       dt=step, duration=sc.duration, init=sc.init,
                                       progress=progress, resume=run, **extra)
                          for step in (sc.dt, sc.dt / 2))
            out.run_cont, out.run_half = cont, half
            if cont.settled and half.settled:
                out.state, out.estimate = best_estimate(cont.state, half.state, analytic,
                                                        sc.tolerances)
        held_comparison(out, sc.tolerances, bank=sc.bank)
        if stability or sc.stability:
            _check_modes(out)
    except (ValueError, KeyError) as exc:
        out.error = str(exc.args[0] if exc.args else exc)
    finally:
        out.wall_time = time.perf_counter() - t0
    return out


# --------------------------------------------------------------------------------------------
# The held operating point and the error budget
# --------------------------------------------------------------------------------------------

#: Relative step of the solver's sensitivities to the held radius and speed.
SENSITIVITY_STEP = 1.0e-4


def held_point(state: dict) -> tuple[float, float]:
    """The operating point a settled state held: ``(R, V)`` of the rear contact [m, m/s].

    V is the rear contact's mean speed and R = V/Ω the radius of its path, Ω the mean yaw
    rate. The mean distance from the target circle's centre (``state["radius"]``) is not used:
    the settled circle's centre lies a few centimetres off the target's (the controller holds
    the mean distance, not the centre), so that distance changes along the window and is not
    the radius the bike turns on.
    """
    v, w = state.get("speed"), state.get("yaw_rate")
    if v is None or w is None or not (math.isfinite(v) and math.isfinite(w) and w > 0):
        raise ValueError("the settled state has no finite speed and yaw rate to take the held "
                         "operating point from")
    return v / w, v


def settled_window(run) -> dict | None:
    """The samples of ``run.history`` that make up its settled window (the state's means)."""
    h = getattr(run, "history", None) or {}
    if "t" not in h or not len(h["t"]) or run.config is None:
        return None
    hold = run.diagnostics.get("control_dt", run.config.dt)
    stride = max(1, int(round(run.config.record_every / hold)))
    n = max(2, int(round(run.config.settle_window / (stride * hold))))
    return {k: np.asarray(v[-n:], dtype=float) for k, v in h.items()}


def _solve_held(bike, turn: str, radius: float, speed: float, bank: float,
                find_limit: bool = False):
    from ..bike.simulation import TYRE_STIFFNESS
    from ..bike.steady import solve_turn
    return solve_turn(bike, radius, speed=speed, turn=turn, bank=bank,
                      tyre_stiffness=TYRE_STIFFNESS, find_limit=find_limit)


def _solver_residual_effect(bike, res, bank: float) -> dict:
    """Each compared quantity's change under the Newton step that the residual leaves: |ΔQ|.

    The solver stops at a residual r; the step ``−J⁻¹ r`` (J by forward differences at the
    solution) is how far its unknowns still are from the exact root, to first order.
    """
    from ..bike import steady
    from ..bike.simulation import TYRE_STIFFNESS
    vd = steady.VehicleData.from_bike(bike, TYRE_STIFFNESS)
    d = 1.0 if res.turn == "left" else -1.0
    x = [d * res.yaw_offset, d * res.roll, d * res.steer, res.pitch, res.normal_load_front,
         res.normal_load_rear, res.drive_force, res.longitudinal_force_front,
         d * res.steer_torque]
    if vd.ideal:
        x += [d * res.lateral_force_front, d * res.lateral_force_rear]
    x = np.array([x])
    R, V, dd = np.array([res.radius]), np.array([res.speed]), np.array([d])
    r0, _ = steady.evaluate(vd, x, R, V, dd, bank)
    w = vd.mass * vd.g
    scale = np.array([1, 1, 1, 1, w, w, w, w, w * vd.wheelbase] + [w] * (x.shape[1] - 9))
    h = 1e-7 * scale
    xp = np.repeat(x, x.shape[1], axis=0) + np.diag(h)
    n = x.shape[1]
    rp, _ = steady.evaluate(vd, xp, np.repeat(R, n), np.repeat(V, n), np.repeat(dd, n), bank)
    J = ((rp - r0) / h[:, None]).T
    try:
        step = np.linalg.solve(J, -r0[0])
    except np.linalg.LinAlgError:
        step = np.linalg.lstsq(J, -r0[0], rcond=None)[0]
    both = np.vstack([x, x + step])
    _, det = steady.evaluate(vd, both, np.repeat(R, 2), np.repeat(V, 2), np.repeat(dd, 2), bank)

    def q(i):
        return {"roll": d * both[i, 1], "steer": d * both[i, 2], "steer_torque": d * both[i, 8],
                "slip_front": d * det["slip_f"][i], "slip_rear": d * det["slip_r"][i],
                "normal_load_front": both[i, 4], "normal_load_rear": both[i, 5],
                "lateral_force_front": d * det["fy_f"][i],
                "lateral_force_rear": d * det["fy_r"][i], "drive_force": both[i, 6],
                "yaw_rate": 0.0}
    a, b = q(0), q(1)
    return {k: abs(float(b[k] - a[k])) for k in COMPARED}


def _runs_of(out: Outcome):
    """(window runs with their weights in the estimate, dt pair (coarse, fine) or None)."""
    if out.estimate == "dt/2" and out.run_half is not None:
        return [(out.run_half, 1.0)], (out.run_cont or out.run, out.run_half)
    if out.estimate == "extrapolated":
        return [(out.run_half, 2.0), (out.run_cont, -1.0)], (out.run_cont, out.run_half)
    return [(out.run, 1.0)], None


def held_comparison(out: Outcome, tolerances: dict | None = None, bank: float = 0.0) -> None:
    """Compare ``out.state`` with the solver at the held operating point, under error budgets.

    Re-solves the turn at :func:`held_point` (and at radius and speed a relative
    :data:`SENSITIVITY_STEP` beyond it, for the sensitivities), builds each compared quantity's
    :class:`cornering.common.budget.Budget` and fills ``out.held``, ``out.budgets`` and
    ``out.checks``. ``out.bike`` is the solver's model, ``out.run``/``run_cont``/``run_half``
    and ``out.estimate`` say which runs made the estimate (:func:`run_scenario`); their
    histories must still be there. ``tolerances`` are a scenario file's overrides (SI
    :class:`~cornering.common.compare.Tolerance`), ``bank`` the road's inclination [rad].

    The comparison series of a run is its window's samples minus the solver followed along
    the held point, ``X(t) − ∂Q/∂R·(R(t) − R) − ∂Q/∂V·(V(t) − V)`` with R(t) = V(t)/Ω(t): its
    spread and drift (:func:`cornering.common.budget.window_uncertainty`) are the window's
    parts, and the difference of its means between the runs at dt and dt/2 the time step's.
    """
    from ..common.budget import budget, window_uncertainty
    st = out.state
    radius, speed = held_point(st)
    turn = out.scenario.turn
    held = _solve_held(out.bike, turn, radius, speed, bank, find_limit=True)
    out.held = held
    if not held.ok:
        out.error = (f"solver at the held operating point R = {radius:.4f} m, "
                     f"V = {speed:.4f} m/s: {held.message()}")
        out.checks = compare_states(st, solver_state(out.analytic), tolerances)
        return
    eps = SENSITIVITY_STEP
    at_r = _solve_held(out.bike, turn, radius * (1 + eps), speed, bank)
    at_v = _solve_held(out.bike, turn, radius, speed * (1 + eps), bank)
    ref = solver_state(held)
    sens = {q: ((getattr(at_r, q) - ref[q]) / (eps * radius) if at_r.converged else 0.0,
                (getattr(at_v, q) - ref[q]) / (eps * speed) if at_v.converged else 0.0)
            for q in COMPARED}

    def series(run):
        w = settled_window(run)
        if w is None:
            return None
        r_t = w["speed"] / w["yaw_rate"]
        return w["t"], r_t, w["speed"], {q: w[q] - sens[q][0] * (r_t - radius)
                                         - sens[q][1] * (w["speed"] - speed) for q in COMPARED}

    window_runs, pair = _runs_of(out)
    win = [(series(r), c) for r, c in window_runs]
    dts = [series(r) for r in pair] if pair else None
    residual = _solver_residual_effect(out.bike, held, bank)
    stand_in = {}
    if out.bike.tyre_model == "ideal":
        from ..bike.params import STIFF_TYRE_STIFFNESS
        for side in ("front", "rear"):
            load = getattr(held, f"normal_load_{side}")
            stand_in[f"slip_{side}"] = (abs(getattr(held, f"lateral_force_{side}"))
                                        / (STIFF_TYRE_STIFFNESS * max(load, 1e-9)))
    # how well the window fixes the held point (its mean radius and speed)
    s0 = win[0][0]
    se_r = se_v = math.nan
    if s0 is not None:
        se_r = window_uncertainty(s0[1], s0[0])[0]
        se_v = window_uncertainty(s0[2], s0[0])[0]
    budgets = {}
    for q in COMPARED:
        spread = drift = math.nan
        if all(s is not None for s, _ in win):
            parts = [(c, window_uncertainty(s[3][q], s[0])) for s, c in win]
            spread = math.sqrt(sum((c * p[0]) ** 2 for c, p in parts))
            drift = math.sqrt(sum((c * p[1]) ** 2 for c, p in parts))
        dt_part = math.nan
        if dts is not None and all(s is not None for s in dts):
            dt_part = float(np.mean(dts[1][3][q]) - np.mean(dts[0][3][q]))
        held_part = math.hypot(sens[q][0] * se_r, sens[q][1] * se_v)
        budgets[q] = budget(q, ref[q], override=(tolerances or {}).get(q), dt=dt_part,
                            spread=spread, drift=drift, solver=residual[q], held=held_part,
                            stand_in=stand_in.get(q, 0.0))
    out.budgets = budgets
    out.checks = compare_states(st, ref, None, budgets)


def check_run(bike, run, tolerances: dict | None = None, dt_check: bool = True) -> Outcome:
    """The cross-validation's comparison for one run of ``simulate`` (what the CLI prints).

    ``bike`` is the model simulated (posture and hub motors applied), ``run`` its
    ``SimResult`` with history and final state. When the run settled and ``dt_check``, it is
    continued from its settled state at dt and at dt/2 over the same stretch of time, exactly as
    :func:`run_scenario` does, so the verdict is the one ``validate`` gives for that turn.
    Without the continuations the raw run is compared and the time step's effect is not
    measured: the tolerances are then the fixed ceiling table. Returns an :class:`Outcome`
    (``held``, ``budgets``, ``checks``; ``analytic`` the commanded turn).
    """
    from ..bike.simulation import TYRE_STIFFNESS, simulate_turn
    from ..bike.steady import solve_turn
    from ..bike.variants import Posture
    t0 = time.perf_counter()
    cfg = run.config
    bank = float(getattr(cfg.surface, "bank", 0.0)) if cfg is not None else 0.0
    sc = Scenario("", bike.name, run.radius, run.speed, None, run.turn,
                  cfg.dt if cfg else math.nan, cfg.duration if cfg else math.nan,
                  cfg.init if cfg else "", Posture(), bank, ())
    out = Outcome(sc, bike=bike, run=run, state=dict(run.state or {}), estimate="raw")
    try:
        out.analytic = solve_turn(bike, run.radius, speed=run.speed, turn=run.turn, bank=bank,
                                  tyre_stiffness=TYRE_STIFFNESS)
        if run.settled and dt_check and run.final_state is not None and cfg is not None:
            out.run_cont, out.run_half = (
                simulate_turn(bike, run.radius, run.speed, run.turn,
                              config=dataclasses.replace(cfg, dt=step, resume=run, gui=False))
                for step in (cfg.dt, cfg.dt / 2))
            if out.run_cont.settled and out.run_half.settled:
                out.state, out.estimate = best_estimate(out.run_cont.state, out.run_half.state,
                                                        out.analytic, tolerances)
        held_comparison(out, tolerances, bank=bank)
    except ValueError as exc:
        out.error = str(exc.args[0] if exc.args else exc)
    finally:
        out.wall_time = time.perf_counter() - t0
    return out


def _check_modes(out: Outcome) -> None:
    """The modes of the settled run against the dynamic model's (issue 13)."""
    from .stability import check_stability
    out.stability = check_stability(out)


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
        # a copy without the link, not re-validated: a continuation of an init='analytic' run
        # has no initial_attitude of its own, which SimConfig refuses without its resume
        import copy
        config = copy.copy(config)
        object.__setattr__(config, "resume", None)
    return dataclasses.replace(run, history={}, final_state=None, config=config)


def scenario_outcome(sc: Scenario, extrapolate_dt: bool = True,
                     keep_history: bool = False, stability: bool = False) -> Outcome:
    """The work item of a validation sweep: :func:`run_scenario`, never raising.

    A top-level function of its arguments alone, so a sweep can run it in another process or on
    a Dask worker and get the same Outcome back. An unexpected exception becomes the outcome's
    ``error`` (one line). Unless ``keep_history``, the runs' time series and resume states are
    dropped (0.6 MB of a 20 kB Outcome; nothing in the CSV or the report uses them).
    """
    try:
        out = run_scenario(sc, extrapolate_dt=extrapolate_dt, stability=stability)
    except Exception as exc:    # a worker must answer for every scenario
        text = str(exc).strip().splitlines()
        return Outcome(sc, error=f"{type(exc).__name__}: {text[0] if text else ''}")
    if not keep_history:
        out.run, out.run_cont, out.run_half = (_slim(r) for r in
                                               (out.run, out.run_cont, out.run_half))
    return out


def run_scenarios(scenarios, extrapolate_dt: bool = True, jobs: int = 1, scheduler=None,
                  progress=None, on_outcome=None, keep_history: bool = False,
                  stability: bool = False) -> list:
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
    stability : bool
        Check every scenario's modes, not only those with ``stability: true``.

    The Outcomes are the same whichever executor ran them, except for the wall times.
    """
    from ..common.sweep import run as sweep_run
    fn = functools.partial(scenario_outcome, extrapolate_dt=extrapolate_dt,
                           keep_history=keep_history, stability=stability)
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
    compared = o.held if o.held is not None and o.held.ok else o.analytic
    for key, name, f, _ in QUANTITIES:
        v = o.state.get(key)
        row[f"sim_{name}"] = None if v is None else v * f
        row[f"solver_{name}"] = getattr(compared, key) * f if compared else None
        if key in checks:
            c = checks[key]
            row[f"error_{name}"] = c.error * f if math.isfinite(c.error) else None
            row[f"tolerance_{name}"] = c.allowed * f if math.isfinite(c.allowed) else None
            row[f"pass_{name}"] = c.passed
    row["sim_radius_m"] = o.state.get("radius")
    row["sim_speed_mps"] = o.state.get("speed")
    row.update(budget_row(o))
    for key, name, f, _ in QUANTITIES:
        v = getattr(o.rigid, key) if o.rigid is not None and o.rigid.ok else None
        row[f"solver_rigid_{name}"] = None if v is None else v * f
    for tag, r in (("dt", o.run_cont or o.run), ("half_dt", o.run_half)):
        st = (r.state or {}) if r is not None else {}
        for key, name, f, _ in QUANTITIES:
            v = st.get(key)
            row[f"sim_{tag}_{name}"] = None if v is None else v * f
    row.update(_modes_row(o))
    row["all_pass"] = o.passed
    row.update(provenance())
    return row


#: What the CSV calls each budget part (``budget_<part>_<quantity>``).
BUDGET_COLUMN_PARTS = ("dt", "spread", "drift", "solver", "held", "stand_in")


def budget_columns() -> list[str]:
    """The held operating point, the commanded solution and each quantity's error budget."""
    from ..common.report import PUBLIC, QUANTITIES
    cols = ["held_radius_m", "held_speed_mps", "coverage_factor"]
    for q in COMPARED:
        name = PUBLIC[q][0]
        cols += [f"budget_{p}_{name}" for p in BUDGET_COLUMN_PARTS]
        cols += [f"uncertainty_{name}", f"floor_{name}", f"ceiling_{name}",
                 f"tolerance_from_{name}"]
    cols += [f"solver_commanded_{name}" for _, name, *_ in QUANTITIES]
    return cols


def budget_row(o: Outcome) -> dict:
    """The :func:`budget_columns` of one Outcome (units as the quantity's)."""
    from ..common.budget import COVERAGE
    from ..common.report import PUBLIC, QUANTITIES

    def num(v, f):
        return v * f if v is not None and math.isfinite(v) else None
    row = {"held_radius_m": o.held.radius if o.held is not None else None,
           "held_speed_mps": o.held.speed if o.held is not None else None,
           "coverage_factor": COVERAGE if o.budgets else None}
    for q in COMPARED:
        name, f = PUBLIC[q]
        b = o.budgets.get(q)
        for p in BUDGET_COLUMN_PARTS:
            row[f"budget_{p}_{name}"] = num(getattr(b, p), f) if b else None
        row[f"uncertainty_{name}"] = num(b.combined, f) if b else None
        row[f"floor_{name}"] = num(b.floor, f) if b else None
        row[f"ceiling_{name}"] = num(b.ceiling, f) if b else None
        row[f"tolerance_from_{name}"] = b.bound if b else None
    for key, name, f, _ in QUANTITIES:
        row[f"solver_commanded_{name}"] = getattr(o.analytic, key) * f if o.analytic else None
    return row


def _modes_row(o: Outcome) -> dict:
    """The modes' columns (:func:`cornering.harness.stability.stability_columns`)."""
    from .stability import stability_row
    return stability_row(o.stability)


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
    cols += budget_columns()
    cols += [f"solver_rigid_{name}" for _, name, *_ in QUANTITIES]
    for tag in ("dt", "half_dt"):
        cols += [f"sim_{tag}_{name}" for _, name, *_ in QUANTITIES]
    from .stability import stability_columns
    cols += stability_columns()
    cols += ["all_pass", "cornering_version", "git_commit"]
    return cols


__all__ = ["run_scenario", "run_scenarios", "scenario_outcome", "outcome_row",
           "settled_columns", "extrapolate", "Outcome", "COMPARED", "TOLERANCES",
           "held_comparison", "held_point", "check_run", "budget_columns", "budget_row"]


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
    return write(outcomes, outdir, total_wall, (budget_section,) + tuple(sections))


def budget_markdown(outcomes: list, rows: list) -> str:
    """The report's error-budget sections (Markdown).

    The held operating points, and per quantity the tolerance over the set against the old
    fixed table, with its budget parts (:func:`budget_table`).
    """
    from ..common.budget import COVERAGE
    header, body = budget_table(rows)
    if not body:
        return ""
    L = ["", "## The operating point the simulation held", "",
         "Compared against the solver solved again at the held point, R = V/Ω of the rear "
         "contact (V its mean speed, Ω the yaw rate); the commanded solution is in the CSV "
         "(`solver_commanded_*`).", "",
         "| scenario | commanded R [m] | held R [m] | mean distance from the centre [m] | "
         "commanded V [m/s] | held V [m/s] |", "|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("held_radius_m") is None:
            continue
        L.append(f"| {r['scenario']} | {r['radius_m']:g} | {r['held_radius_m']:.4f} | "
                 f"{r['sim_radius_m']:.4f} | {r['speed_mps']:.3f} | {r['held_speed_mps']:.4f} |")
    L += ["", "## Error budgets", "",
          f"Tolerance = min(ceiling, max(floor, {COVERAGE:g} × combined uncertainty)); the "
          "combined uncertainty is the root sum of squares of the parts (medians over the set "
          "here; every scenario's in the CSV: `budget_<part>_*`, `uncertainty_*`, `floor_*`, "
          "`ceiling_*`, `tolerance_from_*`). The ceiling is the old fixed table.", "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    L += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(L) + "\n"


def budget_table(rows: list) -> tuple[list, list]:
    """(header, rows) of the error-budget table: per quantity, medians over the set."""
    import statistics

    from ..common.report import PUBLIC, unit_of
    header = ["quantity", "median tolerance", "old fixed table (median)",
              "set by budget / floor / ceiling / override"] + [
        f"median {p}" for p in BUDGET_COLUMN_PARTS] + ["worst error / tolerance"]
    body = []
    for q in COMPARED:
        name = PUBLIC[q][0]
        unit = unit_of(name)
        got = [r for r in rows if r.get(f"tolerance_{name}") is not None
               and r.get(f"uncertainty_{name}") is not None]
        if not got:
            continue

        def med(key):
            vals = [r[key] for r in got if r.get(key) is not None]
            return statistics.median(vals) if vals else math.nan
        bounds = [r.get(f"tolerance_from_{name}") for r in got]
        counts = " / ".join(str(bounds.count(b)) for b in ("budget", "floor", "ceiling",
                                                          "override"))
        ratios = [(abs(r[f"error_{name}"]) / r[f"tolerance_{name}"], r["scenario"])
                  for r in got if r.get(f"error_{name}") is not None and r[f"tolerance_{name}"]
                  and r.get("settled") is not False]
        worst = max(ratios) if ratios else (math.nan, "-")
        body.append([name, f"{med(f'tolerance_{name}'):.3g} {unit}",
                     f"{med(f'ceiling_{name}'):.3g} {unit}", counts]
                    + [f"{med(f'budget_{p}_{name}'):.2g}" for p in BUDGET_COLUMN_PARTS]
                    + [f"{worst[0]:.2f} ({worst[1]})"])
    return header, body


def budget_section(page, outcomes, rows) -> None:
    """The report page's error-budget section (:mod:`cornering.harness.validation_report`)."""
    from ..common.budget import COVERAGE
    header, body = budget_table(rows)
    if not body:
        return
    page.add_section("Error budgets and the held operating point")
    page.add_text(f"Tolerance = min(ceiling, max(floor, {COVERAGE:g} × combined uncertainty)), "
                  "the combined uncertainty the root sum of squares of the parts: the time "
                  "step's effect (dt), the settled window's spread and drift, the solver's "
                  "residual, the held point's own uncertainty and, for ideal tyres, the stiff "
                  "stand-in's slip. The ceiling is the old fixed table; every scenario's parts "
                  "are in the CSV. The solver is solved again at the operating point each run "
                  "held (R = V/Ω of the rear contact); the commanded solution is in the CSV "
                  "as solver_commanded_*.")
    page.add_table(header, body, caption="Medians over the set")
