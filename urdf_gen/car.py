"""URDF of one axle of a car (both corners), built from :mod:`cornering.car.model`.

A URDF is a tree, and a double wishbone is a set of closed loops. The tree holds one path
through each loop; the multibody simulation closes the rest with point-to-point constraints
(:attr:`AxleLayout.closures`). Per corner (suffix ``_left`` / ``_right``):

==================  ==================  =======================  ============================
link                joint (type)        parent                   closed by a constraint to
==================  ==================  =======================  ============================
``lca``             revolute            chassis                  -
``upright``         spherical           ``lca`` at lca_outer     ``uca`` at uca_outer
``uca``             revolute            chassis                  (the upright)
``tie_rod``         spherical           ``rack`` / chassis       ``upright`` at tierod_outer
``bell_crank``      revolute            chassis                  -
``pushrod``         spherical           ``lca`` / ``upright``    ``bell_crank`` at prod_inboard
``drop_link``       spherical           ``bell_crank``           ``arb_arm`` at leaf_link
``arb_arm``         revolute            chassis                  (the drop link)
``pad_z``           prismatic (z)       chassis                  -
``pad_x``           prismatic (x)       ``pad_z``                -
``pad_y``           prismatic (y)       ``pad_x``                ``upright`` at wheel_center
==================  ==================  =======================  ============================

The pad is the test rig's actuator: a vertical slider (driven) carrying a free horizontal
carriage pinned to the wheel centre, so it sets the wheel centre's height and nothing else,
as the solver's driver constraint does. A steered axle has a ``rack`` link on a prismatic joint
(driven) carrying both tie rods.

Every link frame is axis-aligned with the harness frame (x forward, y left, z up) at zero joint
positions and sits at the joint that carries it; :attr:`AxleLayout.frames` gives each frame's
origin, so that a point of a link is ``origin + R·(point − origin_at_design)``. Masses are the
model's ``part_masses_kg`` (round numbers: the quasi-static drive makes them irrelevant to the
poses); inertias are isotropic, of a sphere of the part's size, so that no tensor is near the
triangle inequality's edge. There are no collision shapes.

This module depends on :mod:`cornering.car.model` only; it never imports pybullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from cornering.car.model import Car, Corner

__all__ = ["AxleLayout", "Closure", "axle_urdf", "write_axle_urdf", "SIDES"]

SIDES = ("left", "right")
#: Masses of the rig's parts [kg] (pads and rack): light, so that they follow the drive.
PAD_MASS = 0.2
RACK_MASS = 0.5
CHASSIS_MASS = 1.0
JOINT_LIMIT = 1.0e4


@dataclass(frozen=True)
class Closure:
    """A loop closed by a point-to-point constraint: ``point_a`` of ``link_a`` is ``point_b``
    of ``link_b`` (harness-frame positions at design, both equal to ``where``) [m]."""

    name: str
    link_a: str
    link_b: str
    where: tuple
    hardpoint: str      #: the seed's name of the joint point (for messages)


@dataclass(frozen=True)
class AxleLayout:
    """What the simulation needs besides the URDF text: frames, closures, driven joints."""

    axle: str
    frames: dict            #: link name → its frame's origin at design (harness frame) [m]
    coms: dict              #: link name → its centre of mass at design [m]
    closures: tuple         #: Closure objects
    pads: dict              #: side → name of the driven vertical pad joint
    rack: str | None        #: name of the driven rack joint (steered axle) or None
    revolute: dict          #: (side, part) → revolute joint name (lca, uca, bell_crank, arb_arm)
    sign: dict              #: side → +1 / −1 (σ of the corner)


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _sphere_inertia(mass: float, size: float) -> float:
    return 0.4 * mass * (0.5 * size) ** 2


def _link(name: str, mass: float, com_rel, size: float, segments=()) -> str:
    """A link with the isotropic inertia of a sphere of ``size`` (at least 2 cm)."""
    return _link_full(name, mass, com_rel, _sphere_inertia(mass, max(size, 0.02)), segments)


def _joint(name, kind, parent, child, xyz, axis=None, limit=None) -> str:
    out = [f"  <joint name={quoteattr(name)} type={quoteattr(kind)}>",
           f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
           f'    <origin xyz="{_vec(xyz)}" rpy="0 0 0"/>']
    if axis is not None:
        out.append(f'    <axis xyz="{_vec(axis)}"/>')
    if limit is not None:
        out.append(f'    <limit lower="{_num(-limit)}" upper="{_num(limit)}" '
                   f'effort="{_num(JOINT_LIMIT)}" velocity="{_num(JOINT_LIMIT)}"/>')
    out.append("  </joint>\n")
    return "\n".join(out)


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def axle_urdf(car: Car, axle: str) -> tuple[str, AxleLayout]:
    """The URDF text of one axle and its :class:`AxleLayout`."""
    ax = car.axle(axle)
    pm = car.part_masses
    links, joints = [], []
    frames, coms = {"chassis": np.zeros(3)}, {"chassis": np.zeros(3)}
    closures, pads, revolute, sign = [], {}, {}, {}

    def add_link(name, origin, com, mass, size, segments=()):
        frames[name] = np.asarray(origin, dtype=float)
        coms[name] = np.asarray(com, dtype=float)
        rel = [(np.asarray(a) - origin, np.asarray(b) - origin, r) for a, b, r in segments]
        links.append(_link(name, mass, coms[name] - frames[name], size, rel))

    def add_joint(name, kind, parent, child, axis=None, limit=None):
        joints.append(_joint(name, kind, parent, child, frames[child] - frames[parent], axis,
                             limit))

    links.append(_link("chassis", CHASSIS_MASS, (0, 0, 0), 0.5))
    parent_tie = "chassis"
    rack = None
    if ax.steered:
        rack = "rack"
        e = np.array(ax.left.rack_axis, dtype=float)
        add_link("rack", (0.0, 0.0, 0.0), ax.left.points["tierod_inner"] * np.array([1, 0, 1]),
                 RACK_MASS, 0.4)
        add_joint("rack", "prismatic", "chassis", "rack", e, 0.2)
        parent_tie = "rack"
    for side in SIDES:
        c: Corner = ax.corner(side)
        p = {k: np.array(v, dtype=float) for k, v in c.points.items()}
        sfx = f"_{side}"
        sign[side] = c.sign
        wc = p["wheel_center"]
        # wishbones
        add_link("lca" + sfx, p["lca_front"], (p["lca_front"] + p["lca_rear"] + p["lca_outer"]) / 3,
                 pm["lca"], 0.4, [(p["lca_front"], p["lca_outer"], 0.01),
                                  (p["lca_rear"], p["lca_outer"], 0.01)])
        add_joint("lca" + sfx, "revolute", "chassis", "lca" + sfx,
                  _unit(p["lca_rear"] - p["lca_front"]), math.pi / 2)
        add_link("uca" + sfx, p["uca_front"], (p["uca_front"] + p["uca_rear"] + p["uca_outer"]) / 3,
                 pm["uca"], 0.4, [(p["uca_front"], p["uca_outer"], 0.01),
                                  (p["uca_rear"], p["uca_outer"], 0.01)])
        add_joint("uca" + sfx, "revolute", "chassis", "uca" + sfx,
                  _unit(p["uca_rear"] - p["uca_front"]), math.pi / 2)
        # upright (with the wheel), on the lower ball joint
        add_link("upright" + sfx, p["lca_outer"], wc, pm["upright_and_wheel"], 0.45,
                 [(p["lca_outer"], p["uca_outer"], 0.015), (p["lca_outer"], p["tierod_outer"], 0.01),
                  (wc - c.spin_axis * 0.1, wc + c.spin_axis * 0.1, c.loaded_radius)])
        add_joint("upright" + sfx, "spherical", "lca" + sfx, "upright" + sfx, (1, 0, 0))
        closures.append(Closure("uca" + sfx, "uca" + sfx, "upright" + sfx,
                                tuple(p["uca_outer"]), c.seed_name("uca_outer")))
        # tie rod (toe link)
        add_link("tie_rod" + sfx, p["tierod_inner"], 0.5 * (p["tierod_inner"] + p["tierod_outer"]),
                 pm["tie_rod"], np.linalg.norm(p["tierod_outer"] - p["tierod_inner"]),
                 [(p["tierod_inner"], p["tierod_outer"], 0.008)])
        add_joint("tie_rod" + sfx, "spherical", parent_tie, "tie_rod" + sfx, (1, 0, 0))
        closures.append(Closure("tie_rod" + sfx, "tie_rod" + sfx, "upright" + sfx,
                                tuple(p["tierod_outer"]), c.seed_name("tierod_outer")))
        # bell crank, pushrod, coilover points
        add_link("bell_crank" + sfx, p["bc_center"],
                 (p["bc_center"] + p["prod_inboard"] + p["damper_outboard"]) / 3, pm["bell_crank"],
                 0.15, [(p["bc_center"], p["prod_inboard"], 0.01),
                        (p["bc_center"], p["damper_outboard"], 0.01)])
        add_joint("bell_crank" + sfx, "revolute", "chassis", "bell_crank" + sfx,
                  _unit(p["bc_axis"] - p["bc_center"]), math.pi)
        carrier = "lca" + sfx if c.pushrod_mount == "lca" else "upright" + sfx
        add_link("pushrod" + sfx, p["prod_outboard"], 0.5 * (p["prod_outboard"] + p["prod_inboard"]),
                 pm["pushrod"], np.linalg.norm(p["prod_inboard"] - p["prod_outboard"]),
                 [(p["prod_outboard"], p["prod_inboard"], 0.008)])
        add_joint("pushrod" + sfx, "spherical", carrier, "pushrod" + sfx, (1, 0, 0))
        closures.append(Closure("pushrod" + sfx, "pushrod" + sfx, "bell_crank" + sfx,
                                tuple(p["prod_inboard"]), c.seed_name("prod_inboard")))
        # anti-roll bar arm and drop link
        add_link("arb_arm" + sfx, p["arb_bend"], 0.5 * (p["arb_bend"] + p["leaf_link"]),
                 pm["arb_arm"], 0.1, [(p["arb_bend"], p["leaf_link"], 0.008)])
        add_joint("arb_arm" + sfx, "revolute", "chassis", "arb_arm" + sfx,
                  _unit(p["arb_bend"] - p["arb_center"]), math.pi)
        add_link("drop_link" + sfx, p["drop_link"], 0.5 * (p["drop_link"] + p["leaf_link"]),
                 pm["drop_link"], np.linalg.norm(p["drop_link"] - p["leaf_link"]),
                 [(p["drop_link"], p["leaf_link"], 0.006)])
        add_joint("drop_link" + sfx, "spherical", "bell_crank" + sfx, "drop_link" + sfx,
                  (1, 0, 0))
        closures.append(Closure("drop_link" + sfx, "drop_link" + sfx, "arb_arm" + sfx,
                                tuple(p["leaf_link"]), c.seed_name("leaf_link")))
        # the pad: vertical slider (driven), free x and y carriage, pinned to the wheel centre
        for axis_name, parent, axis in (("pad_z", "chassis", (0, 0, 1)),
                                        ("pad_x", "pad_z" + sfx, (1, 0, 0)),
                                        ("pad_y", "pad_x" + sfx, (0, 1, 0))):
            add_link(axis_name + sfx, wc, wc, PAD_MASS, 0.05)
            add_joint(axis_name + sfx, "prismatic", parent, axis_name + sfx, axis, 0.5)
        closures.append(Closure("pad" + sfx, "pad_y" + sfx, "upright" + sfx, tuple(wc),
                                c.seed_name("wheel_center")))
        pads[side] = "pad_z" + sfx
        for part in ("lca", "uca", "bell_crank", "arb_arm"):
            revolute[(side, part)] = part + sfx
    text = (f'<?xml version="1.0"?>\n<!-- {car.name}, {axle} axle: generated by urdf_gen.car -->\n'
            f'<robot name={quoteattr(f"{car.key}_{axle}")}>\n' + "".join(links) + "".join(joints)
            + "</robot>\n")
    layout = AxleLayout(axle, frames, coms, tuple(closures), pads, rack, revolute, sign)
    return text, layout


def write_axle_urdf(car: Car, axle: str, path) -> AxleLayout:
    """Write one axle's URDF to ``path`` (whole or not at all); returns its layout."""
    from cornering.common.report import atomic_write_text
    text, layout = axle_urdf(car, axle)
    atomic_write_text(path, text)
    return layout


