"""The car's tyre law: the Magic Formula of MF-Tyre 5.2 (Pacejka 2002) and 6.1, steady state.

Pure functions shared by the steady-state solver and the multibody simulation (the motorcycle
tyre, :mod:`cornering.bike.tyre`, is a different law and stays as it is). References:

* MF 5.2 / PAC2002: H. B. Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., Butterworth-Heinemann
  2006, §4.3.2 (eqs. 4.E1-4.E57), as implemented by ADAMS PAC2002 and MFeval for ``FITTYP`` 6,
  21 and 52;
* MF 6.1: Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., Elsevier 2012, §4.3.2 (4.E1-4.E78),
  and I. J. M. Besselink, A. J. C. Schmeitz, H. B. Pacejka, VSD 48 (2010) 337-352, for
  ``FITTYP`` 61.

What is evaluated: the pure-slip longitudinal and lateral forces with camber and load
dependence, and the combined-slip weighting functions G_xα, G_yκ with the κ-induced side force
S_Vyκ. Not evaluated (so not in either path): the moments M_x, M_y, M_z, turn slip (every ζ = 1),
the speed dependence of friction (λ_μV = 0) and the low-speed reductions. Inflation pressure is
the file's nominal (dp_i = 0) unless the parameters say otherwise.

Frame and signs (ISO-W, the MF's own): x along the wheel heading in the road plane, y to the
wheel's left in the road plane, z up along the road normal.

* ``kappa`` κ: longitudinal slip, κ = −V_sx/|V_cx| (positive when the tread at the contact moves
  backward relative to the road: driving);
* ``tan_alpha`` = V_sy/|V_cx|: the tangent of the slip angle, with V_sy the lateral velocity of
  the wheel's material point at the contact (positive to the wheel's left); a positive slip
  angle gives a negative F_y with the usual negative PKY1;
* ``gamma`` γ: inclination, positive when the wheel turns about +x (its top toward −y);
* ``fz`` F_z ≥ 0: the normal load; F_z ≤ 0 gives zero forces.

F_x and F_y are along x and y. The law is odd, F_y(−tan α, −γ) = −F_y(tan α, γ), when the shift
coefficients (PHY, PVY, RHY, RVY) vanish, as in the shipped set.

Backends: every function takes plain floats (evaluated with :mod:`math`, for the simulation's
per-step callback) or array-likes (NumPy, broadcasting). The formulas are written once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType, SimpleNamespace

import numpy as np

from ..common.registry import models_dir
from ..common.schema import ModelError, Reader, read_yaml

__all__ = ["MFParams", "MFForces", "forces", "pure_forces", "cornering_stiffness",
           "camber_stiffness", "peak_friction", "load_tyre", "tyre_path", "SCHEMA",
           "COEFFICIENTS", "VERSIONS"]

SCHEMA = "cornering-car-tyre/1"
#: MF versions evaluated (``FITTYP``): 52 (also given as 6 or 21) and 61.
VERSIONS = (52, 61)
#: Coefficients read from a tyre file (all default to 0 except the scaling factors, which
#: default to 1). The MF 6.1-only ones are ignored by MF 5.2 and vice versa (PHY3).
COEFFICIENTS = (
    "PCX1 PDX1 PDX2 PDX3 PEX1 PEX2 PEX3 PEX4 PKX1 PKX2 PKX3 PHX1 PHX2 PVX1 PVX2 "
    "PPX1 PPX2 PPX3 PPX4 RBX1 RBX2 RBX3 RCX1 REX1 REX2 RHX1 "
    "PCY1 PDY1 PDY2 PDY3 PEY1 PEY2 PEY3 PEY4 PEY5 PKY1 PKY2 PKY3 PKY4 PKY5 PKY6 PKY7 "
    "PHY1 PHY2 PHY3 PVY1 PVY2 PVY3 PVY4 PPY1 PPY2 PPY3 PPY4 PPY5 "
    "RBY1 RBY2 RBY3 RBY4 RCY1 REY1 REY2 RHY1 RHY2 RVY1 RVY2 RVY3 RVY4 RVY5 RVY6").split()
SCALING = ("LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LKYC LXAL LYKA LVYKA "
           "LGAX LGAY").split()
#: ε of the MF equations, which keeps divisions finite at zero load.
EPS = 1e-6


@dataclass(frozen=True)
class MFParams:
    """One Magic Formula parameter set (SI: N, m, Pa, rad).

    Attributes
    ----------
    name, provenance : str
    version : int
        52 (MF 5.2 / PAC2002) or 61 (MF 6.1).
    fnomin : float
        Nominal load F_z0 [N].
    nompres, inflpres : float
        Nominal and actual inflation pressure [Pa] (dp_i = inflpres/nompres − 1).
    coeff : mapping
        Coefficient name → value (every name of :data:`COEFFICIENTS` and :data:`SCALING`).
    unloaded_radius, vertical_stiffness : float
        The file's tyre size and vertical rate [m, N/m], for the record (the car model keeps its
        own; the forces do not use them).
    assumptions : mapping
        Which values are ours rather than the publication's, and why.
    """

    name: str
    provenance: str
    version: int
    fnomin: float
    nompres: float
    inflpres: float
    coeff: MappingProxyType
    unloaded_radius: float = math.nan
    vertical_stiffness: float = math.nan
    source: str = ""
    assumptions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    def __getattr__(self, name):
        c = object.__getattribute__(self, "coeff")
        if name in c:
            return c[name]
        raise AttributeError(name)

    def with_scaling(self, **factors) -> "MFParams":
        """A copy with some coefficients or scaling factors replaced (e.g. ``LMUY=0.7``)."""
        import dataclasses
        bad = [k for k in factors if k not in self.coeff]
        if bad:
            raise KeyError(f"unknown Magic Formula coefficient {bad[0]!r}")
        c = dict(self.coeff)
        c.update({k: float(v) for k, v in factors.items()})
        return dataclasses.replace(self, coeff=MappingProxyType(c))


class MFForces(tuple):
    """``(fx, fy)`` [N] in the ISO-W tyre frame (a plain tuple for speed)."""

    __slots__ = ()


# --------------------------------------------------------------------------------------------
# Backends
# --------------------------------------------------------------------------------------------

def _sign_f(x):
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


_MATH = SimpleNamespace(sin=math.sin, cos=math.cos, atan=math.atan, exp=math.exp,
                        abs=abs, sign=_sign_f, minimum=min, maximum=max, where=None)
_NP = SimpleNamespace(sin=np.sin, cos=np.cos, atan=np.arctan, exp=np.exp, abs=np.abs,
                      sign=np.sign, minimum=np.minimum, maximum=np.maximum, where=np.where)


def _backend(*xs):
    return _MATH if all(isinstance(x, (int, float)) for x in xs) else _NP


def _mf(xp, B, C, E, x):
    """The Magic Formula sine's argument: C·atan(Bx − E(Bx − atan Bx))."""
    bx = B * x
    return C * xp.atan(bx - E * (bx - xp.atan(bx)))


