"""The simulated rider: a steer-into-the-fall steering servo, a path loop and a speed loop.

Pure Python, no pybullet: the simulation measures, calls :meth:`RiderController.update` and applies
the two torques it returns. The controller never sees the steady-state solver's answer; its only
feed-forwards are the knife-edge roll ``atan(V²/(g R))``, the kinematic steer ``p/R`` and a
rolling-resistance estimate ``f·m·g·r`` of the drive torque (docs/simulation-findings.md, section 6;
docs/model.md, "Rider controller").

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
   ``k_pe = (3ω² − Ω²)/G``, ``k_ie = ω³/G``, with ``ω = max(PATH_BANDWIDTH·sqrt(s),
   PATH_BANDWIDTH_PER_YAW_RATE·Ω)`` so that ``k_pe > 0`` (0.6: ``3·0.36 > 1``; with 0.8 tight
   turns, R ≈ 8 m at 5–7 m/s, rang with a growing 0.3 Hz oscillation once the circle was
   taken, measured); ``s = min(1, Fr/K1_FROUDE)`` is the
   low-speed factor (``Fr = V²/(g p)``): below ``Fr = 3`` the roll loop is slower, and a path loop
   at 0.5 rad/s then drove a 0.2–0.4 Hz oscillation of roll target, roll and radius at
   R = 15 m, V = 3.5 m/s on every seed bike (growing to ±10° of roll on Motorcycle 1, capsizing
   the Grand King and the Yamaha; at 0.25 rad/s all five settled, measured). Leaving the ``Ω²``
   term out leaves a slow real pole near ``−G k_ie/(G k_pe + Ω²)`` (a 12 s tail on the Venox at
   50 m, measured). The correction is clamped to ``±path_authority``. The radial velocity may be
   low-passed with the time constant ``PATH_RATE_FILTER`` (default 0: off; 0.1–0.3 s made no
   case better, measured).
   The roll target starts at the measured roll and moves toward ``φ_t`` at most at
   ``ROLL_TARGET_RATE``: from upright the rider leans in over a few seconds instead of
   countersteering 20° at once (which capsized the Venox from upright, measured).
2. **Roll loop, "steer into the fall"** (docs/simulation-findings.md, section 6)::

       δ_c = p/R + k1·(φ − φ_t) + k2·φ̇ + k3·∫(φ − φ_t)

   (the findings' ``− k1·(roll error)`` with roll error ``φ_t − φ``). ``k1`` is scheduled with
   speed: ``k1 = max(k1_min, k1_froude / Fr)`` with ``Fr = V²/(g p)``, because the roll moment a
   steer angle produces grows with ``V²/p`` and must beat gravity ``g``; above ``Fr = k1_froude``
   the findings' fixed ``k1 = 1`` is kept. ``k2`` follows the same law below ``Fr = 3``
   (``k2 = K2_S·(K1_FROUDE/Fr)^K2_LOW_EXPONENT``, exponent 1: ``k2/k1 = 0.3 s``): in the
   second-order lean model ``h φ̈ = g φ − (V²/p) δ − (b V/p) δ̇`` the damping that ``k2`` adds
   scales with ``V²``. With the fixed 0.3 s the Yamaha at 15 m / 3.5 m/s kept a 0.6 Hz roll
   oscillation of ±0.8° (exponent 0.5: still ±0.8°; 0.75 and 1: settled in 30 s); at 30 m/s a
   fixed 0.6 s made every bike at R = 120 m slower or unstable (measured).
   Between about ``Fr = 1.5`` and a band ``Fr_b`` ``k2`` is also at least
   ``K2_S·sqrt(Fr_b/Fr)``: there, at 5.4–8 m/s, the Yamaha and the Choinori kept a 0.3 Hz
   roll-and-radius oscillation growing on 18 of 364 random turns (their weave is lightly
   damped, decaying at 0.3 s⁻¹ hands-free at 6 m/s). ``Fr_b`` is ``K2_BAND_FROUDE = 4.5`` on
   wide turns and ``K2_BAND_FROUDE_WIDE = 6`` on tight ones, blended linearly over yaw rates
   V/R of 0.3–0.4 rad/s: in a tight turn the path loop is faster (its floor is 0.6 V/R), closer
   to the roll loop below it, and the roll loop needs the more damping to stay apart from it.
   Measured on the 200-turn envelope per bike (seed 0): 4.5 everywhere left 5 of the Yamaha's
   189 in-data turns unsettled (97.4 %), all at 0.45–0.94 rad/s; 6 everywhere left 1 (99.5 %)
   but made the bicycles of the cross-validation set (0.2–0.28 rad/s) settle up to 4 s later
   (the set's median 8.89 → 9.54 s); the blend leaves 1 and the set exactly as with 4.5. The
   blend's ends were chosen between those two groups, so they were checked on a draw not used
   to choose them: the Yamaha and the Choinori at seed 1 give the same 187/188 and 178/178 as
   6 everywhere.
   **No roll integral** (``k3 = 0``; the findings used 0.5 s⁻¹): the path integral already
   removes every steady error (it finds the roll target that holds the radius, whatever steady
   roll-error offset ``(δ − p/R)/k1`` the steer needs), and the second integrator in cascade
   made the slow loops ring: with 0.5 s⁻¹ the Grand King, Venox and Choinori at R = 120 m,
   V = 30 m/s, the Choinori at 30–100 m, and all five bikes at 15 m / 3.5 m/s did not settle or
   capsized in 60 s; with 0 every one of them settled (measured, 37 scenarios).
3. **Steering servo**: ``τ = K_s (δ_c − δ) − C_s δ̇`` [N·m], about the steering axis, applied
   equal and opposite to the fork and the rear frame. Once settled ``δ̇ = 0`` and ``τ`` is the
   rider's steering torque, whatever the gains (section 6). The servo is scheduled with the front
   assembly's moment of inertia about the steering axis ``I_s`` to a fixed natural frequency and
   damping ratio: ``K_s = I_s ω_s²``, ``C_s = 2 ζ_s ω_s I_s`` with ``ω_s = 16 rad/s`` (the
   findings' K_s = 150 N·m/rad on the Venox, I_s = 0.58 kg·m²) and ``ζ_s = 0.48``. With the fixed
   150 N·m/rad, the seed forks of I_s = 1.8–3.9 kg·m² (Yamaha, Grand King, Choinori) ring at the
   servo's ~1 Hz resonance and capsize (measured). The servo is designed for at least
   ``SERVO_INERTIA_FLOOR = 0.16 kg·m²`` (the rider's hands hold the bar: a rider's arms do not
   get lighter with the fork): the Choinori's front (as-built, principal-axis correction)
   has 0.10 kg·m², for which 16 rad/s gives only 26 N·m/rad; its steady torque of 1.6 N·m then
   needs a 3.5° servo offset, and at R = 120 m, V = 30 m/s it kept a 0.2 Hz limit cycle of
   ±0.1° (std(roll) 7.7e-4 rad); the floor (41 N·m/rad) settles it in 21 s. A stiffer servo
   for every bike is not the answer: at 24 rad/s the Yamaha (0.20 kg·m²) at R = 120 m,
   V = 30 m/s oscillated, at 32 rad/s it capsized in 4 s (measured).
4. **Lean-in phase** (from the simple guess or upright, on a flat road; the simulation decides
   when it ends). Before the rider takes the target circle, the path loop is given no error and
   the roll the curve needs is learnt from the path's curvature instead::

       φ_t = atan(V_t²/(g R)) + φ_l,     dφ_l/dt = k_l · V_t (V_t/R − χ̇) / g_lat

   with χ the course of the rear contact (the direction of its velocity; χ̇ = v/ρ on a path of
   radius ρ), ``g_lat = g/cos²φ0`` and ``k_l = LEARN_RATE·sqrt(s)``. What the rider knows: the
   target speed and radius, and how the path curves; never the solver's roll. Once the
   low-passed error (time constant ``LEARN_FILTER``) has stayed small for a while, the
   simulation takes the circle tangent to the path, ``φ_l`` stays in the roll target as a
   learnt feed-forward and the path loop starts from zero error, its integral left with only
   what ``φ_l`` missed. Without this phase the path integral alone learns the knife-edge roll's
   offset (4° on the Venox at 43°), the radius runs a metre wide and the slow path loop needs
   18 s (median over the cross-validation set) to bring it back; with it, 9 s (measured,
   ``benchmarks/bench.py --settle``). The phase uses the course, not the rear frame's yaw
   rate: the yaw rate carries the weave, and fed back it kept a 1 Hz weave going on the Venox
   at 43° (measured); the course is what the path loop's radial velocity sees too. Keeping
   the learning on after the circle is taken (two integrators in cascade with the path
   integral) made 4 of 51 scenarios ring, and a faster path loop (0.7–0.85 rad/s) made
   4–26 of them not settle (measured).
5. **Speed loop**: ``τ_drive = f·m·g·r_r + K_pv (V_t − V) + K_iv ∫(V_t − V)`` on the rear axle, with
   ``K_pv = m_eff r_r / T_speed`` and ``K_iv = K_pv / T_speed_i``; ``m_eff`` includes the wheels'
   spin inertia over their radius squared.

Integrators are clamped (anti-windup) at the documented limits.

Settling times with the lean-in phase are in the README ("Settling, and the whole envelope").
Measured before it (seed models, as-built inertia with the principal-axis correction,
dt = 0.5 ms, from init "guess"): every scenario of ``scenarios/*.yaml`` (37: five bikes at
R = 15–120 m,
V = 3.5–30 m/s, 5–42° of lean, both directions; rider postures, 8–10° banks, a rear hub motor)
settles in 13–32 s and its dt/2 continuation (``SimConfig.resume``) within 4.1–4.6 s. The
slowest are the R = 15 m, V = 3.5 m/s turns (25–32 s: the slowed path loop). Before this
schedule (fixed k2, roll integral 0.5 s⁻¹, no servo floor) 13 of the 37 failed. History: with
the earlier as-built forks of 1.8–3.9 kg·m² about the steering axis (Yamaha, Grand King,
Choinori) those bikes capsized within 2 s at 17 m/s and above (open-loop weave unstable, a
steering damper made it worse); that no longer applies to the corrected forks of 0.1–0.5 kg·m².
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["ControllerGains", "Measurement", "RiderController", "default_gains"]


# ---- documented defaults (docs/simulation-findings.md, section 6, unless stated) -----------------
#: Roll-error gain of the steer command at high Froude number [rad steer / rad roll].
K1_MIN = 1.0
#: Froude number V²/(g p) below which k1 grows as K1_FROUDE / Fr (our scheduling, see module).
K1_FROUDE = 3.0
#: Roll-rate gain [rad steer / (rad/s roll)] = [s] at and above Fr = K1_FROUDE; below it grows
#: as sqrt(K1_FROUDE / Fr) (see the module docstring).
K2_S = 0.3
#: Exponent of that growth: k2 = K2_S (K1_FROUDE / Fr)^K2_LOW_EXPONENT below Fr = K1_FROUDE.
K2_LOW_EXPONENT = 1.0
#: Froude number below which k2 is at least K2_S·sqrt(band/Fr), band = K2_BAND_FROUDE on wide
#: turns (see the module docstring; 0: off) ...
K2_BAND_FROUDE = 4.5
#: ... and K2_BAND_FROUDE_WIDE on tight ones: blended linearly in the yaw rate V/R [rad/s]
#: from K2_WIDE_FROM to K2_WIDE_AT.
K2_BAND_FROUDE_WIDE = 6.0
K2_WIDE_FROM, K2_WIDE_AT = 0.3, 0.4
#: Roll-error integral gain [1/s]: 0, no roll integral (the path integral alone removes the
#: steady errors; see the module docstring for what the findings' 0.5 s⁻¹ did).
K3_PER_S = 0.0
#: Steering servo natural frequency sqrt(K_s/I_s) [rad/s] and damping ratio (dimensionless).
#: 16 rad/s is K_s = 150 N·m/rad on the Venox; twice the stiffness excited its weave.
SERVO_FREQUENCY = 16.0
SERVO_DAMPING_RATIO = 0.48
#: Smallest steering inertia the servo is designed for [kg·m²] (see the module docstring).
SERVO_INERTIA_FLOOR = 0.16
#: Time constant of the low-pass on the radial velocity in the path loop [s].
PATH_RATE_FILTER = 0.0
#: Path loop bandwidth: triple pole at −ω [rad/s], and its floor as a multiple of the yaw rate V/R.
PATH_BANDWIDTH = 0.5
PATH_BANDWIDTH_PER_YAW_RATE = 0.6
#: Lean-in phase (before the target circle is taken): rate [1/s] at which the roll correction
#: integrates the lateral-acceleration error, V_t²(1/R − ω/v), over ``g_lat``; ω the rear
#: frame's yaw rate and v the speed, what the rider feels (see the module docstring).
LEARN_RATE = 1.0
#: Integrate the low-passed error (True) or the raw one.
LEARN_LOWPASSED = False
#: Time constant [s] of the low-pass on the curvature error that decides the capture.
LEARN_FILTER = 0.5
#: Largest roll correction the lean-in phase may learn [rad].
LEARN_LIMIT = math.radians(12.0)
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
    k_learn : float
        Lean-in phase: rate [1/s] of the roll correction learnt from the lateral acceleration.
    g_lat : float
        Lateral acceleration per radian of roll, ``g/cos²φ0`` [m/s² per rad].
    learn_limit : float
        Clamp of the learnt roll correction [rad].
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
    k_learn: float = 0.0
    g_lat: float = 9.81
    learn_limit: float = LEARN_LIMIT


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
    froude = speed * speed / (gravity * wheelbase)
    low = min(1.0, froude / K1_FROUDE)               # 1 at and above Fr = K1_FROUDE
    w = max(PATH_BANDWIDTH * math.sqrt(low), PATH_BANDWIDTH_PER_YAW_RATE * yaw_rate)
    k1 = max(K1_MIN, K1_FROUDE / froude)
    tight = min(1.0, max(0.0, (yaw_rate - K2_WIDE_FROM) / (K2_WIDE_AT - K2_WIDE_FROM)))
    band = K2_BAND_FROUDE + tight * (K2_BAND_FROUDE_WIDE - K2_BAND_FROUDE)
    k2 = K2_S * max(1.0 / low ** K2_LOW_EXPONENT, math.sqrt(band / froude))
    m_eff = mass + spin_inertia_sum / (rear_radius * rear_radius)
    k_pv = m_eff * rear_radius / SPEED_TIME_CONSTANT
    mgr = mass * gravity * rear_radius
    i_servo = max(steer_inertia, SERVO_INERTIA_FLOOR)
    return ControllerGains(
        roll_ff=roll_ff, steer_ff=wheelbase / radius,
        k_pe=(3.0 * w * w - yaw_rate * yaw_rate) / g_lat, k_de=3.0 * w / g_lat, k_ie=w ** 3 / g_lat,
        rate_filter=PATH_RATE_FILTER, path_authority=PATH_AUTHORITY,
        roll_target_rate=ROLL_TARGET_RATE,
        k1=k1, k2=k2, k3=K3_PER_S, roll_integral_limit=ROLL_INTEGRAL_LIMIT,
        servo_stiffness=i_servo * SERVO_FREQUENCY ** 2,
        servo_damping=2.0 * SERVO_DAMPING_RATIO * SERVO_FREQUENCY * i_servo,
        steer_command_limit=STEER_COMMAND_LIMIT,
        drive_ff=rolling_resistance * mgr, k_pv=k_pv, k_iv=k_pv / SPEED_INTEGRAL_TIME,
        drive_integral_limit=SPEED_INTEGRAL_LIMIT * mgr,
        k_learn=LEARN_RATE * math.sqrt(low), g_lat=g_lat, learn_limit=LEARN_LIMIT,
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
    course : float or None
        Direction of the rear contact's horizontal velocity, into the turn [rad] (None: not
        sensed).
    """

    roll: float
    roll_rate: float
    steer: float
    steer_rate: float
    radius: float
    radial_velocity: float
    speed: float
    course: float | None = None


