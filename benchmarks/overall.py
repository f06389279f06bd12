"""Time to a verdict, today's code against a baseline commit, in the same run (issue 17).

    python benchmarks/overall.py                     # baseline df583b4 (when issue 17 was filed)
    python benchmarks/overall.py --baseline REV --repeat 2

The baseline is exported with ``git archive`` into a temporary folder (nothing in the working
tree changes) and both codes run as the command line does, ``python -m cornering.cli validate``
with ``PYTHONPATH`` pointing at each one's ``src``, on the same scenario files: the baseline's
cross-validation set (the files of its ``scenarios/``), so that both run the same turns. Runs
alternate (baseline, today, baseline, today, ...) so that the machine's load falls on both
alike. Two figures, each as a ratio of today's against the baseline's:

* the whole set with ``--jobs 2`` (wall time);
* the mean cost of one scenario on one core (``--jobs 1``: the set's wall time over its size);
* the median simulated time to the settled verdict over the set (issue 17, target 1).

From the one-core figure it prints the 10,000-turn sweep estimate on one 2-core machine and on a
cluster of single-threaded workers (a sweep's work items are independent; Dask's own cost per
item is milliseconds against the scenario's tenths of a second).
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "df583b4"


def export(rev: str, into: Path) -> Path:
    """The tree of ``rev`` in ``into`` (``git archive``), returned as its root."""
    tar = into / "tree.tar"
    p = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(tar), rev],
                       capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"error: cannot export the baseline {rev!r}: "
                         f"{(p.stderr.strip().splitlines() or ['git archive failed'])[-1]}")
    root = into / "tree"
    root.mkdir()
    with tarfile.open(tar) as t:
        t.extractall(root, filter="data")
    return root


def run_set(src: Path, files: list[Path], jobs: int, csv_path: Path):
    """``validate FILES --jobs J`` with ``src`` on the path: (wall [s], n, passed, settle times).

    The settle times [s] are the settling runs' simulated time to the settled verdict.
    """
    # the tree's src and root (urdf_gen) ahead of the editable install, whose finder would
    # supply today's modules for any the tree lacks (the run's folder, src.parent, also does)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(src), str(src.parent)]),
               OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "cornering.cli", "validate", *map(str, files), "--jobs",
           str(jobs), "--csv", str(csv_path), "--quiet"]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=src.parent)
    wall = time.perf_counter() - t0
    if not csv_path.is_file():
        raise SystemExit(f"{src}: validate wrote no CSV (exit {p.returncode}): "
                         f"{p.stderr.strip().splitlines()[-1:]}")
    with open(csv_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if not r.get("scenario", "").startswith("#")]
    passed = sum(str(r.get("all_pass", "")).lower() in ("true", "1") for r in rows)
    settle = [float(r["settle_time_s"]) for r in rows if r.get("settle_time_s") not in ("", None)]
    return wall, len(rows), passed, settle


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE, help=f"baseline commit (default {BASELINE})")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each (default 1)")
    a = ap.parse_args()
    if a.repeat < 1:
        ap.error("--repeat must be at least 1")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = export(a.baseline, tmp)
        files = sorted((base / "scenarios").glob("*.yaml"))
        codes = {"baseline": base / "src", "today": ROOT / "src"}
        res = {(k, j): [] for k in codes for j in (2, 1)}
        settles = {}
        for rep in range(a.repeat):
            for jobs in (2, 1):
                for k, src in codes.items():
                    wall, n, ok, settle = run_set(src, files, jobs,
                                                  tmp / f"{k}-{jobs}-{rep}.csv")
                    res[(k, jobs)].append((wall, n, ok))
                    settles[k] = settle
                    print(f"{k:8s} --jobs {jobs}: {n} scenarios, {ok} pass, {wall:.1f} s wall",
                          flush=True)
    med = {key: statistics.median(w for w, _, _ in v) for key, v in res.items()}
    n = res[("today", 1)][0][1]
    print(f"\nbaseline {a.baseline}, {n} scenarios of its set, both codes in this run:")
    print(f"  whole set, --jobs 2: {med[('baseline', 2)]:.1f} s -> {med[('today', 2)]:.1f} s: "
          f"{med[('today', 2)] / med[('baseline', 2)]:.2f}x (target 0.40x)")
    per = {k: med[(k, 1)] / n for k in codes}
    print(f"  one scenario on one core: {per['baseline']:.3f} s -> {per['today']:.3f} s: "
          f"{per['today'] / per['baseline']:.2f}x (target 0.25 s)")
    st = {k: statistics.median(v) for k, v in settles.items()}
    print(f"  median simulated time to settle: {st['baseline']:.2f} s -> {st['today']:.2f} s: "
          f"{st['today'] / st['baseline']:.2f}x (target 0.50x)")
    for k in codes:
        t = 10000 * per[k]
        print(f"  10,000 turns ({k}): {t / 3600 / 2:.2f} h on one 2-core machine, "
              f"{t / 64 / 60:.1f} min on 64 workers, {t / 512 / 60:.1f} min on 512")


if __name__ == "__main__":
    main()
