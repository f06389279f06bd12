"""The car in pybullet: the whole car on a circle, driven by :mod:`cornering.car.driver`.

The URDF (:func:`urdf_gen.car.car_urdf`) is the sprung body as a floating base with both axles'
corners as in the kinematics rig (:mod:`cornering.car.multibody`): the loops closed by
point-to-point constraints (upper ball joint, tie rod, pushrod, drop link), the wheels on
continuous joints. Force elements, applied every step:

* the coilovers: a spring (the model's rate and preload) and a linear damper along the line from
  the bell crank's ``damper_outboard`` to the chassis's ``damper_inboard``, as two equal and
  opposite forces;
* the anti-roll bars: a torsion spring on each axle's arm twist, as joint torques;
* the tyres: our own callback at each patch, a radial spring-damper on the penetration of a disc
  of the unloaded radius and the Magic Formula of :mod:`cornering.car.tyre`, applied at the
  patch on the road (bullet's own contact is off: the links have no collision shapes);
* the drive: the driver's torque, half on each rear wheel about its axle, reacted by the chassis
  (an open differential on the chassis).

The driver holds the steering by the rack (a position servo) and the speed by the drive; it is
told the circle and never sees the solver. The run is settled when, over a trailing window,
roll, rack, speed, radius and yaw rate have stopped drifting (the means of the window's halves
agree, :data:`SETTLE_DRIFT`), none still moves a lot (:data:`SETTLE_STD`), and the path is the
one asked for; the state is the window's mean. A run that does not settle says why (rolled
over, diverged, steering at its lock, time limit).

This module reads the model (:mod:`cornering.car.vehicle`: bodies, springs, tyres) and never
imports a solver: the steering ratio the driver's feed-forward uses is passed in.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .driver import DriverGains, DriverState, DriverTarget, drive
from .multibody import CLOSURE_ROWS, PybulletModel
from .tyre import forces as tyre_forces
from .vehicle import CORNERS, Vehicle

__all__ = ["CarSimConfig", "CarSimResult", "CarSimulation", "simulate_turn", "STATE_KEYS",
           "SETTLE_STD", "SETTLE_DRIFT", "check_step", "SPIN_STEP_LIMIT",
           "CONTINUATION_LEAD"]

SHORT = ("fl", "fr", "rl", "rr")
#: The settled state's keys (SI), as :meth:`cornering.car.steady.TurnResult.state`.
STATE_KEYS = (("roll", "pitch", "steer", "rack", "body_slip", "drive_torque", "yaw_rate",
               "speed", "radius")
              + tuple(f"{q}_{w}" for q in ("load", "slip", "lateral_force", "travel")
                      for w in SHORT))
#: Largest difference between the means of the trailing window's two halves (SI): the run has
#: stopped drifting. A car near its grip limit keeps a small oscillation of its lightly damped
#: yaw-sideslip mode (about 0.6 Hz, excited by the constraint solver's noise); its mean is what
#: is compared, with its uncertainty in the error budget, so the verdict asks for no drift, not
#: for no oscillation.
SETTLE_DRIFT = {"roll": math.radians(0.004), "rack": 2e-5, "speed": 3e-3, "radius": 5e-3,
                "yaw_rate": 5e-4}
#: Largest window standard deviation (SI): a guard against a run that is still moving a lot.
SETTLE_STD = {"roll": math.radians(0.05), "rack": 2e-4, "speed": 0.02, "radius": 0.02,
              "yaw_rate": 0.01}


@dataclass(frozen=True)
class CarSimConfig:
    """Settings of a run (SI).

    Attributes
    ----------
    dt : float
        Time step [s]; the tyres, springs and the driver act every step.
    duration : float
        Time limit [s].
    window, min_time : float
        Trailing window over which settling is judged and averaged; no verdict before
        ``min_time`` [s].
    sample_every : int
        Steps between recorded samples.
    erp, solver_iterations : float, int
        pybullet's constraint error reduction and solver iterations.
    radius_error_abs, radius_error_rel, speed_error_abs, speed_error_rel : float
        Largest mean path errors of a settled window.
    gains : DriverGains
    start_g, ramp_time : float
        The run starts at the speed of ``start_g`` of lateral acceleration on the circle (or
        the target, if slower) and the driver's speed ramps to the target over ``ramp_time``
        [s]: a car launched onto a circle at 1.4 g with its tyres unloaded spins.
    """

    dt: float = 5e-4
    duration: float = 60.0
    window: float = 4.0
    min_time: float = 10.0
    sample_every: int = 10
    erp: float = 0.8
    solver_iterations: int = 20
    solver: str = "si"
    radius_error_abs: float = 0.005
    radius_error_rel: float = 1e-4
    speed_error_abs: float = 1e-3
    speed_error_rel: float = 1e-4
    gains: DriverGains = field(default_factory=DriverGains)
    start_g: float = 0.5
    ramp_time: float = 8.0


@dataclass
class CarSimResult:
    """A run: settled or not and why; the window's mean state; the history; the gaps."""

    settled: bool
    reason: str
    detail: str
    time: float
    state: dict
    std: dict
    history: dict
    max_gap: float
    steps: int
    wall_time: float
    config: CarSimConfig
    radius: float
    speed: float
    turn: str
    #: Every loop's signed opening, mean over the window's samples (FL..RR × the constraint
    #: solver's ten rows; :meth:`CarSimulation.closure_offsets`) [m].
    closure_offsets: np.ndarray = None


