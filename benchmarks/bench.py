"""Benchmarks: figures printed as ratios against baselines measured in the same run.

Usage::

    python benchmarks/bench.py            # solver and map
    python benchmarks/bench.py --sim      # also the simulation
    python benchmarks/bench.py --quick    # naive map loop on a quarter of the grid

Machines here are noisy: every figure is the median of several repeats, and the headline numbers
are ratios against a baseline timed in the same process.
"""

from __future__ import annotations

import argparse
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


def bench_solver(quick: bool):
    from cornering.maps import compute_map
    from cornering.params import load_bike
    from cornering.steady import max_feasible_speed, solve_turn

    bike = load_bike("motorcycle1")
    t_one, _, res = timed(lambda: solve_turn(bike, 50.0, 20.0), repeat=9)
    print(f"one solve (Motorcycle 1, R = 50 m, V = 20 m/s): {t_one * 1e3:.1f} ms "
          f"({res.iterations} Newton iterations, residual {res.residual:.1e})")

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
    agree = np.nanmax(np.abs(np.array(limits, dtype=float) / m.max_speed[j] - 1.0))
    print(f"60 x 60 map, vectorised, grip-limit line included: {t_map:.3f} s wall, "
          f"{c_map:.3f} s CPU on one core ({int(m.feasible.sum())} feasible points)")
    note = " (extrapolated from 1/4 of the grid)" if quick else ""
    print(f"60 x 60 map, per-point solver{note}: {t_naive:.1f} s "
          f"({t_points:.1f} s for the 3600 turns, one solve_turn each, {t_limits:.1f} s for the "
          f"limit line, one max_feasible_speed per radius)")
    print(f"  speed-up of the vectorised map over the per-point solver: {t_naive / t_map:.0f}x")
    print(f"  one map costs as much as {t_map / t_one:.0f} single solves; limit speeds of the "
          f"two paths agree to {agree:.1e} (relative)")


def bench_sim():
    import pybullet as pb
    from pybullet_utils.bullet_client import BulletClient

    from cornering.params import load_bike
    from cornering.simulation import SimConfig, simulate_turn

    bike = load_bike("venox")
    # baseline: the bare engine stepping the same URDF, no callback, in this process
    from urdf_gen import build_urdf
    import os
    import tempfile
    client = BulletClient(connection_mode=pb.DIRECT)
    fd, path = tempfile.mkstemp(suffix=".urdf")
    with os.fdopen(fd, "w") as fh:
        fh.write(build_urdf(bike))
    body = client.loadURDF(path, flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_MAINTAIN_LINK_ORDER)
    os.unlink(path)
    client.setTimeStep(0.0005)
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        client.stepSimulation()
    t_bare = (time.perf_counter() - t0) / n
    client.disconnect()
    del body

    cfg = SimConfig(duration=6.0, settle_window=2.0)
    run = simulate_turn(bike, 50.0, 20.0, config=cfg)
    rtf = run.diagnostics["realtime_factor"]          # step loop only
    per_step = cfg.dt / rtf
    print(f"bare pybullet step (Venox URDF, dt 0.5 ms): {t_bare * 1e6:.1f} us "
          f"= {0.0005 / t_bare:.0f}x real time")
    print(f"full simulation step (tyres, controller, logging): {per_step * 1e6:.1f} us "
          f"= {rtf:.1f}x real time in the step loop, "
          f"{run.diagnostics['realtime_factor_overall']:.1f}x with set-up")
    print(f"  overhead of our per-step code over the bare engine: {per_step / t_bare:.1f}x")
    full = simulate_turn(bike, 50.0, 20.0)
    print(f"Venox R = 50 m, V = 20 m/s from the simple guess: {full.reason} after "
          f"{full.settle_time if full.settle_time else full.sim_time:.1f} s simulated, "
          f"{full.wall_time:.1f} s wall")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sim", action="store_true", help="also benchmark the simulation")
    ap.add_argument("--quick", action="store_true", help="shorter naive-loop baseline")
    a = ap.parse_args()
    np.seterr(all="ignore")
    bench_solver(a.quick)
    if a.sim:
        bench_sim()


if __name__ == "__main__":
    main()