# --------------------------------------------------------------------------------------------
# The law
# --------------------------------------------------------------------------------------------

def _lam_mu_prime(lam, version):
    """λ_μ' of MF 6.1 (A_μ = 10, eq. 4.E8), plain λ_μ in MF 5.2."""
    if version == 61:
        return 10.0 * lam / (1.0 + 9.0 * lam)
    return lam


def _common(p, xp, fz, gamma):
    c = p.coeff
    fz0 = p.fnomin * c["LFZO"]
    dfz = (fz - fz0) / fz0
    dpi = p.inflpres / p.nompres - 1.0 if p.version == 61 else 0.0
    return c, fz0, dfz, dpi


def _fx0(p, xp, kappa, gamma, fz, c, fz0, dfz, dpi):
    gx = gamma * c["LGAX"] if p.version == 52 else gamma
    shx = (c["PHX1"] + c["PHX2"] * dfz) * c["LHX"]
    kx = kappa + shx
    cx = c["PCX1"] * c["LCX"]
    mux = ((c["PDX1"] + c["PDX2"] * dfz) * (1.0 + c["PPX3"] * dpi + c["PPX4"] * dpi * dpi)
           * (1.0 - c["PDX3"] * gx * gx) * c["LMUX"])
    dx = mux * fz
    ex = ((c["PEX1"] + c["PEX2"] * dfz + c["PEX3"] * dfz * dfz)
          * (1.0 - c["PEX4"] * xp.sign(kx)) * c["LEX"])
    ex = xp.minimum(ex, 1.0)
    kxk = (fz * (c["PKX1"] + c["PKX2"] * dfz) * xp.exp(c["PKX3"] * dfz)
           * (1.0 + c["PPX1"] * dpi + c["PPX2"] * dpi * dpi) * c["LKX"])
    bx = kxk / (cx * dx + EPS)
    svx = fz * (c["PVX1"] + c["PVX2"] * dfz) * c["LVX"] * _lam_mu_prime(c["LMUX"], p.version)
    return dx * xp.sin(_mf(xp, bx, cx, ex, kx)) + svx


