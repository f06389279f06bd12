"""Steady-state cornering: the nonlinear equilibrium of a two-wheeler in a uniform turn.

All bodies turn at yaw rate Ω = V/R about the vertical axis through the turn centre C; each wheel
also spins at the rate that rolling gives. Newton–Euler for every body, with the CoM acceleration
``-Ω² r_horizontal`` and the rate of change of angular momentum ``Ωk × H``, gives algebraic
equations. The unknowns, for an input (R, V):

====  ==========================================================================
ψ     yaw of the rear frame relative to the path tangent (sets the rear slip)
φ     roll, positive leaning to the left
δ     steer, positive to the left, about the steering axis
μ     pitch (right-hand about the rear frame's y axis: positive nose down)
N_f   front normal load
N_r   rear normal load
S_r   rear longitudinal (drive) force
S_f   front longitudinal force (from the free front wheel's spin balance)
τ     rider's steering torque about the steering axis (positive to the left)
====  ==========================================================================

and nine equations: the vehicle's three force and three moment balances, the front assembly's
moment about the steering axis, the front wheel's spin balance, and the front contact on the
ground. With input (R, φ) the speed V replaces φ as an unknown.

The tyre law acts at each contact: the normal load, the lateral and longitudinal forces, the
aligning and twisting moments about the road normal, and rolling resistance as the tyre file
says (:func:`cornering.bike.tyre.rolling_resistance_moments`): by default the seed's normal
force shifted f_w·r ahead of the contact, whose moment enters both wheels' spin balances and,
through its part about the wheel's radial line, the steering torque (its own entry
``rolling_resistance`` of ``steer_torque_parts``, about f_w·r·N·sin φ·cos ε); or, as the
option ``axle-moment``, a pure moment about the axle, whose part is zero.

Internally every angle and force is signed in the vehicle's left-handed sense above and the turn
has a direction ``d`` (+1 left, −1 right); reported values are "into the turn" (``d`` times the
internal value). Everything is vectorised over many turns at once (shape (n, ...)), which is what
makes a 60 × 60 map fast; one turn is the case n = 1.

Frames: ground z up; the rear contact point is the origin, the path tangent there is +x, and the
turn centre is at (0, d·R, 0).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from . import limits
from . import tyre as tl
from ..common.contact import cross as _cross
from ..common.contact import dot as _dot
from ..common.contact import torus_contact
from ..common.surface import CONTACT_PASSES
from .params import Bike

EZ = np.array([0.0, 0.0, 1.0])
EY = np.array([0.0, 1.0, 0.0])
_HORIZONTAL = np.array([1.0, 1.0, 0.0])     # keeps a vector's horizontal part

N_UNKNOWNS = 9
IDX = dict(psi=0, phi=1, delta=2, mu=3, nf=4, nr=5, sr=6, sf=7, tau=8, fy_f=9, fy_r=10)

# ---- fault injection: for the harness's self-test only (cornering.faults) -----------------
#: Faults :func:`_injected_faults` can put into the solver, each a known modelling mistake:
#: the front wheel's gyroscopic term dropped; the free front wheel's spin balance dropped (the
#: front longitudinal force taken as −f·N); rolling resistance applied as a force −f·N at each
#: contact instead of its moment.
INJECTABLE_FAULTS = ("no_front_gyro", "no_spin_balance", "rr_as_contact_force")
_active_faults: frozenset = frozenset()


@contextlib.contextmanager
def _injected_faults(*names: str):
    """Deliberately wrong solver physics inside the ``with`` block: FOR TESTS ONLY.

    The fault-injection self-test (:mod:`cornering.harness.faults`) uses it to check that the
    harness flags a solver that is wrong. It acts on this process only (a sweep's worker must
    enter it itself) and is not part of the public API. ``names`` from
    :data:`INJECTABLE_FAULTS`.
    """
    global _active_faults
    unknown = set(names) - set(INJECTABLE_FAULTS)
    if unknown:
        raise ValueError(f"unknown solver fault {sorted(unknown)[0]!r}; known: "
                         f"{', '.join(INJECTABLE_FAULTS)}")
    before = _active_faults
    _active_faults = before | frozenset(names)
    try:
        yield
    finally:
        _active_faults = before


def _rot_zxy(psi, phi, mu):
    """Rz(ψ) Rx(−φ) Ry(μ) for arrays of angles (n,): the rear frame's attitude, in one pass."""
    cz, sz = np.cos(psi), np.sin(psi)
    cx, sx = np.cos(phi), -np.sin(phi)
    cy, sy = np.cos(mu), np.sin(mu)
    out = np.empty(psi.shape + (3, 3))
    out[:, 0, 0] = cz * cy - sz * sx * sy
    out[:, 0, 1] = -sz * cx
    out[:, 0, 2] = cz * sy + sz * sx * cy
    out[:, 1, 0] = sz * cy + cz * sx * sy
    out[:, 1, 1] = cz * cx
    out[:, 1, 2] = sz * sy - cz * sx * cy
    out[:, 2, 0] = -cx * sy
    out[:, 2, 1] = sx
    out[:, 2, 2] = cx * cy
    return out


def _skew(v):
    """The matrix of ``v × ·`` for a vector ``v`` (3,)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rot_axis(axis, angle, skew=None, outer=None):
    """Rodrigues rotation about a fixed unit ``axis`` (3,) by ``angle`` (n,).

    ``skew`` and ``outer``, the axis's cross-product matrix and ``outer(axis, axis)``, may be
    given precomputed.
    """
    skew = _skew(axis) if skew is None else skew
    outer = np.outer(axis, axis) if outer is None else outer
    c, s = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    return c * np.eye(3) + s * skew + (1 - c) * outer


def _about_z(omega, v):
    """``(Ω ẑ) × v`` for rates Ω (n,) about the vertical and vectors ``v`` (n, 3).

    The cross product with a vertical vector, without its products with zeros: the same
    numbers as :func:`cornering.common.contact.cross`, at a third of the cost.
    """
    out = np.empty(v.shape)
    out[:, 0] = -omega * v[:, 1]
    out[:, 1] = omega * v[:, 0]
    out[:, 2] = 0.0
    return out


@dataclass(frozen=True)
class VehicleData:
    """The constants the equations need, taken once from a :class:`Bike`."""

    g: float
    m_f: float
    m_r: float
    c_f: np.ndarray        # front assembly CoM, reference frame
    c_r: np.ndarray
    I_f: np.ndarray        # central inertia, reference axes (front at zero steer)
    I_r: np.ndarray
    axis_point: np.ndarray
    axis: np.ndarray
    wc_f: np.ndarray       # wheel centres, reference frame
    wc_r: np.ndarray
    rho_f: float
    t_f: float
    rho_r: float
    t_r: float
    Iw_f: float
    Iw_r: float
    tyre_f: tl.TyreParams
    tyre_r: tl.TyreParams
    wheelbase: float
    mass: float
    tyre_stiffness: float | None = None   # radial [N/m]; None: rigid tyres
    ideal: bool = False                   # rolling without slip (see module docstring)

    @property
    def n_unknowns(self) -> int:
        """Unknowns at a given speed: nine, and the two lateral forces with ideal tyres."""
        return N_UNKNOWNS + 2 * self.ideal

    @cached_property
    def steer_terms(self) -> tuple:
        """The steering axis's cross-product matrix and ``outer(axis, axis)`` (Rodrigues)."""
        return _skew(self.axis), np.outer(self.axis, self.axis)

    @cached_property
    def rear_points(self) -> np.ndarray:
        """Columns (3, 4), rear frame: rear wheel centre, rear CoM, steering axis, axis point.

        One matrix product with the rear frame's attitude places them all (the axis as a
        direction, the others as points).
        """
        return np.column_stack([self.wc_r, self.c_r, self.axis, self.axis_point])

    @cached_property
    def front_offsets(self) -> np.ndarray:
        """Columns (3, 2): front wheel centre and front CoM from the axis point, at zero steer."""
        return np.column_stack([self.wc_f - self.axis_point, self.c_f - self.axis_point])

    @classmethod
    def from_bike(cls, bike: Bike, tyre_stiffness: float | None = None) -> "VehicleData":
        """Collect the as-built bodies and wheel data of ``bike``.

        With ``tyre_stiffness`` [N/m] each tyre is radially compliant: its crown is compressed
        by N/k along the road normal, as the simulation's spring does, so the contact patch on
        the road lies N/k closer to the wheel centre. ``bike.tyre_model == "ideal"`` gives
        tyres that roll without slip.
        """
        fr, rr = bike.front, bike.rear
        fw, rw = bike.front_wheel, bike.rear_wheel
        return cls(bike.gravity, fr.mass, rr.mass, fr.com, rr.com, fr.inertia, rr.inertia,
                   bike.steer_axis_point, bike.steer_axis, fw.centre, rw.centre,
                   fw.torus_radius, fw.crown_radius, rw.torus_radius, rw.crown_radius,
                   fw.spin_momentum_inertia, rw.spin_momentum_inertia, fw.tyre, rw.tyre,
                   bike.wheelbase,
                   fr.mass + rr.mass, tyre_stiffness, bike.tyre_model == "ideal")


