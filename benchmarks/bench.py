"""Benchmarks: figures printed as ratios against baselines measured in the same run.

Usage::

    python benchmarks/bench.py            # solver, map and modes
    python benchmarks/bench.py --sim      # also the simulation
    python benchmarks/bench.py --modes    # only the modes (dynamic model)
    python benchmarks/bench.py --quick    # naive map loop on a quarter of the grid; one
                                          # repeat of each simulated settle
    python benchmarks/bench.py --solver-baseline REV[,REV]   # one solve and the map against
                                          # each REV's (default: issue 17's commit and the
                                          # solver before its target 4)
    python benchmarks/bench.py --crossval # one cross-validation scenario, with the held-point
                                          # error-budget comparison and with the old one
    python benchmarks/bench.py --cli      # only the command line's start-up
    python benchmarks/bench.py --settle   # the settle test over the cross-validation set
    python benchmarks/bench.py --envelope 200   # pass rates of 200 random turns per bike
    python benchmarks/bench.py --overall  # the whole set and one scenario against the commit
                                          # issue 17 was filed at (benchmarks/overall.py)
    python benchmarks/bench.py --sim --settle --overall   # every issue-17 target in one run

Machines here are noisy: every figure is the median of several repeats, and the headline numbers
are ratios against a baseline timed in the same process.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

# one core: the map figure is a single-core figure, so keep BLAS from threading
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402


def timed(fn, repeat=5):
    """Median wall and CPU time of ``fn()`` over ``repeat`` runs [s], and its last result."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out


#: The same-run baselines of :func:`bench_solver`, exported with ``git archive`` as
#: benchmarks/overall.py does: the commit issue 17 was filed at (its "today", with the flat
#: package layout) and the solver just before its target 4 (one solve under 2 ms).
SOLVER_BASELINE = "df583b4,c16fc01"

_SOLVE_TIMER = """
import statistics, sys, time
try:                                 # before the bike subpackage (df583b4); first, since the
    from cornering.params import load_bike        # editable install would supply today's
    from cornering.steady import solve_turn       # cornering.bike to an older tree
    from cornering.maps import compute_map
except ImportError:
    from cornering.bike.params import load_bike
    from cornering.bike.steady import solve_turn
    from cornering.bike.maps import compute_map
bike = load_bike("motorcycle1")
solve_turn(bike, 50.0, 20.0)
one = []
for _ in range(7):
    t0 = time.perf_counter()
    for _ in range(20):
        solve_turn(bike, 50.0, 20.0)
    one.append((time.perf_counter() - t0) / 20)
maps = []
for _ in range(int(sys.argv[1])):
    t0 = time.perf_counter()
    compute_map(bike, n_radius=60, n_speed=60)
    maps.append(time.perf_counter() - t0)
print(min(one), statistics.median(maps) if maps else 0.0)
"""


def _solver_against_baseline(rev: str, rounds: int, map_repeat: int):
    """One solve and one 60 x 60 map, today's code against ``rev``'s, in alternating
    subprocesses (baseline, today, ...): medians over ``rounds`` of (one solve [s], map [s])
    for each, or None when ``rev`` cannot be exported."""
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from overall import ROOT, export

    with tempfile.TemporaryDirectory() as tmp:
        try:
            old_src = export(rev, Path(tmp)) / "src"
        except SystemExit as e:
            print(f"  (no same-run baseline: {e})")
            return None
        out = {"baseline": [], "today": []}
        for _ in range(rounds):
            for name, src in (("baseline", old_src), ("today", ROOT / "src")):
                env = dict(os.environ, PYTHONPATH=str(src))
                p = subprocess.run([sys.executable, "-c", _SOLVE_TIMER, str(map_repeat)],
                                   env=env, capture_output=True, text=True, check=True,
                                   cwd=src.parent)
                out[name].append(tuple(float(v) for v in p.stdout.split()))
    return {k: tuple(statistics.median(col) for col in zip(*v)) for k, v in out.items()}