def _kya(p, xp, fz, gs, c, fz0, dpi):
    """Cornering stiffness K_yα [N/rad] (negative with the usual PKY1 < 0)."""
    if p.version == 61:
        return (c["PKY1"] * fz0 * (1.0 + c["PPY1"] * dpi) * (1.0 - c["PKY3"] * xp.abs(gs))
                * xp.sin(c["PKY4"] * xp.atan(fz / ((c["PKY2"] + c["PKY5"] * gs * gs)
                                                   * (1.0 + c["PPY2"] * dpi) * fz0)))
                * c["LKY"])
    return (c["PKY1"] * p.fnomin * xp.sin(2.0 * xp.atan(fz / (c["PKY2"] * fz0)))
            * (1.0 - c["PKY3"] * xp.abs(gs)) * c["LFZO"] * c["LKY"])


def _fy0(p, xp, alpha, gamma, fz, c, fz0, dfz, dpi):
    """Pure-slip F_y0 and μ_y; ``alpha`` is α* = tan α (MF 6.1) or α (MF 5.2)."""
    v61 = p.version == 61
    gs = xp.sin(gamma) if v61 else gamma * c["LGAY"]
    kya = _kya(p, xp, fz, gs, c, fz0, dpi)
    lmu_p = _lam_mu_prime(c["LMUY"], p.version)
    if v61:
        kyg0 = fz * (c["PKY6"] + c["PKY7"] * dfz) * (1.0 + c["PPY5"] * dpi) * c["LKYC"]
        svyg = fz * (c["PVY3"] + c["PVY4"] * dfz) * gs * c["LKYC"] * lmu_p
        if xp is _MATH:
            kya_e = kya + (EPS if kya >= 0 else -EPS)
        else:
            kya_e = kya + np.where(kya >= 0, EPS, -EPS)
        shy = (c["PHY1"] + c["PHY2"] * dfz) * c["LHY"] + (kyg0 * gs - svyg) / kya_e
        svy = fz * (c["PVY1"] + c["PVY2"] * dfz) * c["LVY"] * lmu_p + svyg
    else:
        shy = (c["PHY1"] + c["PHY2"] * dfz) * c["LHY"] + c["PHY3"] * gs
        svy = fz * ((c["PVY1"] + c["PVY2"] * dfz) * c["LVY"]
                    + (c["PVY3"] + c["PVY4"] * dfz) * gs) * c["LMUY"]
    ay = alpha + shy
    cy = c["PCY1"] * c["LCY"]
    muy = ((c["PDY1"] + c["PDY2"] * dfz) * (1.0 + c["PPY3"] * dpi + c["PPY4"] * dpi * dpi)
           * (1.0 - c["PDY3"] * gs * gs) * c["LMUY"])
    dy = muy * fz
    if v61:
        ey = ((c["PEY1"] + c["PEY2"] * dfz)
              * (1.0 + c["PEY5"] * gs * gs - (c["PEY3"] + c["PEY4"] * gs) * xp.sign(ay))
              * c["LEY"])
    else:
        ey = (c["PEY1"] + c["PEY2"] * dfz) * (1.0 - (c["PEY3"] + c["PEY4"] * gs)
                                                * xp.sign(ay)) * c["LEY"]
    ey = xp.minimum(ey, 1.0)
    by = kya / (cy * dy + EPS)
    return dy * xp.sin(_mf(xp, by, cy, ey, ay)) + svy, muy, gs