def _cone_normals(points, centre, bank):
    """Normals of the banked-turn cone (flat where bank = 0) at points (n, 3)."""
    rel = points[:, :2] - centre[:, :2]
    rho = np.hypot(rel[:, 0], rel[:, 1])
    sb, cb = np.sin(bank), np.cos(bank)
    return np.column_stack([-sb * rel[:, 0] / rho, -sb * rel[:, 1] / rho, cb])


def _cone_height(points, centre, radius, bank):
    rel = points[:, :2] - centre[:, :2]
    return (np.hypot(rel[:, 0], rel[:, 1]) - radius) * np.tan(bank)


def _flat_normals(n):
    """The normals of a flat road at n points: ẑ, (n, 3)."""
    out = np.zeros((n, 3))
    out[:, 2] = 1.0
    return out


def _contact(centre_w, axis_w, rho, t, turn_centre, bank, flat=False):
    if flat:
        # flat road: the normal is the same everywhere, one pass is exact
        n = _flat_normals(centre_w.shape[0])
        return torus_contact(centre_w, axis_w, rho, t, n), n
    n = _cone_normals(centre_w, turn_centre, bank)
    for _ in range(CONTACT_PASSES - 1):
        n = _cone_normals(torus_contact(centre_w, axis_w, rho, t, n).point, turn_centre, bank)
    return torus_contact(centre_w, axis_w, rho, t, n), n


def kinematics(vd: VehicleData, psi, phi, delta, mu, R=None, d=None, bank=None, loads=None):
    """World pose of both assemblies and both contacts for the given attitude (batched).

    The rear contact point is placed at the origin, on the road; the road is flat, or with
    ``bank`` a cone about the vertical axis through the turn centre (0, d·R, 0). With a radial
    tyre stiffness, ``loads`` (front, rear) [N] compress the crowns. Returns a dict of arrays.
    """
    n = psi.shape[0]
    t_f, t_r = vd.t_f, vd.t_r
    if vd.tyre_stiffness and loads is not None:
        t_f = vd.t_f - np.maximum(loads[0], 0.0) / vd.tyre_stiffness
        t_r = vd.t_r - np.maximum(loads[1], 0.0) / vd.tyre_stiffness
    if R is None:
        R, d, bank = np.full(n, 1e9), np.ones(n), np.zeros(n)
    if bank is None:
        bank = np.zeros(n)
    elif np.shape(bank) != (n,):
        bank = np.broadcast_to(bank, (n,))
    flat = not bank.any()
    turn_centre = np.zeros((n, 3))
    turn_centre[:, 1] = d * R
    R_r = _rot_zxy(psi, phi, mu)
    R_s = _rot_axis(vd.axis, delta, *vd.steer_terms)
    R_f = R_r @ R_s
    a_r = R_r[:, :, 1]
    a_f = R_f[:, :, 1]
    # place the rear wheel so that its contact is at the origin: P = c + rho u - t n
    zero = np.zeros((n, 3))
    n_r = _flat_normals(n) if flat else _cone_normals(zero, turn_centre, bank)
    rc0 = torus_contact(zero, a_r, vd.rho_r, t_r, n_r)
    c_rw = -rc0.point
    # the contact of the wheel centred at c_rw is rc0 moved by c_rw: at the origin by construction
    rear_contact = rc0._replace(point=zero)
    # the rear frame's points and axis, then the front's from the axis point, in two products
    rear = R_r @ vd.rear_points
    origin = c_rw - rear[:, :, 0]
    axis_pt = origin + rear[:, :, 3]
    front = R_f @ vd.front_offsets
    c_fw = axis_pt + front[:, :, 0]
    front_contact, n_f = _contact(c_fw, a_f, vd.rho_f, t_f, turn_centre, bank, flat)
    front_gap = front_contact.point[:, 2]
    if not flat:
        front_gap = front_gap - _cone_height(front_contact.point, turn_centre, R, bank)
    return dict(
        R_r=R_r, R_f=R_f, a_r=a_r, a_f=a_f, c_rw=c_rw, c_fw=c_fw, n_r=n_r, n_f=n_f,
        com_r=origin + rear[:, :, 1], com_f=axis_pt + front[:, :, 1],
        I_r=R_r @ vd.I_r @ np.swapaxes(R_r, 1, 2),
        I_f=R_f @ vd.I_f @ np.swapaxes(R_f, 1, 2),
        axis_w=rear[:, :, 2], axis_pt=axis_pt,
        rc=rear_contact, fc=front_contact, front_gap=front_gap,
    )


def _tyre(p: tl.TyreParams, contact, normal, v_point, load, fx, wheel_radius):
    """Slip, camber, lateral force and moments of one tyre (internal, left-positive signs).

    The rolling-resistance moment is returned as a vector (n, 3), about the contact
    (:func:`cornering.bike.tyre.rolling_resistance_moments`, the model the tyre names).
    """
    vf = _dot(v_point, contact.forward)
    vl = _dot(v_point, contact.lateral)
    slip = np.arctan2(-vl, vf)
    gamma = contact.camber
    fy, m_align, m_twist, m_lat, m_norm = tl.tyre_moments_arrays(p, slip, gamma, load, fx,
                                                                 wheel_radius,
                                                                 contact.rolling_radius)
    m_roll = m_lat[:, None] * contact.lateral + m_norm[:, None] * normal
    return slip, gamma, fy, m_align, m_twist, m_roll


def _ideal_tyre(contact, v_point, fy):
    """A tyre that rolls without slip: the lateral force is an unknown, no moments.

    The slip is taken modulo π: a wheel rolling backward along its own line (a handlebar
    turned round, as in the hands-free turns of the benchmark bicycle) does not slip sideways.
    """
    slip = np.arctan2(-_dot(v_point, contact.lateral), _dot(v_point, contact.forward))
    slip = (slip + 0.5 * np.pi) % np.pi - 0.5 * np.pi
    zero = np.zeros_like(fy)
    return slip, contact.camber, fy, zero, zero, np.zeros(fy.shape + (3,))


