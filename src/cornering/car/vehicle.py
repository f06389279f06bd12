"""The full car as bodies, springs, bars and tyres: the data both steady-turn paths share.

This is parameter loading, one floor above :mod:`cornering.car.model`: what the steady-state
solver (:mod:`cornering.car.steady`) and the multibody simulation (:mod:`cornering.car.simulation`,
through :mod:`urdf_gen.car`) both read. Nothing here solves a turn.

Bodies (harness frame at design: x forward, y left, z up; SI):

* the **sprung body**: the four decoded sprung corner masses (2 × 68.26 + 2 × 85.09 kg) at
  ``cg_height`` above the ground, its x placed by the lever rule so that it splits 68.26 / 85.09
  between the front and rear contact patches; principal inertias from the model file;
* per corner, the moving parts of the suspension, as in the kinematics (wishbones, upright,
  wheel, tie rod, pushrod, bell crank, bar arm, drop link). Their masses are the file's
  ``part_masses_kg``, the wheel's ``wheel_mass_kg``, and the upright takes the rest of the
  decoded unsprung corner mass, so that every moving part of a corner weighs 19.39 kg. Each has
  the isotropic inertia of a sphere of its size (so that only the wheel, spinning, has
  gyroscopic terms); the wheel has its spin and transverse inertias;
* the steering rack (a small mass on the chassis that slides with the rack travel).

Force elements: the coilover spring (rate from the file, preload from :func:`spring_preloads`),
a linear damper (the seed's low-speed compression and rebound rates, averaged; zero in a steady
state), each axle's anti-roll bar (a torsion spring on the arms' twist, rate from
:func:`cornering.car.rates.bar_stiffness`), and the tyres: a radial spring on the penetration of
a disc of the unloaded radius, with the Magic Formula of :mod:`cornering.car.tyre` at the patch.

The spring preload is a model constant: the one that holds each corner at zero wheel travel when
the car stands still (virtual work at design, with the static wheel loads of the lever rule).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..common.contact import cross
from .model import Car
from .tyre import MFParams, load_tyre, tyre_path

__all__ = ["Vehicle", "vehicle", "PART_SIZES", "CornerBodies", "corner_bodies",
           "spring_preloads", "static_wheel_loads", "CORNERS", "RACK_MASS"]

#: The four corners in the order every array of the steady turn uses.
CORNERS = (("front", "left"), ("front", "right"), ("rear", "left"), ("rear", "right"))
#: Characteristic size of each part [m] for its isotropic inertia (a sphere); links use their
#: length (None).
PART_SIZES = {"upright": 0.45, "lca": 0.4, "uca": 0.4, "bell_crank": 0.15, "arb_arm": 0.1,
              "tie_rod": None, "pushrod": None, "drop_link": None}
#: Steering rack mass [kg] (on the chassis, sliding with the rack).
RACK_MASS = 0.5


def sphere_inertia(mass: float, size: float) -> float:
    """Isotropic inertia of a solid sphere of diameter ``size`` [kg·m²] (sizes below 2 cm: 2 cm)."""
    return 0.4 * mass * (0.5 * max(size, 0.02)) ** 2


@dataclass(frozen=True)
class Vehicle:
    """The car's dynamics data (SI). Build with :func:`vehicle`.

    Attributes
    ----------
    car : Car
    tyre : MFParams
        The force law.
    sprung_mass : float
        [kg] (the sprung body, rack excluded).
    sprung_com : ndarray, shape (3,)
        The sprung body's centre of mass at design (harness frame) [m].
    sprung_inertia : ndarray, shape (3, 3)
        About its centre of mass, harness axes [kg·m²].
    part_mass : mapping
        Per axle: part name → mass [kg] (``upright`` derived, ``wheel`` the file's).
    part_inertia : mapping
        Per axle: part name → isotropic inertia [kg·m²] (links: of their length); ``wheel`` has
        ``wheel_spin_inertia`` and ``wheel_transverse_inertia`` instead.
    spring_preload : mapping
        Axle → coilover force at zero wheel travel [N] (compressive positive).
    damping : mapping
        Axle → coilover damping [N·s/m].
    bar_stiffness : mapping
        Axle → anti-roll bar torsional rate [N·m/rad of twist].
    tyre_radius, tyre_stiffness, tyre_damping : float
        Unloaded radius [m], radial rate [N/m], radial damping [N·s/m] (simulation only).
    static_load : mapping
        Axle → static wheel load of one tyre [N] (lever rule).
    """

    car: Car
    tyre: MFParams
    sprung_mass: float
    sprung_com: np.ndarray
    sprung_inertia: np.ndarray
    part_mass: MappingProxyType
    part_inertia: MappingProxyType
    spring_preload: MappingProxyType
    damping: MappingProxyType
    bar_stiffness: MappingProxyType
    tyre_radius: float
    tyre_stiffness: float
    tyre_damping: float
    static_load: MappingProxyType

    @property
    def gravity(self) -> float:
        """The gravity g [m/s²]."""
        return self.car.gravity

    @property
    def total_mass(self) -> float:
        """Everything [kg]."""
        return (self.sprung_mass + RACK_MASS
                + sum(2 * sum(self.part_mass[a].values()) for a in ("front", "rear")))

    @property
    def wheelbase(self) -> float:
        """[m] at design."""
        return self.car.wheelbase

    def track(self, axle: str) -> float:
        """Wheel-centre track of an axle at design [m]."""
        return self.car.axle(axle).track


@dataclass(frozen=True)
class CornerBodies:
    """One corner's moving bodies at n poses, in the chassis (harness) frame.

    ``com[name]`` (n, 3) [m], ``vel[name]`` (n, 3): the velocity per unit wheel travel of each
    body's centre of mass (rack fixed); ``wheel_center``, ``spin_axis`` (outboard, unit),
    ``omega`` (the upright's angular velocity per unit travel); ``damper_length``,
    ``motion_ratio`` (coilover compression per unit travel), ``arb_angle`` and ``arb_rate``
    (σ-signed), ``velocity_at(X)`` for upright points.
    """

    com: dict
    vel: dict
    wheel_center: np.ndarray
    spin_axis: np.ndarray
    v_center: np.ndarray
    omega: np.ndarray
    damper_length: np.ndarray
    motion_ratio: np.ndarray
    arb_angle: np.ndarray
    arb_rate: np.ndarray
    residual: np.ndarray

    def velocity_at(self, X: np.ndarray) -> np.ndarray:
        """Velocity per unit travel of the upright's material point at X (n, 3)."""
        return self.v_center + cross(self.omega, X - self.wheel_center)


def _rot(c, e, th, X):
    r = np.broadcast_to(X - c, (th.shape[0], 3))
    cth, sth = np.cos(th)[:, None], np.sin(th)[:, None]
    return c + cth * r + sth * cross(e, r) + (1.0 - cth) * (r @ e)[:, None] * e


def corner_bodies(car: Car, axle: str, side: str, travel, rack=0.0,
                  offsets=None) -> CornerBodies:
    """The moving bodies of one corner at wheel travel ``travel`` and rack ``rack`` [m].

    Uses the constraint solver of :mod:`cornering.car.kinematics` (the corner's geometry);
    ``offsets`` (10,) holds its loops open by the given amounts [m] (see
    :meth:`cornering.car.kinematics.CornerSolver.solve`), for error budgets.
    """
    from .kinematics import solve_corner
    corner = car.axle(axle).corner(side)
    sol = solve_corner(corner, travel, rack, offsets=offsets)
    s = sol.solver
    p = s.pts
    th = sol.angles
    dq = sol.dq_dtravel
    vc, om = dq[:, 0:3], dq[:, 3:6]
    wc = sol.wheel_center
    R = sol.rotation

    def up(name):
        return wc + R @ (p[name] - s.wc0)

    def up_vel(X):
        return vc + cross(om, X - wc)

    def arm(cax, e, k, X):
        return _rot(cax, e, th[:, k], X)

    def arm_vel(cax, e, k, X):
        return dq[:, 6 + k][:, None] * cross(e, X - cax)

    com, vel = {}, {}
    com["upright"] = wc
    vel["upright"] = vc
    com["wheel"] = wc
    vel["wheel"] = vc
    for name, cax, e, k, pts in (
            ("lca", s.cL, s.eL, 0, ("lca_front", "lca_rear", "lca_outer")),
            ("uca", s.cU, s.eU, 1, ("uca_front", "uca_rear", "uca_outer")),
            ("bell_crank", s.cB, s.eB, 2, ("bc_center", "prod_inboard", "damper_outboard")),
            ("arb_arm", s.cA, s.eA, 3, ("arb_bend", "leaf_link"))):
        X0 = sum(p[q] for q in pts) / len(pts)
        X = arm(cax, e, k, X0)
        com[name] = X
        vel[name] = arm_vel(cax, e, k, X)
    # two-force links: midpoints of their ends
    tin = p["tierod_inner"] + sol.rack[:, None] * s.e_rack
    tout = up("tierod_outer")
    com["tie_rod"] = 0.5 * (tin + tout)
    vel["tie_rod"] = 0.5 * up_vel(tout)
    if s.on_lca:
        pout = arm(s.cL, s.eL, 0, p["prod_outboard"])
        v_pout = arm_vel(s.cL, s.eL, 0, pout)
    else:
        pout = up("prod_outboard")
        v_pout = up_vel(pout)
    pin = arm(s.cB, s.eB, 2, p["prod_inboard"])
    com["pushrod"] = 0.5 * (pout + pin)
    vel["pushrod"] = 0.5 * (v_pout + arm_vel(s.cB, s.eB, 2, pin))
    dl = arm(s.cB, s.eB, 2, p["drop_link"])
    lf = arm(s.cA, s.eA, 3, p["leaf_link"])
    com["drop_link"] = 0.5 * (dl + lf)
    vel["drop_link"] = 0.5 * (arm_vel(s.cB, s.eB, 2, dl) + arm_vel(s.cA, s.eA, 3, lf))
    pose = sol.pose()
    return CornerBodies(com=com, vel=vel, wheel_center=wc, spin_axis=sol.spin_axis, v_center=vc,
                        omega=om, damper_length=pose.damper_length,
                        motion_ratio=-pose.damper_rate, arb_angle=pose.arb_arm_angle,
                        arb_rate=pose.arb_rate, residual=sol.residual)


def _part_masses(car: Car) -> dict:
    out = {}
    pm = car.part_masses
    for a in ("front", "rear"):
        others = {k: pm[k] for k in ("lca", "uca", "tie_rod", "pushrod", "bell_crank", "arb_arm",
                                     "drop_link")}
        m_up = car.unsprung_corner_mass(a) - car.wheel_mass - sum(others.values())
        if m_up <= 0.5:
            raise ValueError(f"the {a} corner's parts ({sum(others.values()) + car.wheel_mass:.2f} "
                             f"kg with the wheel) leave {m_up:.2f} kg for the upright of the "
                             f"decoded unsprung mass {car.unsprung_corner_mass(a):.2f} kg")
        out[a] = {"upright": m_up, "wheel": car.wheel_mass, **others}
    return out


def _part_inertias(car: Car, masses: dict) -> dict:
    out = {}
    for a in ("front", "rear"):
        pts = car.axle(a).left.points
        lengths = {"tie_rod": np.linalg.norm(pts["tierod_outer"] - pts["tierod_inner"]),
                   "pushrod": np.linalg.norm(pts["prod_inboard"] - pts["prod_outboard"]),
                   "drop_link": np.linalg.norm(pts["drop_link"] - pts["leaf_link"])}
        out[a] = {k: sphere_inertia(m, PART_SIZES[k] if PART_SIZES[k] else lengths[k])
                  for k, m in masses[a].items() if k != "wheel"}
    return out


def _sprung_com(car: Car) -> np.ndarray:
    from .metrics import design_contact
    xf = design_contact(car.front.left)[0]
    xr = design_contact(car.rear.left)[0]
    mf, mr = car.sprung_corner_mass("front"), car.sprung_corner_mass("rear")
    x = xr + (xf - xr) * mf / (mf + mr)
    return np.array([x, 0.0, car.ground_z + car.cg_height])


def static_wheel_loads(car: Car, masses: dict, sprung_com) -> dict:
    """Static load of one tyre per axle [N]: vertical and moment balance of every body."""
    from .metrics import design_contact
    g = car.gravity
    xf = design_contact(car.front.left)[0]
    xr = design_contact(car.rear.left)[0]
    m_total = 2 * car.sprung_corner_mass("front") + 2 * car.sprung_corner_mass("rear")
    mx = m_total * sprung_com[0]
    m_sum = m_total
    rack_x = car.front.left.points["tierod_inner"][0]
    mx += RACK_MASS * rack_x
    m_sum += RACK_MASS
    for a in ("front", "rear"):
        b = corner_bodies(car, a, "left", 0.0)
        for k, m in masses[a].items():
            mx += 2 * m * b.com[k][0, 0]
            m_sum += 2 * m
    # 2 W_f + 2 W_r = m g ; 2 W_f x_f + 2 W_r x_r = g Σ m x
    wf = g * (mx - m_sum * xr) / (2 * (xf - xr))
    wr = g * m_sum / 2 - wf
    return {"front": float(wf), "rear": float(wr)}


def spring_preloads(car: Car, masses: dict, loads: dict) -> dict:
    """Coilover force at zero travel that holds each corner static [N] (virtual work at design).

    With the chassis held, a virtual wheel travel δs does work W·v_P,z δs through the tyre's
    static load W at the contact patch (v_P the patch's velocity as a point of the upright),
    −Σ m_j g v_j,z δs through the parts' weights and −F·MR δs through the spring: F follows.
    """
    from .metrics import design_contact
    g = car.gravity
    out = {}
    for a in ("front", "rear"):
        b = corner_bodies(car, a, "left", 0.0)
        P = design_contact(car.axle(a).left)[None, :]
        vz = b.velocity_at(P)[0, 2]
        work = loads[a] * vz - sum(m * g * b.vel[k][0, 2] for k, m in masses[a].items())
        out[a] = float(work / b.motion_ratio[0])
    return out


_CACHE: dict = {}


def vehicle(car: Car, tyre: MFParams | None = None) -> Vehicle:
    """The :class:`Vehicle` of a car (cached per car object; ``tyre`` overrides the file's law)."""
    key = (id(car), id(tyre))
    hit = _CACHE.get(key)
    if hit is not None and hit.car is car and (tyre is None or hit.tyre is tyre):
        return hit
    from .rates import bar_stiffness
    if tyre is None:
        tyre = load_tyre(tyre_path(car.tyre_law))
    masses = _part_masses(car)
    com = _sprung_com(car)
    loads = static_wheel_loads(car, masses, com)
    pre = spring_preloads(car, masses, loads)
    sv = car.seed_values.get("damping_Ns_per_mm", {}) if car.seed_values else {}
    damping = {}
    for a in ("front", "rear"):
        try:
            damping[a] = 0.5 * (sv["low_speed_compression"][a] + sv["low_speed_rebound"][a]) * 1e3
        except (KeyError, TypeError):
            damping[a] = 2.0 * math.sqrt(car.spring_rate * car.sprung_corner_mass(a))
    ms = 2 * car.sprung_corner_mass("front") + 2 * car.sprung_corner_mass("rear")
    v = Vehicle(car=car, tyre=tyre, sprung_mass=ms, sprung_com=com,
                sprung_inertia=np.diag(np.array(car.sprung_inertia, dtype=float)),
                part_mass=MappingProxyType({a: MappingProxyType(masses[a]) for a in masses}),
                part_inertia=MappingProxyType({a: MappingProxyType(d) for a, d in
                                               _part_inertias(car, masses).items()}),
                spring_preload=MappingProxyType(pre), damping=MappingProxyType(damping),
                bar_stiffness=MappingProxyType({a: bar_stiffness(car, a)
                                                for a in ("front", "rear")}),
                tyre_radius=car.tyre_radius, tyre_stiffness=car.tyre_stiffness,
                tyre_damping=car.tyre_damping, static_load=MappingProxyType(loads))
    if len(_CACHE) > 64:
        _CACHE.clear()
    _CACHE[key] = v
    return v