def bench_solver(quick: bool, baseline: str = SOLVER_BASELINE):
    from cornering.bike import steady
    from cornering.bike.maps import compute_map
    from cornering.bike.params import load_bike
    from cornering.bike.steady import max_feasible_speed, solve_turn

    bike = load_bike("motorcycle1")
    t_one, _, res = timed(lambda: solve_turn(bike, 50.0, 20.0), repeat=9)
    calls = []
    evaluate = steady.evaluate
    steady.evaluate = lambda *a, **k: calls.append(a[1].shape[0]) or evaluate(*a, **k)
    try:
        solve_turn(bike, 50.0, 20.0)
    finally:
        steady.evaluate = evaluate
    args = _evaluate_args(steady, bike, res, 10)
    t_eval, _, _ = timed(lambda: evaluate(*args), repeat=9)
    print(f"one solve (Motorcycle 1, R = 50 m, V = 20 m/s): {t_one * 1e3:.2f} ms "
          f"({res.iterations} Newton iterations, residual {res.residual:.1e}; {len(calls)} "
          f"evaluations of {max(calls)} states at most, one of 10 states "
          f"{t_eval * 1e3:.2f} ms: {t_one / t_eval:.1f} evaluations' worth; target < 2 ms)")
    for rev in filter(None, (baseline or "").split(",")):
        r = _solver_against_baseline(rev, 2 if quick else 3, 1 if quick else 3)
        if r:
            (o1, om), (n1, nm) = r["baseline"], r["today"]
            print(f"  against {rev} in the same run (alternating processes): one solve "
                  f"{n1 * 1e3:.2f} ms against {o1 * 1e3:.2f} ms ({n1 / o1:.2f}x), the 60 x 60 "
                  f"map {nm:.3f} s against {om:.3f} s ({nm / om:.2f}x)")
    from cornering.bike.steady import solve_batch
    t_b, _, (b, *_rest) = timed(lambda: solve_batch(bike, 50.0, speed=20.0, broyden=True),
                                repeat=9)
    t_n, _, (bn, *_rest) = timed(lambda: solve_batch(bike, 50.0, speed=20.0, broyden=False),
                                 repeat=9)
    t_g, _, (bg, *_rest) = timed(lambda: solve_batch(bike, 50.0, speed=20.0, broyden=False,
                                                     slip_guess=True), repeat=9)
    print(f"  the Newton core of one turn from the maps' first guess: full Newton "
          f"{t_n * 1e3:.2f} ms ({int(bn.iterations[0])} iterations) against Broyden's updates "
          f"{t_b * 1e3:.2f} ms ({int(b.iterations[0])} iterations): {t_b / t_n:.2f}x; from the "
          f"single turns' guess with the tyres' slips {t_g * 1e3:.2f} ms "
          f"({int(bg.iterations[0])} iterations)")

    t_map, c_map, m = timed(lambda: compute_map(bike, n_radius=60, n_speed=60), repeat=5)
    radii, speeds = m.radius, m.speed
    rows = speeds[::4] if quick else speeds
    cols = radii[::4] if quick else radii
    t0 = time.perf_counter()
    naive_ok = 0
    for v in rows:
        for r in radii:
            naive_ok += solve_turn(bike, float(r), float(v), find_limit=False).ok
    t_points = (time.perf_counter() - t0) * (len(speeds) / len(rows))
    t0 = time.perf_counter()
    limits = [max_feasible_speed(bike, float(r)) for r in cols]
    t_limits = (time.perf_counter() - t0) * (len(radii) / len(cols))
    t_naive = t_points + t_limits
    j = np.searchsorted(radii, cols)
    limit_inside = m.max_speed[j] < speeds[-1]      # elsewhere the map's value is a lower bound
    agree = np.nanmax(np.abs(np.array(limits, dtype=float) / m.max_speed[j] - 1.0)[limit_inside])
    print(f"60 x 60 map, vectorised, grip-limit line included: {t_map:.3f} s wall, "
          f"{c_map:.3f} s CPU on one core ({int(m.feasible.sum())} feasible points)")
    note = " (extrapolated from 1/4 of the grid)" if quick else ""
    print(f"60 x 60 map, per-point solver{note}: {t_naive:.1f} s "
          f"({t_points:.1f} s for the 3600 turns, one solve_turn each, {t_limits:.1f} s for the "
          f"limit line, one max_feasible_speed per radius)")
    print(f"  speed-up of the vectorised map over the per-point solver: {t_naive / t_map:.0f}x")
    print(f"  one map costs as much as {t_map / t_one:.0f} single solves; where the grip limit "
          f"lies inside the grid, the two paths' limit speeds agree to {agree:.1e} (relative)")


def _evaluate_args(steady, bike, res, n):
    """Arguments of ``steady.evaluate`` for ``n`` copies of the solved turn ``res``."""
    vd = steady.VehicleData.from_bike(bike)
    b, *_ = steady.solve_batch(bike, res.radius, speed=res.speed, vd=vd)
    x = np.repeat(b.x[:, :-1], n, axis=0)
    return vd, x, np.full(n, res.radius), np.full(n, res.speed), np.ones(n), 0.0