def _mat(q, getm):
    m = getm(q)
    return ((m[0], m[1], m[2]), (m[3], m[4], m[5]), (m[6], m[7], m[8]))


def _mv(m, v):
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


def _mtv(m, v):
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _scale(k, a):
    return (k * a[0], k * a[1], k * a[2])


#: Simulated time each continuation runs before its window [s]: the switch to dt/2 closes the
#: loops' openings (which scale with dt²) within a few steps, a kick, and the car then relaxes
#: from the dt steady state toward the dt/2 one; both continuations skip the same stretch.
CONTINUATION_LEAD = 1.0

#: Largest λ·dt of the wheel-spin mode (λ = r² K_x/(I V)) the explicit step is allowed (it
#: diverges at 2).
SPIN_STEP_LIMIT = 1.8


def check_step(vm: Vehicle, speed: float, radius: float, cfg: CarSimConfig) -> None:
    """Refuse a time step the tyres' longitudinal slip stiffness cannot take (ValueError).

    The tyre force is explicit in the step: a wheel's spin relaxes to its free-rolling slip at
    λ = r² K_x/(I_spin V), K_x the slip stiffness at 1.3 × the heaviest static load; past
    λ·dt = 2 the step diverges. The run's slowest speed (its start) is checked.
    """
    car = vm.car
    h = 1e-6
    fz = 1.3 * max(vm.static_load.values())
    kx = (tyre_forces(vm.tyre, h, 0.0, 0.0, fz)[0] - tyre_forces(vm.tyre, -h, 0.0, 0.0, fz)[0]) \
        / (2 * h)
    r = car.front.left.loaded_radius
    v = min(speed, math.sqrt(cfg.start_g * vm.gravity * radius))
    lam = r * r * kx / (car.wheel_spin_inertia * v)
    if lam * cfg.dt > SPIN_STEP_LIMIT:
        raise ValueError(f"at {v:.3g} m/s the tyres' slip stiffness ({kx / 1e3:.0f} kN per unit "
                         f"slip) and the wheels' spin inertia need a time step of at most "
                         f"{SPIN_STEP_LIMIT / lam * 1e3:.3g} ms (got {cfg.dt * 1e3:g} ms); give a "
                         f"smaller --dt or a higher speed")