_TWO_PI = 2.0 * math.pi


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
                 "roll_target", "steer_command", "radial_rate", "learnt_roll", "learning",
                 "curvature_error", "roll_goal", "course")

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
        self.learnt_roll = 0.0       # roll correction learnt in the lean-in phase [rad]
        self.learning = 0.0          # 1 in the lean-in phase (see :meth:`start_learning`)
        self.curvature_error = 0.0   # low-passed lateral-acceleration error, as roll [rad]
        self.roll_goal = math.nan    # where the roll target is heading [rad]
        self.course = math.nan       # the last course seen in the lean-in phase [rad]

    #: Internal state saved by :meth:`state` and set by :meth:`restore`.
    STATE = ("path_integral", "roll_integral", "speed_integral", "roll_target", "steer_command",
             "radial_rate", "learnt_roll", "learning", "curvature_error", "roll_goal", "course")

    def state(self) -> dict:
        """The internal state (integrators, filter, roll target, last command) as a dict."""
        return {k: getattr(self, k) for k in self.STATE}

    def restore(self, state: dict) -> None:
        """Continue from :meth:`state` (of this or another controller of the same turn)."""
        for k in self.STATE:
            setattr(self, k, float(state.get(k, 0.0)))

    def start_learning(self) -> None:
        """Enter the lean-in phase until :meth:`stop_learning`.

        The caller gives the path loop no error; the roll correction is learnt from the path's
        curvature.
        """
        self.learning = 1.0

    def stop_learning(self) -> None:
        """Leave the lean-in phase: the learnt correction stays in the roll target."""
        self.learning = 0.0

    @property
    def lean_settled(self) -> bool:
        """The roll target has reached its goal (the ramp is over)."""
        return self.roll_target == self.roll_goal

    def update(self, roll: float, roll_rate: float, steer: float, steer_rate: float,
               radius: float, radial_velocity: float, speed: float,
               dt: float, course: float | None = None) -> tuple[float, float]:
        """Advance the integrators by ``dt`` [s] and return the torques.

        Arguments are the fields of :class:`Measurement`, passed positionally for speed (this
        runs every physics step). ``course`` [rad], the direction of the rear contact's
        horizontal velocity, increasing into the turn, is used only in the lean-in phase
        (:meth:`start_learning`): its change over ``dt`` is the path's curvature times the
        distance run.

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
        if self.learning and course is not None and speed > 0.0:
            # the path's curvature against 1/R (the course's turn over dt, against V_t/R):
            # the lateral acceleration missing, as roll; more roll when running wide; learnt
            # only once the lean-in ramp has reached its goal (no wind-up)
            prev = self.course
            self.course = course
            turned = course - prev if prev == prev else self.speed / self.radius * dt
            turned -= _TWO_PI * round(turned / _TWO_PI)
            err = self.speed * (self.speed / self.radius - turned / dt) / g.g_lat
            self.curvature_error += (err - self.curvature_error) * dt / (LEARN_FILTER + dt)
            if target == self.roll_goal:
                self.learnt_roll = _clamp(self.learnt_roll + g.k_learn * (
                    self.curvature_error if LEARN_LOWPASSED else err) * dt, g.learn_limit)
        goal = g.roll_ff + self.learnt_roll + correction
        self.roll_goal = goal
        target += _clamp(goal - target, step)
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
                           m.radial_velocity, m.speed, dt, m.course)
