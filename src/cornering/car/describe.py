"""The text of ``cornering show <car>``: the model, its assumptions, the seed's values and flaws.

Everything printed is computed here from the model (path 1 where kinematics is needed), so the
figures follow the model file: the seed's printed values against the model's, the hardpoint
motion ratios against the seed's, the facts found in the hardpoint tables, what the choice of
ground height does to the roll centres, and the file's list of the seed's inconsistencies.
"""

from __future__ import annotations

import math
import textwrap

import numpy as np

from .model import ADAMS_TO_HARNESS, Car, with_ground, with_points

__all__ = ["describe_car", "table_facts", "ground_study"]

DEG = 180.0 / math.pi


def _mm(v) -> str:
    return "(" + ", ".join(f"{x * 1e3:.2f}" for x in np.asarray(v)) + ")"


def _adams_mm(v) -> str:
    return _mm(ADAMS_TO_HARNESS @ np.asarray(v))


def table_facts(car: Car) -> list[str]:
    """Facts about the hardpoint tables, checked from the model (sentences)."""
    from .kinematics import corner_kinematics
    out = []
    wz = {a.name: a.left.points["wheel_center"][2] for a in car.axles}
    out.append(f"Wheel centres at z = {wz['front'] * 1e3:.1f} mm (front) and "
               f"{wz['rear'] * 1e3:.1f} mm (rear) above the ADAMS origin: with the ground at "
               f"z = 0 the tyres would be {2e3 * wz['front']:.0f} mm across "
               f"({2 * wz['front'] / 0.0254:.1f} in); Formula Student tyres are 16-20.5 in. "
               f"Ground used: z = {car.ground_z * 1e3:.1f} mm ({car.ground_source}).")
    for a in car.axles:
        p = a.left.points
        v = p["camber_adj_orient"] - p["wheel_center"]
        ang = math.degrees(math.atan2(-v[2], math.hypot(v[0], v[1])))
        out.append(f"{a.name}: hps_camber_adj_orient lies {ang:.1f} deg below the horizontal "
                   f"from the wheel centre, not on a spindle line (that would be {ang:.1f} deg "
                   f"of camber); static camber and toe are assumptions "
                   f"({a.static_camber * DEG:g} and {a.static_toe * DEG:g} deg).")
    r = car.rear.left.points
    k = corner_kinematics(car, "rear", "left", [0.025, -0.025])
    toe = k.outputs["toe"] * DEG
    flat = with_points(car, "rear", tierod_inner=_seed_mm(r["tierod_inner"], z=r["lca_front"][2]))
    toe_flat = corner_kinematics(flat, "rear", "left", 0.025).outputs["toe"][0] * DEG
    toe_flat = 0.0 if abs(toe_flat) < 5e-5 else toe_flat
    out.append(f"rear: the toe link's chassis point hpl_tirerod_inner is at z = "
               f"{r['tierod_inner'][2] * 1e3:.2f} mm, {(r['tierod_inner'][2] - r['lca_front'][2]) * 1e3:.1f} mm "
               f"above the lower wishbone's pivot line (z = {r['lca_front'][2] * 1e3:.2f} mm), while "
               f"its outer point is level with the lower ball joint (z = "
               f"{r['tierod_outer'][2] * 1e3:.2f} mm). Rear toe: {toe[0]:+.2f} deg at +25 mm "
               f"(bump) and {toe[1]:+.2f} deg at -25 mm (toe-in +). With the chassis point at "
               f"the pivot line's height the toe change at +25 mm would be {toe_flat:+.4f} deg: "
               "a slip in the table (26.0 for 9.69?) or a deliberate bump-steer; the seed does "
               "not say.")
    return out


def _seed_mm(harness_point, z=None):
    """A harness-frame point [m] back in the seed's ADAMS axes [mm], optionally at height z [m]."""
    p = np.array(harness_point, dtype=float)
    if z is not None:
        p[2] = z
    return list(ADAMS_TO_HARNESS @ p * 1e3)