class CarSimulation(PybulletModel):
    """One car on one circle in pybullet (a context manager; :meth:`close` disconnects).

    Parameters
    ----------
    vm : Vehicle
        The car's dynamics data (bodies, springs, bars, tyre law).
    radius, speed : float
        The circle [m] and the speed [m/s] of the sprung centre of mass.
    turn : {"left", "right"}
    steer_ratio : float
        Road-wheel steer per rack travel at design [rad/m] (the driver's feed-forward).
    config : CarSimConfig
    gui : bool
        Open pybullet's window.
    """

    def __init__(self, vm: Vehicle, radius: float, speed: float, turn: str, steer_ratio: float,
                 config: CarSimConfig | None = None, gui: bool = False):
        import pybullet as pb
        from urdf_gen.car import car_urdf

        self.vm, self.car = vm, vm.car
        self.config = config or CarSimConfig()
        self.radius, self.speed, self.turn = float(radius), float(speed), turn
        check_step(vm, self.speed, self.radius, self.config)
        self.tau = 1.0 if turn == "left" else -1.0
        self.centre = (0.0, self.tau * self.radius)
        text, self.layout = car_urdf(self.car, vm)
        self._load(pb, text, self.car.key, pb.GUI if gui else pb.DIRECT)
        try:
            self._configure(steer_ratio)
        except Exception:
            self.close()
            raise

    # ---- set-up --------------------------------------------------------------------------
    def _configure(self, steer_ratio: float) -> None:
        pb, c, cfg, vm, car = self.pb, self.client, self.config, self.vm, self.car
        c.setGravity(0.0, 0.0, -vm.gravity)
        c.setTimeStep(cfg.dt)
        kinds = {"si": pb.CONSTRAINT_SOLVER_LCP_SI, "pgs": pb.CONSTRAINT_SOLVER_LCP_PGS,
                 "dantzig": pb.CONSTRAINT_SOLVER_LCP_DANTZIG}
        c.setPhysicsEngineParameter(numSolverIterations=cfg.solver_iterations, erp=cfg.erp,
                                    contactERP=cfg.erp, frictionERP=cfg.erp,
                                    solverResidualThreshold=1e-12,
                                    constraintSolverType=kinds[cfg.solver])
        self._free_joints(0.0)
        c.changeDynamics(self.body, -1, linearDamping=0.0, angularDamping=0.0,
                         maxJointVelocity=1000.0)
        self._close_loops(self.layout, 1e7, cfg.erp)
        lay = self.layout
        # the car at design, its centre of mass over the origin, on the ground
        h = float(vm.sprung_com[2] - car.ground_z)
        self.X_cg = tuple(float(v) for v in vm.sprung_com)
        c.resetBasePositionAndOrientation(self.body, [0.0, 0.0, h], [0, 0, 0, 1])
        # attachments: points and axes fixed in a link's centre-of-mass frame, from the pose now
        self._att = {}
        self.wheels = []
        for i, (axle, side) in enumerate(CORNERS):
            corner = car.axle(axle).corner(side)
            wl = self.index[lay.wheels[(axle, side)]]
            bc = self.index[lay.bell_crank[(axle, side)]]
            aL0 = corner.sign * np.asarray(corner.spin_axis, dtype=float)
            st = c.getLinkState(self.body, wl, computeForwardKinematics=1)
            Rw = np.array(c.getMatrixFromQuaternion(st[1])).reshape(3, 3)
            a_com = tuple(Rw.T @ aL0)
            stb = c.getLinkState(self.body, bc, computeForwardKinematics=1)
            Rb = np.array(c.getMatrixFromQuaternion(stb[1])).reshape(3, 3)
            p = corner.points
            d_out = self._world(p["damper_outboard"])
            d_com = tuple(Rb.T @ (np.array(d_out) - np.array(stb[0])))
            self.wheels.append(dict(
                axle=axle, side=side, sign=corner.sign, link=wl, bc=bc, a_com=a_com,
                d_com=d_com, d_in=tuple(float(v) for v in p["damper_inboard"]),
                L0=float(np.linalg.norm(p["damper_outboard"] - p["damper_inboard"])),
                F0=vm.spring_preload[axle], c=vm.damping[axle],
                wc0_z=float(p["wheel_center"][2]), driven=axle == "rear"))
        self.arb = {a: (self.index[lay.arb[(a, "left")]], self.index[lay.arb[(a, "right")]],
                        vm.bar_stiffness[a]) for a in ("front", "rear")}
        for a in self.arb.values():
            for j in a[:2]:
                c.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, force=0.0)
        self.rack_joint = self.index[lay.rack]
        self.target = DriverTarget(centre=self.centre, radius=self.radius, speed=self.speed,
                                   tau=self.tau, wheelbase=car.wheelbase,
                                   steer_ratio=float(steer_ratio), mass=vm.total_mass,
                                   wheel_radius=float(car.front.left.loaded_radius))
        self.driver_state = DriverState()
        # start on the circle at a moderate speed, heading along it, wheels rolling
        v = min(self.speed, math.sqrt(cfg.start_g * vm.gravity * self.radius))
        self.v_start = v
        Om = self.tau * v / self.radius
        c.resetBaseVelocity(self.body, [v, 0.0, 0.0], [0.0, 0.0, Om])
        # the rack starts at design (the driver's servo moves it): a rack moved by a reset
        # would open the tie rods' loops
        self.rack_cmd = 0.0
        for w in self.wheels:
            st = c.getLinkState(self.body, w["link"], computeLinkVelocity=1,
                                computeForwardKinematics=1)
            speed_c = math.hypot(st[6][0], st[6][1])
            r_l = st[0][2]
            c.resetJointState(self.body, w["link"], 0.0, speed_c / r_l)
        self._apply_rack()
        self.t = 0.0
        self.steps = 0
        self.torque = 0.0
        self.last = None

    def _world(self, X):
        """World point of a chassis design point X now (the base's pose)."""
        pos, orn = self.client.getBasePositionAndOrientation(self.body)
        R = _mat(orn, self.client.getMatrixFromQuaternion)
        return _add(pos, _mv(R, _sub(tuple(float(v) for v in X), self.X_cg)))

    def _apply_rack(self):
        self.client.setJointMotorControl2(self.body, self.rack_joint, self.pb.POSITION_CONTROL,
                                          targetPosition=float(self.rack_cmd), force=1e5,
                                          positionGain=0.3, velocityGain=1.0)

    # ---- one step ------------------------------------------------------------------------
    def step(self) -> dict:
        """Forces, driver, one physics step; returns this step's measurements (SI)."""
        pb, c, vm, car = self.pb, self.client, self.vm, self.car
        body = self.body
        WF = pb.WORLD_FRAME
        pos, orn = c.getBasePositionAndOrientation(body)
        vb, wb = c.getBaseVelocity(body)
        Rb = _mat(orn, c.getMatrixFromQuaternion)
        kt, ct, R0 = vm.tyre_stiffness, vm.tyre_damping, vm.tyre_radius
        tyre = vm.tyre
        links = [w["link"] for w in self.wheels] + [w["bc"] for w in self.wheels]
        states = c.getLinkStates(body, links, computeLinkVelocity=1, computeForwardKinematics=1)
        meas = {"fz": [0.0] * 4, "fy": [0.0] * 4, "tan_alpha": [0.0] * 4, "kappa": [0.0] * 4,
                "travel": [0.0] * 4, "steer": [0.0] * 4}
        T = self.torque
        for i, w in enumerate(self.wheels):
            st = states[i]
            cw, vc, om = st[0], st[6], st[7]
            Rw = _mat(st[1], c.getMatrixFromQuaternion)
            aL = _mv(Rw, w["a_com"])
            na = aL[2]
            nrm = math.sqrt(max(1.0 - na * na, 1e-300))
            u = (na * aL[0] / nrm, na * aL[1] / nrm, (na * aL[2] - 1.0) / nrm)
            pen = -(cw[2] + R0 * u[2])
            fwd_n = math.hypot(aL[0], aL[1])
            f = (aL[1] / fwd_n, -aL[0] / fwd_n, 0.0)
            yw = (-f[1], f[0], 0.0)
            # chassis-frame measurements
            wc_ch = _add(_mtv(Rb, _sub(cw, pos)), self.X_cg)
            meas["travel"][i] = wc_ch[2] - w["wc0_z"]
            a_ch = _mtv(Rb, aL)
            meas["steer"][i] = math.atan2(-a_ch[0], a_ch[1])   # as metrics' steer
            if pen > 0.0:
                t = -cw[2] / u[2]
                Pg = (cw[0] + t * u[0], cw[1] + t * u[1], 0.0)
                vp = _add(vc, _cross(om, _sub(Pg, cw)))
                vcx = abs(_dot(vc, f))
                vcx = max(vcx, 1e-3)
                kappa = -_dot(vp, f) / vcx
                tan_a = _dot(vp, yw) / vcx
                gamma = math.asin(max(-1.0, min(1.0, na)))
                fz = max(0.0, kt * pen - ct * vc[2])
                fx, fy = tyre_forces(tyre, kappa, tan_a, gamma, fz)
                F = (fx * f[0] + fy * yw[0], fx * f[1] + fy * yw[1], fz)
                c.applyExternalForce(body, w["link"], F, Pg, WF)
                meas["fz"][i], meas["fy"][i] = fz, fy
                meas["tan_alpha"][i], meas["kappa"][i] = tan_a, kappa
            if w["driven"] and T != 0.0:
                tq = _scale(0.5 * T, aL)
                c.applyExternalTorque(body, w["link"], tq, WF)
                c.applyExternalTorque(body, -1, _scale(-1.0, tq), WF)
            # coilover
            sb = states[4 + i]
            Rbc = _mat(sb[1], c.getMatrixFromQuaternion)
            r_out = _mv(Rbc, w["d_com"])
            D_out = _add(sb[0], r_out)
            r_in = _mv(Rb, _sub(w["d_in"], self.X_cg))
            D_in = _add(pos, r_in)
            d = _sub(D_out, D_in)
            L = math.sqrt(_dot(d, d))
            e = _scale(1.0 / L, d)
            v_out = _add(sb[6], _cross(sb[7], r_out))
            v_in = _add(vb, _cross(wb, r_in))
            Ldot = _dot(e, _sub(v_out, v_in))
            Fs = w["F0"] + car.spring_rate * (w["L0"] - L) - w["c"] * Ldot
            c.applyExternalForce(body, w["bc"], _scale(Fs, e), D_out, WF)
            c.applyExternalForce(body, -1, _scale(-Fs, e), D_in, WF)
        # the bars: torque −k·twist on each arm (twist = σ_L q_L − σ_R q_R = q_L + q_R)
        for jl, jr, kb in self.arb.values():
            tw = c.getJointState(body, jl)[0] + c.getJointState(body, jr)[0]
            c.setJointMotorControl2(body, jl, pb.TORQUE_CONTROL, force=-kb * tw)
            c.setJointMotorControl2(body, jr, pb.TORQUE_CONTROL, force=-kb * tw)
        # the driver
        cfg = self.config
        ramp = min(1.0, self.t / cfg.ramp_time) if cfg.ramp_time > 0 else 1.0
        v_set = self.v_start + (self.speed - self.v_start) * ramp
        rack, torque, self.driver_state, sig = drive(cfg.gains, self.target,
                                                     self.driver_state, pos, vb, cfg.dt, v_set,
                                                     wb[2])
        self.rack_cmd, self.torque = rack, torque
        self._apply_rack()
        c.stepSimulation()
        self.t += self.config.dt
        self.steps += 1
        meas.update(pos=pos, vel=vb, omega=wb, R=Rb, sig=sig, torque=T)
        return meas

    # ---- measurements --------------------------------------------------------------------
    def sample(self, meas: dict) -> dict:
        """The compared quantities of one step (SI, into-turn signs; see the module docstring)."""
        tau = self.tau
        R = meas["R"]
        v = meas["vel"]
        phi = math.asin(max(-1.0, min(1.0, R[2][1])))
        theta = math.atan2(-R[2][0], R[2][2])
        a0 = math.atan2(R[1][0], R[0][0])
        b0 = math.atan2(math.sin(phi) * math.sin(theta), math.cos(theta))
        psi = a0 - b0 - math.atan2(v[1], v[0])
        psi = (psi + math.pi) % (2 * math.pi) - math.pi
        out = {"t": self.t, "roll": tau * phi, "pitch": theta, "body_slip": -tau * psi,
               "rack": self.client.getJointState(self.body, self.rack_joint)[0],
               "steer": tau * 0.5 * (meas["steer"][0] + meas["steer"][1]),
               "drive_torque": meas["torque"], "yaw_rate": tau * meas["omega"][2],
               "speed": meas["sig"]["speed"], "radius": meas["sig"]["radius"]}
        for i, w in enumerate(SHORT):
            out[f"load_{w}"] = meas["fz"][i]
            out[f"slip_{w}"] = -tau * math.atan(meas["tan_alpha"][i])
            out[f"lateral_force_{w}"] = tau * meas["fy"][i]
            out[f"travel_{w}"] = meas["travel"][i]
        return out

    def gaps(self) -> float:
        """Largest loop-closure gap now [m]."""
        c, lay = self.client, self.layout
        names = sorted({n for cl in lay.closures for n in (cl.link_a, cl.link_b)})
        st = c.getLinkStates(self.body, [self.index[n] for n in names],
                             computeForwardKinematics=1)
        fr = {n: (np.array(s[0]), np.array(c.getMatrixFromQuaternion(s[1])).reshape(3, 3))
              for n, s in zip(names, st)}
        worst = 0.0
        for cl in lay.closures:
            w = np.array(cl.where)
            pa = fr[cl.link_a][0] + fr[cl.link_a][1] @ (w - lay.coms[cl.link_a])
            pb_ = fr[cl.link_b][0] + fr[cl.link_b][1] @ (w - lay.coms[cl.link_b])
            worst = max(worst, float(np.linalg.norm(pa - pb_)))
        return worst

    def closure_offsets(self) -> np.ndarray:
        """Every loop held open now, as the constraint solver's offsets [m], shape (4, 10).

        Rows FL, FR, RL, RR; columns the rows of :mod:`cornering.car.kinematics`' Φ: 3-5 the
        upper ball joint (the upright's copy of ``uca_outer`` minus the wishbone's, in the
        chassis frame), 6 the tie rod, 8 the pushrod, 9 the drop link (each the other body's
        copy of the link's far end minus the link's own, along the link from its tree joint:
        the opening of its length). The lower ball joint and the other tree joints are exact
        (0 in columns 0-2 and 7).
        """
        c, lay = self.client, self.layout
        names = sorted({n for cl in lay.closures for n in (cl.link_a, cl.link_b)})
        st = c.getLinkStates(self.body, [self.index[n] for n in names],
                             computeForwardKinematics=1)
        fr = {n: (np.array(s[0]), np.array(c.getMatrixFromQuaternion(s[1])).reshape(3, 3))
              for n, s in zip(names, st)}
        _, orn = c.getBasePositionAndOrientation(self.body)
        Rc = np.array(c.getMatrixFromQuaternion(orn)).reshape(3, 3)

        def at(link, X):
            return fr[link][0] + fr[link][1] @ (np.asarray(X) - lay.coms[link])

        out = np.zeros((4, 10))
        by_name = {cl.name: cl for cl in lay.closures}
        for i, (axle, side) in enumerate(CORNERS):
            for loop, rows in CLOSURE_ROWS.items():
                cl = by_name[f"{loop}_{axle}_{side}"]
                pa, pb = at(cl.link_a, cl.where), at(cl.link_b, cl.where)
                if len(rows) == 3:                    # a ball joint: the full vector
                    out[i, rows[0]:rows[0] + 3] = Rc.T @ (pb - pa)
                else:                                 # a two-force link: along its length
                    root = at(cl.link_a, lay.frames[cl.link_a])
                    e = (pa - root) / np.linalg.norm(pa - root)
                    out[i, rows[0]] = float((pb - pa) @ e)
        return out

    def save(self):
        """A snapshot of the physics and the driver (for continuations)."""
        return (self.client.saveState(), self.driver_state, self.rack_cmd, self.torque, self.t,
                self.steps)

    def restore(self, snap, dt: float | None = None) -> None:
        """Back to a snapshot; optionally with another time step."""
        sid, self.driver_state, self.rack_cmd, self.torque, self.t, self.steps = snap
        self.client.restoreState(sid)
        if dt is not None:
            self.config = replace(self.config, dt=dt)
            self.client.setTimeStep(dt)
        self._apply_rack()

    # ---- runs ----------------------------------------------------------------------------
    def run(self, duration: float, settle: bool = True, progress=None) -> CarSimResult:
        """Step until settled (``settle``) or for ``duration`` [s] from now; the window's mean."""
        cfg = self.config
        t0w = time.perf_counter()
        t_end = self.t + duration
        t_start = self.t
        hist = {k: [] for k in ("t",) + STATE_KEYS}
        n_win = max(3, int(round(cfg.window / (cfg.dt * cfg.sample_every))))
        next_check = t_start + cfg.min_time
        reason, detail, settled = "time limit", "", False
        max_gap = 0.0
        tro = []
        k = 0
        while self.t < t_end - 0.5 * cfg.dt:
            meas = self.step()
            k += 1
            if k % cfg.sample_every:
                continue
            s = self.sample(meas)
            for key in hist:
                hist[key].append(s[key])
            if k % (25 * cfg.sample_every) == 0:
                tro.append((self.t, self.closure_offsets()))
            if not all(math.isfinite(s[q]) for q in ("roll", "speed", "radius")):
                reason, detail = "diverged", "a state became non-finite (NaN or infinity)"
                break
            if abs(s["roll"]) > math.radians(15.0) or max(
                    abs(s[f"travel_{w}"]) for w in SHORT) > 0.08:
                reason, detail = "diverged", (f"roll {math.degrees(s['roll']):+.1f} deg or a "
                                              f"wheel travel beyond 80 mm at t = {self.t:.2f} s")
                break
            if s["speed"] > 3 * self.speed + 5:
                reason, detail = "diverged", f"speed ran away to {s['speed']:.1f} m/s"
                break
            if progress is not None and k % (50 * cfg.sample_every) == 0:
                progress(self.t - t_start, duration)
            if settle and self.t >= next_check:
                next_check = self.t + 0.25
                if abs(self.rack_cmd) >= cfg.gains.max_rack * 0.999:
                    reason, detail = "steering at its lock", (
                        f"the driver needs more than the rack's {cfg.gains.max_rack * 1e3:.0f} mm "
                        f"stroke at t = {self.t:.1f} s")
                    break
                ok, why = self._settled(hist, n_win)
                detail = why
                if ok:
                    settled, reason = True, "settled"
                    max_gap = max(max_gap, self.gaps())
                    break
        if not settled and not settle and reason == "time limit":
            settled, reason, detail = True, "ran", f"ran {duration:g} s"
        arr = {k: np.asarray(v) for k, v in hist.items()}
        n = min(n_win, len(arr["t"]))
        state = {q: float(np.mean(arr[q][-n:])) if n else math.nan for q in STATE_KEYS}
        std = {q: float(np.std(arr[q][-n:])) if n else math.nan for q in STATE_KEYS}
        max_gap = max(max_gap, self.gaps())
        t_win = self.t - cfg.window
        win = [o for t, o in tro if t >= t_win] or [self.closure_offsets()]
        return CarSimResult(settled=settled, reason=reason, detail=detail, time=self.t,
                            state=state, std=std, history=arr, max_gap=max_gap,
                            steps=self.steps, wall_time=time.perf_counter() - t0w, config=cfg,
                            radius=self.radius, speed=self.speed, turn=self.turn,
                            closure_offsets=np.mean(win, axis=0))

    def _settled(self, hist, n_win):
        if len(hist["t"]) < n_win:
            return False, "window not yet full"
        cfg = self.config
        why = []
        for q, lim in SETTLE_STD.items():
            w = np.asarray(hist[q][-n_win:])
            sd = float(np.std(w))
            if not sd <= lim:
                why.append(f"std({q}) = {sd:.3g} > {lim:.3g}")
            h = len(w) // 2
            drift = float(abs(w[h:].mean() - w[:h].mean()))
            if not drift <= SETTLE_DRIFT[q]:
                why.append(f"drift({q}) = {drift:.3g} > {SETTLE_DRIFT[q]:.3g}")
        r = float(np.mean(hist["radius"][-n_win:]))
        v = float(np.mean(hist["speed"][-n_win:]))
        rl = cfg.radius_error_abs + cfg.radius_error_rel * self.radius
        vl = cfg.speed_error_abs + cfg.speed_error_rel * self.speed
        if abs(r - self.radius) > rl:
            why.append(f"radius error {r - self.radius:+.3g} m (limit {rl:.3g})")
        if abs(v - self.speed) > vl:
            why.append(f"speed error {v - self.speed:+.3g} m/s (limit {vl:.3g})")
        return (not why), "; ".join(why) or "all window spreads and path errors within limits"