def evaluate(vd: VehicleData, x, R, V, d, bank=0.0):
    """Residuals and every intermediate quantity at state ``x`` (n, 9) (internal signs).

    With ideal tyres ``x`` is (n, 11), the last two columns the lateral forces, and the two
    extra residuals are the slip angles.

    ``R``, ``V`` and ``d`` are arrays (n,), ``bank`` [rad] a scalar or array. Returns
    ``(residual (n, 9), details dict)``.
    """
    psi, phi, delta, mu = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    nf, nr, sr, sf, tau = x[:, 4], x[:, 5], x[:, 6], x[:, 7], x[:, 8]
    k = kinematics(vd, psi, phi, delta, mu, R, d, bank, loads=(nf, nr))
    n = x.shape[0]
    omega = d * V / R                     # every body turns at ω = Ω ẑ
    centre = np.zeros((n, 3))
    centre[:, 1] = d * R

    rc, fc = k["rc"], k["fc"]
    v_rc, v_fc = _about_z(omega, rc.point - centre), _about_z(omega, fc.point - centre)
    # spin rates from rolling, (v_P + ω_s a × (P - c))·f = κ |v_P·f|, with the longitudinal slip
    # κ that the tyre's longitudinal law needs for the longitudinal force (the drive force at the
    # rear, the spin-balance force at the front)
    if vd.ideal:
        kappa_r = kappa_f = 0.0
    else:
        kappa_r = tl.longitudinal_slip(vd.tyre_r, sr, nr)
        kappa_f = tl.longitudinal_slip(vd.tyre_f, sf, nf)
    # a × (P - c): the contact's velocity per unit spin; F·(a × (P - c)) is also the moment of
    # the contact force F about the axle
    arm_r = _cross(k["a_r"], rc.point - k["c_rw"])
    arm_f = _cross(k["a_f"], fc.point - k["c_fw"])
    spin_r = _dot(v_rc, rc.forward) * (1.0 + kappa_r) / -_dot(arm_r, rc.forward)
    spin_f = _dot(v_fc, fc.forward) * (1.0 + kappa_f) / -_dot(arm_f, fc.forward)

    if vd.ideal:
        tr = _ideal_tyre(rc, v_rc, x[:, IDX["fy_r"]])
        tf = _ideal_tyre(fc, v_fc, x[:, IDX["fy_f"]])
    else:
        tr = _tyre(vd.tyre_r, rc, k["n_r"], v_rc, nr, sr, vd.rho_r + vd.t_r)
        tf = _tyre(vd.tyre_f, fc, k["n_f"], v_fc, nf, sf, vd.rho_f + vd.t_f)
    slip_r, gam_r, fy_r, mal_r, mtw_r, mrr_r = tr
    slip_f, gam_f, fy_f, mal_f, mtw_f, mrr_f = tf

    n_r, n_f = k["n_r"], k["n_f"]
    F_r = nr[:, None] * n_r + sr[:, None] * rc.forward + fy_r[:, None] * rc.lateral
    F_f = nf[:, None] * n_f + sf[:, None] * fc.forward + fy_f[:, None] * fc.lateral
    if "rr_as_contact_force" in _active_faults:         # injected fault (self-test only)
        # rolling resistance as a force -f N at each contact instead of its moment
        mrr_r, mrr_f = 0.0 * mrr_r, 0.0 * mrr_f
        rr_r = -(0.0 if vd.ideal else vd.tyre_r.rolling_resistance) * np.maximum(nr, 0.0)
        rr_f = -(0.0 if vd.ideal else vd.tyre_f.rolling_resistance) * np.maximum(nf, 0.0)
        F_r = F_r + rr_r[:, None] * rc.forward
        F_f = F_f + rr_f[:, None] * fc.forward
    # tyre moments on the wheels: about the normal, and rolling resistance (the shifted normal
    # force's moment about the contact, or the pure axle moment: tyre.rolling_resistance_moments)
    M_r = (mal_r + mtw_r)[:, None] * n_r + mrr_r
    M_f = (mal_f + mtw_f)[:, None] * n_f + mrr_f

    g_vec = np.array([0.0, 0.0, -vd.g])
    acc_f = -omega[:, None] ** 2 * (k["com_f"] - centre) * _HORIZONTAL
    acc_r = -omega[:, None] ** 2 * (k["com_r"] - centre) * _HORIZONTAL
    Hf_body = omega[:, None] * k["I_f"][:, :, 2]       # I ω, with ω vertical
    Hr_body = omega[:, None] * k["I_r"][:, :, 2]
    Hf_spin = (vd.Iw_f * spin_f)[:, None] * k["a_f"]
    if "no_front_gyro" in _active_faults:               # injected fault (self-test only)
        Hf_spin = 0.0 * Hf_spin
    Hr_spin = (vd.Iw_r * spin_r)[:, None] * k["a_r"]
    dHf = _about_z(omega, Hf_body + Hf_spin)
    dHr = _about_z(omega, Hr_body + Hr_spin)

    force = F_r + F_f + (vd.m_f + vd.m_r) * g_vec - vd.m_f * acc_f - vd.m_r * acc_r
    # about the rear contact, the origin: F_r has no moment there
    moment = (_cross(fc.point, F_f) + M_r + M_f
              + _cross(k["com_f"], vd.m_f * (g_vec - acc_f))
              + _cross(k["com_r"], vd.m_r * (g_vec - acc_r)) - dHf - dHr)
    # moments about the steering axis (s through q): a force F at P has F·(s × (P − q))
    s, q = k["axis_w"], k["axis_pt"]
    arm_com = _cross(s, k["com_f"] - q)
    arm_fc = _cross(s, fc.point - q)
    steer_parts = dict(
        gravity=vd.m_f * vd.g * arm_com[:, 2],
        inertial=vd.m_f * _dot(acc_f, arm_com) + _dot(_about_z(omega, Hf_body), s),
        gyroscopic=_dot(_about_z(omega, Hf_spin), s),
        normal_load=-nf * _dot(n_f, arm_fc),
        lateral_force=-fy_f * _dot(fc.lateral, arm_fc),
        longitudinal_force=-sf * _dot(fc.forward, arm_fc),
        aligning_moment=-mal_f * _dot(n_f, s),
        twisting_moment=-mtw_f * _dot(n_f, s),
        # the shifted normal force's moment has a part about the wheel's radial line, which
        # reaches the steering axis; a pure axle moment has none (the axle is normal to it)
        rolling_resistance=-_dot(mrr_f, s),
    )
    if "rr_as_contact_force" in _active_faults:         # injected fault (self-test only)
        steer_parts["longitudinal_force"] = (steer_parts["longitudinal_force"]
                                             - rr_f * _dot(fc.forward, arm_fc))
    steer_eq = tau - sum(steer_parts.values())
    # about the axles: the contact force's moment F·(a × (P − c)) and the tyre moments'
    spin_eq = _dot(F_f, arm_f) + _dot(M_f, k["a_f"])
    if "no_spin_balance" in _active_faults:             # injected fault (self-test only)
        spin_eq = (sf + (0.0 if vd.ideal else vd.tyre_f.rolling_resistance) * nf) * vd.wheelbase
    drive_torque = -(_dot(F_r, arm_r) + _dot(M_r, k["a_r"]))

    mg = vd.mass * vd.g
    mgl = mg * vd.wheelbase
    res = np.empty((n, vd.n_unknowns))
    res[:, 0:3] = force / mg
    res[:, 3:6] = moment / mgl
    res[:, 6] = steer_eq / mgl
    res[:, 7] = spin_eq / mgl
    res[:, 8] = k["front_gap"] / vd.wheelbase
    if vd.ideal:
        res[:, 9] = slip_f
        res[:, 10] = slip_r
    details = dict(
        kin=k, omega=omega, centre=centre, spin_f=spin_f, spin_r=spin_r,
        slip_f=slip_f, slip_r=slip_r, camber_f=gam_f, camber_r=gam_r, fy_f=fy_f, fy_r=fy_r,
        m_align_f=mal_f, m_twist_f=mtw_f, m_roll_f=mrr_f, m_align_r=mal_r, m_twist_r=mtw_r,
        m_roll_r=mrr_r, F_f=F_f, F_r=F_r, M_f=M_f, M_r=M_r, acc_f=acc_f, acc_r=acc_r,
        dHf=dHf, dHr=dHr, steer_parts=steer_parts, drive_torque=drive_torque,
        force_residual=force, moment_residual=moment,
    )
    return res, details