def _impl(p, xp, kappa, tan_alpha, gamma, fz, combined=True):
    fz = xp.maximum(fz, 0.0)
    c, fz0, dfz, dpi = _common(p, xp, fz, gamma)
    alpha = tan_alpha if p.version == 61 else xp.atan(tan_alpha)
    fx0 = _fx0(p, xp, kappa, gamma, fz, c, fz0, dfz, dpi)
    fy0, muy, gs = _fy0(p, xp, alpha, gamma, fz, c, fz0, dfz, dpi)
    if not combined:
        return fx0, fy0
    g2 = gs * gs if p.version == 61 else 0.0
    # longitudinal force in combined slip (4.E54-4.E57)
    bxa = (c["RBX1"] + c["RBX3"] * g2) * xp.cos(xp.atan(c["RBX2"] * kappa)) * c["LXAL"]
    cxa = c["RCX1"]
    exa = xp.minimum(c["REX1"] + c["REX2"] * dfz, 1.0)
    shxa = c["RHX1"]
    gxa = (xp.cos(_mf(xp, bxa, cxa, exa, alpha + shxa))
           / xp.cos(_mf(xp, bxa, cxa, exa, shxa)))
    fx = gxa * fx0
    # lateral force in combined slip (4.E58-4.E67)
    dvyk = (muy * fz * (c["RVY1"] + c["RVY2"] * dfz + c["RVY3"] * gs)
            * xp.cos(xp.atan(c["RVY4"] * alpha)))
    svyk = dvyk * xp.sin(c["RVY5"] * xp.atan(c["RVY6"] * kappa)) * c["LVYKA"]
    shyk = c["RHY1"] + c["RHY2"] * dfz
    byk = ((c["RBY1"] + (c["RBY4"] * g2 if p.version == 61 else 0.0))
           * xp.cos(xp.atan(c["RBY2"] * (alpha - c["RBY3"]))) * c["LYKA"])
    cyk = c["RCY1"]
    eyk = xp.minimum(c["REY1"] + c["REY2"] * dfz, 1.0)
    gyk = (xp.cos(_mf(xp, byk, cyk, eyk, kappa + shyk))
           / xp.cos(_mf(xp, byk, cyk, eyk, shyk)))
    fy = gyk * fy0 + svyk
    return fx, fy


def forces(p: MFParams, kappa, tan_alpha, gamma, fz):
    """Combined-slip tyre forces ``(F_x, F_y)`` [N] (ISO-W frame, see the module docstring).

    Parameters
    ----------
    p : MFParams
    kappa : float or array_like
        Longitudinal slip κ (dimensionless).
    tan_alpha : float or array_like
        tan α = V_sy/|V_cx| (dimensionless).
    gamma : float or array_like
        Inclination γ [rad].
    fz : float or array_like
        Normal load [N]; ≤ 0 gives zero forces.
    """
    xp = _backend(kappa, tan_alpha, gamma, fz)
    if xp is _NP:
        kappa, tan_alpha, gamma, fz = (np.asarray(v, dtype=float)
                                       for v in (kappa, tan_alpha, gamma, fz))
    return _impl(p, xp, kappa, tan_alpha, gamma, fz)


def pure_forces(p: MFParams, kappa, tan_alpha, gamma, fz):
    """Pure-slip forces ``(F_x0, F_y0)`` [N]: each without the other slip's weighting."""
    xp = _backend(kappa, tan_alpha, gamma, fz)
    if xp is _NP:
        kappa, tan_alpha, gamma, fz = (np.asarray(v, dtype=float)
                                       for v in (kappa, tan_alpha, gamma, fz))
    return _impl(p, xp, kappa, tan_alpha, gamma, fz, combined=False)


def cornering_stiffness(p: MFParams, fz, gamma=0.0):
    """K_yα = ∂F_y0/∂α at α = −S_Hy [N/rad] (negative with PKY1 < 0), the MF's own formula."""
    xp = _backend(fz, gamma)
    if xp is _NP:
        fz, gamma = np.asarray(fz, dtype=float), np.asarray(gamma, dtype=float)
    c, fz0, dfz, dpi = _common(p, xp, fz, gamma)
    gs = xp.sin(gamma) if p.version == 61 else gamma * c["LGAY"]
    return _kya(p, xp, fz, gs, c, fz0, dpi)