def simulate_turn(vm: Vehicle, radius: float, speed: float, turn: str = "left", *,
                  steer_ratio: float, config: CarSimConfig | None = None,
                  continuation: float = 0.0, lead: float = CONTINUATION_LEAD,
                  gui: bool = False, progress=None) -> tuple[CarSimResult, dict]:
    """Run the car on a circle until it settles; optionally two continuations at dt and dt/2.

    Returns ``(result, extra)``: ``extra`` holds ``"dt"`` and ``"half_dt"`` results of
    ``continuation`` seconds each (empty when 0 or not settled). Both start from the settled
    state and first run ``lead`` seconds that are not recorded (:data:`CONTINUATION_LEAD`),
    so that their windows cover the same stretch of time, past the dt/2 run's switch transient.
    """
    cfg = config or CarSimConfig()
    with CarSimulation(vm, radius, speed, turn, steer_ratio, cfg, gui=gui) as sim:
        res = sim.run(cfg.duration, progress=progress)
        extra = {}
        if res.settled and continuation > 0:
            snap = sim.save()
            if lead > 0:
                sim.run(lead, settle=False)
            extra["dt"] = sim.run(continuation, settle=False)
            sim.restore(snap, dt=cfg.dt / 2)
            sim.config = replace(sim.config, sample_every=cfg.sample_every * 2)
            if lead > 0:
                sim.run(lead, settle=False)
            extra["half_dt"] = sim.run(continuation, settle=False)
    return res, extra
