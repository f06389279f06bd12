"""The multibody simulation of a steady turn: pybullet, our tyre law, a closed-loop rider.

The bike is the URDF of :mod:`urdf_gen` (as-built mass properties, no collision shapes). Each
physics step, for each wheel, plain-Python code (tuples and :mod:`math`; small numpy is ~50× slower
per call, docs/pybullet-notes.md) evaluates:

* the torus contact on the surface (:func:`cornering.common.contact.torus_contact_scalar`): contact point
  P, forward f = unit(a × n), lateral l = n × f, camber γ;
* the penetration ``δ_n = (h(P) − P_z)·n_z`` along the normal and the patch point on the road
  surface ``P_s = P + δ_n n``, where every force acts;
* the transport velocity ``v_P = v_c + ω_carrier × (P_s − c)`` of the contact point (the point fixed
  in the wheel's carrier, the fork or the rear frame, that is at the patch:
  ``ω_carrier = ω_wheel − ω_s a`` with ω_s the axle joint rate);
* the normal load of the radial spring-damper ``N = k δ_n + c (−v_P·n)``, zero when ``δ_n ≤ 0``
  and clipped at ≥ 0;
* the slip angle ``λ = atan2(−v_P·l, v_P·f)``;
* the longitudinal slip ``κ = −v_s / max(|v_P·f|, KAPPA_SPEED_FLOOR)``, with the carcass slip
  velocity ``v_s = (v_c + ω_wheel × (P_s − c))·f`` (equivalently ``κ = (ω_s r_e − v_x)/|v_x|``
  with r_e the loaded rolling radius, axle to patch);
* ``F_x`` from :func:`cornering.bike.tyre.longitudinal_force`, then ``F_y`` from
  :func:`cornering.bike.tyre.lateral_force` with that ``F_x`` (friction ellipse);
* the force ``N n + F_x f + F_y l`` applied at ``P_s`` in WORLD_FRAME to the wheel link;
* the tyre's moments about n, aligning ``−t F_y`` and twisting ``M1 γ``, and the rolling-resistance
  moment of :func:`cornering.bike.tyre.rolling_resistance_moments`, as one external torque on the
  wheel. In the seed's model (``shifted-normal``, the default) that is the moment ``−d N l``
  about the patch of the normal force acting ``d = f_w·r`` ahead of it along f, the same as
  applying the normal force at ``P_s + d f``; it is a couple, not a longitudinal force, so the
  wheel's own slip does not cancel it. With ``axle-moment`` it is ``f_w N r_e`` about the axle,
  r_e the loaded rolling radius. Either opposes the spin (it fades to zero below
  ``SPIN_SIGN_RATE``).

On a horizontal plane (:class:`FlatSurface`, :class:`cornering.common.surface.Flat`) the step loop runs
:func:`_tyre_flat`, the same maths written out for n = (0, 0, 1) (a test keeps it equal to the
general path). On any other surface, e.g. the banked turn :class:`cornering.common.surface.Cone` (a
cone about the turn centre's vertical axis, as in the solver), :func:`_tyre` finds the contact
with :func:`cornering.common.surface.contact_on_surface` (normal re-evaluated at the contact point)
and the penetration along that normal. Roll and pitch stay measured from the vertical, cambers
from the road normal, radius and speed horizontally at the rear patch; the initial pose puts
the rear contact at the origin on the road, sunk along the normal there, and solves the pitch
that puts the front tyre on the road; the initial roll guess is atan(V²/gR) from the vertical.
The cone costs about a third of the speed (three contact passes per wheel); the plane does not
pay for it.

A geared hub motor's rotor is a link of its own (:mod:`urdf_gen`) coupled to its wheel's axle
by a pybullet JOINT_GEAR constraint (:meth:`_Engine._gear`): rotor rate = gear × axle rate,
verified in test_sim along with the free-flight energy and momentum. A direct-drive motor is
part of the wheel link.

A tyre with a relaxation length (``relaxation_length_m`` > 0) lags its lateral force as the
dynamic model does, ``dF_y/dt = (|v_x|/σ)(F_y,law − F_y)`` (:func:`_relaxed`, exact per hold);
its filter, like the stiff tyres' lag, is part of the state a resumed run continues from.
``SimConfig.torque_input`` (:class:`TorqueInput`) replaces the rider controller with held
torques and a steering pulse: the open-loop runs of :mod:`cornering.bike.perturb`.

``SimConfig.resume`` continues an earlier run from its ``SimResult.final_state``: base pose and
velocity, every joint's angle and rate, the controller's internal state before its last update,
the tyre filters' values and the target circle's centre. Resumed at the same dt the
continuation matches the uninterrupted run to round-off (test_sim); resumed at dt/2 (with the
earlier run's substeps,
so that the hold halves too) a settled run stays settled, and
the settle check declares it after ``settle_min_time`` as usual (4.1–4.6 s over the 37
scenarios, measured), which is how the cross-validation gets its dt/2 estimate cheaply.

Time steps. The integrator steps dt = 0.5 ms; the tyre forces, the joint torques and the
controller are evaluated once every ``h = dt · substeps`` and held through the substeps
(pybullet's numSubSteps). By default (``SimConfig.substeps = None``) h is as long as the
fastest wheel-spin mode allows, ``λ h ≤ 1`` with ``λ = C_κ r²/(I V)`` (:func:`spin_mode_rate`),
at most 2 ms (:data:`AUTO_MAX_SUBSTEPS`): a held tyre force is an explicit update of that
mode and diverges past λ h = 2. Measured over the 39 cross-validation scenarios (issue 6):
every run that failed to settle with a fixed hold (1.25–2 ms) had λ h > 2 on one wheel, the
Whipple bicycle at 5 m/s (λ ≈ 1800 s⁻¹) and the Yamaha at 3.5 m/s (λ ≈ 1040 s⁻¹); with the
automatic hold (2 ms for 32 scenarios, 0.5–1.5 ms for the slow ones) all 39 pass with the
same worst error as with h = dt (0.13 of its tolerance, the yaw rate, independent of the
step) and the raw run at dt within 0.16 of every tolerance.

Speed (Venox, R = 50 m, V = 20 m/s, h = 2 ms, settled at 20.5 s; ``benchmarks/bench.py
--sim``): the step loop costs about 3.4× the bare ``stepSimulation`` at the same dt and
substeps, about 38× real time on this machine (against 7.1× the bare step and 24× real time
with the tyres every 0.5 ms, in the same run). Per 2 ms step: stepSimulation (4 substeps)
~18 µs, the two tyres ~7.7 µs (the law itself, :func:`cornering.bike.tyre.tyre_forces_kernel`,
~2.7 µs), getLinkStates/getJointStates ~4.1 µs, the four external loads and the joint torques
~3.1 µs, the controller ~0.8 µs, the history sample every 10 ms ~2–4 µs a step, the settle
check ~0.9 µs a step.

The controller (:mod:`cornering.bike.controller`) applies only a steering torque (a joint torque on
``steer``, equal and opposite on fork and rear frame) and a rear drive torque (a joint torque on
``rear_axle``). The run stops when :mod:`cornering.common.settle` says it has settled, capsized or
diverged, or at the time limit; the result carries the window means.

Frames and signs: the world is z up, the turn centre C is at ``(0, d·R, 0)`` (d = +1 left, −1
right), and the rear contact starts at the origin heading +x. Reported angles, slips, lateral
forces, cambers and the steering torque are "into the turn" (d times the left-positive value);
pitch is positive nose down. Speed and radius are those of the rear contact patch point: its
horizontal speed and its horizontal distance from C.

The pybullet setup overrides the defaults that spoil a motorcycle run (docs/pybullet-notes.md): joint
motors off, no link damping, velocity clamp raised, inertia from the file, links in file order,
and the link state read with forward kinematics (without it, ``getLinkState`` after a step returns
the previous step's pose with velocities in a stale frame: a one-step lag, measured).
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol

import numpy as np
from scipy.optimize import brentq

from ..common import surface as surfaces
from . import limits
from . import tyre as tyre_law
from ..common.contact import torus_contact_scalar
from .controller import ControllerGains, RiderController, default_gains
from .params import Bike, sim_counterpart
from ..common.settle import (WATCHED, SettleThresholds, check_failure, check_settled, window_stats,
                             window_statistics)
from ..common.surface import contact_on_surface

from urdf_gen import ROTORS, urdf_links

__all__ = ["SimConfig", "SimResult", "TorqueInput", "FlatSurface", "Surface", "simulate_turn",
           "render_snapshot", "free_flight", "MAX_DT", "STATE_KEYS", "auto_substeps",
           "spin_mode_rate"]

#: Largest accepted physics time step [s]: at 1 ms the explicit gyroscopic term makes fast-spinning
#: wheels gain energy in free flight (docs/pybullet-notes.md). (With the tyres on the road, dt = 1 ms
#: passed all 39 cross-validation scenarios in issue 6's measurements; the guard is kept.)
MAX_DT = 5.0e-4
#: Largest number of integrator steps per tyre-and-controller update that ``substeps=None``
#: chooses: at dt = 0.5 ms a hold of 2 ms, the longest measured against the whole
#: cross-validation set (every scenario whose spin mode allowed it passed, worst raw error at dt
#: 0.16 of its tolerance).
AUTO_MAX_SUBSTEPS = 4
#: ``substeps=None`` keeps λ·h at most this, λ the fastest wheel-spin mode's rate
#: (:func:`spin_mode_rate`) and h the hold: half the explicit update's stability bound λ·h < 2,
#: past which the held tyre force makes the wheel spin oscillate with growing amplitude (measured:
#: every run of the cross-validation set that failed to settle, at holds of 1.25–2 ms, had
#: λ·h > 2 on one wheel; every run with λ·h < 1.9 settled and passed).
SPIN_MODE_LIMIT = 1.0
#: Time constant [s] of the lag on the lateral force of the stiff tyres that stand in for ideal
#: ones (:func:`_lagged`).
STIFF_TYRE_LAG = 0.05
#: Default radial tyre stiffness [N/m] and damping [N·s/m] (docs/simulation-findings.md, section 4).
TYRE_STIFFNESS = 2.0e6
TYRE_DAMPING = 1.2e4
#: Largest torque a hub-motor gear constraint transmits [N·m] (never reached: a limit only).
GEAR_MAX_FORCE = 1.0e5
#: Floor of the speed in the longitudinal slip's denominator [m/s].
KAPPA_SPEED_FLOOR = 1.0
#: Spin rate below which the rolling-resistance moment fades linearly to zero [rad/s].
SPIN_SIGN_RATE = 1.0
#: pybullet velocity clamp per coordinate (default 100) [m/s, rad/s].
MAX_JOINT_VELOCITY = 1000.0
#: Period of the settle checks [s] and of the progress callback [s].
SETTLE_CHECK_PERIOD = 0.1
PROGRESS_PERIOD = 1.0
#: From upright, the target circle is taken once the roll is within this of atan(V²/gR) [rad].
CAPTURE_ROLL_TOLERANCE = math.radians(1.0)
#: ... or once the roll target has reached atan(V²/gR) and the roll rate is below this [rad/s].
CAPTURE_ROLL_RATE = math.radians(0.5)
#: From the simple guess, learn the lean before taking the circle (see :func:`_run`).
LEARN_LEAN = True
#: The lean is learnt once the low-passed lateral-acceleration error is below this, as roll
#: [rad] (:attr:`cornering.bike.controller.RiderController.curvature_error`), not before
#: CAPTURE_MIN_TIME [s], and the circle taken at CAPTURE_MAX_TIME [s] at the latest.
CAPTURE_CURVATURE = math.radians(0.01)
CAPTURE_MIN_TIME = 2.0
CAPTURE_MAX_TIME = 20.0
#: ... and held below it for this long [s].
CAPTURE_HOLD = 1.0
#: Search range of the initial pitch [rad].
PITCH_SEARCH = 0.5

INIT_MODES = ("guess", "upright", "analytic")

#: Keys of :attr:`SimResult.state`, the window means.
STATE_KEYS = ("roll", "steer", "kinematic_steer", "pitch", "slip_front", "slip_rear",
              "camber_front", "camber_rear", "normal_load_front", "normal_load_rear",
              "lateral_force_front", "lateral_force_rear", "longitudinal_force_front",
              "drive_force", "drive_torque", "steer_torque", "yaw_rate", "lateral_accel",
              "radius", "speed", "com_radius", "com_speed")
#: Extra history keys (controller internals and diagnostics).
EXTRA_KEYS = ("roll_target", "steer_command", "kinetic_energy", "total_energy")
STD_KEYS = WATCHED


# --------------------------------------------------------------------------------------------
# Surface
# --------------------------------------------------------------------------------------------

class Surface(Protocol):
    """The road: height and unit normal at a horizontal position (world frame, SI)."""

    def height(self, x: float, y: float) -> float:
        """Surface height z at (x, y) [m]."""

    def normal(self, x: float, y: float) -> tuple:
        """Unit surface normal at (x, y), pointing up, as a 3-tuple."""


@dataclass(frozen=True)
class FlatSurface:
    """A horizontal plane at height ``z0`` [m]."""

    z0: float = 0.0

    def height(self, x: float, y: float) -> float:
        """Height of the plane [m]."""
        return self.z0

    def normal(self, x: float, y: float) -> tuple:
        """The vertical (0, 0, 1)."""
        return (0.0, 0.0, 1.0)


# --------------------------------------------------------------------------------------------
# Configuration and result
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SimConfig:
    """Settings of one simulated turn (SI).

    Attributes
    ----------
    dt : float
        Physics (integrator) step [s], at most :data:`MAX_DT`.
    substeps : int or None
        Integrator steps per tyre-and-controller update: pybullet steps ``h = dt · substeps``
        with ``numSubSteps = substeps``; the tyre forces, joint torques and controller are
        evaluated once per h and held through its substeps (a zero-order hold: bit-identical to
        ``substeps`` steps of dt with the same loads re-applied, test_sim). 1 evaluates them
        every dt. None (the default) chooses it from the turn: the largest number up to
        :data:`AUTO_MAX_SUBSTEPS` that keeps the fastest wheel-spin mode at
        ``λ h ≤ SPIN_MODE_LIMIT`` (:func:`auto_substeps`); a resumed run keeps the earlier
        run's, so a continuation at dt/2 halves h too.
    duration : float
        Time limit [s] of simulated time.
    settle_window : float
        Trailing window of the settle check [s].
    settle_min_time : float
        No "settled" verdict before this time [s].
    tyre_stiffness, tyre_damping : float
        Radial spring [N/m] and damper [N·s/m] of each tyre.
    init : {"guess", "upright", "analytic"}
        Initial state: roll atan(V²/gR) and steer p/R on the circle; upright and straight; or
        the steady-state solver's pose, given as ``initial_attitude`` (the only use of the
        solver; the caller solves, this module never imports a solver). From the guess and
        from upright (on a flat road) the rider first leans in with the path loop off,
        learning the roll that holds the curvature 1/R from the path's own curvature
        (:mod:`cornering.bike.controller`, the lean-in phase), then holds the circle tangent
        to the rear contact's path at that moment (``diagnostics["capture_time"]``); the
        settle test waits a whole window after it. On a banked road the guess holds its
        first circle (the cone's axis) from the start.
    separate_rider : bool
        Rider as a link of its own (same assemblies either way).
    gui : bool
        pybullet GUI instead of DIRECT.
    record_every : float
        History sample period [s] (rounded to a whole number of steps).
    thresholds : SettleThresholds
        Settling and failure thresholds.
    gains : ControllerGains or None
        Controller gains; None gives :func:`cornering.bike.controller.default_gains`.
    surface : Surface
        The road: :class:`FlatSurface`, :class:`cornering.common.surface.Flat` or
        :class:`cornering.common.surface.Cone` (a banked turn about the turn centre's vertical axis),
        or any object with scalar ``height(x, y)`` and ``normal(x, y)``.
    initial_attitude : tuple or None
        ``(yaw offset, roll, steer)`` into the turn [rad] for ``init="analytic"``.
    resume : SimResult or None
        Start from the final state of this earlier run of the same bike and turn (base pose and
        velocity, every joint's angle and rate, the controller's integrators, filter and roll
        target, the target circle's centre) instead of the ``init`` pose: a settled run then
        continues settled, e.g. at another ``dt``. ``init`` is ignored; ``substeps=None``
        takes the earlier run's.
    torque_input : TorqueInput or None
        Open loop: the rider controller is not called, and the steering and drive torques are
        ``torque_input(t)`` instead, t [s] from the start of this run (e.g. a resumed settled
        run with its torques held and a steering pulse, :class:`TorqueInput`). The run has no
        settle check: it runs for ``duration`` unless it capsizes or diverges.
    """

    dt: float = 5.0e-4
    substeps: int | None = None
    duration: float = 60.0
    settle_window: float = 2.0
    settle_min_time: float = 4.0
    tyre_stiffness: float = TYRE_STIFFNESS
    tyre_damping: float = TYRE_DAMPING
    init: str = "guess"
    separate_rider: bool = False
    gui: bool = False
    record_every: float = 0.01
    thresholds: SettleThresholds = field(default_factory=SettleThresholds)
    gains: ControllerGains | None = None
    surface: Surface = field(default_factory=FlatSurface)
    resume: "SimResult | None" = field(default=None, repr=False, compare=False)
    initial_attitude: tuple | None = None
    torque_input: "TorqueInput | None" = None

    def __post_init__(self):
        if not (math.isfinite(self.dt) and self.dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {self.dt!r}")
        if self.dt > MAX_DT * (1.0 + 1e-9):
            raise ValueError(f"dt = {self.dt * 1e3:g} ms is larger than {MAX_DT * 1e3:g} ms: "
                             "fast-spinning wheels gain energy there (docs/pybullet-notes.md)")
        if self.substeps is not None and (isinstance(self.substeps, bool)
                                          or not isinstance(self.substeps, int)
                                          or self.substeps < 1):
            raise ValueError(f"substeps must be a whole number >= 1 or None (automatic), got "
                             f"{self.substeps!r}")
        limits.check_sim_time(self.dt, self.duration)
        if not (self.record_every >= self.dt * (self.substeps or 1)):
            raise ValueError(f"record_every ({self.record_every!r} s) must be at least "
                             f"dt·substeps")
        if not (self.settle_window > 0.0 and self.settle_min_time >= 0.0):
            raise ValueError(f"settle_window must be positive and settle_min_time non-negative, "
                             f"got {self.settle_window!r}, {self.settle_min_time!r}")
        if self.init not in INIT_MODES:
            raise ValueError(f"init must be one of {', '.join(INIT_MODES)}, got {self.init!r}")
        if self.init == "analytic" and self.initial_attitude is None and self.resume is None:
            raise ValueError("init='analytic' needs the solver's attitude (initial_attitude = "
                             "(yaw offset, roll, steer) into the turn [rad]); "
                             "cornering.api.simulate solves for it")
        if not (self.tyre_stiffness > 0.0 and self.tyre_damping >= 0.0):
            raise ValueError("tyre_stiffness must be positive and tyre_damping non-negative")
        if self.resume is not None and getattr(self.resume, "final_state", None) is None:
            raise ValueError("resume must be a SimResult of simulate_turn (with a final_state)")
        if self.torque_input is not None and not callable(self.torque_input):
            raise ValueError("torque_input must be a callable t -> (steer torque, drive "
                             "torque), e.g. a TorqueInput")


@dataclass(frozen=True)
class TorqueInput:
    """Open-loop torques: held values and a rectangular steering-torque pulse (SI).

    ``(steer_torque + pulse·[pulse_start ≤ t < pulse_start + pulse_duration], drive_torque)``
    at time t [s]. The steering torque is into the turn [N·m] (as :attr:`SimResult.state`
    reports it), the drive torque on the rear axle [N·m]. The simulation evaluates it once
    per hold h (at t = 0, h, 2h, ...), so the pulse lasts the whole holds that start inside it.
    """

    steer_torque: float
    drive_torque: float
    pulse: float = 0.0
    pulse_start: float = 0.0
    pulse_duration: float = 0.0

    def __call__(self, t: float) -> tuple:
        """``(steering torque, drive torque)`` [N·m] at time ``t`` [s]."""
        tau = self.steer_torque
        if self.pulse_start <= t < self.pulse_start + self.pulse_duration:
            tau += self.pulse
        return tau, self.drive_torque


@dataclass(frozen=True)
class SimResult:
    """Outcome of :func:`simulate_turn`.

    Attributes
    ----------
    settled : bool
        Whether the run settled.
    reason : str
        "settled", "capsized", "diverged" or "time limit".
    detail : str
        A sentence on the reason (which threshold, which limit).
    settle_time : float or None
        Simulated time at which it settled [s].
    sim_time, wall_time : float
        Simulated [s] and wall-clock [s] time of the run.
    state : dict
        Window means over the last ``settle_window`` (keys :data:`STATE_KEYS`; SI, into-turn
        signs), also when not settled (then the last window, for diagnosis). ``roll`` and
        ``pitch`` are the rear frame's (pitch positive nose down); ``steer`` is the joint angle
        about the steering axis; ``kinematic_steer`` the angle between the rear and front contact
        forward directions in the ground plane; ``steer_torque`` the servo's torque;
        ``drive_force`` the rear tyre's longitudinal force; ``yaw_rate`` the rear frame's
        vertical angular velocity; ``lateral_accel`` = yaw_rate × speed (V²/R once settled);
        ``com_radius``/``com_speed`` those of the total centre of mass.
    stds : dict
        Window standard deviations of roll, steer, steer_torque, speed, radius.
    history : dict of ndarray
        Samples every ``record_every``: ``t`` and every state key, plus ``roll_target``,
        ``steer_command``, ``kinetic_energy`` [J] and ``total_energy`` [J].
    diagnostics : dict
        Steps, steps per wall second and real-time factor of the step loop
        (``realtime_factor``; ``realtime_factor_overall`` includes loading and setup), initial
        and final energies, the gains, and the pose at the end (``pose``: base position,
        orientation, joint angles) for rendering.
    final_state : dict
        Everything :attr:`SimConfig.resume` needs to continue the run: bike, turn, radius,
        speed; the base's centre-of-mass pose and velocity as pybullet holds them; every joint's
        (angle, rate) by name; the controller's internal state
        (:meth:`cornering.bike.controller.RiderController.state`) before its last update; the
        target circle's centre.
    drift : dict
        Per :data:`STATE_KEYS`: the change over the window of the straight line fitted to its
        samples (SI) (:func:`cornering.common.settle.window_statistics`).
    uncertainty : dict
        Per :data:`STATE_KEYS`: the standard error of the window mean from batch means of the
        detrended samples (SI), at least their standard deviation over sqrt(samples).
    """

    bike: str
    radius: float
    speed: float
    turn: str
    settled: bool
    reason: str
    detail: str
    settle_time: float | None
    sim_time: float
    wall_time: float
    state: dict
    stds: dict
    history: dict = field(repr=False)
    diagnostics: dict = field(default_factory=dict, repr=False)
    config: SimConfig | None = field(default=None, repr=False)
    final_state: dict | None = field(default=None, repr=False)
    drift: dict = field(default_factory=dict)
    uncertainty: dict = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# Small plain-Python vector helpers (setup and sampling; the step loop inlines its maths)
# --------------------------------------------------------------------------------------------

def _quat_y_axis(q):
    """Second column (image of the y axis) of the rotation of quaternion ``q`` = (x, y, z, w)."""
    x, y, z, w = q
    return (2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w))


def _quat_matrix(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _matrix_quat(m: np.ndarray) -> tuple:
    """Quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (m[j, i] + m[i, j]) / s
    q[k] = (m[k, i] + m[i, k]) / s
    q[3] = (m[k, j] - m[j, k]) / s
    return tuple(q)


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _rot_axis(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


# --------------------------------------------------------------------------------------------
# Initial pose: our own kinematics (rear frame = Rz(ψ) Rx(−φ) Ry(μ), front = rotation about the
# steering axis), with pitch solved so that both tyres touch the surface
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Pose:
    origin: np.ndarray       # URDF base frame origin (reference origin) in the world [m]
    R_r: np.ndarray          # rear frame rotation
    R_s: np.ndarray          # steer rotation, in rear-frame axes
    steer: float             # joint angle (left-positive) [rad]


def _contact_of(centre, axis, wheel, surface: Surface):
    """Torus contact of ``wheel`` on ``surface``, the normal re-evaluated at the contact.

    Returns ``(point, forward, lateral, camber, rolling_radius, normal, penetration)``
    (:func:`cornering.common.surface.contact_on_surface`).
    """
    return contact_on_surface(surface, tuple(float(x) for x in centre),
                              tuple(float(x) for x in axis), wheel.torus_radius,
                              wheel.crown_radius)


def _pose_for(bike: Bike, psi: float, phi: float, delta: float, mu: float, surface: Surface,
              sink: float) -> tuple[_Pose, float]:
    """Place the bike with its rear contact at the origin, sunk ``sink`` [m] into the surface.

    Angles are left-positive (internal), roll and pitch from the vertical (as in the solver,
    also on a banked road). The rear contact is at the origin with the surface normal there;
    the sink is along the normal. Returns the pose and the front contact's error (``sink``
    minus its penetration along the normal) [m].
    """
    R_r = _rot_z(psi) @ _rot_x(-phi) @ _rot_y(mu)
    R_s = _rot_axis(np.asarray(bike.steer_axis, dtype=float), delta)
    a_r = R_r[:, 1]
    n0 = np.asarray(surface.normal(0.0, 0.0), dtype=float)
    rw = bike.rear_wheel
    P0 = torus_contact_scalar((0.0, 0.0, 0.0), tuple(float(x) for x in a_r), rw.torus_radius,
                              rw.crown_radius, tuple(n0))[0]
    c_rw = -np.asarray(P0) + np.array([0.0, 0.0, surface.height(0.0, 0.0)]) - sink * n0
    origin = c_rw - R_r @ np.asarray(rw.centre, dtype=float)
    Q = np.asarray(bike.steer_axis_point, dtype=float)
    c_fw = origin + R_r @ (Q + R_s @ (np.asarray(bike.front_wheel.centre) - Q))
    a_f = (R_r @ R_s)[:, 1]
    pen = _contact_of(c_fw, a_f, bike.front_wheel, surface)[6]
    return _Pose(origin, R_r, R_s, delta), sink - pen


def _solve_pose(bike: Bike, psi: float, phi: float, delta: float, surface: Surface,
                sink: float) -> _Pose:
    def err(mu):
        return _pose_for(bike, psi, phi, delta, mu, surface, sink)[1]

    try:
        mu = brentq(err, -PITCH_SEARCH, PITCH_SEARCH, xtol=1e-14)
    except ValueError as exc:
        raise ValueError(f"no pitch puts both tyres on the surface at roll "
                         f"{math.degrees(phi):.1f} deg, steer {math.degrees(delta):.2f} deg") \
            from exc
    return _pose_for(bike, psi, phi, delta, mu, surface, sink)[0]


# --------------------------------------------------------------------------------------------
# Engine setup
# --------------------------------------------------------------------------------------------

def _flush_c_stdio() -> None:
    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def _capture_fd(fd: int):
    """Redirect an OS-level file descriptor into a temporary file; yields a reader.

    pybullet prints from C (for instance "Bad inertia tensor properties"), so Python's
    ``sys.stdout`` cannot catch it; C's buffers are flushed before the descriptor is restored.
    """
    sys.stdout.flush()
    saved = os.dup(fd)
    tmp = tempfile.TemporaryFile(mode="w+b")
    out = {"text": ""}
    try:
        os.dup2(tmp.fileno(), fd)
        yield out
    finally:
        _flush_c_stdio()
        os.dup2(saved, fd)
        os.close(saved)
        tmp.seek(0)
        out["text"] = tmp.read().decode(errors="replace")
        tmp.close()


def _import_pybullet():
    """``pybullet``, imported with its C "build time" banner (on stderr) kept off the terminal."""
    if "pybullet" not in sys.modules:
        with _capture_fd(2), _capture_fd(1):
            import pybullet  # noqa: F401
    return sys.modules["pybullet"]


class _Engine:
    """A pybullet client with the bike loaded and the spoiling defaults overridden."""

    def __init__(self, bike: Bike, dt: float, gravity: float, separate_rider: bool,
                 gui: bool = False, steer_lock: bool = True, substeps: int = 1):
        pb = _import_pybullet()
        from pybullet_utils.bullet_client import BulletClient

        from urdf_gen import build_urdf

        self.pb = pb
        self.bike = bike
        with tempfile.TemporaryDirectory(prefix="cornering-urdf-") as tmpdir:
            kw = {} if steer_lock else {"steer_limit": None}
            # a scratch file for pybullet, written at once: not a user output, so never
            # staged into an active common.files.Outputs set (which would leave it unwritten)
            path = Path(tmpdir) / f"{bike.key}.urdf"
            path.write_text(build_urdf(bike, separate_rider=separate_rider, **kw),
                            encoding="utf-8")
            with _capture_fd(1) as captured:
                self.client = BulletClient(pb.GUI if gui else pb.DIRECT)
                self.cid = self.client._client
                try:
                    self.body = self.client.loadURDF(str(path), flags=(
                        pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_MAINTAIN_LINK_ORDER))
                except Exception:
                    self.close()
                    raise
        self.load_log = captured["text"]
        try:
            self._configure(bike, dt, gravity, separate_rider, substeps)
        except Exception:
            self.close()
            raise

    def _configure(self, bike: Bike, dt: float, gravity: float, separate_rider: bool,
                   substeps: int = 1) -> None:
        """Check the load log and masses; override the spoiling defaults; index by name.

        pybullet steps ``dt · substeps``, in ``substeps`` integrator steps of dt each.
        """
        pb = self.pb
        if "inertia" in self.load_log.lower():
            raise RuntimeError(f"pybullet rejected an inertia tensor of {bike.name}: "
                               f"{self.load_log.strip()}")
        c = self.client
        c.setTimeStep(dt * substeps)
        if substeps > 1:
            c.setPhysicsEngineParameter(numSubSteps=substeps)
        c.setGravity(0.0, 0.0, -gravity)
        self.joint = {}
        self.link = {"rear_frame": -1}
        self.movable = []
        for j in range(c.getNumJoints(self.body)):
            info = c.getJointInfo(self.body, j)
            self.joint[info[1].decode()] = j
            self.link[info[12].decode()] = j
            if info[2] != pb.JOINT_FIXED:
                self.movable.append(info[1].decode())
        for name, j in self.joint.items():
            c.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, targetVelocity=0.0,
                                    force=0.0)
        for link in self.link.values():
            c.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0,
                             jointDamping=0.0)
        c.changeDynamics(self.body, -1, maxJointVelocity=MAX_JOINT_VELOCITY)
        self._check_masses(urdf_links(bike, separate_rider))
        info = c.getDynamicsInfo(self.body, -1)
        self.base_inertial = (tuple(info[3]), tuple(info[4]))
        self.base_inertial_inv = c.invertTransform(*self.base_inertial)
        self.masses = {name: c.getDynamicsInfo(self.body, j)[0] for name, j in self.link.items()}
        self.gears = {}
        for side in ("front", "rear"):
            rotor_link, rotor_joint, axle = ROTORS[side]
            if rotor_joint in self.joint:
                wheel = bike.front_wheel if side == "front" else bike.rear_wheel
                self.gears[rotor_joint] = (axle, wheel.motor_gear)
                self._gear(rotor_joint, axle, wheel.motor_gear)
        self.local_inertia = {name: tuple(c.getDynamicsInfo(self.body, j)[2])
                              for name, j in self.link.items()}
        for name in ("front_wheel", "rear_wheel"):
            # the tyre code reads a wheel's pose from its CoM frame (double precision; the link
            # frame's pose, getLinkState[4:6], is rounded to single): the two must coincide
            pos, orn = c.getDynamicsInfo(self.body, self.link[name])[3:5]
            if max(map(abs, pos)) > 1e-12 or max(map(abs, orn[:3])) > 1e-12:
                raise RuntimeError(f"the {name}'s inertial frame is not its link frame "
                                   f"({pos}, {orn}): the tyre code needs them equal")

    def _gear(self, rotor_joint: str, axle: str, gear: float) -> None:
        """Couple a hub-motor rotor's joint to its wheel's axle: rotor rate = gear × axle rate.

        pybullet's JOINT_GEAR constraint (btMultiBodyGearConstraint) holds
        ``q̇_parent + ratio·q̇_child = 0`` on the two joints' rates; with the rotor as parent
        the ratio is −gear (measured: ratio +5 turned the rotor backwards at 5× the wheel,
        ratio −5 forwards, and a torque on the axle spun the pair up as the reflected inertia
        I_w + gear²·I_rotor says). No position error feedback (erp 0): only the rates are
        geared. The generalised forces act on both joints, so the reaction goes to the
        carrier, as in a gearbox fixed to the fork or frame.
        """
        pb, c = self.pb, self.client
        rotor, wheel = self.link[ROTORS["front" if rotor_joint.startswith("front") else
                                        "rear"][0]], self.joint[axle]
        cid = c.createConstraint(self.body, rotor, self.body, wheel, pb.JOINT_GEAR,
                                 (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        c.changeConstraint(cid, gearRatio=-float(gear), maxForce=GEAR_MAX_FORCE, erp=0.0)

    def _check_masses(self, links: dict) -> None:
        for name, body in links.items():
            m = self.client.getDynamicsInfo(self.body, self.link[name])[0]
            if abs(m - body.mass) > 1e-9 * body.mass:
                raise RuntimeError(f"pybullet mass of {name} is {m!r} kg, the model's "
                                   f"{body.mass!r} kg")

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.disconnect()

    def set_pose(self, pose: _Pose) -> None:
        """Place the URDF base frame at ``pose`` and set the steer joint (velocities zero)."""
        c = self.client
        q = _matrix_quat(pose.R_r)
        pos, orn = c.multiplyTransforms(tuple(pose.origin), q, *self.base_inertial)
        c.resetBasePositionAndOrientation(self.body, pos, orn)
        c.resetJointState(self.body, self.joint["steer"], pose.steer, 0.0)
        for name in self.joint:
            if name != "steer":
                c.resetJointState(self.body, self.joint[name], 0.0, 0.0)

    def capture(self) -> dict:
        """The mechanical state: URDF base frame pose, base CoM velocity, joints by name."""
        c, body = self.client, self.body
        pos, orn = c.getBasePositionAndOrientation(body)
        lin, ang = c.getBaseVelocity(body)
        frame_pos, frame_orn = c.multiplyTransforms(pos, orn, *self.base_inertial_inv)
        return dict(base_frame_position=tuple(frame_pos), base_frame_orientation=tuple(frame_orn),
                    base_com_position=tuple(pos), base_com_orientation=tuple(orn),
                    base_inertial=self.base_inertial, base_linear_velocity=tuple(lin),
                    base_angular_velocity=tuple(ang),
                    joints={n: tuple(c.getJointState(body, self.joint[n])[:2])
                            for n in self.movable})

    def restore(self, state: dict) -> None:
        """Set the state of :meth:`capture`.

        Also across a change of the base link's CoM (with or without a separate rider): the CoM
        velocity is then moved to the new CoM.
        """
        c, body = self.client, self.body
        if set(state["joints"]) != set(self.movable):
            raise ValueError(f"resume: the earlier run's joints {sorted(state['joints'])} are "
                             f"not this model's {sorted(self.movable)}")
        old = state["base_com_position"]
        if tuple(state["base_inertial"]) == tuple(self.base_inertial):
            pos, orn = old, state["base_com_orientation"]       # the same base link: exact
        else:
            pos, orn = c.multiplyTransforms(state["base_frame_position"],
                                            state["base_frame_orientation"], *self.base_inertial)
        w = state["base_angular_velocity"]
        r = (pos[0] - old[0], pos[1] - old[1], pos[2] - old[2])
        v = state["base_linear_velocity"]
        lin = (v[0] + w[1] * r[2] - w[2] * r[1], v[1] + w[2] * r[0] - w[0] * r[2],
               v[2] + w[0] * r[1] - w[1] * r[0])
        c.resetBasePositionAndOrientation(body, pos, orn)
        c.resetBaseVelocity(body, lin, w)
        for name, (q, qd) in state["joints"].items():
            c.resetJointState(body, self.joint[name], q, qd)

    def base_frame(self):
        """URDF base frame (position, quaternion) in the world."""
        c = self.client
        pos, orn = c.getBasePositionAndOrientation(self.body)
        return c.multiplyTransforms(pos, orn, *self.base_inertial_inv)

    def link_states(self):
        """{name: (CoM position, CoM orientation, linear velocity, angular velocity)}."""
        c, body = self.client, self.body
        pos, orn = c.getBasePositionAndOrientation(body)
        lin, ang = c.getBaseVelocity(body)
        out = {"rear_frame": (pos, orn, lin, ang)}
        names = [n for n in self.link if n != "rear_frame"]
        states = c.getLinkStates(body, [self.link[n] for n in names], computeLinkVelocity=1,
                                 computeForwardKinematics=1)
        for n, s in zip(names, states):
            out[n] = (s[0], s[1], s[6], s[7])
        return out


# --------------------------------------------------------------------------------------------
# Initial state
# --------------------------------------------------------------------------------------------

def _initial_state(bike: Bike, radius: float, speed: float, d: float, config: SimConfig):
    """Pose, rigid-body velocity field and wheel spins of the chosen initial state.

    Returns ``(pose, omega_z, centre, velocity_of)``: the yaw rate [rad/s] of the rigid motion
    (zero for "upright"), the turn centre, and a function giving the velocity of a world point.
    """
    g = bike.gravity
    centre = np.array([0.0, d * radius, 0.0])
    static_front, static_rear = bike.static_loads
    sink = 0.5 * (static_front + static_rear) / 2.0 / config.tyre_stiffness
    if config.init == "upright":
        pose = _solve_pose(bike, 0.0, 0.0, 0.0, config.surface, sink)
        omega = 0.0

        def velocity_of(x):
            return np.array([speed, 0.0, 0.0])
    else:
        if config.init == "analytic":
            # the solver's attitude, handed in by the caller (cornering.api.simulate): this
            # module never imports a solver
            psi, phi, delta = (d * a for a in config.initial_attitude)
        else:
            psi, phi, delta = 0.0, d * math.atan(speed * speed / (g * radius)), \
                d * bike.wheelbase / radius
        pose = _solve_pose(bike, psi, phi, delta, config.surface, sink)
        omega = d * speed / radius

        def velocity_of(x):
            r = np.asarray(x) - centre
            return np.array([-omega * r[1], omega * r[0], 0.0])
    return pose, omega, centre, velocity_of


# --------------------------------------------------------------------------------------------
# The simulation
# --------------------------------------------------------------------------------------------

def steer_axis_inertia(bike: Bike) -> float:
    """Moment of inertia of the as-built front assembly about the steering axis [kg·m²]."""
    front = bike.front
    s = np.asarray(bike.steer_axis, dtype=float)
    r = np.asarray(front.com) - np.asarray(bike.steer_axis_point)
    r_perp = r - float(r @ s) * s
    return float(s @ front.inertia @ s + front.mass * float(r_perp @ r_perp))


def _lagged(forces, h: float, lag: float, start: float | None = None):
    """The tyre law ``forces`` with its lateral force lagged by a first-order filter.

    The filter has time constant ``lag`` [s], is updated once per hold ``h`` and starts from
    ``start`` [N] (zero by default: a filter started at the stiff law's first, transient value
    diverges).

    For the stiff tyres that stand in for ideal ones (:func:`cornering.bike.params.sim_counterpart`):
    their lateral force is a damper on the contact's sideways speed, far too stiff for an
    explicit update (it would need h < m/c, about 10 µs). Filtered, force and sideways motion
    form an oscillator that the step integrates stably while ω h < 2, ω² = c / (m τ); the
    steady state, the only thing compared, is the unfiltered law's.
    """
    a = h / lag
    y0 = 0.0 if start is None else float(start)
    state = [y0, y0]           # the filtered force, and its value before the latest update

    def law(slip, camber, load, kappa):
        fx, fy, mz = forces(slip, camber, load, kappa)
        state[1] = state[0]
        state[0] += a * (fy - state[0])
        return fx, state[0], mz
    law.state = state
    return law


def _relaxed(p, h: float, start: float | None = None):
    """The tyre law of ``p`` with its lateral force relaxed over σ = ``p.relaxation_length_m``.

    ``dF_y/dt = (|v_x|/σ)(F_y,law − F_y)``, as in the dynamic model
    (:mod:`cornering.bike.dynamics`), with v_x the forward speed of the contact point. Updated
    once per hold ``h`` by the exact solution for a law held over the hold,
    ``F_y += (1 − exp(−h |v_x|/σ))(F_y,law − F_y)``, so that it is stable at any speed; the
    aligning moment is the trail times the relaxed force, ``−t F_y``, the twisting moment the
    law's. The filter starts from ``start`` [N], or from the law's first value. The returned
    law takes the speed as a fifth argument (``law.needs_speed``); ``law.state`` is the filtered
    force and its value before the latest update, as for :func:`_lagged`.
    """
    parts = tyre_law.tyre_forces_kernel(p, split=True)
    sigma = float(p.relaxation_length_m)
    exp = math.exp
    state = [math.nan, math.nan] if start is None else [float(start), float(start)]

    def law(slip, camber, load, kappa, vx):
        fx, fy, trail, twist = parts(slip, camber, load, kappa)
        y = state[0]
        if y != y:                           # first call: start at the law's value
            y = fy
        state[1] = y
        y += (1.0 - exp(-h * (vx if vx > 0.0 else -vx) / sigma)) * (fy - y)
        state[0] = y
        return fx, y, twist - trail * y
    law.state = state
    law.needs_speed = True
    return law


def _open_loop(torques, h: float):
    """A stand-in for :meth:`RiderController.update`: ``torques(t)`` at t = 0, h, 2h, ...

    The step loop calls the update once per hold, so its n-th call is at t = n·h.
    """
    calls = [0]

    def update(*_):
        t = calls[0] * h
        calls[0] += 1
        return torques(t)
    return update


def _filter_states(front_k, rear_k):
    """The tyre filters' values before their latest update, (front, rear), or None if none.

    A wheel without a filter (no stiff-tyre lag, no relaxation length) has None.
    """
    out = tuple(k[4].state[1] if hasattr(k[4], "state") else None for k in (front_k, rear_k))
    return None if out == (None, None) else out


def _wheel_constants(wheel, config: SimConfig, h: float | None = None, lag_start=None,
                     relax_h: float | None = None):
    """``(ρ, t, k, c, tyre law, rolling resistance)`` of one wheel.

    The law is a :func:`cornering.bike.tyre.tyre_forces_kernel` (floats, parameters bound), lagged
    (:func:`_lagged`, from ``lag_start``) when ``h``, the hold, is given (the stiff tyres that
    stand in for ideal ones), or relaxed (:func:`_relaxed`, from ``lag_start``) when
    ``relax_h``, the hold, is given and the tyre has a relaxation length; the rolling resistance
    a :func:`cornering.bike.tyre.rolling_resistance_kernel` for the wheel's outer radius.
    """
    forces = tyre_law.tyre_forces_kernel(wheel.tyre)
    if h is not None:
        forces = _lagged(forces, h, STIFF_TYRE_LAG, lag_start)
    elif relax_h is not None and wheel.tyre.relaxation_length_m > 0.0:
        forces = _relaxed(wheel.tyre, relax_h, lag_start)
    return (wheel.torus_radius, wheel.crown_radius, config.tyre_stiffness, config.tyre_damping,
            forces, tyre_law.rolling_resistance_kernel(wheel.tyre, wheel.radius))


def spin_mode_rate(bike: Bike, speed: float) -> float:
    """Rate [1/s] of the fastest wheel-spin mode, over both wheels: ``C_κ r² / (I V)``.

    A wheel's spin relative to rolling decays through the longitudinal slip force, whose slope
    is ``C_κ = long_stiffness · N`` per unit slip with κ = (ω r − V)/V: a mode of rate
    ``λ = C_κ r² / (I V)``, I the spin inertia (with a geared rotor's ``gear² I_rotor``), r the
    wheel radius, N the static load and V the speed (floored as the slip's denominator is). A
    tyre force computed once per hold h and held (an explicit update) is stable for λ h < 2.
    Light wheels at low speed are the fast ones: the Whipple bicycle's rear at 5 m/s has
    λ ≈ 1800 s⁻¹, a motorcycle's at 20 m/s about 130 s⁻¹.
    """
    v = max(float(speed), KAPPA_SPEED_FLOOR)
    rate = 0.0
    for wheel, load in zip((bike.front_wheel, bike.rear_wheel), bike.static_loads):
        inertia = wheel.body("w").inertia[1, 1]
        if wheel.geared_motor:
            inertia += wheel.motor_gear ** 2 * wheel.motor_inertia
        rate = max(rate, wheel.tyre.long_stiffness * load * wheel.radius ** 2 / (inertia * v))
    return rate


def radial_mode_rate(bike: Bike, stiffness: float = TYRE_STIFFNESS,
                     damping: float = TYRE_DAMPING) -> float:
    """Rate [1/s] of the fastest radial tyre mode, over both wheels: ``max(c/m, sqrt(k/m))``.

    The radial spring-damper (stiffness k, damping c) carries the mass ``m = N/g`` that rests on
    that tyre (N its static load). Held over h, the damper force is an explicit update of a mode
    of rate c/m (stable for c h/m < 2) and the spring one of frequency sqrt(k/m) (ω h < 2). On a
    motorcycle (m ≈ 100 kg) both are slow; on a 18 kg measured bicycle the front tyre's damper
    mode is 1700 s⁻¹ and a hold of 2 ms diverged (measured: BicycleParameters' Browser on Magic
    Formula tyres at 5 m/s, R = 20 m; settled with 0.5 ms).
    """
    rate = 0.0
    for load in bike.static_loads:
        m = max(float(load), 1e-9) / bike.gravity
        rate = max(rate, damping / m, math.sqrt(stiffness / m))
    return rate


def auto_substeps(bike: Bike, speed: float, dt: float, stiffness: float = TYRE_STIFFNESS,
                  damping: float = TYRE_DAMPING) -> int:
    """Substeps for ``substeps=None``: integrator steps of ``dt`` per tyre-and-controller update.

    The most (at most :data:`AUTO_MAX_SUBSTEPS`, at least 1) with ``λ · dt · substeps ≤
    SPIN_MODE_LIMIT`` for λ the faster of the wheel-spin mode (:func:`spin_mode_rate`) and the
    radial tyre modes (:func:`radial_mode_rate`).
    """
    rate = max(spin_mode_rate(bike, speed), radial_mode_rate(bike, stiffness, damping))
    k = int(SPIN_MODE_LIMIT / (rate * dt) * (1.0 + 1e-9))
    return max(1, min(AUTO_MAX_SUBSTEPS, k))


def _is_flat(surface) -> bool:
    """A horizontal plane (the step loop then needs no per-point surface queries)."""
    return surface.__class__ is FlatSurface or surface.__class__ is surfaces.Flat


def simulate_turn(bike: Bike, radius: float, speed: float, turn: str = "left",
                  config: SimConfig = SimConfig(),
                  progress: Callable[[float, float, dict], None] | None = None) -> SimResult:
    """Simulate the bike on a circle of ``radius`` at ``speed`` until it settles.

    Parameters
    ----------
    bike : Bike
        The model.
    radius : float
        Target radius of the rear contact point's path [m] (horizontal distance from the turn
        axis, also on a banked road).
    speed : float
        Target speed of the rear contact point [m/s] (horizontal).
    turn : {"left", "right"}
        Turn direction.
    config : SimConfig
        Settings.
    progress : callable, optional
        Called about every simulated second as ``progress(t, duration, info)`` with ``info`` a
        dict of the current roll, steer, steer_torque, speed and radius (into-turn, SI).

    Returns
    -------
    SimResult
        Never raises for a run that does not settle: ``reason`` says why.

    Raises
    ------
    ValueError
        For invalid inputs (radius, speed, turn, a rider asked for on a rider-less bike, a
        ``resume`` result of another bike or turn).
    """
    if turn not in ("left", "right"):
        raise ValueError(f"turn must be 'left' or 'right', got {turn!r}")
    radius = limits.check_radius(radius, simulation=True)
    speed = limits.check_speed(speed, simulation=True)
    if config.separate_rider and bike.rider is None:
        raise ValueError(f"bike {bike.name!r} has no separate rider body")
    radius, speed = float(radius), float(speed)
    if config.resume is not None:
        fs = config.resume.final_state
        same = (fs["bike"] == bike.name and fs["turn"] == turn
                and abs(fs["radius"] - radius) <= 1e-9 * radius
                and abs(fs["speed"] - speed) <= 1e-9 * speed)
        if not same:
            raise ValueError(f"resume: the earlier run is {fs['bike']}, {fs['turn']} turn, "
                             f"R = {fs['radius']:g} m, V = {fs['speed']:g} m/s; this one is "
                             f"{bike.name}, {turn}, R = {radius:g} m, V = {speed:g} m/s")
    d = 1.0 if turn == "left" else -1.0
    # ideal tyres run as very stiff tyres with a lagged lateral force, updated every step
    bike = sim_counterpart(bike)
    substeps = config.substeps
    if substeps is None and bike.tyre_model == "stiff":
        substeps = 1
    if substeps is None:
        earlier = config.resume.final_state.get("substeps") if config.resume else None
        substeps = earlier or auto_substeps(bike, speed, config.dt, config.tyre_stiffness,
                                            config.tyre_damping)
    wall0 = time.perf_counter()
    engine = _Engine(bike, config.dt, bike.gravity, config.separate_rider, config.gui,
                     substeps=substeps)
    try:
        return _run(bike, radius, speed, turn, d, config, engine, progress, wall0, substeps)
    finally:
        engine.close()


def _start(bike, radius, speed, d, config, engine):
    """Put the engine in the initial state; returns the turn centre (x, y, 0) as an array."""
    c, body = engine.client, engine.body
    if config.resume is not None:
        engine.restore(config.resume.final_state)
        return np.asarray(config.resume.final_state["centre"], dtype=float)
    pose, omega, centre, velocity_of = _initial_state(bike, radius, speed, d, config)
    engine.set_pose(pose)
    base_pos, _ = c.getBasePositionAndOrientation(body)
    c.resetBaseVelocity(body, tuple(velocity_of(base_pos)), (0.0, 0.0, omega))
    for side, wheel in (("front", bike.front_wheel), ("rear", bike.rear_wheel)):
        st = c.getLinkState(body, engine.link[f"{side}_wheel"], computeForwardKinematics=1)
        P, f, _l, _g, r_roll, _n, _pen = _contact_of(st[4], _quat_y_axis(st[5]), wheel,
                                                     config.surface)
        spin = float(np.dot(velocity_of(P), f)) / r_roll
        c.resetJointState(body, engine.joint[f"{side}_axle"], 0.0, spin)
        rotor = ROTORS[side][1]
        if rotor in engine.joint:
            c.resetJointState(body, engine.joint[rotor], 0.0, wheel.motor_gear * spin)
    return centre


def _run(bike, radius, speed, turn, d, config, engine, progress, wall0, substeps):
    pb = engine.pb
    cid, body = engine.cid, engine.body
    fw_link, rw_link = engine.link["front_wheel"], engine.link["rear_wheel"]
    j_steer, j_fa, j_ra = (engine.joint[n] for n in ("steer", "front_axle", "rear_axle"))
    surface = config.surface
    dt = config.dt
    c = engine.client

    # ---- initial state ------------------------------------------------------------------
    centre = _start(bike, radius, speed, d, config, engine)
    rotor_inertia = sum(w.motor_gear ** 2 * w.motor_inertia
                        for w in (bike.front_wheel, bike.rear_wheel) if w.geared_motor)
    gains = config.gains or default_gains(
        radius=radius, speed=speed, wheelbase=bike.wheelbase, mass=bike.mass,
        rear_radius=bike.rear_wheel.radius,
        spin_inertia_sum=(bike.front_wheel.body("w").inertia[1, 1]
                          + bike.rear_wheel.body("w").inertia[1, 1] + rotor_inertia),
        rolling_resistance=0.5 * (bike.front_wheel.tyre.rolling_resistance
                                  + bike.rear_wheel.tyre.rolling_resistance),
        gravity=bike.gravity, steer_inertia=steer_axis_inertia(bike))
    ctrl = RiderController(radius, speed, gains)
    if config.resume is not None:
        ctrl.restore(config.resume.final_state["controller"])

    # ---- time steps and history buffers ---------------------------------------------------
    # h is pybullet's step: the tyre forces, the controller and the joint torques are evaluated
    # once per h and held through its ``substeps`` integrator steps of dt (numSubSteps)
    h = dt * substeps
    stride = max(1, int(round(config.record_every / h)))
    n_steps = int(math.ceil(config.duration / h - 1e-9))
    n_rec = n_steps // stride + 2
    keys = ("t",) + STATE_KEYS + EXTRA_KEYS
    buf = np.full((n_rec, len(keys)), np.nan)
    hist = {k: buf[:, j] for j, k in enumerate(keys)}      # column views of one buffer
    window_n = max(2, int(round(config.settle_window / (stride * h))))
    check_every = max(1, int(round(SETTLE_CHECK_PERIOD / (stride * h))))
    progress_every = max(1, int(round(PROGRESS_PERIOD / (stride * h))))
    ke0, pe0, _ = _energy(engine)
    e_ref = ke0
    sample = _Sampler(engine, pe0)
    ke_col = keys.index("kinetic_energy")
    r_col = keys.index("radius")

    # ---- hot-loop bindings (pybullet's module functions, positional arguments) -----------
    get_links = pb.getLinkStates
    get_joints = pb.getJointStates
    apply_force = pb.applyExternalForce
    apply_torque = pb.applyExternalTorque
    motor = pb.setJointMotorControlArray
    step_sim = pb.stepSimulation
    WORLD = pb.WORLD_FRAME
    TORQUE = pb.TORQUE_CONTROL
    wheel_ids = [fw_link, rw_link]
    joint_ids = [j_steer, j_fa, j_ra]
    motor_ids = [j_steer, j_ra]
    lag_h = h if bike.tyre_model == "stiff" else None
    relax_h = h if bike.tyre_model != "stiff" else None     # ideal tyres have no relaxation
    lag0 = (config.resume.final_state.get("tyre_lag") if config.resume else None) or (None, None)
    front_k = _wheel_constants(bike.front_wheel, config, lag_h, lag0[0], relax_h)
    rear_k = _wheel_constants(bike.rear_wheel, config, lag_h, lag0[1], relax_h)
    if _is_flat(surface):
        z0 = float(surface.height(0.0, 0.0))
        front_tyre, rear_tyre = _flat_wheel(front_k, z0), _flat_wheel(rear_k, z0)
    else:
        front_tyre, rear_tyre = _surface_wheel(front_k, surface), _surface_wheel(rear_k, surface)
    cx, cy = float(centre[0]), float(centre[1])
    # From upright the rider first leans in with the path loop off, then takes the circle through
    # the rear contact tangent to its path as the fixed target (see CAPTURE_ROLL_TOLERANCE).
    # From the simple guess too (LEARN_LEAN) the rider first learns the roll that holds the
    # curvature 1/R from the path's own curvature (the course of the rear contact), with the
    # path loop off, and only then takes the circle tangent to the path as the target: the
    # offset of the knife-edge roll is learnt in a few seconds instead of by the slow path
    # integral (on a horizontal plane only: a banked road is a cone about the turn's axis, so
    # the circle cannot be moved).
    # A resumed run continues the lean-in where the earlier one left it (``final_state``'s
    # "capture"), with the capture conditions on the earlier run's clock (t + t_offset).
    held = config.resume.final_state.get("capture") if config.resume is not None else None
    init = held["init"] if held else config.init
    learn = (held["learn"] if held else
             (LEARN_LEAN and gains.k_learn > 0.0 and config.init in ("guess", "upright")
              and config.resume is None and _is_flat(surface)))
    capturing = (held["capturing"] if held else
                 (config.init == "upright" or learn) and config.resume is None)
    capture_time = None if capturing else 0.0
    capture_roll = gains.roll_ff - CAPTURE_ROLL_TOLERANCE
    learnt_since = held["learnt_since"] if held else 0.0
    t_offset = held["elapsed"] if held else 0.0
    if learn and held is None:
        ctrl.start_learning()
    update = ctrl.update
    if config.torque_input is not None:
        update = _open_loop(config.torque_input, h)
    snapshot = ctrl.state
    asin, sqrt, isfinite, atan2 = math.asin, math.sqrt, math.isfinite, math.atan2
    settle_min_time = config.settle_min_time - 1e-12
    thresholds = config.thresholds

    reason, detail, settle_time = "time limit", "", None
    last_verdict = "not yet checked"
    last_window = None
    rec = 0
    steer_torque = drive_torque = 0.0
    t = 0.0
    step = 0
    ctrl_before = snapshot()
    loop0 = time.perf_counter()
    try:
        for step in range(n_steps + 1):
            lf, lr = get_links(body, wheel_ids, 1, 1, cid)
            js_s, js_f, js_r = get_joints(body, joint_ids, cid)
            tf = front_tyre(lf, js_f[1])
            tr = rear_tyre(lr, js_r[1])
            apply_force(body, fw_link, tf[0], tf[1], WORLD, cid)
            apply_torque(body, fw_link, tf[2], WORLD, cid)
            apply_force(body, rw_link, tr[0], tr[1], WORLD, cid)
            apply_torque(body, rw_link, tr[2], WORLD, cid)

            # rear contact: radius, radial velocity, speed (horizontal); rear frame roll from
            # the vertical and its rate
            patch, vp = tr[1], tr[3]
            px, py = patch[0] - cx, patch[1] - cy
            r = sqrt(px * px + py * py)
            vx, vy = vp[0], vp[1]
            radial_v = (px * vx + py * vy) / r
            v = sqrt(vx * vx + vy * vy)
            ax, ay, az = tr[4]
            roll_left = asin(-az)
            hn = sqrt(ax * ax + ay * ay)          # heading h = unit(a × z) = (ay, -ax, 0)/hn
            w = lr[7]
            roll_rate_left = -(w[0] * ay - w[1] * ax) / hn
            r_ctrl, radial_ctrl = r, radial_v
            if capturing:
                if learn:
                    # learnt: the curvature right (low-passed) for CAPTURE_HOLD on end, and
                    # then the roll target at its goal and the roll still (or out of time)
                    if abs(ctrl.curvature_error) >= CAPTURE_CURVATURE:
                        learnt_since = t + t_offset
                    tc = t + t_offset
                    done = ((tc >= CAPTURE_MIN_TIME and tc - learnt_since >= CAPTURE_HOLD
                             and ctrl.lean_settled and abs(roll_rate_left) < CAPTURE_ROLL_RATE)
                            or tc >= CAPTURE_MAX_TIME)
                else:
                    # the lean-in is over when the roll is near the feed-forward, or when the
                    # roll target has reached it and the roll has stopped moving
                    done = (d * roll_left >= capture_roll or
                            (ctrl.roll_target == gains.roll_ff
                             and abs(roll_rate_left) < CAPTURE_ROLL_RATE))
                if done:
                    capturing, capture_time = False, t
                    ctrl.stop_learning()
                    cx = patch[0] - d * radius * vy / v         # inward normal of the velocity
                    cy = patch[1] + d * radius * vx / v
                    centre = np.array([cx, cy, 0.0])
                    px, py = patch[0] - cx, patch[1] - cy
                    r = sqrt(px * px + py * py)
                    radial_v = (px * vx + py * vy) / r
                    r_ctrl, radial_ctrl = r, radial_v
                else:
                    # no target circle yet: the rider's path loop is off (it sees no error);
                    # from upright the radius recorded is the path's own, V over the yaw rate
                    r_ctrl, radial_ctrl = radius, 0.0
                    if init == "upright":
                        yaw = abs(w[2])
                        r = v / yaw if yaw > 1e-12 else math.nan
                        radial_v = 0.0
            recording = step % stride == 0
            if recording or step == n_steps:
                ctrl_before = snapshot()
            steer = js_s[0]
            steer_torque, drive_torque = update(
                d * roll_left, d * roll_rate_left, d * steer, d * js_s[1], r_ctrl, radial_ctrl,
                v, h, d * atan2(vy, vx) if capturing else None)
            motor(body, motor_ids, TORQUE, forces=[d * steer_torque, drive_torque],
                  physicsClientId=cid)

            if recording:
                row = sample(t, lf, lr, tf, tr, d, steer, steer_torque, drive_torque, r, v,
                             roll_left, ctrl, cx, cy)
                buf[rec] = row
                rec += 1
                # before the target circle is taken the recorded radius may be undefined
                finite = isfinite(sum(row)) or (capturing and all(
                    isfinite(x) for j, x in enumerate(row) if j != r_col))
                fail = check_failure(roll_left, finite, row[ke_col], e_ref, v, speed, thresholds)
                if fail is not None:
                    reason, detail = fail
                    break
                # never settled on a window that starts before the target circle was taken
                if (t >= settle_min_time and rec >= window_n and rec % check_every == 0
                        and capture_time is not None and config.torque_input is None
                        and t - capture_time >= config.settle_window):
                    verdict = check_settled(hist, rec - window_n, rec, radius, speed, thresholds,
                                            full=False)
                    last_window = rec
                    if verdict.settled:
                        reason, detail, settle_time = "settled", verdict.detail, t
                        break
                if progress is not None and rec % progress_every == 0:
                    progress(t, config.duration, {k: float(hist[k][rec - 1]) for k in WATCHED})
            if step == n_steps:
                break
            step_sim(cid)
            t = (step + 1) * h
    except (ValueError, ZeroDivisionError, OverflowError) as exc:
        reason, detail = "diverged", f"the tyre or contact maths failed at t = {t:.3f} s ({exc})"
    if reason == "time limit" and config.torque_input is not None:
        detail = f"open loop (torque_input): ran for {config.duration:g} s"
    elif reason == "time limit":
        if last_window is not None:     # every reason of the last window checked
            last_verdict = check_settled(hist, last_window - window_n, last_window, radius,
                                         speed, thresholds).detail
        detail = f"not settled after {config.duration:g} s: {last_verdict}"
        if capture_time is None:
            detail = (f"not settled after {config.duration:g} s: the rider never finished "
                      "leaning in, so no target circle was taken")

    loop_wall = time.perf_counter() - loop0
    hist = {k: v[:rec].copy() for k, v in hist.items()}
    lo = max(0, rec - window_n)
    means, stds = window_stats({k: hist[k] for k in STATE_KEYS}, lo, rec)
    trend = window_statistics(hist, lo, rec, STATE_KEYS)
    ke1, pe1, _ = _energy(engine)
    base_pos, base_orn = engine.base_frame()
    joints = {n: c.getJointState(body, j)[0] for n, j in engine.joint.items()}
    final_state = dict(engine.capture(), bike=bike.name, turn=turn, radius=radius, speed=speed,
                       controller=ctrl_before, centre=(float(cx), float(cy), 0.0), dt=dt,
                       substeps=substeps,
                       capture=dict(init=init, learn=bool(learn), capturing=bool(capturing),
                                    learnt_since=learnt_since, elapsed=t + t_offset),
                       # the filters as they were before this last step's update, as the
                       # state and the controller are: a resumed run repeats that update
                       tyre_lag=_filter_states(front_k, rear_k))
    steps = step + 1
    wall = time.perf_counter() - wall0
    diagnostics = dict(
        steps=steps * substeps, control_steps=steps, dt=dt, substeps=substeps,
        control_dt=h, spin_mode_rate=spin_mode_rate(bike, speed),
        spin_mode_step=spin_mode_rate(bike, speed) * h, loop_wall_time=loop_wall,
        steps_per_wall_second=steps * substeps / loop_wall if loop_wall > 0 else math.inf,
        realtime_factor=t / loop_wall if loop_wall > 0 else math.inf,
        realtime_factor_overall=t / wall if wall > 0 else math.inf,
        kinetic_energy_initial=ke0, kinetic_energy_final=ke1,
        potential_energy_initial=pe0, potential_energy_final=pe1,
        gains=gains, centre=(float(cx), float(cy), 0.0), capture_time=capture_time,
        learnt_roll=ctrl.learnt_roll,
        resumed=config.resume is not None,
        pose=dict(base_position=tuple(base_pos), base_orientation=tuple(base_orn),
                  joints=joints, separate_rider=config.separate_rider, turn=turn),
    )
    return SimResult(
        bike=bike.name, radius=radius, speed=speed, turn=turn, settled=reason == "settled",
        reason=reason, detail=detail, settle_time=settle_time, sim_time=t, wall_time=wall,
        state={k: means[k] for k in STATE_KEYS}, stds={k: stds[k] for k in STD_KEYS},
        history=hist, diagnostics=diagnostics, config=config, final_state=final_state,
        drift={k: trend[k]["drift"] for k in STATE_KEYS},
        uncertainty={k: trend[k]["uncertainty"] for k in STATE_KEYS})


# --------------------------------------------------------------------------------------------
# Tyre forces of one step (plain Python; see the module docstring)
# --------------------------------------------------------------------------------------------

def _tyre_loads(c, a, v, om, spin, P, n, f, lat, gamma, pen, k):
    """Forces and moments of one wheel from its contact geometry (see :func:`_tyre`)."""
    rho, t, kz, cz, forces, rolling = k
    nx, ny, nz = n
    sx, sy, sz = P[0] + pen * nx, P[1] + pen * ny, P[2] + pen * nz     # patch on the surface
    rx, ry, rz = sx - c[0], sy - c[1], sz - c[2]
    ax, ay, az = a
    # carrier angular velocity: the wheel's minus its spin about the axle
    wx, wy, wz = om[0] - spin * ax, om[1] - spin * ay, om[2] - spin * az
    vpx = v[0] + wy * rz - wz * ry
    vpy = v[1] + wz * rx - wx * rz
    vpz = v[2] + wx * ry - wy * rx
    fx_, fy_, fz_ = f
    lx, ly, lz = lat
    vf = vpx * fx_ + vpy * fy_ + vpz * fz_
    vl = vpx * lx + vpy * ly + vpz * lz
    if pen > 0.0:
        load = kz * pen - cz * (vpx * nx + vpy * ny + vpz * nz)
        if load < 0.0:
            load = 0.0
    else:
        load = 0.0
    # carcass slip velocity along f: transport velocity plus spin × lever; (a × r)·f
    axr_f = (ay * rz - az * ry) * fx_ + (az * rx - ax * rz) * fy_ + (ax * ry - ay * rx) * fz_
    v_slip = vf + spin * axr_f
    kappa = -v_slip / (vf if vf > KAPPA_SPEED_FLOOR else
                       (-vf if -vf > KAPPA_SPEED_FLOOR else KAPPA_SPEED_FLOOR))
    slip = math.atan2(-vl, vf)
    # mz: −t F_y + M1 γ; a relaxed law also takes the contact's forward speed
    fxl, fyl, mz = (forces(slip, gamma, load, kappa, vf) if getattr(forces, "needs_speed", False)
                    else forces(slip, gamma, load, kappa))
    # rolling resistance about the patch, in (l, n): the normal force's shift ahead along f, or
    # the axle moment with the loaded rolling radius |(a × r)·f|; reversed rolling backward
    m_l, m_n = rolling(load, gamma, -axr_f if axr_f < 0.0 else axr_f)
    if -SPIN_SIGN_RATE < spin < SPIN_SIGN_RATE:
        fade = spin / SPIN_SIGN_RATE
        m_l, m_n = m_l * fade, m_n * fade
    elif spin < 0.0:
        m_l, m_n = -m_l, -m_n
    mz += m_n
    force = (load * nx + fxl * fx_ + fyl * lx, load * ny + fxl * fy_ + fyl * ly,
             load * nz + fxl * fz_ + fyl * lz)
    torque = (mz * nx + m_l * lx, mz * ny + m_l * ly, mz * nz + m_l * lz)
    return (force, (sx, sy, sz), torque, (vpx, vpy, vpz), a, f, load, fxl, fyl, slip, gamma)


def _tyre(ls, spin, k, surface):
    """Contact force and moment of one wheel on any surface (plain Python).

    Parameters
    ----------
    ls : tuple
        The wheel's ``getLinkState``: [0] its CoM (the wheel centre), [1] its CoM frame's
        orientation, which is the link frame's (a wheel's inertial frame is the identity,
        checked by :meth:`_Engine._configure`; [5] would be rounded to single precision, about
        3e-8 rad, too coarse for the linearisation), [6], [7] linear and angular velocity,
        world frame.
    spin : float
        Axle joint rate ω_s [rad/s] (relative to the carrier, positive rolling forward).
    k : tuple
        ``(rho, t, stiffness, damping, tyre law, rolling-resistance law)``
        (:func:`_wheel_constants`).
    surface : Surface
        The road; the contact normal is re-evaluated at the contact point
        (:func:`cornering.common.surface.contact_on_surface`).

    Returns
    -------
    tuple
        ``(force, patch point, torque, transport velocity v_P, axis a, forward f, N, F_x, F_y,
        slip, camber)``; vectors are world-frame 3-tuples; slip, camber and F_y are signed to
        the wheel's left.
    """
    c = ls[0]
    x, y, z, w = ls[1]
    a = (2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w))
    P, f, lat, gamma, _r, n, pen = contact_on_surface(surface, c, a, k[0], k[1])
    return _tyre_loads(c, a, ls[6], ls[7], spin, P, n, f, lat, gamma, pen, k)


def _surface_wheel(k, surface):
    """The step loop's tyre of one wheel on a general surface: ``tyre(ls, spin)``."""
    def tyre(ls, spin):
        return _tyre(ls, spin, k, surface)
    return tyre


_UP = (0.0, 0.0, 1.0)


def _flat_wheel(k, z0):
    """The step loop's tyre of one wheel on the horizontal plane z = ``z0``: a closure.

    Returns ``tyre(ls, spin)``, :func:`_tyre` written out for n = (0, 0, 1) with the wheel's
    constants ``k`` (:func:`_wheel_constants`, the tyre law as a
    :func:`cornering.bike.tyre.tyre_forces_kernel`) bound once. The contact geometry of
    :func:`cornering.common.contact.torus_contact_scalar` reduces to: heading f = (a_y, −a_x, 0)/h,
    lateral l = (a_x, a_y, 0)/h with h = |a × n| = sqrt(a_x² + a_y²), camber γ = asin(−a_z),
    P = c + ρ u − t n with u = −(n − a_z a)/h, so that P_z = c_z − ρ h − t; the rest is
    :func:`_tyre_loads` with every n_x, n_y, f_z, l_z term dropped (test_sim checks it against
    the general path).
    """
    rho, t, kz, cz, forces, rolling = k
    relaxed = getattr(forces, "needs_speed", False)     # takes the forward speed too
    sqrt, atan2, asin = math.sqrt, math.atan2, math.asin
    floor, spin_rate = KAPPA_SPEED_FLOOR, SPIN_SIGN_RATE
    z0 = float(z0)

    def tyre(ls, spin):
        c = ls[0]
        x, y, z, w = ls[1]            # the CoM frame: double precision ([5] is single)
        ax = 2.0 * (x * y - z * w)
        ay = 1.0 - 2.0 * (x * x + z * z)
        az = 2.0 * (y * z + x * w)
        h = sqrt(ax * ax + ay * ay)
        ih = 1.0 / h
        fx_, fy_ = ay * ih, -ax * ih              # forward f; lateral l = (−f_y, f_x, 0)
        s = rho * ih * az
        # patch point on the plane (the contact point P moved up by the penetration)
        rx, ry = s * ax, s * ay                   # patch − centre
        cz_ = c[2]
        pen = z0 - (cz_ - rho * h - t)
        rz = z0 - cz_
        v = ls[6]
        om = ls[7]
        wx, wy, wz = om[0] - spin * ax, om[1] - spin * ay, om[2] - spin * az
        vpx = v[0] + wy * rz - wz * ry
        vpy = v[1] + wz * rx - wx * rz
        vpz = v[2] + wx * ry - wy * rx
        vf = vpx * fx_ + vpy * fy_
        vl = vpy * fx_ - vpx * fy_
        if pen > 0.0:
            load = kz * pen - cz * vpz
            if load < 0.0:
                load = 0.0
        else:
            load = 0.0
        axr_f = (ay * rz - az * ry) * fx_ + (az * rx - ax * rz) * fy_
        kappa = -(vf + spin * axr_f) / (vf if vf > floor else
                                        (-vf if -vf > floor else floor))
        slip = atan2(-vl, vf)
        gamma = asin(-az if -1.0 <= az <= 1.0 else (-1.0 if az > 0.0 else 1.0))
        fxl, fyl, mz = (forces(slip, gamma, load, kappa, vf) if relaxed
                        else forces(slip, gamma, load, kappa))
        m_l, m_n = rolling(load, gamma, -axr_f if axr_f < 0.0 else axr_f)
        if -spin_rate < spin < spin_rate:
            fade = spin / spin_rate
            m_l, m_n = m_l * fade, m_n * fade
        elif spin < 0.0:
            m_l, m_n = -m_l, -m_n
        # l = (−f_y, f_x, 0), n = (0, 0, 1)
        return ((fxl * fx_ - fyl * fy_, fxl * fy_ + fyl * fx_, load),
                (c[0] + rx, c[1] + ry, z0), (-m_l * fy_, m_l * fx_, mz + m_n),
                (vpx, vpy, vpz), (ax, ay, az), (fx_, fy_, 0.0), load, fxl, fyl, slip, gamma)

    return tyre


def _tyre_flat(ls, spin, k, z0):
    """:func:`_tyre` on the horizontal plane z = ``z0`` (the step loop's :func:`_flat_wheel`)."""
    return _flat_wheel(k, z0)(ls, spin)


def _energy(engine: _Engine):
    """Kinetic and potential energy [J] and angular momentum about the origin [N·m·s]."""
    ke = pe = 0.0
    g = engine.bike.gravity
    h = np.zeros(3)
    for name, (pos, orn, lin, ang) in engine.link_states().items():
        m = engine.masses[name]
        R = _quat_matrix(orn)
        inertia = R @ np.diag(engine.local_inertia[name]) @ R.T
        w = np.asarray(ang)
        v = np.asarray(lin)
        ke += 0.5 * m * float(v @ v) + 0.5 * float(w @ inertia @ w)
        pe += m * g * pos[2]
        h += inertia @ w + m * np.cross(np.asarray(pos), v)
    return ke, pe, h


#: Order of a history row (:class:`_Sampler`): ``t``, :data:`STATE_KEYS`, :data:`EXTRA_KEYS`.
ROW_KEYS = ("t",) + STATE_KEYS + EXTRA_KEYS


class _Sampler:
    """One history row (into-turn signs) from the step's tyre results and the whole body.

    Called every ``record_every`` with the step's wheel link states; reads the other links'
    states with one ``getLinkStates`` call (and the base's pose and velocity) and returns the row
    as a tuple in :data:`ROW_KEYS` order.
    """

    def __init__(self, engine: _Engine, pe0: float):
        pb = engine.pb
        self.get_base_pose = pb.getBasePositionAndOrientation
        self.get_base_velocity = pb.getBaseVelocity
        self.get_links = pb.getLinkStates
        self.cid, self.body = engine.cid, engine.body
        names = [n for n in engine.link if n != "rear_frame"]
        # the wheels' states come from the step loop (read at the same instant); the other
        # links' from one call, slotted back in link order so the sums run in a fixed order
        others = [n for n in names if n not in ("front_wheel", "rear_wheel")]
        self.ids = [engine.link[n] for n in others]
        slot = {n: i for i, n in enumerate(others)}
        self.order = tuple(-1 if n == "front_wheel" else -2 if n == "rear_wheel" else slot[n]
                           for n in names)
        self.bodies = tuple((engine.masses[n], tuple(engine.local_inertia[n]))
                            for n in ["rear_frame"] + names)
        self.inv_pos, self.inv_orn = engine.base_inertial_inv
        self.g = engine.bike.gravity
        self.pe0 = pe0

    def __call__(self, t, lf, lr, tf, tr, d, steer, steer_torque, drive_torque, r, v, roll_left,
                 ctrl, cx, cy) -> tuple:
        cid, body = self.cid, self.body
        pos, orn = self.get_base_pose(body, cid)
        lin, ang = self.get_base_velocity(body, cid)
        # rear frame attitude: pitch from its x and z axes, yaw rate from its angular velocity;
        # the URDF base frame's orientation is the CoM frame's times the inverse inertial one
        x1, y1, z1, w1 = orn
        x2, y2, z2, w2 = self.inv_orn
        x = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
        y = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
        z = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
        w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
        x_z = 2.0 * (x * z - y * w)
        z_z = 1.0 - 2.0 * (x * x + y * y)
        pitch = math.atan2(-x_z, z_z)
        yaw_rate = d * ang[2]
        # kinematic steer: angle from the rear to the front contact's forward direction
        fr, ff = tr[5], tf[5]
        kin = math.atan2(fr[0] * ff[1] - fr[1] * ff[0], fr[0] * ff[0] + fr[1] * ff[1])
        # total CoM, its velocity, and the energies
        others = self.get_links(body, self.ids, 1, 1, cid) if self.ids else ()
        states = [(pos, orn, lin, ang)]
        for i in self.order:
            s = lf if i == -1 else lr if i == -2 else others[i]
            states.append((s[0], s[1], s[6], s[7]))
        mass = cmx = cmy = cvx = cvy = ke = pe = 0.0
        g = self.g
        for (m, inert), (p_, o_, l_, a_) in zip(self.bodies, states):
            mass += m
            cmx += m * p_[0]
            cmy += m * p_[1]
            cvx += m * l_[0]
            cvy += m * l_[1]
            # rotational energy in the principal (inertial) frame: ω_local = R^T ω
            ox, oy, oz, ow = o_
            a0, a1, a2 = a_
            w0 = (1 - 2 * (oy * oy + oz * oz)) * a0 + 2 * (ox * oy + oz * ow) * a1 \
                + 2 * (ox * oz - oy * ow) * a2
            w1 = 2 * (ox * oy - oz * ow) * a0 + (1 - 2 * (ox * ox + oz * oz)) * a1 \
                + 2 * (oy * oz + ox * ow) * a2
            w2 = 2 * (ox * oz + oy * ow) * a0 + 2 * (oy * oz - ox * ow) * a1 \
                + (1 - 2 * (ox * ox + oy * oy)) * a2
            rot = inert[0] * w0 * w0 + inert[1] * w1 * w1 + inert[2] * w2 * w2
            ke += 0.5 * (m * (l_[0] * l_[0] + l_[1] * l_[1] + l_[2] * l_[2]) + rot)
            pe += m * g * p_[2]
        com_r = math.hypot(cmx / mass - cx, cmy / mass - cy)
        com_v = math.hypot(cvx / mass, cvy / mass)
        return (t, d * roll_left, d * steer, d * kin, pitch,
                d * tf[9], d * tr[9], d * tf[10], d * tr[10], tf[6], tr[6],
                d * tf[8], d * tr[8], tf[7], tr[7], drive_torque, steer_torque,
                yaw_rate, yaw_rate * v, r, v, com_r, com_v,
                ctrl.roll_target, ctrl.steer_command, ke, ke + pe - self.pe0)


assert ROW_KEYS == ("t", "roll", "steer", "kinematic_steer", "pitch", "slip_front", "slip_rear",
                    "camber_front", "camber_rear", "normal_load_front", "normal_load_rear",
                    "lateral_force_front", "lateral_force_rear", "longitudinal_force_front",
                    "drive_force", "drive_torque", "steer_torque", "yaw_rate", "lateral_accel",
                    "radius", "speed", "com_radius", "com_speed", "roll_target",
                    "steer_command", "kinetic_energy", "total_energy")


# --------------------------------------------------------------------------------------------
# Free flight: the engine without tyres (energy and momentum checks)
# --------------------------------------------------------------------------------------------

def free_flight(bike: Bike, duration: float, dt: float = 5.0e-4, spin: float = 60.0,
                yaw_rate: float = 0.5, roll_rate: float = 0.0, gravity: bool = False,
                sample_every: float = 0.05) -> dict:
    """Integrate the bike with no tyre forces: energy and angular momentum drift of the engine.

    The bike starts upright with both wheels spinning at ``spin`` [rad/s] relative to their
    carriers and the whole body yawing at ``yaw_rate`` [rad/s] (and rolling at ``roll_rate``).
    In zero gravity (``gravity=False``) the kinetic energy and the angular momentum about the
    origin are exact invariants; their drift measures the integrator. The URDF is built without
    the steering lock: the unloaded fork precesses freely and would otherwise hit the stop.

    Returns
    -------
    dict
        ``t`` [s], ``kinetic_energy`` [J], ``angular_momentum`` (n, 3) [N·m·s], as arrays.
    """
    if dt > MAX_DT * (1.0 + 1e-9):
        raise ValueError(f"dt = {dt * 1e3:g} ms is larger than {MAX_DT * 1e3:g} ms")
    engine = _Engine(bike, dt, bike.gravity if gravity else 0.0, False, steer_lock=False)
    try:
        c, body = engine.client, engine.body
        pose = _pose_for(bike, 0.0, 0.0, 0.0, 0.0, FlatSurface(), 0.0)[0]
        engine.set_pose(pose)
        c.resetBaseVelocity(body, (0.0, 0.0, 0.0), (roll_rate, 0.0, yaw_rate))
        for name in ("front_axle", "rear_axle"):
            c.resetJointState(body, engine.joint[name], 0.0, spin)
        for rotor, (axle, gear) in engine.gears.items():
            c.resetJointState(body, engine.joint[rotor], 0.0, gear * spin)
        stride = max(1, int(round(sample_every / dt)))
        n = int(round(duration / dt))
        ts, kes, hs = [], [], []
        for k in range(n + 1):
            if k % stride == 0:
                ke, _pe, h = _energy(engine)
                ts.append(k * dt)
                kes.append(ke)
                hs.append(h)
            if k < n:
                c.stepSimulation()
        return {"t": np.array(ts), "kinetic_energy": np.array(kes),
                "angular_momentum": np.array(hs)}
    finally:
        engine.close()


# --------------------------------------------------------------------------------------------
# Rendering
# --------------------------------------------------------------------------------------------

def render_snapshot(bike: Bike, result_or_state, path, width: int = 960, height: int = 720,
                    separate_rider: bool | None = None, camera="behind",
                    caption: str | bool | None = None) -> Path:
    """Render the bike in its settled pose to a PNG with pybullet's TinyRenderer (headless).

    The picture (:mod:`cornering.bike.snapshot`) frames the bike to fill it, shows its
    shadow and red markers at the two tyre contacts, and has a caption below (bike, turn, R,
    V, roll, steer, settled or not).

    Parameters
    ----------
    bike : Bike
        The model.
    result_or_state : SimResult or dict
        A result (its final pose is drawn) or a state dict with ``roll``, ``steer`` [rad]
        (into-turn) and optionally ``turn`` ("left"/"right"), ``radius`` [m] and ``speed``
        [m/s]; the pose then comes from our own kinematics with both tyres on the ground.
    path : str or Path
        Output PNG, written atomically.
    width, height : int
        Size of the picture [px], 16 to 4096 (the caption adds a band below).
    separate_rider : bool, optional
        Draw the rider as its own link (default: as the run had it, else when the bike has a
        rider body).
    camera : str or cornering.bike.snapshot.Camera
        "behind" (default), "side" (from the inside of the turn), "front" or "top", or a
        ``Camera(azimuth_deg, elevation_deg, distance_m)``.
    caption : str, bool or None
        None or True: the automatic caption; False: none; a text: that text.

    Returns
    -------
    Path
        The path written.
    """
    from .snapshot import render, write_png
    snap = render(bike, result_or_state, width, height, separate_rider, camera, caption)
    return write_png(snap, path)
