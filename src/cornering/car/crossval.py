"""Cross-validation of the two paths, with tolerances from an error budget.

For a sweep, the multibody (path 2) is compared with the constraint solver (path 1) output by
output, point by point, at exactly the poses the multibody reached: the solver is evaluated at
the wheel travels and rack travel the multibody measured, so the servos' tracking error does
not enter. What remains has two sources, and the budget sizes each from the run itself:

* **closure gaps** (pose outputs and rates). A multibody pose whose loops are open by the
  measured gaps is, to first order, the solver's pose with those loops held open by the same
  amounts. So the solver is run again with its constraint equations offset by each closure's
  measured gap (:meth:`cornering.car.kinematics.CornerSolver.solve`, ``offsets``): the upper
  ball joint along x, y and z in turn, the tie rod, pushrod and drop link along their lengths.
  The gaps' signs from point to point are unknown, so each is tried with two sign patterns:
  alternating (the worst case for the one-sided stencils at the sweep's ends) and period four
  (opposite signs two points apart, the worst case for every central difference); the larger
  change counts. The sum over the closures bounds the gaps' effect (triangle inequality, first
  order). The pad's own closure does not enter: the travel is measured on the upright.
* **differentiation** (rates only). The multibody's rates (motion ratio, instant centres, roll
  centre, anti angles, bar rates) are finite differences along its sweep. The same differences
  of the solver's own poses, against the solver's exact rates, give the truncation error of that
  stencil at those points exactly.

The tolerance at each point is ``SAFETY × (gap part + differentiation part) + floor``, with the
floor at round-off (:data:`REL_FLOOR` of the output's scale over the sweep plus
:data:`ABS_FLOOR`). The quasi-static drive's residual motion does not enter separately: pose
and travel are read at the same instant, so a mechanism still moving is still a consistent pose
whose only error is its gaps, which are measured at that instant.

The closed-form construction is compared with the solver too, with its own budget: positions
to about 1e-15 m, rates by central differences of 1 µm, hence :data:`CF_POSE_TOL` and
:data:`CF_RATE_REL`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .model import Car
from .multibody import CLOSURE_ROWS
from .outputs import BY_KEY, Output
from .sweeps import PathResult, Sweep, closed_form_sweep, multibody_sweep, solve_sweep

__all__ = ["Check", "SweepOutcome", "compare_multibody", "compare_closed_form",
           "cross_validate", "SAFETY", "REL_FLOOR", "ABS_FLOOR", "GAP_PATTERNS"]

#: Margin on the first-order budget.
SAFETY = 2.0
#: Round-off floors: a fraction of the output's largest value over the sweep, plus an absolute
#: part (SI).
REL_FLOOR = 1e-9
ABS_FLOOR = 1e-12
#: Closure (without the side suffix) → the solver's constraint rows it corresponds to.
GAP_PATTERNS = CLOSURE_ROWS
#: Closed form against the solver, relative to the output's scale over the sweep (at least 1 in
#: SI units): pose outputs, and rates (the construction's positions are good to ~1e-15 m, its
#: rates central differences over 1 µm: 1e-15/1e-6 ≈ 1e-9, with a factor 1000).
CF_POSE_TOL = 1e-9
CF_RATE_REL = 1e-6


@dataclass
class Check:
    """One output of one sweep compared between two paths (SI arrays over the points)."""

    sweep: str
    scope: str                    #: "left", "right" or "axle"
    output: Output
    path: str                     #: the path compared with the solver
    x: np.ndarray
    reference: np.ndarray         #: the solver's
    value: np.ndarray             #: the other path's
    tolerance: np.ndarray
    gap_part: np.ndarray = None
    fd_part: np.ndarray = None
    fd_reference: np.ndarray = None    #: the solver's poses differentiated as the other path's

    @property
    def worst_stencil_free_error(self) -> float:
        """Largest |value − the solver differentiated with the same stencil| (SI): what is left
        of the difference once the stencil's own error is taken out (rates only; else NaN)."""
        if self.fd_reference is None:
            return float("nan")
        d = np.abs(self.value - self.fd_reference)
        m = np.isfinite(d)
        return float(d[m].max()) if m.any() else float("nan")

    @property
    def error(self) -> np.ndarray:
        """value − reference."""
        return self.value - self.reference

    def _mask(self):
        both = np.isfinite(self.reference) & np.isfinite(self.value)
        return both

    @property
    def comparable(self) -> bool:
        """At least one point where both are finite."""
        return bool(self._mask().any())

    @property
    def worst(self) -> int:
        """Index of the point with the largest |error| (NaN points skipped)."""
        e = np.where(self._mask(), np.abs(self.error), -1.0)
        return int(np.argmax(e))

    @property
    def worst_error(self) -> float:
        """Largest |error| over the sweep (SI)."""
        m = self._mask()
        return float(np.abs(self.error[m]).max()) if m.any() else float("nan")

    @property
    def worst_ratio(self) -> float:
        """Largest |error| / tolerance over the sweep."""
        m = self._mask()
        return float((np.abs(self.error[m]) / self.tolerance[m]).max()) if m.any() else 0.0

    @property
    def passed(self) -> bool:
        """Every point within tolerance, and NaN exactly where the solver has NaN."""
        nan_ok = np.array_equal(np.isnan(self.reference), np.isnan(self.value))
        m = self._mask()
        return bool(nan_ok and np.all(np.abs(self.error[m]) <= self.tolerance[m]))

    @property
    def target(self) -> float | None:
        """The issue's target at the worst point (SI), or None."""
        i = self.worst
        return self.output.target(float(self.reference[i]))

    @property
    def within_target(self) -> bool | None:
        """Whether every point is within the issue's target (None without a target)."""
        if self.output.target_abs is None and self.output.target_rel is None:
            return None
        m = self._mask()
        t = np.array([self.output.target(r) for r in self.reference[m]])
        return bool(np.all(np.abs(self.error[m]) <= t))

    @property
    def label(self) -> str:
        """``front_parallel left camber_deg``."""
        return f"{self.sweep} {self.scope} {self.output.name}"


