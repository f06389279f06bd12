"""Record a car turn's compared windows for the tests (``tests/test_car_turn_budget.py``).

Runs one turn through :func:`cornering.car.turns.run_turn` (the multibody settles, then the
continuations at dt and dt/2) and writes what the budget reads from the runs: each
continuation's window as block means (16 blocks of equal length, which keep the window's mean
and :func:`cornering.car.turns._spread` exactly: 8 batches of two blocks, two halves of eight)
and the dt/2 window's mean loop openings. Nothing of the solver is recorded.

    PYTHONPATH=src .venv/bin/python tests/data/record_car_turn.py 30 5 left \
        tests/data/car_turn_r30_v5_left.json
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from cornering.car.simulation import STATE_KEYS
from cornering.car.turns import TurnScenario, run_turn

BLOCKS = 16


def blocks(x) -> list:
    x = np.asarray(x, dtype=float)
    if x.size % BLOCKS:
        raise ValueError(f"a window of {x.size} samples does not split into {BLOCKS} blocks")
    return [float(b.mean()) for b in np.split(x, BLOCKS)]


def main(argv):
    radius, speed, turn, out = float(argv[0]), float(argv[1]), argv[2], Path(argv[3])
    sc = TurnScenario(name=out.stem, car="fs-upct", radius=radius, speed=speed, lateral_g=None,
                      turn=turn)
    o = run_turn(sc)
    if o.sim_half_dt is None:
        raise SystemExit(f"nothing to record: {o.reason}")
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    rec = {"what": "a car turn's continuation windows as block means (SI), for the budget's "
                   "tests; written by tests/data/record_car_turn.py",
           "commit": commit, "car": sc.car, "radius_m": radius, "speed_mps": speed,
           "turn": turn, "dt_s": sc.dt, "continuation_s": sc.continuation,
           "blocks": BLOCKS, "passed_when_recorded": o.passed, "reason": o.reason,
           "closure_offsets_m": np.asarray(o.sim_half_dt.closure_offsets).tolist(),
           "windows": {name: {q: blocks(run.history[q]) for q in STATE_KEYS}
                       for name, run in (("dt", o.sim_dt), ("half_dt", o.sim_half_dt))}}
    out.write_text(json.dumps(rec, indent=1) + "\n")
    print(f"{out}: {o.reason}")


if __name__ == "__main__":
    main(sys.argv[1:])