# --------------------------------------------------------------------------------------------
# The full car (issue 15): a floating chassis with both axles, wheels and no test-rig pads
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CarLayout:
    """What the full car's simulation needs besides the URDF text (names, frames, closures).

    ``frames``/``coms`` as :class:`AxleLayout`; ``wheels[(axle, side)]`` the wheel joint's name;
    ``arb[(axle, side)]`` the bar arm's joint; ``bell_crank[(axle, side)]`` its link;
    ``rack`` the rack joint; ``closures`` the loops closed by point-to-point constraints.
    """

    frames: dict
    coms: dict
    closures: tuple
    wheels: dict
    arb: dict
    bell_crank: dict
    uprights: dict
    rack: str
    sign: dict


def _inertia_tensor(It: float, Is: float, axis) -> np.ndarray:
    a = _unit(axis)
    return It * np.eye(3) + (Is - It) * np.outer(a, a)


def _link_full(name: str, mass: float, com_rel, inertia, segments=()) -> str:
    vis = ""
    for p0, p1, radius in segments:
        p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
        d = p1 - p0
        length = float(np.linalg.norm(d))
        if length < 1e-6:
            continue
        u = d / length
        pitch = math.acos(max(-1.0, min(1.0, u[2])))
        yaw = math.atan2(u[1], u[0])
        vis += (f"    <visual><origin xyz=\"{_vec(0.5 * (p0 + p1))}\" rpy=\"0 {_num(pitch)} "
                f"{_num(yaw)}\"/><geometry><cylinder radius=\"{_num(radius)}\" "
                f"length=\"{_num(length)}\"/></geometry></visual>\n")
    tensor = np.asarray(inertia, dtype=float)
    if tensor.ndim == 0:
        tensor = float(tensor) * np.eye(3)
    return (f"  <link name={quoteattr(name)}>\n"
            f"    <inertial><origin xyz=\"{_vec(com_rel)}\" rpy=\"0 0 0\"/>"
            f"<mass value=\"{_num(mass)}\"/><inertia ixx=\"{_num(tensor[0, 0])}\" "
            f"ixy=\"{_num(tensor[0, 1])}\" ixz=\"{_num(tensor[0, 2])}\" "
            f"iyy=\"{_num(tensor[1, 1])}\" iyz=\"{_num(tensor[1, 2])}\" "
            f"izz=\"{_num(tensor[2, 2])}\"/></inertial>\n{vis}  </link>\n")