def _scale(ref: np.ndarray) -> float:
    m = np.isfinite(ref)
    return float(np.abs(ref[m]).max()) if m.any() else 0.0


def _common(a: PathResult, b: PathResult):
    """(scope, key, ref array, other array) for every output both results have."""
    for side in ("left", "right"):
        for key in a.corners[side]:
            if ("corner", key) in BY_KEY and key in b.corners[side]:
                yield side, key, a.corners[side][key], b.corners[side][key]
    for key in a.axle:
        if ("axle", key) in BY_KEY and key in b.axle:
            yield "axle", key, a.axle[key], b.axle[key]


def _get(res: PathResult, scope: str, key: str):
    return res.axle[key] if scope == "axle" else res.corners[scope][key]


def compare_multibody(car: Car, sweep: Sweep, mb: PathResult) -> tuple[list, PathResult]:
    """Checks of the multibody against the solver at the multibody's poses, with the budget.

    Returns ``(checks, solver result at the multibody's travels)``.
    """
    travel = {s: mb.corners[s]["travel"] for s in ("left", "right")}
    rack = mb.corners["left"]["rack"]
    ref = solve_sweep(car, sweep, travel, rack)
    fd = solve_sweep(car, sweep, travel, rack, rates="sweep")
    n = len(rack)
    k = np.arange(n)
    # sign patterns: alternating (the worst case for the one-sided end stencils) and period 4
    # (opposite signs two points apart: the worst case for every central difference)
    patterns = (np.where(k % 2 == 0, 1.0, -1.0), np.where(k % 4 < 2, 1.0, -1.0))
    gaps = mb.info["gaps"]
    gap_part = {}
    for side in ("left", "right"):
        for base, rows in GAP_PATTERNS.items():
            g = gaps[f"{base}_{side}"]
            for row in rows:
                worst = {}
                for sign in patterns:
                    off = np.zeros((n, 10))
                    off[:, row] = g * sign
                    pert = solve_sweep(car, sweep, travel, rack, rates="sweep",
                                       offsets={side: off})
                    for scope, key, a, b in _common(fd, pert):
                        d = np.abs(b - a)
                        d = np.where(np.isfinite(d), d, 0.0)
                        worst[(scope, key)] = np.maximum(worst.get((scope, key), 0.0), d)
                for sk, d in worst.items():
                    gap_part[sk] = gap_part.get(sk, 0.0) + d
    checks = []
    for scope, key, r, v in _common(ref, mb):
        out = BY_KEY[("axle" if scope == "axle" else "corner", key)]
        fd_part = np.abs(_get(fd, scope, key) - r) if out.rate else np.zeros(n)
        fd_part = np.where(np.isfinite(fd_part), fd_part, 0.0)
        gp = gap_part.get((scope, key), np.zeros(n))
        tol = SAFETY * (gp + fd_part) + ABS_FLOOR + REL_FLOOR * _scale(r)
        checks.append(Check(sweep.name, scope, out, "multibody", mb.x, r, v, tol, gp, fd_part,
                            _get(fd, scope, key) if out.rate else None))
    return checks, ref