def bench_modes(quick: bool):
    """The dynamic model's modes (issue 12), against the issue's targets: one turn < 20 ms, a
    root locus of 100 speeds < 2 s, the 60 x 60 stability map < 10 s on one core. The
    baselines are the steady solver's own solve_turn and compute_map, timed in the same run."""
    import math as _m

    from cornering.bike.maps import compute_map
    from cornering.bike.modes import root_locus, stability, stability_map
    from cornering.bike.params import load_bike
    from cornering.bike.steady import solve_turn

    bike = load_bike("motorcycle1")
    rep = 3 if quick else 9
    t_solve, _, res = timed(lambda: solve_turn(bike, 50.0, 20.0), repeat=rep)
    t_modes, c_modes, st = timed(lambda: stability(bike, 50.0, 20.0, steady=res), repeat=rep)
    t_both, _, _ = timed(lambda: stability(bike, 50.0, 20.0), repeat=rep)
    t_str, _, _ = timed(lambda: stability(bike, _m.inf, 20.0), repeat=rep)
    print(f"modes of one turn (Motorcycle 1, R = 50 m, V = 20 m/s, {len(st.eigenvalues)} "
          f"eigenvalues): {t_modes * 1e3:.1f} ms wall, {c_modes * 1e3:.1f} ms CPU given the "
          f"solver's turn (target < 20 ms), "
          f"{t_both * 1e3:.1f} ms with the solve; the solve alone {t_solve * 1e3:.1f} ms "
          f"(modes = {t_modes / t_solve:.2f}x a solve); straight running {t_str * 1e3:.1f} ms")
    speeds = [i * 59.0 / 99 + 1.0 for i in range(100)]
    r = 1 if quick else 3
    for label, kw in (("straight running", {}), ("R = 50 m", {"radius": 50.0}),
                      ("0.5 g", {"lateral_accel": 0.5 * 9.81})):
        t_loc, c_loc, loc = timed(lambda kw=kw: root_locus(bike, speeds, **kw), repeat=r)
        held = sum(x is not None for x in loc.results)
        print(f"root locus of 100 speeds, 1-60 m/s, {label}: {t_loc:.2f} s wall, {c_loc:.2f} s "
              f"CPU (target < 2 s; "
              f"{held} turns held), {t_loc / t_solve:.0f} solves' worth")
    t_map, _, m = timed(lambda: compute_map(bike, n_radius=60, n_speed=60), repeat=r)
    t_smap, c_smap, sm = timed(lambda: stability_map(bike, cornering_map=m), repeat=1 if quick
                               else 2)
    n = int(m.feasible.sum())
    print(f"60 x 60 stability map ({n} held turns): {t_smap:.2f} s wall, {c_smap:.2f} s CPU "
          f"on one core given the cornering map (target < 10 s), {t_smap + t_map:.2f} s with "
          f"it; the cornering map alone {t_map:.2f} s ({t_smap / t_map:.0f}x); "
          f"{t_smap / max(n, 1) * 1e3:.2f} ms a turn")