def car_urdf(car: Car, vm=None) -> tuple[str, CarLayout]:
    """The URDF text of the whole car (floating chassis, both axles, wheels) and its layout.

    Masses, centres of mass and inertias are :class:`cornering.car.vehicle.Vehicle`'s, the ones
    the steady-state solver uses: the sprung body is the base link (its inertia about its centre
    of mass, harness axes), the rack, and per corner the wishbones, upright, tie rod, bell crank,
    pushrod, bar arm, drop link (isotropic inertias of :func:`cornering.car.vehicle.sphere_inertia`)
    and the wheel on a continuous joint about its spin axis. The loops are closed by the
    simulation with point-to-point constraints (:attr:`CarLayout.closures`), as in
    :func:`axle_urdf`.
    """
    from cornering.car.vehicle import PART_SIZES, RACK_MASS, sphere_inertia, vehicle
    vm = vm or vehicle(car)
    links, joints = [], []
    frames, coms = {"chassis": np.zeros(3)}, {"chassis": np.asarray(vm.sprung_com, dtype=float)}
    closures, wheels, arb, bcs, ups, sign = [], {}, {}, {}, {}, {}

    def add_link(name, origin, com, mass, inertia, segments=()):
        frames[name] = np.asarray(origin, dtype=float)
        coms[name] = np.asarray(com, dtype=float)
        rel = [(np.asarray(a) - origin, np.asarray(b) - origin, r) for a, b, r in segments]
        links.append(_link_full(name, mass, coms[name] - frames[name], inertia, rel))

    def add_joint(name, kind, parent, child, axis=None, limit=None):
        joints.append(_joint(name, kind, parent, child, frames[child] - frames[parent], axis,
                             limit))

    links.append(_link_full("chassis", vm.sprung_mass, vm.sprung_com, vm.sprung_inertia))
    e = np.array(car.front.left.rack_axis, dtype=float)
    rack_com = car.front.left.points["tierod_inner"] * np.array([1, 0, 1])
    add_link("rack", (0.0, 0.0, 0.0), rack_com, RACK_MASS, sphere_inertia(RACK_MASS, 0.4))
    add_joint("rack", "prismatic", "chassis", "rack", e, 0.2)
    for axle in ("front", "rear"):
        ax = car.axle(axle)
        pm, pi = vm.part_mass[axle], vm.part_inertia[axle]
        for side in SIDES:
            c: Corner = ax.corner(side)
            p = {k: np.array(v, dtype=float) for k, v in c.points.items()}
            sfx = f"_{axle}_{side}"
            sign[(axle, side)] = c.sign
            wc = p["wheel_center"]
            add_link("lca" + sfx, p["lca_front"],
                     (p["lca_front"] + p["lca_rear"] + p["lca_outer"]) / 3, pm["lca"], pi["lca"],
                     [(p["lca_front"], p["lca_outer"], 0.01),
                      (p["lca_rear"], p["lca_outer"], 0.01)])
            add_joint("lca" + sfx, "revolute", "chassis", "lca" + sfx,
                      _unit(p["lca_rear"] - p["lca_front"]), math.pi / 2)
            add_link("uca" + sfx, p["uca_front"],
                     (p["uca_front"] + p["uca_rear"] + p["uca_outer"]) / 3, pm["uca"], pi["uca"],
                     [(p["uca_front"], p["uca_outer"], 0.01),
                      (p["uca_rear"], p["uca_outer"], 0.01)])
            add_joint("uca" + sfx, "revolute", "chassis", "uca" + sfx,
                      _unit(p["uca_rear"] - p["uca_front"]), math.pi / 2)
            add_link("upright" + sfx, p["lca_outer"], wc, pm["upright"], pi["upright"],
                     [(p["lca_outer"], p["uca_outer"], 0.015),
                      (p["lca_outer"], p["tierod_outer"], 0.01)])
            add_joint("upright" + sfx, "spherical", "lca" + sfx, "upright" + sfx, (1, 0, 0))
            closures.append(Closure("uca" + sfx, "uca" + sfx, "upright" + sfx,
                                    tuple(p["uca_outer"]), c.seed_name("uca_outer")))
            ups[(axle, side)] = "upright" + sfx
            aL = c.sign * np.asarray(c.spin_axis, dtype=float)
            add_link("wheel" + sfx, wc, wc, pm["wheel"],
                     _inertia_tensor(car.wheel_transverse_inertia, car.wheel_spin_inertia, aL),
                     [(wc - aL * 0.1, wc + aL * 0.1, c.loaded_radius)])
            add_joint("wheel" + sfx, "continuous", "upright" + sfx, "wheel" + sfx, aL)
            wheels[(axle, side)] = "wheel" + sfx
            tie_parent = "rack" if ax.steered else "chassis"
            L_t = np.linalg.norm(p["tierod_outer"] - p["tierod_inner"])
            add_link("tie_rod" + sfx, p["tierod_inner"],
                     0.5 * (p["tierod_inner"] + p["tierod_outer"]), pm["tie_rod"], sphere_inertia(pm["tie_rod"], L_t),
                     [(p["tierod_inner"], p["tierod_outer"], 0.008)])
            add_joint("tie_rod" + sfx, "spherical", tie_parent, "tie_rod" + sfx, (1, 0, 0))
            closures.append(Closure("tie_rod" + sfx, "tie_rod" + sfx, "upright" + sfx,
                                    tuple(p["tierod_outer"]), c.seed_name("tierod_outer")))
            add_link("bell_crank" + sfx, p["bc_center"],
                     (p["bc_center"] + p["prod_inboard"] + p["damper_outboard"]) / 3,
                     pm["bell_crank"], pi["bell_crank"],
                     [(p["bc_center"], p["prod_inboard"], 0.01),
                      (p["bc_center"], p["damper_outboard"], 0.01)])
            add_joint("bell_crank" + sfx, "revolute", "chassis", "bell_crank" + sfx,
                      _unit(p["bc_axis"] - p["bc_center"]), math.pi)
            bcs[(axle, side)] = "bell_crank" + sfx
            carrier = "lca" + sfx if c.pushrod_mount == "lca" else "upright" + sfx
            add_link("pushrod" + sfx, p["prod_outboard"],
                     0.5 * (p["prod_outboard"] + p["prod_inboard"]), pm["pushrod"],
                     pi["pushrod"], [(p["prod_outboard"], p["prod_inboard"], 0.008)])
            add_joint("pushrod" + sfx, "spherical", carrier, "pushrod" + sfx, (1, 0, 0))
            closures.append(Closure("pushrod" + sfx, "pushrod" + sfx, "bell_crank" + sfx,
                                    tuple(p["prod_inboard"]), c.seed_name("prod_inboard")))
            add_link("arb_arm" + sfx, p["arb_bend"], 0.5 * (p["arb_bend"] + p["leaf_link"]),
                     pm["arb_arm"], pi["arb_arm"], [(p["arb_bend"], p["leaf_link"], 0.008)])
            add_joint("arb_arm" + sfx, "revolute", "chassis", "arb_arm" + sfx,
                      _unit(p["arb_bend"] - p["arb_center"]), math.pi)
            arb[(axle, side)] = "arb_arm" + sfx
            add_link("drop_link" + sfx, p["drop_link"], 0.5 * (p["drop_link"] + p["leaf_link"]),
                     pm["drop_link"], pi["drop_link"], [(p["drop_link"], p["leaf_link"], 0.006)])
            add_joint("drop_link" + sfx, "spherical", "bell_crank" + sfx, "drop_link" + sfx,
                      (1, 0, 0))
            closures.append(Closure("drop_link" + sfx, "drop_link" + sfx, "arb_arm" + sfx,
                                    tuple(p["leaf_link"]), c.seed_name("leaf_link")))
    assert PART_SIZES  # the sizes are the vehicle's (its inertias are used above)
    text = (f'<?xml version="1.0"?>\n<!-- {car.name}, the whole car: generated by '
            'urdf_gen.car -->\n'
            f'<robot name={quoteattr(car.key)}>\n' + "".join(links) + "".join(joints)
            + "</robot>\n")
    layout = CarLayout(frames, coms, tuple(closures), wheels, arb, bcs, ups, "rack", sign)
    return text, layout


__all__ += ["CarLayout", "car_urdf"]