# --------------------------------------------------------------------------------------------
# Newton on many turns at once
# --------------------------------------------------------------------------------------------

def _initial_guess(vd: VehicleData, R, V, d, phi=None, bank=0.0, slips: bool = False):
    """First guess of the state of turns (R, V) (arrays (n,)), internal signs.

    The knife-edge roll with a thick-tyre correction (or the roll given), the static loads,
    and the centripetal force shared as the static loads. The steer is the path's turn
    between the contacts, L/R.

    With ``slips``, a closer start for Newton: each tyre's share of the centripetal force is
    taken in the road plane (of a banked road, too), and for a tyre law the slip that gives
    it at a camber equal to the roll relative to the road is found from the law's inverse.
    The rear slip is then the yaw offset; the front wheel's heading on the ground is the
    path's turn between the contacts plus the front slip less the rear's, reached by a steer
    δ with heading δ cos ε / cos φ (caster ε); the drive force also overcomes the lateral
    forces' components against the motion.
    """
    n = R.shape[0]
    x = np.zeros((n, vd.n_unknowns))
    knife_edge = np.arctan(V ** 2 / (vd.g * R))
    phi0 = knife_edge if phi is None else phi
    # thick-tyre correction of the knife-edge roll (docs/model.md limit check)
    total_com = (vd.m_f * vd.c_f + vd.m_r * vd.c_r) / vd.mass
    t = 0.5 * (vd.t_f + vd.t_r)
    h = total_com[2]
    if phi is None:
        phi0 = phi0 + np.arcsin(np.clip(t * np.sin(phi0) / (h - t), -1, 1))
    x[:, 1] = d * phi0
    x[:, 2] = d * vd.wheelbase / R
    w = vd.mass * vd.g
    x[:, 4] = w * total_com[0] / vd.wheelbase
    x[:, 5] = w - x[:, 4]
    if vd.ideal:
        # the centripetal force shared as the static loads
        x[:, IDX["fy_f"]] = d * x[:, 4] * V ** 2 / (vd.g * R)
        x[:, IDX["fy_r"]] = d * x[:, 5] * V ** 2 / (vd.g * R)
    else:
        x[:, 6] = vd.tyre_r.rolling_resistance * x[:, 5]
        x[:, 7] = -vd.tyre_f.rolling_resistance * x[:, 4]
    if not slips:
        return x
    slip_f = slip_r = 0.0
    # lateral over normal force in the road plane, as for a point mass on the banked road
    grip = d * np.tan(knife_edge - bank)
    if vd.ideal:
        x[:, IDX["fy_f"]] = grip * x[:, 4]
        x[:, IDX["fy_r"]] = grip * x[:, 5]
    else:
        camber = d * (phi0 - bank)
        slip_r = tl.lateral_slip(vd.tyre_r, grip * x[:, 5], camber, x[:, 5], x[:, 6])
        slip_f = tl.lateral_slip(vd.tyre_f, grip * x[:, 4], camber, x[:, 4], x[:, 7])
        x[:, 6] -= x[:, 7] - grip * (x[:, 5] * np.sin(slip_r) + x[:, 4] * np.sin(slip_f))
    x[:, 0] = slip_r
    heading = d * np.arctan(vd.wheelbase / R) + slip_f - slip_r
    x[:, 2] = np.arctan(np.tan(heading) * np.cos(phi0) / abs(vd.axis[2]))
    return x


@dataclass
class _Batch:
    x: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    details: dict | None = None     # evaluate's details at x, when asked for


def _map_details(fn, *trees):
    """``fn`` applied to the arrays of :func:`evaluate`'s details (dicts and contacts)."""
    first = trees[0]
    if isinstance(first, dict):
        return {k: _map_details(fn, *(t[k] for t in trees)) for k in first}
    if isinstance(first, tuple):
        return type(first)(*(_map_details(fn, *parts) for parts in zip(*trees)))
    return fn(*trees)


def _take_rows(tree, rows):
    """The rows ``rows`` (an index array or a slice) of every array of details ``tree``."""
    if isinstance(tree, np.ndarray):
        return tree[rows] if tree.ndim else tree
    if isinstance(tree, dict):
        return {k: _take_rows(v, rows) for k, v in tree.items()}
    if isinstance(tree, tuple):
        return type(tree)(*[_take_rows(v, rows) for v in tree])
    return tree


def _gather_details(dets, which, rows):
    """The details of each turn from the evaluation ``dets[which[i]]``, row ``rows[i]``."""
    if not which.size:
        return _take_rows(dets[0], rows)
    if which.size == 1 or (which == which[0]).all():
        take = rows
        if rows.size and rows[-1] - rows[0] == rows.size - 1 and np.all(rows[1:] > rows[:-1]):
            take = slice(rows[0], rows[-1] + 1)             # consecutive rows: views
        return _take_rows(dets[which[0]], take)
    sources = np.unique(which)
    parts = [np.nonzero(which == k)[0] for k in sources]
    back = np.argsort(np.concatenate(parts))

    def join(*arrays):
        if not np.ndim(arrays[0]):
            return arrays[0]
        return np.concatenate([a[rows[p]] for a, p in zip(arrays, parts)])[back]
    return _map_details(join, *(dets[k] for k in sources))


def _norms(r):
    """Euclidean norms of the rows of ``r`` (n, m): ``np.linalg.norm(r, axis=1)``'s sums."""
    return np.sqrt(np.add.reduce(r * r, axis=1))