def compare_closed_form(car: Car, sweep: Sweep, ref: PathResult,
                        cf: PathResult | None = None) -> tuple[list, PathResult]:
    """Checks of the closed-form construction against the solver at the solver's points."""
    travel = {s: ref.corners[s]["travel"] for s in ("left", "right")}
    rack = ref.corners["left"]["rack"]
    cf = cf or closed_form_sweep(car, sweep, travel, rack)
    checks = []
    for scope, key, r, v in _common(ref, cf):
        out = BY_KEY[("axle" if scope == "axle" else "corner", key)]
        tol = (CF_RATE_REL if out.rate else CF_POSE_TOL) * max(_scale(r), 1.0) + np.zeros_like(r)
        if key == "ackermann_pct":
            tol = _ackermann_tolerance(car, ref, CF_POSE_TOL)
        checks.append(Check(sweep.name, scope, out, "closed-form", ref.x, r, v, tol))
    return checks, cf


def _ackermann_tolerance(car: Car, ref: PathResult, angle_tol: float) -> np.ndarray:
    """Percent Ackermann's tolerance from a steer-angle tolerance [rad] (it amplifies it)."""
    from .metrics import ackermann
    dl, dr = ref.corners["left"]["steer"], ref.corners["right"]["steer"]
    track0 = ref.axle["track"] - ref.axle.get("track_change", 0.0)
    a0 = ackermann(dl, dr, car.wheelbase, track0)
    eps = 1e-7
    sl = np.abs(ackermann(dl + eps, dr, car.wheelbase, track0) - a0) / eps
    sr = np.abs(ackermann(dl, dr + eps, car.wheelbase, track0) - a0) / eps
    return np.where(np.isfinite(a0), (sl + sr) * angle_tol, np.inf) + ABS_FLOOR


@dataclass
class SweepOutcome:
    """Everything measured for one sweep."""

    sweep: Sweep
    solver: PathResult | None = None          #: at the multibody's travels
    multibody: PathResult | None = None
    closed_form: PathResult | None = None
    checks: list = field(default_factory=list)
    cf_checks: list = field(default_factory=list)
    wall_time: float = 0.0
    error: str = ""
    name: str = ""

    @property
    def reference(self) -> PathResult | None:
        """The solver's result (at the multibody's travels when the multibody ran)."""
        return self.solver

    @property
    def passed(self) -> bool:
        """No error, the multibody (if run) settled, every check within its budget's tolerance
        and within the issue's target where it sets one (a budget loose enough to pass a miss
        of the target would not resolve what the comparison is for)."""
        return (not self.error and self.solver is not None
                and (self.multibody is None or bool(self.multibody.info.get("settled")))
                and not self.failing and not self.off_target)

    @property
    def failing(self) -> list:
        """The checks outside their budget's tolerance."""
        return [c for c in self.checks + self.cf_checks if not c.passed]

    @property
    def off_target(self) -> list:
        """The multibody checks outside the issue's target (camber, toe, roll centre, MR)."""
        return [c for c in self.checks if c.within_target is False]

    @property
    def reason(self) -> str:
        """What went wrong, or "pass"."""
        if self.error:
            return self.error
        if self.multibody is not None and not self.multibody.info.get("settled"):
            return "the multibody did not settle at every point"
        f, t = self.failing, self.off_target
        if f:
            return f"{len(f)} output(s) outside tolerance"
        if t:
            return (f"{len(t)} output(s) outside the targets: "
                    + ", ".join(f"{c.label} {c.worst_error * c.output.factor:.3g} "
                                f"{c.output.unit} (target {c.target * c.output.factor:.3g})"
                                for c in t))
        return "pass"


def cross_validate(car: Car, sweep: Sweep, settings=None, closed_form: bool = True,
                   rig=None, name: str = "", multibody: bool = True) -> SweepOutcome:
    """Run a sweep through the multibody, compare with the solver (and the closed form).

    With ``multibody=False`` only the solver runs (and the closed form, if asked), at the
    sweep's targets. Never raises for a kinematic failure: an
    :class:`cornering.car.kinematics.AssemblyError` (or any ValueError) becomes the outcome's
    ``error``.
    """
    t0 = time.perf_counter()
    out = SweepOutcome(sweep, name=name or sweep.name)
    try:
        if multibody:
            mb = multibody_sweep(car, sweep, settings, rig=rig)
            out.multibody = mb
            out.checks, out.solver = compare_multibody(car, sweep, mb)
        else:
            out.solver = solve_sweep(car, sweep)
        if closed_form:
            out.cf_checks, out.closed_form = compare_closed_form(car, sweep, out.solver)
    except ValueError as exc:
        out.error = str(exc)
    finally:
        out.wall_time = time.perf_counter() - t0
    return out
