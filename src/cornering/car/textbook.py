"""The seed's textbook formulas of a steady turn, evaluated on the model.

The seed (sections (57)-(61), (137), (142) and (29)-(31) of the thesis) gives, for a lateral
acceleration A_y:

* the lateral load transfer of each axle, ΔW = ΔW_unsprung + ΔW_geometric + ΔW_elastic:

  - unsprung: M_u · A_y · H_u / t, the axle's unsprung mass at its wheel-centre height;
  - geometric (through the roll centre): M_s · (b_s/l) · A_y · H_rc / t, the sprung mass the
    axle carries, at its roll-centre height;
  - elastic (through the roll stiffness): M_s · A_y · (H_s − H_ra) · K_φ,axle/K_φ / t, the
    sprung CoG's height above the roll axis, shared by the roll-stiffness split;

  ΔW is the change of each wheel's load (outer +ΔW, inner −ΔW); the seed's rear formula repeats
  the front's roll-centre height, a slip; the rear's is used here;
* the roll gradient φ/A_y = M_s · h_sr / (K_φF + K_φR) (no gravity term, as the seed);
* the steady-state steer δ = L/R + K · A_y/g with the understeer gradient K = W_F/C_F − W_R/C_R
  (axle loads over axle cornering stiffnesses).

Inputs from the model: the decoded masses (:mod:`cornering.car.vehicle`), the roll centres and
motion ratios of the hardpoints at design (path 1, :mod:`cornering.car.kinematics`), the bars'
roll stiffness, and the tyres' cornering stiffness at the static loads (:mod:`cornering.car.tyre`).
The seed's own printed load transfer ((142), 454.81 and 447.89 N per g) comes from a shorter
form; :func:`seed_load_transfer` evaluates it and says what reproduces the printed values.

These are approximations of the nonlinear turn: their error against the solver and the
simulation is a result, not a failure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import Car
from .tyre import cornering_stiffness
from .vehicle import Vehicle, vehicle

__all__ = ["TextbookInputs", "textbook_inputs", "textbook_turn", "seed_load_transfer"]

DEG = math.pi / 180.0


@dataclass(frozen=True)
class TextbookInputs:
    """What the formulas need, per axle (``{"front": ..., "rear": ...}``), SI."""

    unsprung_mass: dict          #: both wheels of the axle [kg]
    unsprung_height: dict        #: wheel-centre height [m]
    sprung_share: dict           #: sprung mass the axle carries [kg]
    roll_centre: dict            #: roll-centre height at design [m]
    roll_stiffness: dict         #: springs (hardpoints' MR) + bar [N·m/rad]
    track: dict                  #: wheel-centre track [m]
    axle_load: dict              #: static axle load [N]
    cornering_stiffness: dict    #: both tyres at the static load [N/rad] (positive)
    sprung_mass: float
    sprung_height: float         #: sprung CoG above the ground [m]
    roll_axis_height: float      #: roll axis under the sprung CoG [m]
    wheelbase: float


def textbook_inputs(car: Car, vm: Vehicle | None = None) -> TextbookInputs:
    """The formulas' inputs from the model (kinematics at design for the roll centres)."""
    from .kinematics import corner_kinematics
    from .metrics import axle_outputs
    vm = vm or vehicle(car)
    g = car.gravity
    out = {k: {} for k in ("mu", "hu", "ms", "rc", "kphi", "t", "w", "cs")}
    ms = vm.sprung_mass
    ms_axle = {a: 2 * car.sprung_corner_mass(a) for a in ("front", "rear")}
    xs = vm.sprung_com[0]
    xc = {}
    for a in ("front", "rear"):
        ax = car.axle(a)
        left = corner_kinematics(car, a, "left", 0.0).outputs
        right = corner_kinematics(car, a, "right", 0.0).outputs
        ao = axle_outputs(ax, left, right, bar_stiffness=vm.bar_stiffness[a])
        out["mu"][a] = 2 * sum(vm.part_mass[a].values())
        out["hu"][a] = ax.left.loaded_radius
        out["ms"][a] = ms_axle[a]
        out["rc"][a] = float(ao["rc_height"][0])
        out["kphi"][a] = float(ao["roll_stiffness_springs"][0]) + ax.arb_roll_stiffness
        out["t"][a] = ax.track
        out["w"][a] = 2 * vm.static_load[a]
        out["cs"][a] = -2 * float(cornering_stiffness(vm.tyre, vm.static_load[a],
                                                      -ax.static_camber))
        xc[a] = float(left["contact_x"][0])
    hs = vm.sprung_com[2] - car.ground_z
    lam = (xc["front"] - xs) / (xc["front"] - xc["rear"])
    hra = out["rc"]["front"] + (out["rc"]["rear"] - out["rc"]["front"]) * lam
    del g
    return TextbookInputs(out["mu"], out["hu"], out["ms"], out["rc"], out["kphi"], out["t"],
                          out["w"], out["cs"], ms, float(hs), float(hra), car.wheelbase)