def _bare_steps_per_second(bike, dt, substeps=1, n=20000, repeat=5):
    """Bare ``stepSimulation`` of the same URDF with the same engine settings, no callback:
    integrator steps of ``dt`` per wall second (median of ``repeat``), stepping ``substeps``
    per call as the simulation does."""
    from cornering.bike.simulation import _Engine
    eng = _Engine(bike, dt, bike.gravity, False, substeps=substeps)
    try:
        step, cid = eng.pb.stepSimulation, eng.cid
        calls = max(1, n // substeps)

        def run():
            for _ in range(calls):
                step(cid)
        t, _, _ = timed(run, repeat=repeat)
        return calls * substeps / t
    finally:
        eng.close()


def _profile_step(bike, config, n=20000):
    """Cost of each part of one tyre-and-controller step [µs], timed in isolation at a
    rolling state (each call repeated ``n`` times; the best of three)."""
    from cornering.bike import simulation as S
    from cornering.bike.controller import RiderController, default_gains
    from cornering.common.settle import SettleThresholds, check_settled
    eng = S._Engine(bike, config.dt, bike.gravity, False, substeps=config.substeps)
    try:
        pb, cid, body = eng.pb, eng.cid, eng.body
        S._start(bike, 50.0, 20.0, 1.0, config, eng)
        for _ in range(1000):
            pb.stepSimulation(cid)
        fw, rw = eng.link["front_wheel"], eng.link["rear_wheel"]
        joints = [eng.joint[k] for k in ("steer", "front_axle", "rear_axle")]
        fk = S._wheel_constants(bike.front_wheel, config)
        rk = S._wheel_constants(bike.rear_wheel, config)
        front, rear = S._flat_wheel(fk, 0.0), S._flat_wheel(rk, 0.0)
        ls = pb.getLinkStates(body, [fw, rw], 1, 1, cid)
        js = pb.getJointStates(body, joints, cid)
        tf, tr = front(ls[0], js[1][1]), rear(ls[1], js[2][1])
        W, TQ = pb.WORLD_FRAME, pb.TORQUE_CONTROL
        gains = default_gains(radius=50.0, speed=20.0, wheelbase=bike.wheelbase,
                              mass=bike.mass, rear_radius=bike.rear_wheel.radius,
                              spin_inertia_sum=1.0, rolling_resistance=0.015,
                              gravity=bike.gravity, steer_inertia=S.steer_axis_inertia(bike))
        ctrl = RiderController(50.0, 20.0, gains)
        sampler = S._Sampler(eng, 0.0)
        buf = np.random.default_rng(0).random((400, len(S.ROW_KEYS)))
        hist = {k: buf[:, j] for j, k in enumerate(S.ROW_KEYS)}
        h = config.dt * config.substeps
        stride = max(1, int(round(config.record_every / h)))
        window = int(round(config.settle_window / config.record_every))
        check_stride = stride * max(1, int(round(0.1 / (stride * h))))
        parts = [
            ("stepSimulation (all substeps)", 1, lambda: pb.stepSimulation(cid)),
            ("getLinkStates (2 wheels)", 1, lambda: pb.getLinkStates(body, [fw, rw], 1, 1, cid)),
            ("getJointStates (3 joints)", 1, lambda: pb.getJointStates(body, joints, cid)),
            ("tyres (2 wheels, contact + law)", 1,
             lambda: (front(ls[0], js[1][1]), rear(ls[1], js[2][1]))),
            ("  of which the tyre law (2 calls)", 0,
             lambda: (fk[4](0.01, 0.7, 1000.0, 1e-3), rk[4](0.01, 0.7, 1400.0, 1e-3))),
            ("apply forces and torques (4 calls)", 1,
             lambda: (pb.applyExternalForce(body, fw, tf[0], tf[1], W, cid),
                      pb.applyExternalTorque(body, fw, tf[2], W, cid),
                      pb.applyExternalForce(body, rw, tr[0], tr[1], W, cid),
                      pb.applyExternalTorque(body, rw, tr[2], W, cid))),
            ("joint torques (1 call)", 1,
             lambda: pb.setJointMotorControlArray(body, joints[::2], TQ, forces=[1.0, 2.0],
                                                  physicsClientId=cid)),
            ("controller update", 1,
             lambda: ctrl.update(0.7, 0.0, 5e-3, 0.0, 50.0, 0.0, 20.0, h)),
            (f"history sample (every {stride} steps)", 1.0 / stride,
             lambda: sampler(0.0, ls[0], ls[1], tf, tr, 1.0, 0.0, 0.0, 0.0, 50.0, 20.0, 0.7,
                             ctrl, 0.0, 50.0)),
            (f"settle check (every {check_stride} steps)", 1.0 / check_stride,
             lambda: check_settled(hist, 0, window, 50.0, 20.0, SettleThresholds())),
        ]
        out = []
        for name, weight, fn in parts:
            m = max(200, int(n * min(1.0, weight or 1.0)))
            best = math.inf
            for _ in range(3):
                t0 = time.perf_counter()
                for _ in range(m):
                    fn()
                best = min(best, (time.perf_counter() - t0) / m)
            out.append((name, weight, best * 1e6))
        return out
    finally:
        eng.close()


def _settled_answer(bike, config, substeps, repeat):
    """Venox R = 50 m, V = 20 m/s from the simple guess until settled; compared with the solver
    (with the simulation's radial tyre stiffness). Each of ``repeat`` runs is preceded by a
    bare-engine timing at the same dt and substeps, so every ratio is of two timings taken
    moments apart; medians are reported."""
    from cornering.common.compare import compare_states, solver_state
    from cornering.bike.simulation import TYRE_STIFFNESS, simulate_turn
    from cornering.bike.steady import solve_turn
    runs, bare = [], []
    for _ in range(repeat):
        bare.append(_bare_steps_per_second(bike, config.dt, substeps, n=10000, repeat=3))
        runs.append(simulate_turn(bike, 50.0, 20.0, config=config))
    run = runs[-1]
    sol = solve_turn(bike, 50.0, 20.0, tyre_stiffness=TYRE_STIFFNESS)
    checks = compare_states(run.state, solver_state(sol))
    worst = max(checks, key=lambda c: abs(c.error) / c.allowed)
    rates = [r.diagnostics["steps_per_wall_second"] for r in runs]
    return dict(
        run=run, wall=statistics.median(r.wall_time for r in runs),
        loop_rate=statistics.median(rates), bare=statistics.median(bare),
        cost_ratio=statistics.median(b / r for b, r in zip(bare, rates)),
        rtf=statistics.median(r.diagnostics["realtime_factor"] for r in runs),
        passed=run.settled and all(c.passed for c in checks),
        worst=abs(worst.error) / worst.allowed, worst_q=worst.quantity)


def bench_sim(quick: bool = False):
    """Simulation step against the bare engine, and the wall time to a settled answer."""
    import dataclasses

    from cornering.bike.params import load_bike
    from cornering.bike.simulation import SimConfig, auto_substeps, spin_mode_rate

    bike = load_bike("venox")
    chosen = SimConfig()                          # the defaults
    previous = SimConfig(dt=5.0e-4, substeps=1)   # before issue 6: tyres every 0.5 ms step
    repeat = 1 if quick else 3
    dt = chosen.dt
    k = chosen.substeps or auto_substeps(bike, 20.0, dt)
    rate = spin_mode_rate(bike, 20.0)
    how = "given" if chosen.substeps else (f"automatic: spin mode {rate:.0f} 1/s, "
                                           f"lambda*h = {rate * dt * k:.2f}")
    print(f"simulation, Venox URDF, R = 50 m, V = 20 m/s; default configuration dt = "
          f"{dt * 1e3:g} ms, substeps = {k} ({how}): tyres and controller every "
          f"{dt * k * 1e3:g} ms")
    bare = _bare_steps_per_second(bike, dt)
    bare_sub = _bare_steps_per_second(bike, dt, k) if k > 1 else bare
    bare_ref = bare if dt == 5.0e-4 else _bare_steps_per_second(bike, 5.0e-4)
    print(f"  bare stepSimulation at dt {dt * 1e3:g} ms: {bare:,.0f} steps/s "
          f"= {bare * dt:.0f}x real time")
    if k > 1:
        print(f"  bare stepSimulation at dt {dt * 1e3:g} ms, {k} substeps per call: "
              f"{bare_sub:,.0f} steps/s = {bare_sub * dt:.0f}x real time (the floor)")
    if dt != 5.0e-4:
        print(f"  bare stepSimulation at dt 0.5 ms: {bare_ref:,.0f} steps/s")

    print("  per-step profile of the chosen configuration [us per tyre-and-controller step]:")
    total = 0.0
    for name, weight, us in _profile_step(bike, dataclasses.replace(chosen, substeps=k)):
        if weight:
            total += weight * us
        share = f"{weight * us:6.2f}" if weight else "      "
        print(f"    {name:40s} {us:6.2f} per call {share} per step")
    print(f"    {'sum of the parts':40s}        {total:13.2f} per step "
          f"= {total / k:.2f} per {dt * 1e3:g} ms physics step")

    for label, cfg in (("chosen", chosen), ("previous", previous)):
        a = _settled_answer(bike, cfg, cfg.substeps or k, repeat)
        run = a["run"]
        step_us = 1e6 / a["loop_rate"]
        print(f"  {label} (dt {cfg.dt * 1e3:g} ms, substeps {cfg.substeps or k}): our step loop "
              f"{a['loop_rate']:,.0f} physics steps/s ({step_us:.1f} us each) beside bare "
              f"stepSimulation {a['bare']:,.0f} steps/s at the same dt and substeps: "
              f"{a['cost_ratio']:.2f}x the bare step's cost; {a['rtf']:.1f}x real time")
        settled = f"settled at {run.settle_time:.2f} s simulated" if run.settled else \
            f"NOT settled ({run.reason})"
        print(f"    Venox R = 50 m, V = 20 m/s from the simple guess: {settled}, wall "
              f"{a['wall']:.2f} s (median of {repeat}); against the solver: "
              f"{'PASS' if a['passed'] else 'FAIL'}, worst {a['worst']:.3f} of its tolerance "
              f"({a['worst_q']})")
        if label == "chosen":
            chosen_a = a
    print(f"  same-run gain of the chosen over the previous configuration: wall time to the "
          f"settled answer {a['wall'] / chosen_a['wall']:.2f}x, step loop "
          f"{chosen_a['rtf'] / a['rtf']:.2f}x")


def _old_comparison(out, tolerances=None, bank=0.0):
    """The comparison step before issue 11: the estimate against the commanded solution, with
    the fixed table (the line ``run_scenario`` had)."""
    from cornering.common.compare import compare_states, solver_state
    out.checks = compare_states(out.state, solver_state(out.analytic), tolerances)


def bench_crossval(quick: bool = False):
    """Mean wall time of one cross-validation scenario, the held-point error-budget comparison
    against the old fixed-table comparison, interleaved in the same run (the simulations are the
    same; only the comparison step differs)."""
    from cornering.harness import validate
    from cornering.harness.scenario import load_scenarios, scenario_files
    scs = [s for f in scenario_files() for s in load_scenarios(f)]
    scs = scs[::8] if quick else scs[::3]
    new_step = validate.held_comparison
    walls = {"before": [], "after": []}
    step = []
    for sc in scs:
        for label in (("before", "after") if len(walls["before"]) % 2 == 0
                      else ("after", "before")):
            validate.held_comparison = _old_comparison if label == "before" else new_step
            try:
                o = validate.run_scenario(sc)
            finally:
                validate.held_comparison = new_step
            walls[label].append(o.wall_time)
            if label == "after":
                t0 = time.perf_counter()
                new_step(o, sc.tolerances, bank=sc.bank)
                step.append(time.perf_counter() - t0)
    before, after = (statistics.mean(walls[k]) for k in ("before", "after"))
    print(f"cross-validation, {len(scs)} scenarios (every {8 if quick else 3}rd of the set), "
          f"each run with the old and the new comparison, interleaved:")
    print(f"  mean wall per scenario: before {before:.3f} s, after {after:.3f} s: "
          f"{after / before:.3f}x (limit 1.33x)")
    print(f"  the held-point comparison with its error budget alone: "
          f"{statistics.mean(step) * 1e3:.1f} ms mean ({statistics.mean(step) / before:.1%} "
          f"of a scenario)")


def bench_cli(repeat: int = 7):
    """The command line's start-up: ``cornering solve``, ``bikes`` and ``show`` against
    ``python -c "import numpy, yaml"``, interleaved and timed in the same run (issue 17, target
    5: each within 3× the baseline)."""
    import subprocess
    import sys
    from pathlib import Path
    exe = Path(sys.executable)
    cmds = {
        "python -c 'import numpy, yaml' (baseline)": [str(exe), "-c", "import numpy, yaml"],
        "cornering solve --bike venox --radius 50 --speed 20":
            [str(exe.with_name("cornering")), "solve", "--bike", "venox", "--radius", "50",
             "--speed", "20"],
        "cornering bikes": [str(exe.with_name("cornering")), "bikes"],
        "cornering show venox": [str(exe.with_name("cornering")), "show", "venox"],
    }
    times = {k: [] for k in cmds}
    for _ in range(repeat):
        for k, argv in cmds.items():
            t0 = time.perf_counter()
            subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
            times[k].append(time.perf_counter() - t0)
    base = statistics.median(times[next(iter(cmds))])
    print(f"\n== command line start-up (median of {repeat}, interleaved)")
    for k, ts in times.items():
        m = statistics.median(ts)
        print(f"  {k:<58} {m:6.3f} s  {m / base:5.2f}x the baseline")


def bench_stability(quick: bool = False):
    """One stability scenario (issue 13), part by part, as multiples of its own settling run.

    The Venox at R = 109 m, 30 m/s (45 deg): the closed-loop run to the settled state (the
    baseline), the two continuations of the equilibrium cross-validation, the linearised
    simulation (7 Jacobians at three holds and three tyre stiffnesses, 3 more at 2 eps, and two
    re-settling runs on the stiffer springs), the two pulse runs and their fit, and the dynamic
    model's modes.
    """
    import dataclasses as _dc

    from cornering.bike import linearsim, perturb
    from cornering.bike.modes import stability
    from cornering.harness.scenario import load_scenarios, scenarios_dir
    from cornering.harness.validate import run_scenario

    (sc,) = [s for s in load_scenarios(scenarios_dir() / "stability" / "stability.yaml")
             if s.name == "stab-venox-r109-v30-left"]
    rep = 1 if quick else 3
    t_all, c_all, o = timed(lambda: run_scenario(sc), repeat=rep)
    t_eq, _, o_eq = timed(lambda: run_scenario(_dc.replace(sc, stability=False)), repeat=rep)
    run, bike = o.run, o.bike
    t_settle = run.wall_time
    t_cont = sum(r.wall_time for r in (o.run_cont, o.run_half))
    t_lin, _, lin = timed(lambda: linearsim.linearise(bike, run, extra_holds=(run.config.dt,)),
                          repeat=rep)
    t_fit, _, fit = timed(lambda: perturb.perturb(bike, run), repeat=rep)
    t_mod, _, _ = timed(lambda: stability(bike, sc.radius, run.speed, steady=o.rigid),
                        repeat=rep)
    print(f"one stability scenario (Venox, R = 109 m, 30 m/s): {t_all:.2f} s wall, "
          f"{c_all:.2f} s CPU; the equilibrium cross-validation alone {t_eq:.2f} s "
          f"(the modes add {t_all / t_eq - 1:.0%})")
    print(f"  settling run {t_settle:.2f} s (the baseline, {run.sim_time:.1f} s simulated): "
          f"continuations at dt and dt/2 {t_cont / t_settle:.2f}x, linearised simulation "
          f"{t_lin / t_settle:.2f}x ({t_lin:.2f} s), pulse runs and fit "
          f"{t_fit / t_settle:.2f}x ({t_fit:.2f} s), dynamic model {t_mod / t_settle:.3f}x "
          f"({t_mod * 1e3:.0f} ms)")


def _fixed_threshold_settled(h, lo, hi, radius, speed):
    """Today's path before issue 20: fixed absolute standard deviations (roll 0.004°, steer
    0.002°, steering torque 0.03 N·m, speed 1e-3 m/s, radius 5 mm), the same radius and speed
    errors, yaw consistency 5e-4."""
    lim = dict(roll=math.radians(0.004), steer=math.radians(0.002), steer_torque=0.03,
               speed=1.0e-3, radius=5.0e-3)
    for k, v in lim.items():
        if not np.std(h[k][lo:hi]) <= v:
            return False
    r, v = np.mean(h["radius"][lo:hi]), np.mean(h["speed"][lo:hi])
    w = np.mean(h["yaw_rate"][lo:hi])
    return (abs(r - radius) <= 0.01 + 2e-4 * radius and abs(v - speed) <= 1e-3 + 1e-4 * speed
            and abs(w * r / v - 1.0) <= 5e-4)


def _long_run(sc, duration, before=False):
    """One cross-validation scenario's settling run, never declared settled, for ``duration``.

    ``before``: the rider as before issue 20 (no lean-in phase from the guess, the path loop's
    bandwidth floor 0.8 of the yaw rate, no roll-rate band), set in this (worker) process for
    this run.
    """
    import cornering.api as api
    import cornering.bike.controller as controller
    import cornering.bike.simulation as simulation
    now = (simulation.LEARN_LEAN, controller.PATH_BANDWIDTH_PER_YAW_RATE,
           controller.K2_BAND_FROUDE, controller.K2_BAND_FROUDE_WIDE)
    if before:
        simulation.LEARN_LEAN = False
        controller.PATH_BANDWIDTH_PER_YAW_RATE = 0.8
        controller.K2_BAND_FROUDE = controller.K2_BAND_FROUDE_WIDE = 0.0
    try:
        from cornering.bike.params import physical
        from cornering.bike.simulation import TYRE_STIFFNESS
        from cornering.common.compare import solver_state
        from cornering.common.settle import SettleThresholds
        bike = physical(api.prepare(sc.bike, sc.turn, sc.posture, list(sc.hub_motors), sc.tyre,
                                    sc.rolling_resistance))
        sol = api.solve(bike, sc.radius, speed=sc.speed, roll=sc.roll, turn=sc.turn,
                        bank_deg=math.degrees(sc.bank), tyre_stiffness=TYRE_STIFFNESS)
        run = api.simulate(bike, sc.radius, sol.speed, turn=sc.turn, dt=sc.dt, duration=duration,
                           init=sc.init, bank_deg=math.degrees(sc.bank),
                           separate_rider=bike.rider is not None and not sc.posture.neutral,
                           thresholds=SettleThresholds(yaw_consistency_rel=-1.0))   # never settles
    finally:
        (simulation.LEARN_LEAN, controller.PATH_BANDWIDTH_PER_YAW_RATE,
         controller.K2_BAND_FROUDE, controller.K2_BAND_FROUDE_WIDE) = now
    return sc.name, sol.radius, sol.speed, solver_state(sol), run.history, before


def bench_settle(jobs: int = 2, duration: float = 60.0):
    """Settling over the cross-validation set, before and after, in the same run.

    Each scenario's settling run is simulated for ``duration`` without stopping, once with the
    rider as it was (today's path: no lean-in phase) and once as it is; both settle tests (the
    fixed thresholds it had, the statistical one now) are then replayed over each history every
    0.1 s, as the step loop checks: the simulated time each declares settled, and how far the
    window it settles on is from the same run's last window (its steady state), the worst
    compared quantity as a fraction of its tolerance.
    """
    from cornering.common.compare import TOLERANCES
    from cornering.common.settle import SettleThresholds, check_settled
    from cornering.common.sweep import run as sweep_run
    from cornering.harness.scenario import load_scenario_files, scenario_files
    scs = [s for s in load_scenario_files(scenario_files()) if not s.error]
    import functools
    t0 = time.perf_counter()
    items = [(sc, before) for before in (True, False) for sc in scs]
    runs = sweep_run(functools.partial(_long_run_item, duration=duration), items, jobs=jobs)
    print(f"settle test: {len(scs)} cross-validation scenarios, each settling run simulated "
          f"{duration:g} s with the rider before and after issue 20 ({time.perf_counter() - t0:.0f}"
          f" s wall, {jobs} jobs); both settle tests replayed on the same histories")
    th = SettleThresholds()
    n = 200
    results = {}
    for name, radius, speed, sol, h, before in runs:
        last = {q: np.mean(h[q][-n:]) for q in TOLERANCES}
        rider = "rider before" if before else "rider now"
        for label, test in (("fixed thresholds",
                             lambda lo, hi: _fixed_threshold_settled(h, lo, hi, radius, speed)),
                            ("statistical test",
                             lambda lo, hi: check_settled(h, lo, hi, radius, speed, th).settled)):
            at = next((hi for hi in range(2 * n, len(h["t"]) + 1, 10) if test(hi - n, hi)), None)
            res = results.setdefault(f"{rider}, {label}", [])
            if at is None:
                res.append((math.inf, math.nan))
                continue
            dev = max(abs(np.mean(h[q][at - n:at]) - last[q]) / TOLERANCES[q].limit(sol[q])
                      for q in TOLERANCES)
            res.append((h["t"][at - 1], dev))
    base = statistics.median(t for t, _ in results["rider before, fixed thresholds"])
    for label, res in results.items():
        ts = [t for t, _ in res]
        devs = [d for _, d in res if math.isfinite(d)]
        med = statistics.median(ts)
        print(f"  {label:34s}: median settle {med:5.2f} s simulated ({med / base:.2f}x today's "
              f"path), slowest {max(ts):.2f} s, {sum(math.isinf(t) for t in ts)} never; the "
              f"window settled on is off the run's steady state by at most {max(devs):.3f} of a "
              f"tolerance (median {statistics.median(devs):.3f})")


def _long_run_item(item, duration):
    sc, before = item
    return _long_run(sc, duration, before)


def bench_envelope(n: int, seed: int = 0, jobs: int = 2):
    """Pass rates of ``n`` random solver-held turns per seed motorcycle
    (:mod:`cornering.harness.envelope`), every failure with its class."""
    from cornering.harness import envelope as env
    t0 = time.perf_counter()
    turns = env.draw_turns(env.SEED_BIKES, n, seed)
    outcomes = env.run_envelope(turns, jobs=jobs)
    print(f"envelope: {n} random turns per seed motorcycle, seed {seed} "
          f"({time.perf_counter() - t0:.0f} s wall, {jobs} jobs)")
    for line in env.summary_text(outcomes):
        print("  " + line)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sim", action="store_true", help="also benchmark the simulation")
    ap.add_argument("--quick", action="store_true", help="shorter naive-loop baseline")
    ap.add_argument("--cli", action="store_true", help="only the command line's start-up")
    ap.add_argument("--modes", action="store_true", help="only the modes of the dynamic model")
    ap.add_argument("--stability", action="store_true",
                    help="only one stability scenario (the modes in the simulation), by part")
    ap.add_argument("--crossval", action="store_true",
                    help="only the cost of one cross-validation scenario, before and after "
                    "the held-point error-budget comparison")
    ap.add_argument("--settle", action="store_true",
                    help="the settle test over the cross-validation set, before and after")
    ap.add_argument("--envelope", type=int, default=0, metavar="N",
                    help="pass rates of N random turns per seed motorcycle")
    ap.add_argument("--jobs", type=int, default=2, help="processes of --settle and --envelope")
    ap.add_argument("--solver-baseline", default=SOLVER_BASELINE, metavar="REV[,REV]",
                    help="commits whose one solve and map are timed in the same run (default "
                    f"{SOLVER_BASELINE}: issue 17's commit and the solver before its target 4); "
                    "'' for none")
    ap.add_argument("--overall", action="store_true",
                    help="also the time to a verdict against a baseline commit "
                    "(benchmarks/overall.py)")
    a = ap.parse_args()
    np.seterr(all="ignore")
    if a.crossval:
        bench_crossval(a.quick)
        return
    if a.cli:
        bench_cli()
        return
    if a.stability:
        bench_stability(a.quick)
        return
    if a.modes:
        bench_modes(a.quick)
        return
    bench_solver(a.quick, a.solver_baseline)
    bench_cli()
    bench_modes(a.quick)
    if a.sim:
        bench_sim(a.quick)
    if a.settle:
        bench_settle(a.jobs)
    if a.envelope:
        bench_envelope(a.envelope, jobs=a.jobs)
    if a.overall:
        import runpy
        import sys
        from pathlib import Path
        sys.argv = [sys.argv[0]]
        runpy.run_path(str(Path(__file__).with_name("overall.py")), run_name="__main__")


if __name__ == "__main__":
    main()
