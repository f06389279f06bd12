"""The car model: hardpoints, rates and masses from a ``cornering-car/1`` file.

A car file (``models/cars/*.yaml``) keeps the hardpoints as the seed prints them: millimetres,
ADAMS/Car global axes (x rearward, y to the driver's right, z up), left side. Loading converts
them to the harness's frame, SI:

* axes x forward, y left, z up: a half turn about z, ``(x, y, z)_harness = (-x, -y, z)_ADAMS``
  (a rotation, so no handedness changes); the origin stays ADAMS's;
* metres.

The left corner of each axle is read from the file; the right corner is its mirror image
(y → −y) and is built as a corner of its own, so that the kinematics solves it independently.

Masses are decoded from the seed's own relations (:meth:`Car.sprung_corner_mass`,
:meth:`Car.unsprung_corner_mass`); everything else the seed does not give is an assumption
named in the file. The file's ``inconsistencies`` list is kept verbatim for ``cornering show``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..common.registry import registry, resolve
from ..common.schema import ModelError, Reader, read_yaml

__all__ = ["Car", "Axle", "Corner", "load_car", "car_registry", "resolve_car", "known_cars",
           "SCHEMA", "GRAVITY", "SEED_NAMES", "with_points"]

SCHEMA = "cornering-car/1"
GRAVITY = 9.81  # m/s², as in the seed
DEG = math.pi / 180.0

#: Internal point name → (table, the seed's hardpoint name). Tables: ``suspension`` (157)/(158b),
#: ``anti_roll_bar``, ``steering`` (158).
SEED_NAMES = {
    "bc_axis": ("suspension", "hpl_BC_axis"),
    "bc_center": ("suspension", "hpl_BC_center"),
    "damper_inboard": ("suspension", "hpl_damper_inboard"),
    "damper_outboard": ("suspension", "hpl_damper_outboard"),
    "lca_front": ("suspension", "hpl_lca_front"),
    "lca_outer": ("suspension", "hpl_lca_outer"),
    "lca_rear": ("suspension", "hpl_lca_rear"),
    "prod_inboard": ("suspension", "hpl_prod_inboard"),
    "prod_outboard": ("suspension", "hpl_prod_outboard"),
    "ride_height": ("suspension", "hpl_ride_height"),
    "tierod_inner": ("suspension", "hpl_tirerod_inner"),
    "tierod_outer": ("suspension", "hpl_tierod_outer"),
    "uca_front": ("suspension", "hpl_uca_front"),
    "uca_outer": ("suspension", "hpl_uca_outer"),
    "uca_rear": ("suspension", "hpl_uca_rear"),
    "wheel_center": ("suspension", "hpl_wheel_center"),
    "camber_adj_orient": ("suspension", "hps_camber_adj_orient"),
    "arb_bend": ("anti_roll_bar", "hpl_arb_bend"),
    "drop_link": ("anti_roll_bar", "hpl_drop_link"),
    "leaf_link": ("anti_roll_bar", "hpl_leaf_link"),
    "arb_center": ("anti_roll_bar", "hps_arb_center"),
}
#: Steering table (158), front only.
STEERING_NAMES = ("hpl_rack_house_mount", "hpl_tierod_inner", "hps_intermediate_shaft_forward",
                  "hps_intermediate_shaft_rearward", "hps_pinion_pivot",
                  "hps_steering_wheel_center")
#: Points that must agree between tables [m].
COINCIDENCE_TOLERANCE = 1e-6
ADAMS_TO_HARNESS = np.diag([-1.0, -1.0, 1.0])
PART_NAMES = ("upright_and_wheel", "lca", "uca", "tie_rod", "pushrod", "bell_crank", "arb_arm",
              "drop_link")


def _frozen(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Corner:
    """One corner's geometry in the harness frame (x forward, y left, z up) [m], at design.

    Attributes
    ----------
    axle, side : str
        ``"front"``/``"rear"`` and ``"left"``/``"right"``.
    points : mapping of str to ndarray, shape (3,)
        Hardpoints by internal name (:data:`SEED_NAMES`) [m].
    spin_axis : ndarray, shape (3,)
        Unit spin axis at design, pointing outboard (static camber and toe applied).
    loaded_radius : float
        Wheel-centre height above the ground at design [m]: the rigid tyre's radius.
    ground_z : float
        Height of the ground plane in the harness frame [m].
    rack_axis : ndarray, shape (3,) or None
        Unit direction of positive rack travel (toward the car's left); None when not steered.
    pushrod_mount : str
        ``"lca"`` or ``"upright"``: the body carrying ``prod_outboard``.
    """

    axle: str
    side: str
    points: MappingProxyType
    spin_axis: np.ndarray
    loaded_radius: float
    ground_z: float
    rack_axis: np.ndarray | None
    pushrod_mount: str = "lca"

    @property
    def sign(self) -> float:
        """+1 for a left corner, −1 for a right one (the outboard direction is sign·y)."""
        return 1.0 if self.side == "left" else -1.0

    @property
    def steered(self) -> bool:
        """Whether a rack moves the tie rod's inner point."""
        return self.rack_axis is not None

    @property
    def label(self) -> str:
        """``"front left"`` and the like."""
        return f"{self.axle} {self.side}"

    def seed_name(self, point: str) -> str:
        """The seed's name of an internal point, e.g. ``hpl_lca_outer`` (``hpr_`` on the right)."""
        name = SEED_NAMES.get(point, ("", point))[1]
        if self.side == "right" and name.startswith("hpl_"):
            name = "hpr_" + name[4:]
        return name

    def mirrored(self) -> "Corner":
        """The mirror image through the car's centre plane (y → −y)."""
        m = np.array([1.0, -1.0, 1.0])
        pts = MappingProxyType({k: _frozen(v * m) for k, v in self.points.items()})
        return Corner(self.axle, "right" if self.side == "left" else "left", pts,
                      _frozen(self.spin_axis * m), self.loaded_radius, self.ground_z,
                      None if self.rack_axis is None else _frozen(self.rack_axis),
                      self.pushrod_mount)


@dataclass(frozen=True)
class Axle:
    """One axle: its two corners and its rates (SI).

    ``arb_roll_stiffness`` is the anti-roll bar's share of the axle's roll stiffness [N·m/rad];
    ``wheel_rate`` the seed's target wheel rate [N/m] (from ``ride_frequency``);
    ``motion_ratio_seed`` the seed's printed motion ratio (from the targets, not the geometry).
    """

    name: str
    left: Corner
    right: Corner
    static_camber: float
    static_toe: float
    rack_travel: float
    arb_roll_stiffness: float
    ride_frequency: float
    wheel_rate: float
    wheel_hop_frequency: float
    motion_ratio_seed: float

    @property
    def steered(self) -> bool:
        """Whether the axle has a steering rack."""
        return self.left.steered

    @property
    def track(self) -> float:
        """Distance between the wheel centres at design [m]."""
        return float(self.left.points["wheel_center"][1] - self.right.points["wheel_center"][1])

    def corner(self, side: str) -> Corner:
        """The ``"left"`` or ``"right"`` corner."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be left or right, got {side!r}")
        return self.left if side == "left" else self.right


@dataclass(frozen=True)
class Car:
    """A car: two axles, springs, tyres and the seed's printed values (SI inside).

    Masses are not stored: :meth:`sprung_corner_mass` and :meth:`unsprung_corner_mass` decode
    them from the seed's relations each time.
    """

    key: str
    name: str
    aliases: tuple
    source: str
    provenance: str
    front: Axle
    rear: Axle
    spring_rate: float               #: N/m, the same coilover spring front and rear
    spring_test: tuple               #: ((F1, F2) N, (l1, l2) m), the seed's spring test
    tyre_stiffness: float            #: N/m, vertical
    tyre_radius: float               #: m, unloaded (assumption)
    ground_z: float                  #: m, the ground plane's height in the harness frame
    ground_source: str               #: how ground_z was chosen
    cg_height: float                 #: m above the ground (assumption)
    front_brake_fraction: float
    brakes: str                      #: "outboard" or "inboard"
    drive: str                       #: "inboard" or "outboard"
    driver_included: bool
    part_masses: MappingProxyType
    seed_values: MappingProxyType    #: printed values, as read (units in the key names)
    inconsistencies: tuple
    gravity: float = GRAVITY
    assumptions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # For the steady turn (issue 15): the full car's dynamics data (assumptions in the file).
    sprung_inertia: tuple = (30.0, 110.0, 120.0)   #: kg·m², principal, about the sprung CoM
    wheel_mass: float = 6.5                        #: kg, rim and tyre (part of the unsprung)
    wheel_spin_inertia: float = 0.20               #: kg·m²
    wheel_transverse_inertia: float = 0.12         #: kg·m²
    rack_per_rev: float = 0.089                    #: m of rack travel per steering-wheel turn
    tyre_law: str = "fsae_mf61"                    #: the Magic Formula file (models/tyres)
    tyre_damping: float = 500.0                    #: N·s/m, vertical (simulation transients)

    def axle(self, name: str) -> Axle:
        """The ``"front"`` or ``"rear"`` axle."""
        if name not in ("front", "rear"):
            raise ValueError(f"axle must be front or rear, got {name!r}")
        return self.front if name == "front" else self.rear

    @property
    def axles(self) -> tuple:
        """(front, rear)."""
        return (self.front, self.rear)

    @property
    def wheelbase(self) -> float:
        """Distance between the front and rear wheel centres at design [m]."""
        return float(self.front.left.points["wheel_center"][0]
                     - self.rear.left.points["wheel_center"][0])

    def sprung_corner_mass(self, axle: str) -> float:
        """Sprung mass on one corner [kg] from the seed's K_wheel = 4π² f² m (139)."""
        a = self.axle(axle)
        return a.wheel_rate / (2.0 * math.pi * a.ride_frequency) ** 2

    def unsprung_corner_mass(self, axle: str) -> float:
        """Unsprung corner mass [kg] from the seed's f_hop = √((K_wheel + K_tyre)/m_u)/(2π) (147)."""
        a = self.axle(axle)
        return (a.wheel_rate + self.tyre_stiffness) / (2.0 * math.pi * a.wheel_hop_frequency) ** 2

    def static_corner_load(self, axle: str) -> float:
        """Static load of one tyre [N]: (sprung + unsprung corner mass)·g."""
        return (self.sprung_corner_mass(axle) + self.unsprung_corner_mass(axle)) * self.gravity


# --------------------------------------------------------------------------------------------
# Registry
# --------------------------------------------------------------------------------------------

def car_registry() -> dict:
    """Known cars: ``{stem: (display name, aliases, path)}`` from ``models/cars``."""
    return registry("cars")


def known_cars() -> list[str]:
    """Stems of the car model files."""
    return list(car_registry())


def resolve_car(name: str) -> Path:
    """The model file of a car by stem, name or alias; KeyError listing the known cars."""
    return resolve(name, "cars", "car")


def load_car(name_or_path) -> Car:
    """Load a car by name or alias (``"fs-upct"``), or from a ``cornering-car/1`` file path.

    Raises
    ------
    ModelError
        For a malformed file (file and key named), unknown keys included.
    KeyError
        For an unknown name (the known cars are listed).
    """
    p = Path(str(name_or_path))
    if p.suffix.lower() in (".yaml", ".yml") or p.exists():
        return load_car_file(p)
    return load_car_file(resolve_car(str(name_or_path)))


# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------

def _vec_mm(r: Reader, key: str) -> np.ndarray:
    v = r.raw(key)
    if (not isinstance(v, list) or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
            or not all(math.isfinite(float(x)) for x in v)):
        r.fail(key, f"must be a list of three finite numbers [x, y, z] in mm, got {v!r}")
    return np.array(v, dtype=float)


def _table(r: Reader, name: str, keys) -> dict:
    t = r.sub(name)
    out = {}
    for k in keys:
        if not t.has(k):
            t.fail(k, "missing hardpoint")
        out[k] = _vec_mm(t, k)
    return out


def _side_pair(r: Reader, key: str, **kw) -> dict:
    s = r.sub(key)
    return {"front": s.num("front", **kw), "rear": s.num("rear", **kw)}


def _seed_values(r: Reader) -> dict:
    """The printed values as nested plain dicts of floats (units in the key names)."""
    def walk(rd: Reader) -> dict:
        out = {}
        for k, v in rd.data.items():
            if isinstance(v, dict):
                out[k] = walk(rd.sub(k))
            else:
                out[k] = rd.num(k)
        return out
    return walk(r)


def _freeze(d):
    if isinstance(d, dict):
        return MappingProxyType({k: _freeze(v) for k, v in d.items()})
    return d


def _spin_axis(camber: float, toe: float) -> np.ndarray:
    """Outboard unit spin axis of a left wheel: camber γ (top outboard +), toe-in δ (+)."""
    return np.array([math.cos(camber) * math.sin(toe), math.cos(camber) * math.cos(toe),
                     -math.sin(camber)])


def with_points(car: Car, axle: str, **points_mm) -> Car:
    """A copy of ``car`` with some left-side hardpoints of ``axle`` moved (ADAMS axes, mm).

    Keys are internal point names (:data:`SEED_NAMES`), values ``[x, y, z]`` in the seed's
    axes and units, as in the model file. For design studies and tests.
    """
    import dataclasses
    a = car.axle(axle)
    pts = dict(a.left.points)
    for k, v in points_mm.items():
        if k not in pts:
            raise KeyError(f"unknown point {k!r}; known points: {', '.join(pts)}")
        pts[k] = _frozen(ADAMS_TO_HARNESS @ (np.asarray(v, dtype=float) * 1e-3))
    left = dataclasses.replace(a.left, points=MappingProxyType(pts))
    new = dataclasses.replace(a, left=left, right=left.mirrored())
    return dataclasses.replace(car, **{axle: new})


def load_car_file(path) -> Car:
    """Load and check one ``cornering-car/1`` file (see the module docstring)."""
    path = Path(path)
    data = read_yaml(path)
    r = Reader(path, data)
    schema = r.text("schema")
    if schema != SCHEMA:
        r.fail("schema", f"unsupported schema {schema!r} (expected {SCHEMA!r})")
    name = r.text("name")
    aliases = tuple(r.strings("aliases"))
    provenance = r.text("provenance", "")

    hp = r.sub("hardpoints")
    hp.text("units", choices=("mm",))           # the only units and axes read so far
    hp.text("axes", choices=("adams",))
    raw_points = {}
    for axle in ("front", "rear"):
        ha = hp.sub(axle)
        tables = {}
        for table in ("suspension", "anti_roll_bar"):
            keys = [seed for t, seed in SEED_NAMES.values() if t == table]
            tables[table] = _table(ha, table, keys)
        if axle == "front":
            steer = _table(ha, "steering", STEERING_NAMES)
            a, b = steer["hpl_tierod_inner"], tables["suspension"]["hpl_tirerod_inner"]
            if np.abs(a - b).max() * 1e-3 > COINCIDENCE_TOLERANCE:
                ha.sub("steering").fail("hpl_tierod_inner", f"{a.tolist()} differs from "
                                        f"suspension.hpl_tirerod_inner {b.tolist()}: the tie "
                                        "rod's inner point must be one point")
            rack_dir = steer["hpl_tierod_inner"] - steer["hps_pinion_pivot"]
            if np.linalg.norm(rack_dir) < 1e-9:
                ha.sub("steering").fail("hps_pinion_pivot", "coincides with hpl_tierod_inner: "
                                        "no rack direction")
            tables["rack_dir"] = rack_dir / np.linalg.norm(rack_dir)
        raw_points[axle] = tables

    topo = r.sub("topology")
    pushrod_mount = topo.text("pushrod_mount", "lca", choices=("lca", "upright"))

    ax = r.sub("axles")
    axle_data = {}
    for axle in ("front", "rear"):
        a = ax.sub(axle)
        steered = a.flag("steered", axle == "front")
        if steered and "rack_dir" not in raw_points[axle]:
            a.fail("steered", "a steered axle needs a steering table under hardpoints")
        axle_data[axle] = dict(
            steered=steered,
            camber=a.num("static_camber_deg", 0.0, lo=-10.0, hi=10.0) * DEG,
            toe=a.num("static_toe_deg", 0.0, lo=-5.0, hi=5.0) * DEG,
            rack=(a.num("rack_travel_mm", positive=True, hi=200.0) * 1e-3 if steered else 0.0),
            arb=a.num("arb_roll_stiffness_Nm_per_deg", nonneg=True) / DEG,
            f_ride=a.num("ride_frequency_Hz", positive=True, hi=20.0),
            k_wheel=a.num("wheel_rate_N_per_mm", positive=True) * 1e3,
            f_hop=a.num("wheel_hop_Hz", positive=True, hi=100.0),
            mr=a.num("motion_ratio", positive=True, hi=5.0))
        if not steered:
            a.mark("rack_travel_mm")

    sp = r.sub("spring")
    spring_rate = sp.num("rate_N_per_mm", positive=True) * 1e3
    forces = sp.raw("test_force_N") or []
    lengths = sp.raw("test_length_mm") or []
    spring_test = (tuple(float(f) for f in forces), tuple(float(x) * 1e-3 for x in lengths))

    ty = r.sub("tyre")
    tyre_k = ty.num("vertical_stiffness_N_per_mm", positive=True) * 1e3
    tyre_r = ty.num("unloaded_radius_mm", positive=True, hi=600.0) * 1e-3
    tyre_law = ty.text("force_law", "fsae_mf61")
    tyre_damping = ty.num("vertical_damping_Ns_per_m", 500.0, nonneg=True)

    ve = r.sub("vehicle")
    cg = ve.num("cg_height_mm", positive=True, hi=2000.0) * 1e-3
    brake_frac = ve.num("front_brake_fraction", lo_incl=0.0, hi_incl=1.0)
    brakes = ve.text("brakes", "outboard", choices=("outboard", "inboard"))
    drive = ve.text("drive", "inboard", choices=("outboard", "inboard"))
    driver = ve.flag("driver_included_in_sprung_mass", True)
    inertia = ve.sub("sprung_inertia_kgm2", optional=True)
    sprung_inertia = ((inertia.num("xx", positive=True), inertia.num("yy", positive=True),
                       inertia.num("zz", positive=True)) if inertia is not None
                      else (30.0, 110.0, 120.0))
    if inertia is not None:
        inertia.finish()
        i1, i2, i3 = sprung_inertia
        if i1 > i2 + i3 or i2 > i1 + i3 or i3 > i1 + i2:
            ve.fail("sprung_inertia_kgm2", f"{sprung_inertia} breaks the triangle inequality")
    wheel_mass = ve.num("wheel_mass_kg", 6.5, positive=True, hi=50.0)
    wheel_is = ve.num("wheel_spin_inertia_kgm2", 0.20, positive=True, hi=5.0)
    wheel_it = ve.num("wheel_transverse_inertia_kgm2", 0.12, positive=True, hi=5.0)
    if wheel_is > 2 * wheel_it:
        ve.fail("wheel_spin_inertia_kgm2", f"{wheel_is:g} is more than twice the transverse "
                f"inertia {wheel_it:g}: no rigid wheel has that")
    rack_per_rev = ve.num("rack_per_rev_mm", 89.0, positive=True, hi=500.0) * 1e-3
    pm = ve.sub("part_masses_kg")
    parts = {k: pm.num(k, positive=True) for k in PART_NAMES}

    seed_values = _seed_values(r.sub("seed_values")) if r.has("seed_values") else {}
    incons = tuple(r.strings("inconsistencies"))

    # ---- build the axles -----------------------------------------------------------------
    def corner(axle: str, ground_z: float) -> Corner:
        t = raw_points[axle]
        pts = {k: _frozen(ADAMS_TO_HARNESS @ (t[table][seed] * 1e-3))
               for k, (table, seed) in SEED_NAMES.items()}
        rack = (_frozen(ADAMS_TO_HARNESS @ t["rack_dir"]) if axle_data[axle]["steered"]
                else None)
        d = axle_data[axle]
        wc = pts["wheel_center"]
        radius = float(wc[2] - ground_z)
        if radius <= 0.05:
            where = "tyre.ground_z_mm" if ground_from_file else "tyre.unloaded_radius_mm"
            raise ModelError(path, where, f"puts the ground {ground_z * 1e3:.1f} mm high, "
                             f"less than 50 mm below the {axle} wheel centre "
                             f"(z = {wc[2] * 1e3:.1f} mm)")
        return Corner(axle, "left", MappingProxyType(pts), _frozen(_spin_axis(d["camber"],
                                                                                d["toe"])),
                      radius, ground_z, rack, pushrod_mount)

    # The ground: given, or the wheel-centre height less the static loaded radius, averaged over
    # the axles (the sprung and unsprung masses follow from the seed's relations).
    def corner_mass(axle):
        d = axle_data[axle]
        m_s = d["k_wheel"] / (2 * math.pi * d["f_ride"]) ** 2
        m_u = (d["k_wheel"] + tyre_k) / (2 * math.pi * d["f_hop"]) ** 2
        return m_s + m_u

    ground_from_file = ty.has("ground_z_mm")
    if ground_from_file:
        ground_z = ty.num("ground_z_mm") * 1e-3
        ground_source = "given in the model file (tyre.ground_z_mm)"
    else:
        zs = []
        for axle in ("front", "rear"):
            wc_z = raw_points[axle]["suspension"]["hpl_wheel_center"][2] * 1e-3
            zs.append(wc_z - (tyre_r - corner_mass(axle) * GRAVITY / tyre_k))
        ground_z = float(np.mean(zs))
        ground_source = (f"wheel-centre height less the static loaded radius of the assumed "
                         f"{tyre_r * 2e3 / 25.4:.1f} in tyre ({tyre_r * 1e3:.1f} mm less the "
                         f"static deflection), mean of the axles "
                         f"({zs[0] * 1e3:.2f} and {zs[1] * 1e3:.2f} mm)")
    axles = {}
    for axle in ("front", "rear"):
        left = corner(axle, ground_z)
        d = axle_data[axle]
        axles[axle] = Axle(axle, left, left.mirrored(), d["camber"], d["toe"], d["rack"], d["arb"],
                           d["f_ride"], d["k_wheel"], d["f_hop"], d["mr"])
    r.finish()

    assumptions = {
        "static camber and toe": "axles.*.static_camber_deg / static_toe_deg",
        "rack travel": "axles.front.rack_travel_mm",
        "tyre size and ground height": "tyre.unloaded_radius_mm (ground_z_mm)",
        "CoG height": "vehicle.cg_height_mm",
        "front brake fraction": "vehicle.front_brake_fraction",
        "brakes and drive": "vehicle.brakes, vehicle.drive",
        "driver in the sprung mass": "vehicle.driver_included_in_sprung_mass",
        "part masses and inertias (multibody only)": "vehicle.part_masses_kg",
        "pushrod on the lower wishbone": "topology.pushrod_mount",
        "tyre force law (Magic Formula set)": "tyre.force_law",
        "sprung inertia, wheel mass and inertias": "vehicle.sprung_inertia_kgm2, wheel_*",
        "steering rack per steering-wheel turn": "vehicle.rack_per_rev_mm",
    }
    car = Car(key=path.stem, name=name, aliases=aliases, source=str(path),
              provenance=provenance.strip(), front=axles["front"], rear=axles["rear"],
              spring_rate=spring_rate, spring_test=spring_test, tyre_stiffness=tyre_k,
              tyre_radius=tyre_r, ground_z=ground_z, ground_source=ground_source, cg_height=cg,
              front_brake_fraction=brake_frac, brakes=brakes, drive=drive,
              driver_included=driver, part_masses=MappingProxyType(parts),
              seed_values=_freeze(seed_values), inconsistencies=incons,
              assumptions=MappingProxyType(assumptions), sprung_inertia=sprung_inertia,
              wheel_mass=wheel_mass, wheel_spin_inertia=wheel_is,
              wheel_transverse_inertia=wheel_it, rack_per_rev=rack_per_rev,
              tyre_law=tyre_law, tyre_damping=tyre_damping)
    _check_geometry(car, path)
    return car


def _check_geometry(car: Car, path) -> None:
    """Degenerate hardpoints: coincident axis points, a point on its own pivot axis."""
    for axle in car.axles:
        c = axle.left
        p = c.points
        for a, b in (("lca_front", "lca_rear"), ("uca_front", "uca_rear"),
                     ("bc_center", "bc_axis"), ("arb_center", "arb_bend")):
            if np.linalg.norm(p[a] - p[b]) < 1e-6:
                raise ModelError(path, f"hardpoints.{axle.name}", f"{c.seed_name(a)} and "
                                 f"{c.seed_name(b)} coincide: they must define a pivot axis")
        for pivot, ends, points in (
                (("lca_front", "lca_rear"), "lower wishbone", ("lca_outer",)),
                (("uca_front", "uca_rear"), "upper wishbone", ("uca_outer",)),
                (("bc_center", "bc_axis"), "bell crank", ("prod_inboard", "damper_outboard")),
                (("arb_center", "arb_bend"), "anti-roll bar", ("leaf_link",))):
            o, e = p[pivot[0]], p[pivot[1]] - p[pivot[0]]
            e = e / np.linalg.norm(e)
            for q in points:
                d = p[q] - o
                if np.linalg.norm(d - (d @ e) * e) < 1e-4:
                    raise ModelError(path, f"hardpoints.{axle.name}", f"{c.seed_name(q)} lies on "
                                     f"the {ends}'s pivot axis ({c.seed_name(pivot[0])} - "
                                     f"{c.seed_name(pivot[1])}): it cannot move")
        for a, b in (("lca_outer", "uca_outer"), ("lca_outer", "tierod_outer"),
                     ("uca_outer", "tierod_outer")):
            if np.linalg.norm(p[a] - p[b]) < 1e-3:
                raise ModelError(path, f"hardpoints.{axle.name}", f"{c.seed_name(a)} and "
                                 f"{c.seed_name(b)} are less than 1 mm apart: the upright is "
                                 "not located")


def with_ground(car: Car, ground_z: float, source: str = "") -> Car:
    """A copy of ``car`` with the ground plane at height ``ground_z`` [m] (harness frame).

    The rigid tyre's radius follows: each wheel-centre height above the new ground.
    """
    import dataclasses
    axles = {}
    for a in car.axles:
        radius = float(a.left.points["wheel_center"][2] - ground_z)
        if radius <= 0.05:
            raise ValueError(f"a ground at z = {ground_z * 1e3:.1f} mm leaves the {a.name} wheel "
                             f"centre less than 50 mm above it")
        left = dataclasses.replace(a.left, loaded_radius=radius, ground_z=float(ground_z))
        axles[a.name] = dataclasses.replace(a, left=left, right=left.mirrored())
    return dataclasses.replace(car, ground_z=float(ground_z),
                               ground_source=source or f"set to {ground_z * 1e3:.1f} mm", **axles)


__all__ += ["with_ground"]