def textbook_turn(car: Car, lateral_accel: float, radius: float, vm: Vehicle | None = None,
                  inputs: TextbookInputs | None = None) -> dict:
    """The seed's formulas at a lateral acceleration [m/s²] and radius [m] (SI).

    Returns ``load_transfer_{front,rear}`` [N] (per wheel: outer +, inner −) with its parts
    ``_unsprung``, ``_geometric``, ``_elastic``; ``roll`` [rad]; ``steer`` [rad];
    ``understeer_gradient`` [rad per g]; ``loads`` (FL, FR, RL, RR for a left turn) [N].
    """
    p = inputs or textbook_inputs(car, vm)
    g = car.gravity
    ay = float(lateral_accel)
    out = {}
    k_total = p.roll_stiffness["front"] + p.roll_stiffness["rear"]
    h_sr = p.sprung_height - p.roll_axis_height
    for a in ("front", "rear"):
        t = p.track[a]
        un = p.unsprung_mass[a] * ay * p.unsprung_height[a] / t
        geo = p.sprung_share[a] * ay * p.roll_centre[a] / t
        ela = p.sprung_mass * ay * h_sr * (p.roll_stiffness[a] / k_total) / t
        out[f"load_transfer_{a}_unsprung"] = un
        out[f"load_transfer_{a}_geometric"] = geo
        out[f"load_transfer_{a}_elastic"] = ela
        out[f"load_transfer_{a}"] = un + geo + ela
    out["roll"] = p.sprung_mass * h_sr * ay / k_total
    K = (p.axle_load["front"] / p.cornering_stiffness["front"]
         - p.axle_load["rear"] / p.cornering_stiffness["rear"])
    out["understeer_gradient"] = K
    out["steer"] = p.wheelbase / radius + K * ay / g
    wf, wr = p.axle_load["front"] / 2, p.axle_load["rear"] / 2
    lf, lr = out["load_transfer_front"], out["load_transfer_rear"]
    out["loads"] = np.array([wf - lf, wf + lf, wr - lr, wr + lr])
    return out


def seed_load_transfer(car: Car, vm: Vehicle | None = None) -> dict:
    """The seed's printed load transfer (142) against the formula on the decoded model.

    (142) prints W = A_y · M/t · (H · K_φ,axle/K_φ + (b/l) · h_roll) = 454.81 N/g front and
    447.89 N/g rear, with the seed's roll stiffnesses (361.64 and 349.49 N·m/°) and the
    track of 1.2 m, but without M, H, b/l or h_roll. Returns the printed values, the formula's
    values on the model (M the total decoded mass, H the sprung CoG above the roll axis, the
    roll centres of the hardpoints, b/l the sprung mass's split), and for each axle the H that
    would reproduce its printed value with everything else as the model has it; the same for
    the full formula (61) (``full_formula``, ``full_formula_cg_height_needed``: the sprung CoG
    height above the ground); and the one (M, H) pair (``joint``) that would give both.
    """
    p = textbook_inputs(car, vm)
    vm = vm or vehicle(car)
    sv = car.seed_values
    printed = {a: float(sv["load_transfer_N_per_g"][a]) for a in ("front", "rear")}
    kphi = {a: float(sv["roll_stiffness_total_Nm_per_deg"][a]) for a in ("front", "rear")}
    ksum = kphi["front"] + kphi["rear"]
    M = vm.total_mass
    g = car.gravity
    H = p.sprung_height - p.roll_axis_height
    share = {a: p.sprung_share[a] / p.sprung_mass for a in ("front", "rear")}
    model, h_needed = {}, {}
    for a in ("front", "rear"):
        t = p.track[a]
        model[a] = g * M / t * (H * kphi[a] / ksum + share[a] * p.roll_centre[a])
        h_needed[a] = (printed[a] * t / (g * M) - share[a] * p.roll_centre[a]) * ksum / kphi[a]
    # one (M, H) for both axles: W_a t_a/g = M (H k_a/k + s_a h_a), two linear equations in
    # (M H, M)
    A = np.array([[kphi[a] / ksum, share[a] * p.roll_centre[a]] for a in ("front", "rear")])
    b = np.array([printed[a] * p.track[a] / g for a in ("front", "rear")])
    try:
        mh, m = np.linalg.solve(A, b)
        joint = {"mass": float(m), "cg_above_roll_axis": float(mh / m)}
    except np.linalg.LinAlgError:
        joint = {"mass": math.nan, "cg_above_roll_axis": math.nan}
    # the full formula (61) (unsprung + geometric + elastic, the model's roll stiffnesses) at
    # 1 g, and the sprung CoG height each axle's printed value needs with it
    tb = textbook_turn(car, g, 1e6, vm, p)
    k_tot = p.roll_stiffness["front"] + p.roll_stiffness["rear"]
    full, full_h = {}, {}
    for a in ("front", "rear"):
        full[a] = tb[f"load_transfer_{a}"]
        rest = tb[f"load_transfer_{a}_unsprung"] + tb[f"load_transfer_{a}_geometric"]
        per_m = p.sprung_mass * g * (p.roll_stiffness[a] / k_tot) / p.track[a]
        full_h[a] = p.roll_axis_height + (printed[a] - rest) / per_m
    return {"printed": printed, "model": model, "cg_above_roll_axis": H, "joint": joint,
            "full_formula": full, "full_formula_cg_height_needed": full_h,
            "cg_above_roll_axis_needed": h_needed,
            "cg_height_needed": {a: h_needed[a] + p.roll_axis_height for a in h_needed},
            "mass": M, "roll_centre": dict(p.roll_centre), "roll_stiffness_seed": kphi,
            "split": share}
