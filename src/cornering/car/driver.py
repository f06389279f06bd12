"""The driver of the car's simulated turn: steering and drive only, from what a driver sees.

A pure controller (no pybullet, no solver): it reads the sprung centre of mass's position and
velocity and the circle it is asked to hold (centre, radius, speed, direction), and returns a
rack travel and a rear drive torque. It never reads the steady-state solver's answer; its only
feed-forward is the kinematic steer L/R, turned into rack travel by the steering's ratio at design
(a property of the linkage, given to it).

Loops (all first order by design):

* path: the heading it wants is inward by e_r/(V·T_path), with e_r the radius error (outside
  positive); heading: road-wheel steer L/(V·T_heading) per radian of heading error, so that the
  heading error decays with T_heading; an integrator (T_integral) holds the steer the turn needs
  beyond L/R (the understeer), so that the settled path has no radius error;
* yaw rate: steer (L/V)·k_yaw per rad/s of yaw rate short of V/R, the circle's (what a driver
  feels and counters near the limit); zero once settled, where the yaw rate is V/R;
* speed: drive torque m·r_w·(speed error)/T_speed, with an integrator (T_speed_integral) that
  holds the torque the tyres' drag needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["DriverGains", "DriverState", "DriverTarget", "drive"]


@dataclass(frozen=True)
class DriverGains:
    """Time constants [s] and limits of the driver."""

    t_path: float = 1.0
    t_heading: float = 0.25
    t_integral: float = 1.0
    t_speed: float = 0.5
    t_speed_integral: float = 2.0
    yaw_gain: float = 0.0           #: yaw-rate feedback, (V/L)·(steer per yaw-rate error)
    max_rack: float = 0.025         #: the rack's stroke [m]


@dataclass(frozen=True)
class DriverTarget:
    """The turn asked for: circle centre (x, y) [m], radius [m], speed [m/s], τ = ±1 (left +)."""

    centre: tuple
    radius: float
    speed: float
    tau: float
    wheelbase: float                #: L [m], for the feed-forward L/R
    steer_ratio: float              #: road-wheel steer per rack travel [rad/m] (left positive)
    mass: float                     #: the car's mass [kg]
    wheel_radius: float             #: [m]


@dataclass(frozen=True)
class DriverState:
    """The integrators: extra road-wheel steer [rad] and drive torque [N·m]."""

    steer: float = 0.0
    torque: float = 0.0


def drive(g: DriverGains, tgt: DriverTarget, st: DriverState, position, velocity,
          dt: float, speed: float | None = None,
          yaw_rate: float | None = None) -> tuple[float, float, DriverState, dict]:
    """One control step: ``(rack [m], drive torque [N·m], new state, signals)``.

    ``position`` and ``velocity`` are the sprung centre of mass's (world, [m] and [m/s]; only x
    and y are used); ``dt`` is the control step [s]; ``speed`` the speed to hold now (default
    the target's: a run ramps up to it). ``signals`` holds the radius error [m], the inward
    heading error [rad] and the speed [m/s] for the record. ``yaw_rate`` is the body's [rad/s]
    (counter-clockwise positive), for the yaw-rate feedback. The integrators stop while the
    rack is at its stroke (no wind-up).
    """
    v_set = tgt.speed if speed is None else speed
    dx, dy = position[0] - tgt.centre[0], position[1] - tgt.centre[1]
    r = math.hypot(dx, dy)
    vx, vy = velocity[0], velocity[1]
    v = math.hypot(vx, vy)
    # circle tangent in the turn's direction: τ ẑ × (p − C)/r
    tx, ty = -tgt.tau * dy / r, tgt.tau * dx / r
    eps = math.atan2(tx * vy - ty * vx, tx * vx + ty * vy)       # CCW from the tangent
    eps_in = tgt.tau * eps
    e_r = r - tgt.radius
    vref = max(v_set, 1.0)
    e_h = e_r / (vref * g.t_path) - eps_in
    k_h = tgt.wheelbase / (vref * g.t_heading)
    steer_int = st.steer + k_h * e_h * dt / g.t_integral
    delta = tgt.wheelbase / tgt.radius + steer_int + k_h * e_h
    if yaw_rate is not None:
        delta += g.yaw_gain * tgt.wheelbase / vref * (v / tgt.radius - tgt.tau * yaw_rate)
    rack = tgt.tau * delta / tgt.steer_ratio
    if abs(rack) > g.max_rack:
        rack = math.copysign(g.max_rack, rack)
        steer_int = st.steer
    e_v = v_set - v
    k_v = tgt.mass * tgt.wheel_radius / g.t_speed
    torque_int = st.torque + k_v * e_v * dt / g.t_speed_integral
    torque = torque_int + k_v * e_v
    return rack, torque, DriverState(steer_int, torque_int), {"radius_error": e_r,
                                                              "heading_error": eps_in,
                                                              "speed": v, "radius": r}
