"""The car in a steady turn: the quasi-static equilibrium of the whole car, four wheels, nonlinear.

Every body turns at the yaw rate Ω = V/R about the vertical axis through the turn centre C; the
wheels also spin. The sprung body sits on the four corners' kinematics (each corner's closed
loops solved by :mod:`cornering.car.kinematics` at its wheel travel and the rack travel), with
the coilover springs, the anti-roll bars, the radial tyre springs and the Magic Formula tyre law
(:mod:`cornering.car.tyre`) at each contact patch. The data come from :mod:`cornering.car.vehicle`.

Turn frame (world, at the instant): ground z = 0, z up; the sprung body's centre of mass is over
the origin and moves along +x at V; the turn centre is at (0, τR, 0), τ = +1 for a left turn,
−1 for a right one. The chassis pose is z (centre-of-mass height), then R = Rz(ψ)·Rx(φ)·Ry(θ)
applied to the design frame about the centre of mass.

Unknowns (14): z, φ, θ, ψ, the rack travel, the four wheel travels, the four wheels'
longitudinal slips κ and the drive torque T (rear, split equally: an open differential, reacted
by the chassis). Equations (14):

* the whole car's force and moment balance (6), d'Alembert: gravity, the centrifugal forces
  m Ω² r_horizontal of every body, the tyre forces at the patches, and Ω k × H of the bodies
  with gyroscopic terms (the sprung body and the spinning wheels; the other parts have isotropic
  inertia);
* each corner's equilibrium along its wheel travel (4): the virtual work of every force on the
  corner's moving parts, of the spring (F·MR) and of the bar, with the chassis held;
* each wheel's spin balance (4): the tyre force's moment about the axle plus the drive torque.

The steering is held by the rack (position: the rack force is a reaction, not an unknown of the
balance); R and V (or R and the lateral acceleration V²/R) are given at the sprung centre of
mass. Newton's method with a finite-difference Jacobian (one batched evaluation), from the
design pose with the kinematic steer L/R; a turn that does not converge is continued from a
slower one. A turn beyond grip returns a result that says so, with the largest feasible speed
when asked (:func:`max_speed`).

Reported signs: roll positive toward the outside of the turn, pitch positive nose down, steer,
slip angles and lateral forces positive toward the turn centre, body slip angle β positive when
the centre of mass's velocity points toward the centre relative to the heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..common.contact import cross, dot
from .model import Car
from .tyre import forces as tyre_forces
from .vehicle import CORNERS, RACK_MASS, Vehicle, corner_bodies, vehicle

__all__ = ["TurnResult", "solve_turn", "max_speed", "N_UNKNOWNS", "UNKNOWNS", "steer_ratio",
           "TurnError", "RESIDUAL_TOL"]

UNKNOWNS = ("z", "roll", "pitch", "yaw", "rack", "s_fl", "s_fr", "s_rl", "s_rr",
            "kappa_fl", "kappa_fr", "kappa_rl", "kappa_rr", "drive_torque")
N_UNKNOWNS = len(UNKNOWNS)
#: Newton stops when every scaled residual is below this (forces over the car's weight,
#: moments over weight × 1 m, spin over weight × 0.2 m).
RESIDUAL_TOL = 1e-11
MAX_ITER = 25
#: Finite-difference steps of the Jacobian, per unknown (SI).
_FD = np.array([1e-7, 1e-7, 1e-7, 1e-7, 1e-7] + [1e-7] * 4 + [1e-8] * 4 + [1e-4])
SHORT = ("fl", "fr", "rl", "rr")


class TurnError(ValueError):
    """A turn that cannot be held (bad input or beyond grip): one line, the limit named."""


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                     np.stack([z, s, c], -1)], -2)


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1),
                     np.stack([-s, z, c], -1)], -2)


def _unit(v):
    return v / np.sqrt(dot(v, v))[..., None]


def _mv(R, v):
    return np.einsum("nij,nj->ni", R, v)


def _evaluate(vm: Vehicle, x: np.ndarray, radius: float, speed: float, tau: float,
              details: bool = False, offsets=None):
    """Scaled residuals (n, 14) of the unknowns ``x`` (n, 14); with ``details`` also a dict."""
    car = vm.car
    n = x.shape[0]
    g = vm.gravity
    Om = tau * speed / radius
    C = np.array([0.0, tau * radius, 0.0])
    kz = np.array([0.0, 0.0, 1.0])
    Omk = Om * kz
    gvec = np.array([0.0, 0.0, -g])
    zc, phi, theta, psi, rack = x[:, 0], x[:, 1], x[:, 2], x[:, 3], x[:, 4]
    Rb = _rz(psi) @ _rx(phi) @ _ry(theta)
    O = np.zeros((n, 3))
    O[:, 2] = zc
    Xcg = vm.sprung_com

    def world(X):
        return O + _mv(Rb, X - Xcg)

    def body_force(m, W):
        h = W - C
        h[:, 2] = 0.0
        return m * (gvec + Om * Om * h)

    F_sum = np.zeros((n, 3))
    M_sum = np.zeros((n, 3))
    # sprung body and the rack
    f = body_force(vm.sprung_mass, O.copy())
    F_sum += f
    Ib = Rb @ vm.sprung_inertia @ np.transpose(Rb, (0, 2, 1))
    M_sum -= cross(np.broadcast_to(Omk, (n, 3)), _mv(Ib, np.broadcast_to(Omk, (n, 3))))
    e_rack = np.asarray(car.front.left.rack_axis, dtype=float)
    rp = car.front.left.points["tierod_inner"] * np.array([1.0, 0.0, 1.0])
    Wr = world(rp + rack[:, None] * e_rack)
    f = body_force(RACK_MASS, Wr)
    F_sum += f
    M_sum += cross(Wr - O, f)

    Q = np.zeros((n, 4))
    spin = np.zeros((n, 4))
    det = {k: np.zeros((n, 4)) for k in ("fz", "fx", "fy", "tan_alpha", "gamma", "omega",
                                         "travel", "kappa", "steer", "spring_force",
                                         "r_loaded", "pen")} if details else None
    bar_twist = {}
    bar_rates = {}
    T = x[:, 13]
    kt, R0 = vm.tyre_stiffness, vm.tyre_radius
    for i, (axle, side) in enumerate(CORNERS):
        s_i = x[:, 5 + i]
        kappa = x[:, 9 + i]
        b = corner_bodies(car, axle, side, s_i, rack if axle == "front" else 0.0,
                          None if offsets is None else offsets[i])
        sg = 1.0 if side == "left" else -1.0
        pm = vm.part_mass[axle]
        q = np.zeros(n)
        # parts: weight and centrifugal force; their virtual work along the travel
        for name, m in pm.items():
            W = world(b.com[name])
            f = body_force(m, W)
            F_sum += f
            M_sum += cross(W - O, f)
            q += dot(f, _mv(Rb, b.vel[name]))
        # the tyre
        c = world(b.wheel_center)
        aL = sg * _mv(Rb, b.spin_axis)
        nz = np.broadcast_to(kz, (n, 3))
        u = _unit(-(nz - dot(nz, aL)[:, None] * aL))
        pen = -(c[:, 2] + R0 * u[:, 2])
        fz = kt * np.maximum(pen, 0.0)
        t = -c[:, 2] / u[:, 2]
        Pg = c + t[:, None] * u
        fwd = _unit(cross(aL, nz))
        yw = cross(nz, fwd)
        gamma = np.arcsin(np.clip(dot(aL, nz), -1.0, 1.0))
        Omn = np.broadcast_to(Omk, (n, 3))
        vc = cross(Omn, c - C)
        vcx = dot(vc, fwd)
        vp = cross(Omn, Pg - C)
        arm = cross(aL, Pg - c)
        vsx = -kappa * np.abs(vcx)
        omega_s = (vsx - dot(vp, fwd)) / dot(arm, fwd)
        tan_a = dot(vp, yw) / np.abs(vcx)
        fx, fy = tyre_forces(vm.tyre, kappa, tan_a, gamma, fz)
        F = fx[:, None] * fwd + fy[:, None] * yw + fz[:, None] * nz
        F_sum += F
        M_sum += cross(Pg - O, F)
        # the wheel's angular momentum (spin and yaw) and its rate Ω k × H
        ww = Omn + omega_s[:, None] * aL
        It, Is = car.wheel_transverse_inertia, car.wheel_spin_inertia
        H = It * ww + (Is - It) * dot(aL, ww)[:, None] * aL
        Hdot = cross(Omn, H)
        M_sum -= Hdot
        Ti = 0.5 * T if axle == "rear" else np.zeros(n)
        spin[:, i] = dot(cross(Pg - c, F), aL) + Ti
        # virtual work of the tyre force, the wheel's inertia torque and the drive torque
        Pg_ch = _mv(np.transpose(Rb, (0, 2, 1)), Pg - O) + Xcg
        q += dot(F, _mv(Rb, b.velocity_at(Pg_ch)))
        q += dot(-Hdot + Ti[:, None] * aL, _mv(Rb, b.omega))
        # the spring (compression from design × rate + preload)
        L0 = _design_damper_length(car, axle)
        Fs = vm.spring_preload[axle] + car.spring_rate * (L0 - b.damper_length)
        q -= Fs * b.motion_ratio
        Q[:, i] = q
        bar_twist.setdefault(axle, {})[side] = b.arb_angle
        bar_rates.setdefault(axle, {})[side] = b.arb_rate
        if details:
            for k, v in (("fz", fz), ("fx", fx), ("fy", fy), ("tan_alpha", tan_a),
                         ("gamma", gamma), ("omega", omega_s), ("travel", s_i),
                         ("kappa", kappa), ("spring_force", Fs), ("r_loaded", t), ("pen", pen)):
                det[k][:, i] = v
    # the bars
    for j, axle in enumerate(("front", "rear")):
        tw = bar_twist[axle]["left"] - bar_twist[axle]["right"]
        kb = vm.bar_stiffness[axle]
        Q[:, 2 * j] -= kb * tw * bar_rates[axle]["left"]
        Q[:, 2 * j + 1] += kb * tw * bar_rates[axle]["right"]
        if details:
            det.setdefault("bar_twist", {})[axle] = tw
    W = vm.total_mass * g
    res = np.concatenate([F_sum / W, M_sum / W, Q / W, spin / (0.2 * W)], axis=1)
    if details:
        det["rotation"] = Rb
        return res, det
    return res


_L0: dict = {}


def _design_damper_length(car: Car, axle: str) -> float:
    key = (id(car), axle)
    hit = _L0.get(key)
    if hit is None or hit[0] is not car:
        p = car.axle(axle).left.points
        hit = (car, float(np.linalg.norm(p["damper_outboard"] - p["damper_inboard"])))
        if len(_L0) > 256:
            _L0.clear()
        _L0[key] = hit
    return hit[1]


_RATIO: dict = {}


def steer_ratio(car: Car) -> float:
    """Mean front road-wheel steer per unit rack travel at design [rad/m] (kinematics)."""
    key = id(car)
    hit = _RATIO.get(key)
    if hit is not None and hit[0] is car:
        return hit[1]
    from .kinematics import corner_kinematics
    h = 1e-4
    d = 0.0
    for side in ("left", "right"):
        k = corner_kinematics(car, "front", side, [0.0, 0.0], [-h, h])
        d += 0.5 * (k.outputs["steer"][1] - k.outputs["steer"][0]) / (2 * h)
    if len(_RATIO) > 64:
        _RATIO.clear()
    _RATIO[key] = (car, float(d))
    return float(d)


def _guess(vm: Vehicle, radius: float, speed: float, tau: float) -> np.ndarray:
    car = vm.car
    x = np.zeros(N_UNKNOWNS)
    x[0] = vm.sprung_com[2] - car.ground_z
    x[4] = tau * car.wheelbase / radius / steer_ratio(car)
    return x


def _newton(vm, x0, radius, speed, tau, tol=RESIDUAL_TOL, max_iter=MAX_ITER, offsets=None):
    """Damped Newton on the 14 unknowns from ``x0``: ``(x, max |residual|, iterations, ok)``.

    The Jacobian is a forward difference, its 14 perturbed states evaluated in one batch with
    the state itself (a batch of 15 costs about what one state does). Each full step is
    evaluated that way, so an accepted full step brings the next iteration's Jacobian with it;
    a step cut back by the line search is evaluated alone and its Jacobian comes at the next
    iteration.
    """
    fails = (ValueError, FloatingPointError, np.linalg.LinAlgError)

    def with_jacobian(z):
        Z = np.repeat(z[None], N_UNKNOWNS + 1, axis=0)
        Z[1:] += np.diag(_FD)
        Rr = _evaluate(vm, Z, radius, speed, tau, offsets=offsets)
        return Rr[0], (Rr[1:] - Rr[0]).T / _FD

    def alone(z):
        return _evaluate(vm, z[None], radius, speed, tau, offsets=offsets)[0]

    x = np.array(x0, dtype=float)
    try:
        r, J = with_jacobian(x)
    except fails:
        r, J = alone(x), None          # raises as before when the state itself fails
    err = float(np.abs(r).max())
    it = 0
    # limit the step (angles and travels stay small; slips below 0.3)
    lim = np.array([0.02, 0.05, 0.05, 0.05, 0.01] + [0.01] * 4 + [0.05] * 4 + [200.0])
    while err > tol and it < max_iter:
        it += 1
        if J is None:
            try:
                r, J = with_jacobian(x)
            except fails:
                return x, err, it, False
        try:
            dx = -np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            return x, err, it, False
        scale = min(1.0, float(np.min(lim / np.maximum(np.abs(dx), 1e-300))))
        dx *= scale
        lam = 1.0
        for _ in range(8):
            xn = x + lam * dx
            Jn = None
            try:
                if lam == 1.0:
                    try:
                        rn, Jn = with_jacobian(xn)
                    except fails:
                        rn = alone(xn)
                else:
                    rn = alone(xn)
            except fails:
                rn = None
            if rn is not None and np.all(np.isfinite(rn)) and np.abs(rn).max() < max(err, tol):
                break
            lam *= 0.5
        else:
            return x, err, it, False
        x, r, J, err = xn, rn, Jn, float(np.abs(rn).max())
    return x, err, it, err <= tol


@dataclass
class TurnResult:
    """A steady turn of the car (SI; signs in the module docstring).

    Per-wheel arrays are in the order FL, FR, RL, RR (:data:`cornering.car.vehicle.CORNERS`).
    ``converged`` False means no steady turn was found; ``message`` says why.
    """

    car: str
    radius: float
    speed: float
    turn: str
    converged: bool
    message: str
    residual: float
    iterations: int
    x: np.ndarray = field(repr=False)
    roll: float = math.nan
    pitch: float = math.nan
    heave: float = math.nan
    body_slip: float = math.nan
    rack: float = math.nan
    steer: float = math.nan
    steer_wheels: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    steering_wheel: float = math.nan
    normal_loads: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    slip_angles: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    lateral_forces: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    longitudinal_forces: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    camber: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    travel: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    kappa: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    drive_torque: float = math.nan
    drive_force: float = math.nan
    bar_twist: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))

    @property
    def ok(self) -> bool:
        """Whether the turn converged."""
        return self.converged

    @property
    def yaw_rate(self) -> float:
        """Ω = V/R [rad/s] (positive: the turn's direction)."""
        return self.speed / self.radius

    @property
    def lateral_accel(self) -> float:
        """V²/R [m/s²] at the sprung centre of mass."""
        return self.speed ** 2 / self.radius

    @property
    def lateral_accel_g(self) -> float:
        """V²/(gR)."""
        return self.lateral_accel / 9.81

    def load_transfer(self) -> np.ndarray:
        """Lateral load transfer per axle (front, rear) [N]: (outer − inner)/2."""
        n = self.normal_loads
        if self.turn == "left":
            return np.array([(n[1] - n[0]) / 2, (n[3] - n[2]) / 2])
        return np.array([(n[0] - n[1]) / 2, (n[2] - n[3]) / 2])

    def understeer_gradient(self, wheelbase: float) -> float:
        """K of δ = L/R + K·a_y/g [rad per g] at this turn (a secant: K = (δ − L/R) g/a_y)."""
        return (self.steer - wheelbase / self.radius) / self.lateral_accel_g

    def state(self) -> dict:
        """The compared quantities, SI, keyed as the simulation's settled state."""
        out = {"roll": self.roll, "pitch": self.pitch, "steer": self.steer,
               "rack": self.rack, "body_slip": self.body_slip, "drive_torque": self.drive_torque,
               "yaw_rate": self.yaw_rate, "speed": self.speed, "radius": self.radius}
        for i, w in enumerate(SHORT):
            out[f"load_{w}"] = float(self.normal_loads[i])
            out[f"slip_{w}"] = float(self.slip_angles[i])
            out[f"lateral_force_{w}"] = float(self.lateral_forces[i])
            out[f"travel_{w}"] = float(self.travel[i])
        return out


def _finish(vm, res: TurnResult, radius, speed, tau, offsets=None):
    car = vm.car
    r, det = _evaluate(vm, res.x[None], radius, speed, tau, details=True, offsets=offsets)
    x = res.x
    res.roll = float(tau * x[1])
    res.pitch = float(x[2])
    res.heave = float(x[0] - (vm.sprung_com[2] - car.ground_z))
    res.rack = float(x[4])
    # road-wheel steer from the kinematics (positive left), into-turn positive
    st = []
    for i, side in enumerate(("left", "right")):
        a = corner_bodies(car, "front", side, x[5 + i], x[4],
                          None if offsets is None else offsets[i]).spin_axis[0]
        sg = 1.0 if side == "left" else -1.0
        st.append(math.atan2(-sg * a[0], sg * a[1]))     # metrics' steer: heading, left +
    res.steer_wheels = tau * np.array(st)
    # the heading's yaw ψ adds nothing to the steer relative to the chassis
    res.steer = float(np.mean(res.steer_wheels))
    # the steering wheel turns the way the road wheels do (positive into the turn)
    res.steering_wheel = float(tau * x[4] * math.copysign(1.0, steer_ratio(car))
                               / car.rack_per_rev * 2 * math.pi)
    res.body_slip = float(tau * -x[3])
    res.normal_loads = det["fz"][0].copy()
    res.slip_angles = -tau * np.arctan(det["tan_alpha"][0])
    res.lateral_forces = tau * det["fy"][0]
    res.longitudinal_forces = det["fx"][0].copy()
    sg = np.array([1.0, -1.0, 1.0, -1.0])
    res.camber = -sg * det["gamma"][0]          # car convention: top outward positive
    res.travel = det["travel"][0].copy()
    res.kappa = det["kappa"][0].copy()
    res.drive_torque = float(x[13])
    rl = det["r_loaded"][0]
    res.drive_force = float(0.5 * x[13] / rl[2] + 0.5 * x[13] / rl[3])
    res.bar_twist = np.array([det["bar_twist"]["front"][0], det["bar_twist"]["rear"][0]])
    return res


def solve_turn(car: Car, radius: float, speed: float | None = None, *,
               lateral_accel: float | None = None, turn: str = "left",
               vm: Vehicle | None = None, guess=None, offsets=None,
               max_iter: int = MAX_ITER, continuation: bool = True) -> TurnResult:
    """The steady turn of ``car`` at radius ``radius`` [m] and speed [m/s] (or V²/R [m/s²]).

    Parameters
    ----------
    car : Car
    radius : float
        Path radius of the sprung centre of mass [m].
    speed, lateral_accel : float
        Give one: the speed of the sprung centre of mass [m/s], or V²/R [m/s²].
    turn : {"left", "right"}
    vm : Vehicle, optional
        The dynamics data (default :func:`cornering.car.vehicle.vehicle` of ``car``).
    guess : TurnResult or array_like, optional
        A starting point (another turn's solution): continuation.
    offsets : array_like, shape (4, 10), optional
        Hold each corner's kinematic loops open by these amounts [m] (FL, FR, RL, RR; rows as
        :mod:`cornering.car.kinematics`): how a multibody's closure gaps move the turn.
    max_iter : int
        Newton iterations allowed (a turn continued from a near one needs 3 to 5).
    continuation : bool
        Without a guess, when Newton from the design pose fails, continue from slower turns.

    Returns
    -------
    TurnResult
        ``converged`` says whether a steady turn was found; never raises for a turn beyond grip.
    """
    if (speed is None) == (lateral_accel is None):
        raise TurnError("give exactly one of speed and lateral_accel")
    if turn not in ("left", "right"):
        raise TurnError(f"turn must be left or right, got {turn!r}")
    if not (math.isfinite(radius) and radius > 0):
        raise TurnError(f"radius must be a positive number of metres, got {radius}")
    if speed is None:
        if not (math.isfinite(lateral_accel) and lateral_accel > 0):
            raise TurnError(f"lateral acceleration must be positive, got {lateral_accel}")
        speed = math.sqrt(lateral_accel * radius)
    if not (math.isfinite(speed) and speed > 0):
        raise TurnError(f"speed must be a positive number of m/s, got {speed}")
    vm = vm or vehicle(car)
    tau = 1.0 if turn == "left" else -1.0
    if guess is None:
        x0 = _guess(vm, radius, speed, tau)
    else:
        x0 = np.array(guess.x if isinstance(guess, TurnResult) else guess, dtype=float)
        if isinstance(guess, TurnResult) and guess.turn != turn:
            x0[[1, 3, 4]] *= -1.0
            x0[[5, 6, 7, 8, 9, 10, 11, 12]] = x0[[6, 5, 8, 7, 10, 9, 12, 11]]
    x, err, it, ok = _newton(vm, x0, radius, speed, tau, offsets=offsets, max_iter=max_iter)
    if not ok and guess is None and continuation:
        # continuation in speed from a slow turn
        steps = 6
        xs = _guess(vm, radius, speed, tau)
        for k in range(1, steps + 1):
            v = speed * k / steps
            xs, err, it2, ok = _newton(vm, xs, radius, v, tau, offsets=offsets)
            it += it2
            if not ok:
                break
        x = xs
    res = TurnResult(car=car.key, radius=float(radius), speed=float(speed), turn=turn,
                     converged=bool(ok), residual=float(err), iterations=int(it), x=x,
                     message="")
    if not ok:
        res.message = (f"no steady turn at R = {radius:g} m, V = {speed:.3g} m/s "
                       f"({speed ** 2 / radius / 9.81:.2f} g): the equilibrium did not converge "
                       f"(residual {err:.1e}); the tyres cannot hold it")
        return res
    _finish(vm, res, radius, speed, tau, offsets)
    res.message = "converged"
    return res


def max_speed(car: Car, radius: float, turn: str = "left", *, vm: Vehicle | None = None,
              rel_tol: float = 2e-3) -> tuple[float, TurnResult | None]:
    """The largest speed [m/s] with a steady turn at ``radius``, and that turn.

    Marches up in speed from 0.2 g (each turn continued from the last) until no equilibrium is
    found, then bisects to ``rel_tol``.
    """
    vm = vm or vehicle(car)
    g = vm.gravity
    lo = solve_turn(car, radius, math.sqrt(0.2 * g * radius), turn=turn, vm=vm)
    if not lo.ok:
        return 0.0, None
    hi_v = None
    a = 0.2
    while hi_v is None:                     # march up in steps of 0.2 g, each from the last
        a += 0.2
        v_try = math.sqrt(a * g * radius)
        t = solve_turn(car, radius, v_try, turn=turn, vm=vm, guess=lo, max_iter=12)
        if t.ok:
            lo = t
            if v_try > 100.0:
                return v_try, lo
        else:
            hi_v = v_try
    while (hi_v - lo.speed) > rel_tol * lo.speed:
        mid = 0.5 * (lo.speed + hi_v)
        t = solve_turn(car, radius, mid, turn=turn, vm=vm, guess=lo, max_iter=12)
        if t.ok:
            lo = t
        else:
            hi_v = mid
    return lo.speed, lo