def ground_study(car: Car) -> list[tuple[str, float, dict]]:
    """Roll-centre height at design for several ground choices: (label, ground z [m], {axle: m})."""
    from .sweeps import Sweep, solve_sweep
    wz = float(np.mean([a.left.points["wheel_center"][2] for a in car.axles]))
    defl = float(np.mean([car.static_corner_load(a) / car.tyre_stiffness
                          for a in ("front", "rear")]))
    choices = [("ground at the ADAMS origin (z = 0)", 0.0)]
    for inch in (16.0, 18.0, 20.5):
        choices.append((f"{inch:g} in tyre, static deflection {defl * 1e3:.1f} mm",
                        wz - (inch * 0.0254 / 2 - defl)))
    choices.append(("the model's ground", car.ground_z))
    out = []
    for label, g in choices:
        c = with_ground(car, g)
        rc = {a: float(solve_sweep(c, Sweep(a, "parallel", 0.01, 3)).axle["rc_height"][1])
              for a in ("front", "rear")}
        out.append((label, g, rc))
    return out


def describe_car(car: Car) -> str:
    """The full text of ``cornering show`` for a car."""
    from .kinematics import corner_kinematics
    from .rates import bar_stiffness, hardpoint_rates, seed_checks
    L = [f"{car.name} ({car.key}; {car.source})", ""]
    L += textwrap.wrap(car.provenance, 96)
    L += [""] + textwrap.wrap("Frame: hardpoints as printed (mm, ADAMS axes: x rearward, y "
                              "right, z up, left side); inside: x forward, y left, z up, SI (a "
                              "half turn about z). Right side = mirror image.", 96) + [""]
    L.append("Geometry at design")
    L += textwrap.wrap(f"wheelbase {car.wheelbase * 1e3:.1f} mm (wheel centres); ground z = "
                       f"{car.ground_z * 1e3:.2f} mm ({car.ground_source})", 96,
                       initial_indent="  ", subsequent_indent="    ")
    for a in car.axles:
        k = corner_kinematics(car, a.name, "left", 0.0)
        o = k.outputs
        L.append(f"  {a.name}: track {a.track * 1e3:.1f} mm, tyre radius "
                 f"{a.left.loaded_radius * 1e3:.1f} mm, caster {o['caster'][0] * DEG:.2f} deg, "
                 f"KPI {o['kpi'][0] * DEG:.2f} deg, scrub {o['scrub_radius'][0] * 1e3:.1f} mm, "
                 f"trail {o['trail'][0] * 1e3:.1f} mm, FVSA {o['fvsa_length'][0] * 1e3:.0f} mm"
                 + (f", rack +/-{a.rack_travel * 1e3:g} mm" if a.steered else ""))
    L += ["", "Masses decoded from the seed's relations"]
    for a in ("front", "rear"):
        L.append(f"  {a}: sprung corner {car.sprung_corner_mass(a):.2f} kg (K_wheel = 4 pi^2 f^2 "
                 f"m), unsprung corner {car.unsprung_corner_mass(a):.2f} kg (wheel-hop relation), "
                 f"static tyre load {car.static_corner_load(a):.0f} N")
    total = 2 * sum(car.sprung_corner_mass(a) + car.unsprung_corner_mass(a)
                    for a in ("front", "rear"))
    L.append(f"  total {total:.1f} kg (driver included: "
             f"{'yes' if car.driver_included else 'no'}, an assumption)")
    L += ["", "Steady turn (the full car's data, cornering.car.vehicle)"]
    try:
        from .vehicle import vehicle
        vm = vehicle(car)
        L.append(f"  sprung body {vm.sprung_mass:.1f} kg, CoG at x = {vm.sprung_com[0] * 1e3:.1f} mm, "
                 f"{car.cg_height * 1e3:.0f} mm above the ground; whole car {vm.total_mass:.1f} kg")
        for a in ("front", "rear"):
            L += textwrap.wrap(
                f"{a}: static tyre load {vm.static_load[a]:.1f} N, spring preload "
                f"{vm.spring_preload[a]:.1f} N, upright {vm.part_mass[a]['upright']:.2f} kg + "
                f"wheel {vm.part_mass[a]['wheel']:.1f} kg + parts, bar "
                f"{vm.bar_stiffness[a] * math.pi / 180:.3f} N m/deg of twist, damper "
                f"{vm.damping[a] * 1e-3:.2f} N s/mm", 96, initial_indent="  ",
                subsequent_indent="    ")
        L += textwrap.wrap(f"tyre law: {vm.tyre.name} (MF {vm.tyre.version / 10:.1f}; "
                           f"{vm.tyre.source}); {vm.tyre.provenance}", 96,
                           initial_indent="  ", subsequent_indent="    ")
    except (ValueError, OSError) as exc:
        L.append(f"  not available: {exc}")
    L += ["", "Assumptions (not in the seed; key in the model file)"]
    for what, key in car.assumptions.items():
        L.append(f"  {what}: {key}")
    L.append(f"  values: CoG height {car.cg_height * 1e3:.0f} mm, front braking "
             f"{car.front_brake_fraction * 100:.0f} %, {car.brakes} brakes, {car.drive} drive, "
             f"{car.tyre_radius * 2e3 / 25.4:.1f} in tyre")

    L += ["", "Seed values reproduced (printed -> computed from the model; digits that agree)"]
    for c in seed_checks(car):
        d, n = c.digits
        mark = "ok " if d == n else "NO "
        L.append(f"  {mark}{c.quantity:46s} {c.printed_text:>9s} -> {c.computed:<10.5g}"
                 f" {c.unit:8s} {d}/{n} ({c.relative_difference * 100:+.2f} %)"
                 + (f"; {c.note}" if c.note else ""))
        L.append(f"      {c.relation}")

    hp = hardpoint_rates(car)
    L += ["", "Motion ratio from the hardpoints (path 1 at design) against the seed's"]
    for a in ("front", "rear"):
        h = hp[a]
        ax = car.axle(a)
        mr, ms = h["motion_ratio"], h["motion_ratio_seed"]
        L.append(f"  {a}: MR {mr:.4f} against {ms:.3f} ({(mr / ms - 1) * 100:+.2f} %): wheel rate "
                 f"{h['wheel_rate'] * 1e-3:.3f} N/mm ({(h['wheel_rate'] / ax.wheel_rate - 1) * 100:+.2f} "
                 f"% on the target {ax.wheel_rate * 1e-3:.3f}), ride rate {h['ride_rate'] * 1e-3:.2f} "
                 f"N/mm, ride frequency {h['ride_frequency']:.3f} Hz (target {ax.ride_frequency:g}), "
                 f"springs' roll stiffness {h['roll_stiffness_springs'] / DEG:.2f} N m/deg "
                 f"(total {h['roll_stiffness_total'] / DEG:.2f}), wheel hop {h['wheel_hop']:.2f} Hz; "
                 f"the target needs a {ax.wheel_rate / mr ** 2 * 1e-3:.2f} N/mm spring")
    tot = sum(hp[a]["roll_stiffness_total"] for a in ("front", "rear")) / DEG
    front = hp["front"]["roll_stiffness_total"] / DEG
    printed = car.seed_values.get("roll_stiffness_total_Nm_per_deg", {})
    seed_txt = (f"; the seed prints {printed['front']:.2f} + {printed['rear']:.2f} = "
                f"{printed['front'] + printed['rear']:.2f}" if printed else "")
    L.append(f"  roll stiffness with the hardpoints: {tot:.2f} N m/deg in total, "
             f"{100 * front / tot:.2f} % front{seed_txt}")
    for a in ("front", "rear"):
        L.append(f"  {a} anti-roll bar: {car.axle(a).arb_roll_stiffness / DEG:g} N m/deg of roll "
                 f"needs a torsional rate of {bar_stiffness(car, a) * math.pi / 180:.3f} N m/deg of "
                 f"twist ({hp[a]['arb_rate'] * DEG * 1e-3:+.4f} deg of arm per mm of wheel travel)")

    L += ["", "Facts found in the hardpoint tables"]
    for f in table_facts(car):
        L += textwrap.wrap(f, 96, initial_indent="  - ", subsequent_indent="    ")
    L += ["", "Roll-centre height at design for several ground heights (the ground is not in "
          "the seed)"]
    for label, g, rc in ground_study(car):
        L.append(f"  {label:44s} z = {g * 1e3:7.1f} mm: front {rc['front'] * 1e3:6.1f} mm, "
                 f"rear {rc['rear'] * 1e3:6.1f} mm")
    L += ["", f"Inconsistencies of the seed ({len(car.inconsistencies)}, from the model file)"]
    for i, text in enumerate(car.inconsistencies, 1):
        L += textwrap.wrap(text, 96, initial_indent=f"  {i:2d}. ", subsequent_indent="      ")
    return "\n".join(L)