def _solve_steps(J, r):
    """Newton steps ``-J⁻¹ r`` for a stack of Jacobians, each on its own.

    Least squares where a Jacobian is singular, so that a turn's step never depends on the other
    turns of the batch.
    """
    try:
        return np.linalg.solve(J, -r[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.stack([_solve_one(Ji, ri) for Ji, ri in zip(J, r)])


def _solve_one(J, r):
    try:
        return np.linalg.solve(J, -r)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(J, -r, rcond=None)[0]


def tyre_sides(vd: VehicleData, x, details):
    """Per tyre, front then rear: ``(name, params, load, F_x, slip, camber, F_y)``.

    Arrays over the batch, internal (left-positive) signs; ``x`` the states and ``details``
    those of :func:`evaluate`.
    """
    return (("front", vd.tyre_f, x[:, 4], x[:, 7], details["slip_f"], details["camber_f"],
             details["fy_f"]),
            ("rear", vd.tyre_r, x[:, 5], x[:, 6], details["slip_r"], details["camber_r"],
             details["fy_r"]))


def _peak_residual(vd: VehicleData, x, det, d, side):
    """Slip of tyre ``side`` (0 front, 1 rear) beyond its force peak [rad], into the turn."""
    out = np.empty(x.shape[0])
    for s_, (_, p, load, fx, slip, gam, _fy) in enumerate(tyre_sides(vd, x, det)):
        m = side == s_
        if m.any():
            peak = tl.peak_slip(p, d[m] * gam[m], np.maximum(load[m], 1e-9), fx[m])
            out[m] = d[m] * slip[m] - peak
    return out


def newton(vd: VehicleData, R, d, V=None, phi=None, x0=None, tol=1e-12, max_iter=40,
           bank=None, peak=None, broyden: bool = True, details: bool = False,
           slip_guess: bool = False) -> _Batch:
    """Solve many turns at once: damped Newton, with Broyden updates of the Jacobian or without.

    Exactly one of ``V`` (speed [m/s], arrays (n,)) or ``phi`` (into-turn roll [rad]) is given.
    With ``peak`` (an array (n,) of 0 for the front tyre, 1 for the rear) the speed is an
    unknown too, ``V`` is its first guess, and the extra equation puts that tyre's slip at its
    force peak: the solution is the grip limit, where the steady turns of the radius end in a
    fold. Near a fold Newton at a fixed speed is ill-conditioned; this augmented system is not.

    Jacobians are forward differences, all ``nu`` perturbed states of the turns in one batched
    evaluation together with the unperturbed ones: the first guess comes with its Jacobian.
    With ``broyden`` (the default, for maps) later iterations update it by Broyden's rank-one
    secant formula, which costs no extra evaluation; a turn whose Broyden step fails to reduce
    its residual gets a fresh finite-difference Jacobian and a backtracking line search instead.
    Without it every iteration has the Jacobian at its iterate (full Newton), in fewer
    iterations than Broyden's. A batched evaluation of a few turns costs about as much as one
    of a single turn, so every trial point is evaluated with its perturbations, and a full step
    that is accepted brings the next iteration's Jacobian with it; only a step cut back by the
    line search needs a Jacobian of its own. The single-turn calls (:func:`solve_turn` and its
    continuations) use full Newton.
    Every decision is taken turn by turn, so a turn's iterates do not depend on which other
    turns share the batch: a map split into chunks gives the same answers.

    With ``details`` the result also carries :func:`evaluate`'s details at the final states,
    taken from the evaluations Newton made, with no further evaluation. With ``slip_guess``
    (and no ``x0``) the first guess includes the tyres' slips (:func:`_initial_guess`): the
    single-turn calls and the maps' grid use it (the map in 0.21 s instead of 0.28 s, the same
    feasible turns and rolls within 2e-12 rad; its limit line, continued from the grid's last
    held turns, moves by up to 1.3e-3 at R = 5 m, inside the limit search's 2e-3).
    """
    free_speed = V is None
    R = np.asarray(R, dtype=float)
    d = np.asarray(d, dtype=float)
    bank = np.zeros(R.shape) if bank is None else np.broadcast_to(
        np.asarray(bank, dtype=float), R.shape)
    if free_speed:
        phi = np.asarray(phi, dtype=float)
        V = np.sqrt(vd.g * R * np.tan(np.abs(phi)))
        x = (_initial_guess(vd, R, V, d, phi=phi, bank=bank, slips=slip_guess) if x0 is None
             else x0.copy())
        z = x.copy()
        z[:, IDX["phi"]] = V                    # the speed takes the roll's slot
    else:
        V = np.asarray(V, dtype=float)
        x = (_initial_guess(vd, R, V, d, bank=bank, slips=slip_guess) if x0 is None
             else x0.copy())
        z = np.column_stack([x, V]) if peak is not None else x
    nx = vd.n_unknowns

    # variable scales for the difference steps
    w = vd.mass * vd.g
    scale = np.concatenate([[1.0, 1.0, 1.0, 1.0, w, w, w, w, w * vd.wheelbase],
                            [w] * (nx - N_UNKNOWNS), [10.0] * (peak is not None)])
    if free_speed:
        scale[IDX["phi"]] = 10.0
    h = 1e-7 * scale
    nu = scale.size
    attitude_scale = scale[:4]

    def unpack(zz, idx):
        """(x, V) of Newton variables ``zz`` of the turns ``idx``."""
        if peak is not None:
            return zz[:, :nx], zz[:, nx]
        if free_speed:
            xx = zz.copy()
            xx[:, IDX["phi"]] = d[idx] * phi[idx]
            return xx, zz[:, IDX["phi"]]
        return zz, V[idx]

    def F(zz, idx, copies=1):
        """Residuals and details of states ``zz`` for the turns ``idx`` (stacked ``copies``
        times)."""
        if copies > 1:
            idx = np.tile(idx, copies)
        xx, VV = unpack(zz, idx)
        r, det = evaluate(vd, xx, R[idx], VV, d[idx], bank[idx])
        if peak is None:
            return r, det
        return np.column_stack([r, _peak_residual(vd, xx, det, d[idx], peak[idx])]), det

    # the perturbations: copy j + 1 of a state adds h_j to its variable j; copy 0 is the state
    shifts = np.concatenate([np.zeros((1, nu)), np.diag(h)])[:, None, :]
    h_col = h[:, None, None]

    def fd_jacobian(zz, rr, idx):
        """Forward-difference Jacobians at ``zz``, whose residuals ``rr`` are known."""
        zp = (zz[None] + shifts[1:]).reshape(-1, nu)
        rp = F(zp, idx, copies=nu)[0].reshape(nu, idx.size, nu)
        return np.transpose((rp - rr[None]) / h_col, (1, 2, 0))

    def F_and_jacobian(zz, idx):
        """Residuals at ``zz``, their forward-difference Jacobians and the details of the
        unperturbed rows, in one batched evaluation."""
        zp = (zz[None] + shifts).reshape(-1, nu)
        rp, det = F(zp, idx, copies=nu + 1)
        rp = rp.reshape(nu + 1, idx.size, nu)
        return rp[0], np.transpose((rp[1:] - rp[0][None]) / h_col, (1, 2, 0)), det

    n = R.shape[0]
    iters = np.zeros(n, dtype=int)
    res, J, det = F_and_jacobian(z, np.arange(n))
    exact = np.ones(n, dtype=bool)        # J is the finite-difference Jacobian at z
    fresh = np.zeros(n, dtype=bool)       # needs a finite-difference Jacobian
    # where each turn's details are: evaluation (in dets) and row
    dets = [det] if details else None
    det_of, det_row = np.zeros(n, dtype=int), np.arange(n)
    norm = _norms(res)
    ok = np.all(np.isfinite(res), axis=1)
    best = norm.copy()                    # for the stall test
    since_best = np.zeros(n, dtype=int)
    for _ in range(max_iter):
        active = ok & (norm > tol)
        if not active.any():
            break
        idx = np.nonzero(active)[0]
        za, ra, na = z[idx], res[idx], norm[idx]
        stale = idx[fresh[idx] & ~exact[idx]]
        if stale.size:
            J[stale] = fd_jacobian(z[stale], res[stale], stale)
            exact[stale] = True
        fd = exact[idx]                   # this iteration's Jacobian is at the iterate
        step = _solve_steps(J[idx], ra)
        # limit the attitude part of the step to keep Newton in the physical basin: 0.2 rad,
        # and 2 m/s where the speed takes the roll's slot (its scale, 10 m/s, against 1 rad)
        ang = np.maximum.reduce(np.abs(step[:, :4]) / attitude_scale, axis=1)
        big = ang > 0.2
        if big.any():
            step[big] *= (0.2 / ang[big])[:, None]
        zt = za + step
        if broyden:
            rt, det = F(zt, idx)
        else:
            rt, Jt, det = F_and_jacobian(zt, idx)
        nt = _norms(rt)
        good = np.isfinite(nt) & (nt < na * (1 - 1e-4) + 1e-14)
        if details:
            dets.append(det)
            cand_of, cand_row = np.full(idx.size, len(dets) - 1), np.arange(idx.size)
        # backtracking only for steps from a fresh Jacobian; a failed Broyden step is retried
        # from a fresh Jacobian at the next iteration
        retry = np.nonzero(fd & ~good)[0]
        full_step = good.copy() if retry.size else good   # zt is the first trial
        t = np.ones(idx.size)
        for _ls in range(8):
            if retry.size == 0:
                break
            t[retry] *= 0.5
            zt[retry] = za[retry] + t[retry, None] * step[retry]
            rt[retry], det = F(zt[retry], idx[retry])
            nt[retry] = _norms(rt[retry])
            good[retry] = np.isfinite(nt[retry]) & (
                nt[retry] < na[retry] * (1 - 1e-4 * t[retry]) + 1e-14)
            if details:
                dets.append(det)
                cand_of[retry], cand_row[retry] = len(dets) - 1, np.arange(retry.size)
            retry = np.nonzero(fd & ~good)[0]
        finite = np.isfinite(nt)
        move = np.where(fd, finite, good)
        moved = move.all()
        if broyden:
            # Broyden's update of the Jacobian of every turn that moved
            s_ = zt - za
            y_ = rt - ra
            ss = np.einsum("ni,ni->n", s_, s_)
            upd = move & (ss > 0)
            corr = (y_ - np.einsum("nij,nj->ni", J[idx], s_)) / np.where(upd, ss, 1.0)[:, None]
            J[idx[upd]] += corr[upd][:, :, None] * s_[upd][:, None, :]
            exact[idx] &= ~move
            fresh[idx] = ~good
        else:
            # a full step brought the Jacobian at its point; any other turn needs one
            took = move & full_step
            if took.all():
                J[idx] = Jt
            else:
                J[idx[took]] = Jt[took]
            exact[idx] = took | (exact[idx] & ~move)
            fresh[idx] = True
        if details:
            det_of[idx[move]], det_row[idx[move]] = cand_of[move], cand_row[move]
        if moved:
            z[idx], res[idx], norm[idx] = zt, rt, nt
        else:
            z[idx] = np.where(move[:, None], zt, za)
            res[idx] = np.where(move[:, None], rt, ra)
            norm[idx] = np.where(move, nt, na)
        if not finite.all():
            ok[idx] &= ~(fd & ~finite)
        iters[idx] += 1
        # give up on turns that stall (no steady solution nearby): the best residual has not
        # halved in five iterations
        now = norm[idx]
        improved = now < 0.5 * best[idx]
        best[idx[improved]] = now[improved]
        since_best[idx] += 1
        since_best[idx[improved]] = 0
        ok[idx] &= ~((since_best[idx] > 4) & (now > 1e-6))
    x, Vout = unpack(z, np.arange(n))
    conv = ok & (norm <= max(tol * 100, 1e-9))
    return _Batch(np.column_stack([x, Vout]), norm, iters, conv,
                  _gather_details(dets, det_of, det_row) if details else None)


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------

STEERING_CLASSES = ("understeer", "neutral", "oversteer", "critical", "counter-steering")


@dataclass(frozen=True)
class SteadyResult:
    """One steady turn. Angles [rad], forces [N], torques [N·m], SI throughout.

    Angles, forces, slips and the steering torque are signed "into the turn". ``converged``
    and ``residual`` say whether the equilibrium holds; ``feasible`` whether the tyres are on the
    stable side of their force peak. ``warnings`` lists points outside the tyre data and the like.
    """

    bike: str
    radius: float
    speed: float
    turn: str
    roll: float
    steer: float
    kinematic_steer: float
    pitch: float
    yaw_offset: float
    slip_front: float
    slip_rear: float
    camber_front: float
    camber_rear: float
    normal_load_front: float
    normal_load_rear: float
    lateral_force_front: float
    lateral_force_rear: float
    longitudinal_force_front: float
    drive_force: float
    drive_torque: float
    steer_torque: float
    steer_torque_parts: dict
    yaw_rate: float
    lateral_accel: float
    com_radius: float
    com_speed: float
    steering_ratio: float
    steering_class: str
    converged: bool
    residual: float
    iterations: int
    feasible: bool
    limit: str | None = None
    max_feasible_speed: float | None = None
    warnings: tuple = ()
    bank: float = 0.0
    tyre_stiffness: float | None = None
    tyre_model: str = "magic-formula"
    roll_asked: float | None = None     #: the into-turn roll given instead of a speed [rad]
    rolling_resistance: str = "shifted-normal"   # the tyres' model ("front/rear" if they differ)
    bodies: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def ok(self) -> bool:
        """Converged and feasible."""
        return self.converged and self.feasible

    def message(self) -> str:
        """A sentence on why the turn is not held, or '' when it is."""
        if self.ok:
            return ""
        asked = (f"R = {self.radius:g} m with {math.degrees(self.roll_asked):g} deg of roll"
                 if self.roll_asked is not None else
                 f"R = {self.radius:g} m, V = {self.speed:g} m/s")
        if not self.converged and self.limit is None:
            return (f"no steady turn found at {asked} (Newton residual {self.residual:.2e})")
        where = (f"the largest feasible speed at R = {self.radius:g} m is "
                 f"{self.max_feasible_speed:.2f} m/s ({self.max_feasible_speed * 3.6:.1f} km/h)"
                 if self.max_feasible_speed else "no feasible speed was found at this radius")
        return f"no steady turn at {asked}: {self.limit}; {where}"


def steering_ratios(details, R, d):
    """Steering ratio ξ = R_O/R_C of every turn in a batch (Cossalter's convention).

    R_O is the kinematic (no-slip) radius at the same roll and steer: the distance from the rear
    contact to the intersection of the two wheels' lateral lines on the ground. It is negative
    when that point lies on the other side of the vehicle than the turn centre. Parallel lines
    (the critical case) give ξ = ∞. ``R`` and ``d`` are arrays (n,); returns ξ (n,).
    """
    k = details["kin"]
    pr, lr = k["rc"].point[:, :2], k["rc"].lateral[:, :2]
    pf, lf = k["fc"].point[:, :2], k["fc"].lateral[:, :2]
    # pr + a lr = pf + b lf, by Cramer's rule
    q = pf - pr
    det = lf[:, 0] * lr[:, 1] - lr[:, 0] * lf[:, 1]
    wb = np.hypot(q[:, 0], q[:, 1])
    parallel = (np.abs(det) < 1e-9 * np.maximum(wb, 1e-9) / R) | (np.abs(det) < 1e-14)
    a = (lf[:, 0] * q[:, 1] - q[:, 0] * lf[:, 1]) / np.where(parallel, 1.0, det)
    # a > 0: intersection to the left of the rear wheel; into-turn sign with d
    return np.where(parallel, np.inf, d * a / R)


def steering_class(xi: float) -> str:
    """Understeer, neutral, oversteer, counter-steering or critical, from ξ."""
    if math.isinf(xi):
        return "critical"
    if abs(xi - 1.0) < 1e-3:
        return "neutral"
    if xi < 0:
        return "counter-steering"
    return "oversteer" if xi > 1 else "understeer"


def _kinematic_steer(details, i) -> float:
    k = details["kin"]
    fr, ff = k["rc"].forward[i], k["fc"].forward[i]
    return math.atan2(fr[0] * ff[1] - fr[1] * ff[0], fr[0] * ff[0] + fr[1] * ff[1])


def _feasibility(vd: VehicleData, x, details, i, d):
    """Is each tyre on the stable side of its force peak? Returns (ok, limit text)."""
    roll = abs(float(x[i, IDX["phi"]]))
    if roll > limits.ROLL_MAX_RAD:
        return False, (f"the turn needs {math.degrees(roll):.1f} deg of roll, beyond the "
                       f"{math.degrees(limits.ROLL_MAX_RAD):g} deg the model accepts")
    worst = None
    for side, p, loads, fxs, slips, gammas, _fy in tyre_sides(vd, x, details):
        load, fx, slip, gamma = loads[i], fxs[i], slips[i], gammas[i]
        if load <= 0:
            return False, f"the {side} tyre lifts off the ground (normal load {load:.0f} N)"
        if vd.ideal:
            continue           # rolls without slip: any lateral force is held
        d0 = p.d4 * load / (1.0 + p.d7 * gamma ** 2)
        if abs(fx) >= d0:
            return False, f"the {side} tyre cannot transmit the longitudinal force {fx:.0f} N"
        sgn = d
        peak = float(tl.peak_slip(p, sgn * gamma, load, fx))
        if sgn * slip > peak:
            util = sgn * slip / peak if peak > 0 else math.inf
            if worst is None or util > worst[0]:
                worst = (util, f"the {side} tyre's lateral force is past its grip peak "
                         f"(slip {math.degrees(abs(slip)):.2f} deg beyond the peak at "
                         f"{math.degrees(peak):.2f} deg)")
    if worst:
        return False, worst[1]
    return True, None


def _result(bike: Bike, vd, x_full, res_norm, iters, conv, R, d, details, i, warnings=(),
            bank=0.0):
    x = x_full[:, :-1]
    V = x_full[i, -1]
    di = float(d[i])
    feasible, limit = (_feasibility(vd, x, details, i, di) if conv[i] else (False, None))
    warn = list(warnings)
    for side, p in (("front", vd.tyre_f), ("rear", vd.tyre_r)):
        slip = details[f"slip_{side[0]}"][i]
        if tl.outside_data(p, slip):
            warn.append(f"{side} slip {math.degrees(abs(slip)):.2f} deg is outside the tyre data "
                        f"(beyond lambda_max = {math.degrees(p.slip_max_rad):.2f} deg)")
    parts = {k_: float(di * v[i]) for k_, v in details["steer_parts"].items()}
    xi = float(steering_ratios(details, R, d)[i]) if conv[i] else math.nan
    cls = steering_class(xi) if conv[i] else "unknown"
    k = details["kin"]
    total_com = (vd.m_f * k["com_f"][i] + vd.m_r * k["com_r"][i]) / vd.mass
    com_radius = float(np.linalg.norm((total_com - details["centre"][i])[:2]))
    omega = float(details["omega"][i])
    bodies = dict(
        front=dict(mass=vd.m_f, com=k["com_f"][i], inertia=k["I_f"][i], spin=details["spin_f"][i],
                   spin_inertia=vd.Iw_f, spin_axis=k["a_f"][i]),
        rear=dict(mass=vd.m_r, com=k["com_r"][i], inertia=k["I_r"][i], spin=details["spin_r"][i],
                  spin_inertia=vd.Iw_r, spin_axis=k["a_r"][i]),
        contacts=dict(front=dict(point=k["fc"].point[i], force=details["F_f"][i],
                                 moment=details["M_f"][i], wheel_centre=k["c_fw"][i]),
                      rear=dict(point=k["rc"].point[i], force=details["F_r"][i],
                                moment=details["M_r"][i], wheel_centre=k["c_rw"][i])),
        centre=details["centre"][i], omega=omega, gravity=vd.g,
        steer_axis=k["axis_w"][i], steer_axis_point=k["axis_pt"][i],
    )
    return SteadyResult(
        bike=bike.name, radius=float(R[i]), speed=float(V), turn="left" if di > 0 else "right",
        roll=di * x[i, 1], steer=di * x[i, 2], kinematic_steer=di * _kinematic_steer(details, i),
        pitch=float(x[i, 3]), yaw_offset=di * x[i, 0],
        slip_front=float(di * details["slip_f"][i]), slip_rear=float(di * details["slip_r"][i]),
        camber_front=float(di * details["camber_f"][i]),
        camber_rear=float(di * details["camber_r"][i]),
        normal_load_front=float(x[i, 4]), normal_load_rear=float(x[i, 5]),
        lateral_force_front=float(di * details["fy_f"][i]),
        lateral_force_rear=float(di * details["fy_r"][i]),
        longitudinal_force_front=float(x[i, 7]), drive_force=float(x[i, 6]),
        drive_torque=float(details["drive_torque"][i]), steer_torque=float(di * x[i, 8]),
        steer_torque_parts=parts, yaw_rate=abs(omega), lateral_accel=float(V) ** 2 / float(R[i]),
        com_radius=com_radius, com_speed=abs(omega) * com_radius,
        steering_ratio=xi, steering_class=cls, converged=bool(conv[i]),
        residual=float(res_norm[i]), iterations=int(iters[i]), feasible=bool(feasible),
        limit=limit, warnings=tuple(warn), bank=float(bank),
        tyre_stiffness=vd.tyre_stiffness, bodies=bodies,
        tyre_model="ideal" if vd.ideal else "magic-formula",
        rolling_resistance=_rolling_model(vd),
    )


def _rolling_model(vd: VehicleData) -> str:
    f, r = vd.tyre_f.rolling_resistance_model, vd.tyre_r.rolling_resistance_model
    return f if f == r else f"{f}/{r}"


def _direction(turn: str) -> float:
    t = turn.lower()
    if t not in ("left", "right"):
        raise ValueError(f"turn must be 'left' or 'right', got {turn!r}")
    return 1.0 if t == "left" else -1.0


def solve_batch(bike: Bike, radius, speed=None, roll=None, turn="left", vd=None, bank=0.0,
                tyre_stiffness=None, broyden: bool = True, slip_guess: bool = False):
    """Solve many turns at once: arrays of radius [m] and speed [m/s] (or into-turn roll [rad]).

    Returns ``(batch, details, R, d, vd)``: Newton's result (``batch.x`` (n, unknowns + 1)
    with the speed last, its residual norms, iterations and convergence), :func:`evaluate`'s
    details at the solutions, the radii, the turn directions and the vehicle data, in
    internal signs. ``broyden`` and ``slip_guess`` as :func:`newton`'s. See
    :func:`solve_turn` for one turn.
    """
    vd = vd or VehicleData.from_bike(bike, tyre_stiffness)
    R = np.atleast_1d(np.asarray(radius, dtype=float))
    d = np.full(R.shape, _direction(turn))
    if speed is not None:
        V = np.broadcast_to(np.asarray(speed, dtype=float), R.shape).copy()
        b = newton(vd, R, d, V=V, bank=bank, broyden=broyden, details=True,
                   slip_guess=slip_guess)
    else:
        phi = np.broadcast_to(np.asarray(roll, dtype=float), R.shape).copy()
        b = newton(vd, R, d, phi=phi, bank=bank, broyden=broyden, details=True,
                   slip_guess=slip_guess)
    return b, b.details, R, d, vd


def _check_inputs(radius, speed, roll, bank):
    limits.check_radius(radius)
    if (speed is None) == (roll is None):
        raise ValueError("give exactly one of speed and roll")
    if speed is not None:
        limits.check_speed(speed)
    if roll is not None:
        limits.check_roll(roll)
    limits.check_bank(bank)


def solve_turn(bike: Bike, radius: float, speed: float | None = None, roll: float | None = None,
               turn: str = "left", find_limit: bool = True, bank: float = 0.0,
               tyre_stiffness: float | None = None) -> SteadyResult:
    """Solve one steady turn.

    Parameters
    ----------
    bike : Bike
        The model (:func:`cornering.load_bike`).
    radius : float
        Path radius of the rear contact point [m].
    speed : float, optional
        Speed of the rear contact point [m/s].
    roll : float, optional
        Roll angle into the turn [rad], instead of the speed (the speed is then solved for).
    turn : {"left", "right"}
        Direction of the turn.
    find_limit : bool
        When the turn is not held, search the largest feasible speed at this radius.
    bank : float
        Road inclination [rad], positive toward the turn centre: the road is a cone about the
        turn axis; roll and pitch stay relative to the vertical, cambers to the road normal.
    tyre_stiffness : float, optional
        Radial tyre stiffness [N/m] (the simulation's spring); None for rigid tyres.

    Returns
    -------
    SteadyResult
        Never a silent NaN: ``converged``, ``feasible``, ``limit`` and ``message()`` say why a
        turn is not held.
    """
    _check_inputs(radius, speed, roll, bank)
    if tyre_stiffness is not None:
        limits.check_tyre_stiffness(tyre_stiffness)
    b, det, R, d, vd = solve_batch(bike, radius, speed=speed, roll=roll, turn=turn, bank=bank,
                                   broyden=False, slip_guess=True,
                                   tyre_stiffness=tyre_stiffness)
    out = _result(bike, vd, b.x, b.residual, b.iterations, b.converged, R, d, det, 0, bank=bank)
    if not out.ok and speed is not None and not _beyond_grip(vd, radius, speed, bank):
        # the first guess can miss a turn that exists (strong load transfer at small radii):
        # follow the branch up from a slow, surely held turn
        x = _continue_to(vd, radius, speed, turn, bank)
        if x is not None:
            b = newton(vd, R, d, V=np.array([float(speed)]), x0=x, bank=bank, broyden=False,
                       details=True)
            out = _result(bike, vd, b.x, b.residual, b.iterations, b.converged, R, d,
                          b.details, 0, bank=bank)
    if not out.ok:
        limit = out.limit
        v_target = out.speed if speed is not None else math.sqrt(
            bike.gravity * radius * math.tan(roll))
        vmax, x_max = (_fastest_held(vd, radius, turn, v_target, 1e-3, bank) if find_limit
                       else (None, None))
        if limit is None:
            limit = _diagnose(vd, radius, turn, vmax, x_max, bank)
        out = replace(out, limit=limit, max_feasible_speed=vmax)
    if roll is not None:
        out = replace(out, roll_asked=float(roll))
    return out


def grip_coefficient(vd: VehicleData) -> float:
    """An upper bound on any tyre's in-road-plane force per unit normal load.

    With the friction ellipse the tyre's horizontal force is at most D0 + S_V, i.e.
    N·(d4/(1 + d7 γ²) + |d6| γ) (tyre.py), largest when F_x = 0; this is its maximum over camber
    0–90°, for the grippier tyre, with 0.1 % added for the sampling.
    """
    gam = np.linspace(0.0, 0.5 * np.pi, 4001)
    return 1.001 * max(float(np.max(p.d4 / (1.0 + p.d7 * gam ** 2) + abs(p.d6) * gam))
                       for p in (vd.tyre_f, vd.tyre_r))


def beyond_grip(vd: VehicleData, R, V, bank=0.0):
    """Turns that no tyre can hold, whatever the attitude: a cheap certificate, no solve.

    On a flat road the normal loads sum to m g and the CoM needs the horizontal force
    m (V/R)² R_G, with R_G at least R minus the largest distance ``reach`` from the rear contact
    to the CoM. No equilibrium exists when that force exceeds :func:`grip_coefficient` · m g.
    Banked roads and ideal tyres are not screened (all False).
    """
    R = np.asarray(R, dtype=float)
    if np.any(bank) or vd.ideal:
        return np.zeros(R.shape, dtype=bool)
    r_rear = vd.rho_r + vd.t_r
    reach = r_rear + max(float(np.linalg.norm(vd.c_r - vd.wc_r)),
                         float(np.linalg.norm(vd.c_f - vd.axis_point)
                               + np.linalg.norm(vd.axis_point - vd.wc_r)))
    omega2 = (np.asarray(V, dtype=float) / R) ** 2
    return omega2 * np.maximum(R - reach, 0.0) > grip_coefficient(vd) * vd.g


def _beyond_grip(vd, radius, speed, bank) -> bool:
    return bool(beyond_grip(vd, np.array([float(radius)]), np.array([float(speed)]), bank)[0])


def _continue_to(vd, radius, V, turn, bank=0.0, step=1.15):
    """State of the held turn at speed ``V``, reached by continuation in speed, or None.

    Starts from a slow turn (0.3·sqrt(g R)) and steps up by ``step`` with the previous turn as
    the first guess; None as soon as a step is not held.
    """
    v = min(0.3 * math.sqrt(vd.g * radius), V)
    ok, x, _ = _feasible_at(vd, radius, v, turn, bank=bank)
    while ok and v < V:
        v = min(v * step, V)
        ok, x, _ = _feasible_at(vd, radius, v, turn, x0=x, bank=bank)
    return x if ok else None


def _feasible_at(vd, radius, V, turn, x0=None, bank=0.0):
    R = np.array([float(radius)])
    d = np.array([_direction(turn)])
    b = newton(vd, R, d, V=np.array([float(V)]), x0=x0, bank=bank, broyden=False, details=True,
               slip_guess=True)
    if not b.converged[0]:
        return False, None, None
    ok, limit = _feasibility(vd, b.x[:, :-1], b.details, 0, float(d[0]))
    return ok, b.x[:, :-1], limit


def max_feasible_speed(bike: Bike, radius: float, turn: str = "left", v_hint: float = 30.0,
                       vd=None, rel_tol: float = 1e-3, bank: float = 0.0) -> float | None:
    """Largest speed [m/s] at which a steady turn of this radius is held, by continuation.

    Walks up from a slow, surely feasible speed with the previous solution as the initial guess,
    then bisects the last step. Returns None when not even the slowest speed is feasible.
    """
    vd = vd or VehicleData.from_bike(bike)
    return _fastest_held(vd, radius, turn, v_hint, rel_tol, bank)[0]


def _fastest_held(vd, radius, turn, v_hint, rel_tol, bank):
    """:func:`max_feasible_speed` and the state of that turn: ``(speed, x)``, or (None, None)."""
    v = min(0.3 * math.sqrt(vd.g * radius), v_hint)
    ok, x, _ = _feasible_at(vd, radius, v, turn, bank=bank)
    if not ok:
        return None, None
    lo, x_lo = v, x
    hi = None
    step = 1.15
    while hi is None:
        v_next = lo * step
        if v_next > 300:
            return lo, x_lo
        ok, x, _ = _feasible_at(vd, radius, v_next, turn, x0=x_lo, bank=bank)
        if ok:
            lo, x_lo = v_next, x
        else:
            hi = v_next
    while (hi - lo) > rel_tol * lo:
        mid = 0.5 * (lo + hi)
        ok, x, _ = _feasible_at(vd, radius, mid, turn, x0=x_lo, bank=bank)
        if ok:
            lo, x_lo = mid, x
        else:
            hi = mid
    return lo, x_lo


def _diagnose(vd, radius, turn, vmax, x, bank=0.0):
    """Name the limit when Newton found no solution.

    ``x`` is the turn at the largest feasible speed ``vmax`` (:func:`_fastest_held`).
    """
    if vmax is None:
        return "no steady turn exists even at low speed"
    R = np.array([float(radius)])
    d = np.array([_direction(turn)])
    _, det = evaluate(vd, x, R, np.array([vmax]), d, bank)
    roll = abs(float(x[0, IDX["phi"]]))
    utils = [(roll / limits.ROLL_MAX_RAD, "roll")]
    for side, p, load, fx, slip, gam, _fy in tyre_sides(vd, x, det):
        if vd.ideal:
            continue
        utils.append((abs(slip[0]) / float(tl.peak_slip(p, abs(gam[0]), load[0], fx[0])), side))
    static = (vd.m_f * vd.c_f[0] + vd.m_r * vd.c_r[0]) / vd.mass / vd.wheelbase
    for side, load, share in (("front", x[0, 4], static), ("rear", x[0, 5], 1.0 - static)):
        # lift-off: the load's fall from its static value, as a fraction of it
        utils.append((1.0 - load / (vd.mass * vd.g * share), f"{side} lift-off"))
    util, what = max(utils)
    if what == "roll":
        return (f"the roll reaches the {math.degrees(limits.ROLL_MAX_RAD):g} deg the model "
                f"accepts ({math.degrees(roll):.1f} deg at the largest held speed)")
    if what.endswith("lift-off"):
        side = what.split()[0]
        return f"the {side} tyre lifts off the ground as speed rises"
    return (f"the {what} tyre's lateral grip is exhausted (the {what} slip reaches its force "
            f"peak first as speed rises)")
