"""The simulated rider: a steer-into-the-fall steering servo, a path loop and a speed loop.

Pure Python, no pybullet: the simulation measures, calls :meth:`RiderController.update` and applies
the two torques it returns. The controller never sees the steady-state solver's answer; its only
feed-forwards are the knife-edge roll ``atan(V²/(g R))``, the kinematic steer ``p/R`` and a
rolling-resistance estimate ``f·m·g·r`` of the drive torque (simulation-findings.md, section 6;
model.md, "Rider controller").

Signs: every angle, rate and torque here is "into the turn" (positive toward the turn centre),
so one controller serves left and right turns; the simulation multiplies by the turn direction.

The loops, from the outside in:

1. **Path loop** (slow). With the radius error ``e = r − R`` of the rear contact point (positive
   outside the circle) and its rate ``ė`` (the radial velocity of the rear contact, which carries
   the heading error: ``ė = V sin(heading error)``), the roll target is::

       φ_t = atan(V_t²/(g R)) + k_pe·e + k_de·ė + k_ie·∫e

   Linearised, ``ë ≈ −Ω² e − G·Δφ`` with ``G = g/cos²φ0`` (the lateral acceleration per radian of
   roll) and ``Ω = V/R`` (at fixed roll and speed a wider circle needs less lateral acceleration:
   a natural stiffness). The three gains place a triple pole at ``−ω``: ``k_de = 3ω/G``,
   ``k_pe = (3ω² − Ω²)/G``, ``k_ie = ω³/G``, with ``ω = max(PATH_BANDWIDTH,
   PATH_BANDWIDTH_PER_YAW_RATE·Ω)`` so that ``k_pe > 0``. Leaving the ``Ω²`` term out leaves a slow
   real pole near ``−G k_ie/(G k_pe + Ω²)`` (a 12 s tail on the Venox at 50 m, measured). The
   correction is clamped to ``±path_authority``. The radial velocity may be low-passed with the
   time constant ``PATH_RATE_FILTER`` (default 0: off; 0.1–0.3 s made no case better, measured).
   The roll target starts at the measured roll and moves toward ``φ_t`` at most at
   ``ROLL_TARGET_RATE``: from upright the rider leans in over a few seconds instead of
   countersteering 20° at once (which capsized the Venox from upright, measured).
2. **Roll loop, "steer into the fall"** (simulation-findings.md, section 6)::

       δ_c = p/R + k1·(φ − φ_t) + k2·φ̇ + k3·∫(φ − φ_t)

   (the findings' ``− k1·(roll error)`` with roll error ``φ_t − φ``). ``k1`` is scheduled with
   speed: ``k1 = max(k1_min, k1_froude / Fr)`` with ``Fr = V²/(g p)``, because the roll moment a
   steer angle produces grows with ``V²/p`` and must beat gravity ``g``; above ``Fr = k1_froude``
   the findings' fixed ``k1 = 1`` is kept.
3. **Steering servo**: ``τ = K_s (δ_c − δ) − C_s δ̇`` [N·m], about the steering axis, applied
   equal and opposite to the fork and the rear frame. Once settled ``δ̇ = 0`` and ``τ`` is the
   rider's steering torque, whatever the gains (section 6). The servo is scheduled with the front
   assembly's moment of inertia about the steering axis ``I_s`` to a fixed natural frequency and
   damping ratio: ``K_s = I_s ω_s²``, ``C_s = 2 ζ_s ω_s I_s`` with ``ω_s = 16 rad/s`` (the
   findings' K_s = 150 N·m/rad on the Venox, I_s = 0.58 kg·m²) and ``ζ_s = 0.48``. With the fixed
   150 N·m/rad, the seed forks of I_s = 1.8–3.9 kg·m² (Yamaha, Grand King, Choinori) ring at the
   servo's ~1 Hz resonance and capsize (measured).
4. **Speed loop**: ``τ_drive = f·m·g·r_r + K_pv (V_t − V) + K_iv ∫(V_t − V)`` on the rear axle, with
   ``K_pv = m_eff r_r / T_speed`` and ``K_iv = K_pv / T_speed_i``; ``m_eff`` includes the wheels'
   spin inertia over their radius squared.

Integrators are clamped (anti-windup) at the documented limits.

Known limits (measured, seed models at R = 50 m): the schedule holds every model at 10 m/s
(12–13° of roll), the Venox and Motorcycle 1 at 19–20 m/s (41–44°), the Yamaha and Grand King
up to 15 m/s (about 25°). The three bikes whose as-built forks have 1.8–3.9 kg·m² about the
steering axis (Yamaha, Grand King, Choinori) capsize within 2 s at 17 m/s and above: open loop
their weave is unstable there, a steering damper makes it worse, and with the steer held by
the servo the roll oscillation is stable but lightly damped; only roll gains some twenty times
lower (k1 ≈ 0.05, k2 ≈ 0.01 s) kept the Yamaha up, too weak to recover from the start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["ControllerGains", "Measurement", "RiderController", "default_gains"]


# ---- documented defaults (simulation-findings.md, section 6, unless stated) -----------------
#: Roll-error gain of the steer command at high Froude number [rad steer / rad roll].
K1_MIN = 1.0
#: Froude number V²/(g p) below which k1 grows as K1_FROUDE / Fr (our scheduling, see module).
K1_FROUDE = 3.0
#: Roll-rate gain [rad steer / (rad/s roll)] = [s].
K2_S = 0.3
#: Roll-error integral gain [1/s].
K3_PER_S = 0.5
#: Steering servo natural frequency sqrt(K_s/I_s) [rad/s] and damping ratio (dimensionless).
#: 16 rad/s is K_s = 150 N·m/rad on the Venox; twice the stiffness excited its weave.
SERVO_FREQUENCY = 16.0
SERVO_DAMPING_RATIO = 0.48
#: Time constant of the low-pass on the radial velocity in the path loop [s].
PATH_RATE_FILTER = 0.0
#: Path loop bandwidth: triple pole at −ω [rad/s], and its floor as a multiple of the yaw rate V/R.
PATH_BANDWIDTH = 0.5
PATH_BANDWIDTH_PER_YAW_RATE = 0.8
#: Largest rate of change of the roll target [rad/s].
ROLL_TARGET_RATE = math.radians(15.0)
#: Largest roll-target correction of the path loop [rad].
PATH_AUTHORITY = math.radians(12.0)
#: Largest steer command correction from the roll integral [rad].
ROLL_INTEGRAL_LIMIT = math.radians(5.0)
#: Speed loop time constants [s]: proportional, then integral.
SPEED_TIME_CONSTANT = 0.5
SPEED_INTEGRAL_TIME = 1.5
#: Largest drive torque correction from the speed integral, as a multiple of m g r_r [N·m / N·m].
SPEED_INTEGRAL_LIMIT = 0.3
#: Largest steering command away from p/R [rad] (keeps the servo from slamming the fork).
STEER_COMMAND_LIMIT = math.radians(20.0)


@dataclass(frozen=True)
class ControllerGains:
    """Gains of :class:`RiderController` for one turn (SI; see the module docstring).

    Attributes
    ----------
    roll_ff, steer_ff : float
        Feed-forwards: knife-edge roll atan(V²/(gR)) [rad] and steer p/R [rad].
    k_pe, k_de, k_ie : float
        Path loop: roll target per metre [rad/m], per m/s [rad·s/m], per m·s [rad/(m·s)].
    rate_filter : float
        Time constant of the radial-velocity low-pass [s].
    path_authority : float
        Clamp of the path correction [rad].
    roll_target_rate : float
        Largest rate of change of the roll target [rad/s].
    k1, k2, k3 : float
        Roll loop: [rad/rad], [s], [1/s].
    roll_integral_limit : float
        Clamp of ``k3·∫(φ − φ_t)`` [rad].
    servo_stiffness, servo_damping : float
        Steering servo K_s [N·m/rad], C_s [N·m·s/rad].
    steer_command_limit : float
        Clamp of ``δ_c − p/R`` [rad].
    drive_ff : float
        Drive torque feed-forward [N·m].
    k_pv, k_iv : float
        Speed loop [N·m/(m/s)], [N·m/m].
    drive_integral_limit : float
        Clamp of ``k_iv·∫(V_t − V)`` [N·m].
    """

    roll_ff: float
    steer_ff: float
    k_pe: float
    k_de: float
    k_ie: float
    rate_filter: float
    path_authority: float
    roll_target_rate: float
    k1: float
    k2: float
    k3: float
    roll_integral_limit: float
    servo_stiffness: float
    servo_damping: float
    steer_command_limit: float
    drive_ff: float
    k_pv: float
    k_iv: float
    drive_integral_limit: float


def default_gains(*, radius: float, speed: float, wheelbase: float, mass: float,
                  rear_radius: float, spin_inertia_sum: float, rolling_resistance: float,
                  gravity: float, steer_inertia: float) -> ControllerGains:
    """The documented gain schedule for a turn of ``radius`` [m] at ``speed`` [m/s].

    Parameters
    ----------
    radius, speed : float
        Target path radius and speed of the rear contact point [m], [m/s].
    wheelbase : float
        p [m].
    mass : float
        Total mass [kg].
    rear_radius : float
        Rear wheel radius [m] (drive torque per unit drive force).
    spin_inertia_sum : float
        Sum of both wheels' spin inertias [kg·m²] (adds to the effective mass).
    rolling_resistance : float
        Rolling-resistance coefficient f (dimensionless), for the drive feed-forward.
    gravity : float
        g [m/s²].
    steer_inertia : float
        Moment of inertia of the front assembly about the steering axis [kg·m²].
    """
    if not (radius > 0.0 and speed > 0.0):
        raise ValueError(f"radius and speed must be positive, got {radius!r}, {speed!r}")
    roll_ff = math.atan(speed * speed / (gravity * radius))
    g_lat = gravity / math.cos(roll_ff) ** 2          # d(a_lat)/dφ [m/s² per rad]
    yaw_rate = speed / radius
    w = max(PATH_BANDWIDTH, PATH_BANDWIDTH_PER_YAW_RATE * yaw_rate)
    froude = speed * speed / (gravity * wheelbase)
    k1 = max(K1_MIN, K1_FROUDE / froude)
    m_eff = mass + spin_inertia_sum / (rear_radius * rear_radius)
    k_pv = m_eff * rear_radius / SPEED_TIME_CONSTANT
    mgr = mass * gravity * rear_radius
    return ControllerGains(
        roll_ff=roll_ff, steer_ff=wheelbase / radius,
        k_pe=(3.0 * w * w - yaw_rate * yaw_rate) / g_lat, k_de=3.0 * w / g_lat, k_ie=w ** 3 / g_lat,
        rate_filter=PATH_RATE_FILTER, path_authority=PATH_AUTHORITY,
        roll_target_rate=ROLL_TARGET_RATE,
        k1=k1, k2=K2_S, k3=K3_PER_S, roll_integral_limit=ROLL_INTEGRAL_LIMIT,
        servo_stiffness=steer_inertia * SERVO_FREQUENCY ** 2,
        servo_damping=2.0 * SERVO_DAMPING_RATIO * SERVO_FREQUENCY * steer_inertia,
        steer_command_limit=STEER_COMMAND_LIMIT,
        drive_ff=rolling_resistance * mgr, k_pv=k_pv, k_iv=k_pv / SPEED_INTEGRAL_TIME,
        drive_integral_limit=SPEED_INTEGRAL_LIMIT * mgr,
    )


@dataclass(frozen=True)
class Measurement:
    """What the rider senses (into-turn signs, SI). Documents :meth:`RiderController.update`.

    Attributes
    ----------
    roll, roll_rate : float
        Rear frame roll [rad] and its rate [rad/s].
    steer, steer_rate : float
        Steer angle about the steering axis [rad] and its rate [rad/s].
    radius, radial_velocity : float
        Distance of the rear contact from the turn centre [m] and its rate [m/s].
    speed : float
        Horizontal speed of the rear contact point [m/s].
    """

    roll: float
    roll_rate: float
    steer: float
    steer_rate: float
    radius: float
    radial_velocity: float
    speed: float


def _clamp(x: float, limit: float) -> float:
    return limit if x > limit else (-limit if x < -limit else x)


class RiderController:
    """Closed-loop rider holding a circle of ``radius`` at ``speed`` (see module docstring).

    The state is the three integrators; :meth:`update` advances them by ``dt`` and returns the
    torques. No I/O, no randomness: the same measurements give the same torques.

    Parameters
    ----------
    radius, speed : float
        Target radius [m] and speed [m/s] of the rear contact point.
    gains : ControllerGains
        From :func:`default_gains` or hand-made.
    """

    __slots__ = ("radius", "speed", "gains", "path_integral", "roll_integral", "speed_integral",
                 "roll_target", "steer_command", "radial_rate")

    def __init__(self, radius: float, speed: float, gains: ControllerGains):
        self.radius = float(radius)
        self.speed = float(speed)
        self.gains = gains
        self.path_integral = 0.0     # ∫(r − R) dt [m·s], stored as its roll contribution [rad]
        self.roll_integral = 0.0     # k3 ∫(φ − φ_t) dt, as a steer contribution [rad]
        self.speed_integral = 0.0    # k_iv ∫(V_t − V) dt, as a torque [N·m]
        self.roll_target = math.nan  # set to the measured roll by the first update
        self.steer_command = gains.steer_ff
        self.radial_rate = 0.0       # low-passed radial velocity [m/s]

    #: Internal state saved by :meth:`state` and set by :meth:`restore`.
    STATE = ("path_integral", "roll_integral", "speed_integral", "roll_target", "steer_command",
             "radial_rate")

    def state(self) -> dict:
        """The internal state (integrators, filter, roll target, last command) as a dict."""
        return {"path_integral": self.path_integral, "roll_integral": self.roll_integral,
                "speed_integral": self.speed_integral, "roll_target": self.roll_target,
                "steer_command": self.steer_command, "radial_rate": self.radial_rate}

    def restore(self, state: dict) -> None:
        """Continue from :meth:`state` (of this or another controller of the same turn)."""
        for k in self.STATE:
            setattr(self, k, float(state[k]))

    def update(self, roll: float, roll_rate: float, steer: float, steer_rate: float,
               radius: float, radial_velocity: float, speed: float,
               dt: float) -> tuple[float, float]:
        """Advance the integrators by ``dt`` [s] and return the torques.

        Arguments are the fields of :class:`Measurement`, passed positionally for speed (this
        runs every physics step).

        Returns
        -------
        tuple of float
            ``(steer_torque, drive_torque)``: the rider's torque about the steering axis, into the
            turn [N·m], and the rear axle drive torque, positive driving forward [N·m].
        """
        g = self.gains
        e = radius - self.radius
        self.path_integral = _clamp(self.path_integral + g.k_ie * e * dt, g.path_authority)
        self.radial_rate += (radial_velocity - self.radial_rate) * dt / (g.rate_filter + dt)
        correction = _clamp(g.k_pe * e + g.k_de * self.radial_rate + self.path_integral,
                            g.path_authority)
        target = self.roll_target
        if target != target:                       # first call (NaN): start at the measured roll
            target = roll
        step = g.roll_target_rate * dt
        target += _clamp(g.roll_ff + correction - target, step)
        self.roll_target = target
        roll_err = roll - target
        self.roll_integral = _clamp(self.roll_integral + g.k3 * roll_err * dt,
                                    g.roll_integral_limit)
        cmd = _clamp(g.k1 * roll_err + g.k2 * roll_rate + self.roll_integral,
                     g.steer_command_limit) + g.steer_ff
        self.steer_command = cmd
        steer_torque = g.servo_stiffness * (cmd - steer) - g.servo_damping * steer_rate
        ev = self.speed - speed
        self.speed_integral = _clamp(self.speed_integral + g.k_iv * ev * dt,
                                     g.drive_integral_limit)
        drive_torque = g.drive_ff + g.k_pv * ev + self.speed_integral
        return steer_torque, drive_torque

    def update_measurement(self, m: Measurement, dt: float) -> tuple[float, float]:
        """:meth:`update` from a :class:`Measurement` (convenience for tests and tools)."""
        return self.update(m.roll, m.roll_rate, m.steer, m.steer_rate, m.radius,
                           m.radial_velocity, m.speed, dt)