def camber_stiffness(p: MFParams, fz):
    """∂F_y0/∂γ at α = γ = 0 [N/rad], by a central difference of the law (pure slip)."""
    h = 1e-6
    return (pure_forces(p, 0.0, 0.0, h, fz)[1] - pure_forces(p, 0.0, 0.0, -h, fz)[1]) / (2 * h)


def peak_friction(p: MFParams, fz, gamma=0.0):
    """(μ_x, μ_y): the peak friction coefficients D/F_z at a load [N] (pure slip)."""
    c, fz0, dfz, dpi = _common(p, _MATH, float(fz), float(gamma))
    gs = math.sin(gamma) if p.version == 61 else gamma
    mux = ((c["PDX1"] + c["PDX2"] * dfz) * (1.0 + c["PPX3"] * dpi + c["PPX4"] * dpi * dpi)
           * (1.0 - c["PDX3"] * gamma * gamma) * c["LMUX"])
    muy = ((c["PDY1"] + c["PDY2"] * dfz) * (1.0 + c["PPY3"] * dpi + c["PPY4"] * dpi * dpi)
           * (1.0 - c["PDY3"] * gs * gs) * c["LMUY"])
    return mux, muy


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------

def tyre_path(name: str) -> Path:
    """A tyre file by path, or by stem in ``models/tyres/`` (``fsae_mf61`` → its YAML)."""
    p = Path(name)
    if p.suffix.lower() in (".yaml", ".yml"):
        return p
    return models_dir() / "tyres" / f"{name}.yaml"


def load_tyre(path) -> MFParams:
    """Read a ``cornering-car-tyre/1`` file (strict: unknown keys are errors).

    Layout: ``schema``, ``name``, ``provenance``, ``licence`` (text), ``fittyp`` (52, 6, 21 or
    61), ``fnomin_N``, ``nompres_Pa``, ``inflpres_Pa``, ``unloaded_radius_m``,
    ``vertical_stiffness_N_per_m``, ``coefficients: {NAME: value}`` (MF names, upper case),
    ``scaling: {LMUY: ...}``, ``assumptions: {key: why}``.
    """
    path = Path(path)
    data = read_yaml(path)
    r = Reader(path, data)
    if r.text("schema") != SCHEMA:
        r.fail("schema", f"must be {SCHEMA!r}")
    name = r.text("name")
    prov = r.text("provenance")
    r.text("licence", "")
    fit = r.num("fittyp")
    version = {6: 52, 21: 52, 52: 52, 61: 61}.get(int(fit)) if fit == int(fit) else None
    if version is None:
        r.fail("fittyp", f"must be 52 (or 6, 21) for MF 5.2 or 61 for MF 6.1, got {fit:g}")
    fnomin = r.num("fnomin_N", positive=True)
    nompres = r.num("nompres_Pa", 1.0, positive=True)
    inflpres = r.num("inflpres_Pa", nompres, positive=True)
    radius = r.num("unloaded_radius_m", math.nan, positive=True)
    kz = r.num("vertical_stiffness_N_per_m", math.nan, positive=True)
    coeff = {k: 0.0 for k in COEFFICIENTS}
    coeff.update({k: 1.0 for k in SCALING})
    for section, known in (("coefficients", COEFFICIENTS), ("scaling", SCALING)):
        s = r.sub(section, optional=section == "scaling")
        if s is None:
            continue
        for k in list(s.data):
            if k not in known:
                s.fail(k, f"unknown {section[:-1] if section == 'coefficients' else 'scaling'}"
                       f" name; known: {', '.join(known)}")
            coeff[k] = s.num(k)
    assumptions = {}
    a = r.sub("assumptions", optional=True)
    if a is not None:
        for k in list(a.data):
            assumptions[k] = a.text(k)
    r.finish()
    if coeff["PCX1"] <= 0 or coeff["PCY1"] <= 0:
        raise ModelError(path, "coefficients.PCY1", "the shape factors PCX1 and PCY1 must be "
                         "positive")
    if version == 52 and coeff["PKY2"] == 0:
        raise ModelError(path, "coefficients.PKY2", "must not be zero (it divides the load)")
    return MFParams(name=name, provenance=prov, version=version, fnomin=fnomin, nompres=nompres,
                    inflpres=inflpres, coeff=MappingProxyType(coeff), unloaded_radius=radius,
                    vertical_stiffness=kz, source=str(path),
                    assumptions=MappingProxyType(assumptions))
