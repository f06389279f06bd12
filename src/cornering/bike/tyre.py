"""The shared tyre law: the seed's motorcycle Magic Formula, as pure functions.

This is the simple motorcycle Magic Formula of Pacejka, "Tire and Vehicle Dynamics", ch. 11, as used
by the seed thesis (Lin Yu-Chu, eqs. 2.28-2.38; see ``docs/seed-parameters.md``, "Tyres").
Both the steady-state solver and the multibody simulation call these functions, so they carry their
own reference tests (``tests/test_tyre.py``).

Tyre frame and signs
--------------------
Every function works in the tyre's local frame: x forward along the wheel heading in the road
plane, z along the road normal (up, away from the road), y = z × x (to the left). In a left turn,
with the turn centre on +y:

* slip angle λ [rad] is positive when the contact point's carcass velocity points to the right of
  the heading (−y side), so that the force it produces points to +y, toward the turn centre;
* camber γ [rad] is positive when the top of the wheel leans toward +y (leaning into the turn);
* lateral force F_y [N] is positive along +y; longitudinal force F_x [N] positive forward (driving);
* moments about the road normal [N·m] are positive counter-clockwise seen from above (about +z).

Positive slip and positive camber both give a positive force, and the law is odd in (λ, γ) jointly:
F_y(−λ, −γ) = −F_y(λ, γ). A right turn is the mirror image: the caller flips the signs of λ, γ and
F_y (and of the moments about the normal).

The formula
-----------
With r = C_γ/C_λ the camber-to-cornering stiffness ratio (``camber_ratio``, constant), N the normal
load and N0 the nominal load::

    C_λ0 = d1 N0 + d2 (N − N0)            C_λ = C_λ0 / (1 + d5 γ²)       C_γ = r C_λ
    D0   = d4 N / (1 + d7 γ²)             D   = sqrt(D0² − F_x²)          (friction ellipse)
    S_V  = d6 N γ D / D0                  S_H = (C_γ γ − S_V) / C_λ
    B    = C_λ / (C D0)                   λ_eq = (D0/D)(λ + r γ) − r γ
    F_y  = D sin[C arctan(B (λ_eq + S_H))] + S_V

The code evaluates the algebraically identical arrangement, with e = D/D0 the ellipse ratio::

    X   = B (λ_eq + S_H) = [C_λ (λ + r γ) / e − d6 N γ e] / (C D0)
    F_y = e [D0 sin(C arctan X) + d6 N γ]

which needs no division by C_λ or D and so stays finite where those vanish.

Moments
-------
The aligning moment −t·F_y and the twisting moment M1·γ act about the road normal at the
contact. Rolling resistance (:func:`rolling_resistance_moments`) is, in the seed's model
(Cossalter's M_y = −d·N, thesis eqs. 2.25–2.26, the default ``"shifted-normal"``), the normal
force acting d = f_w·r ahead of the contact along the heading: a moment −d·N about the
road-plane lateral axis, which on a cambered wheel has a part about the wheel's radial line and
so about the steering axis. The option ``"axle-moment"`` is a pure moment −f_w·N·r_roll about
the axle, which drops that part. Both are couples, which the solver and the simulation apply
alike; f_w (``rolling_resistance``, default 0.015) is ours, the thesis prints none.

Numerical guards (all continuous, none active in the normal operating range):

* N ≤ 0 (tyre off the ground) is treated as N = 0: every force and load-proportional moment is
  exactly zero there, and tends to zero continuously as N → 0+.
* D0 is floored at ``_D0_FLOOR_N`` only where it appears as a divisor.
* The ellipse ratio e is floored at ``ELLIPSE_FLOOR``: when |F_x| ≥ D0 there is no lateral grip
  left, D → ``ELLIPSE_FLOOR``·D0 and F_y → 0 continuously, never NaN.
* C_λ0 is floored at ``_STIFFNESS_FLOOR_N_PER_RAD``; this can only bite for d2 < 0 at loads where
  the linear stiffness law would turn negative.

Backends
--------
Every function accepts plain Python numbers (evaluated with :mod:`math`, about a microsecond per
call, for the simulation's per-step use) or array-likes (evaluated with NumPy, broadcasting,
returning arrays). The formulas are written once, in private ``_..._impl`` functions taking the
math backend as an argument; the public functions only pick the backend from the input types.
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType, SimpleNamespace
from typing import Any

import numpy as np

from .limits import ROLLING_RESISTANCE_MODELS

__all__ = [
    "AXLE_MOMENT",
    "ELLIPSE_FLOOR",
    "ROLLING_RESISTANCE_MODELS",
    "SEED_FRONT",
    "SHIFTED_NORMAL",
    "SEED_REAR",
    "STATIC_LOAD",
    "TyreParams",
    "aligning_moment",
    "lateral_force",
    "longitudinal_force",
    "normal_moment",
    "outside_data",
    "peak_force",
    "peak_slip",
    "pneumatic_trail",
    "rolling_resistance_arm",
    "rolling_resistance_kernel",
    "rolling_resistance_moment",
    "rolling_resistance_moments",
    "seed_front",
    "seed_rear",
    "twisting_moment",
    "rolling_resistance_complex",
    "tyre_forces_complex",
    "tyre_forces_float",
    "tyre_forces_kernel",
    "tyre_params_from_mapping",
]

#: Smallest ellipse ratio D/D0 (dimensionless). With |F_x| ≥ D0 the lateral force is at most this
#: fraction of D0 (plus the same fraction of the camber shift): zero for every practical purpose.
ELLIPSE_FLOOR = 1e-9

#: Floor on D0 where it is a divisor [N]; D0 itself (zero at zero load) still multiplies the force.
_D0_FLOOR_N = 1e-12

#: Floor on the uncambered cornering stiffness C_λ0 [N/rad].
_STIFFNESS_FLOOR_N_PER_RAD = 1e-6

#: Value of ``nominal_load_N`` in a tyre file meaning "the static load of the tyre on its bike".
STATIC_LOAD = "static"

#: Rolling resistance as the seed model has it (Cossalter's M_y = −d·N, thesis eqs. 2.25–2.26):
#: the normal force acts d = f_w·r ahead of the contact along the heading.
#: Rolling resistance as a pure moment −f_w·N·r_roll about the axle (a simplification: it drops
#: the shifted normal force's component about the wheel's radial line): AXLE_MOMENT.
#: The rolling-resistance models, the default (the seed's) first (named in
#: :mod:`cornering.bike.limits`, the vocabulary of inputs).
SHIFTED_NORMAL, AXLE_MOMENT = ROLLING_RESISTANCE_MODELS


# --------------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class TyreParams:
    """Parameters of one tyre's force law (SI units throughout).

    Immutable; derive variants with :func:`dataclasses.replace`. The constructor converts every
    value to ``float`` and calls :meth:`validate`.

    Parameters
    ----------
    d1 : float
        Cornering stiffness per unit load at the nominal load [1/rad].
    d2 : float
        Slope of cornering stiffness with load [1/rad]: C_λ0 = d1 N0 + d2 (N − N0).
    d4 : float
        Peak lateral friction coefficient (dimensionless).
    d5 : float
        Loss of cornering stiffness with camber [1/rad²]: C_λ = C_λ0 / (1 + d5 γ²).
    d6 : float
        Camber part of the vertical shift (dimensionless): S_V = d6 N γ D/D0.
    d7 : float
        Loss of friction with camber [1/rad²]: D0 = d4 N / (1 + d7 γ²).
    shape_c : float
        Magic Formula shape factor C (dimensionless), 1 < C < 2.
    camber_ratio : float
        Camber stiffness over cornering stiffness, C_γ/C_λ (dimensionless, per rad of camber over
        per rad of slip).
    trail0_m : float
        Pneumatic trail at zero slip t0 [m].
    slip_max_rad : float
        Slip angle λ_max at which the trail vanishes [rad]; also the edge of the tyre data.
    twist_coeff_m_per_rad : float
        Twisting-moment coefficient M1/N [m/rad]: M_t = M1 γ with M1 = twist_coeff · N.
    nominal_load_N : float
        Nominal load N0 [N]. The seed gives none; the documented default is each tyre's static load.
    rolling_resistance : float, default 0.015
        Rolling-resistance coefficient f_w (dimensionless). The seed thesis uses it (eq. 2.26,
        d = f_w·R) but prints no value: 0.015 is our documented default, a middle value of the
        0.01–0.03 range usual for motorcycle tyres on asphalt.
    long_stiffness : float, default 20.0
        Longitudinal slip stiffness per unit load (dimensionless): C_κ = long_stiffness · N.
    long_shape_c : float, default 1.65
        Longitudinal Magic Formula shape factor C_x (dimensionless), 0 < C_x < 2.
    long_peak : float, default 1.2
        Peak longitudinal friction coefficient (dimensionless): D_x = long_peak · N.
    relaxation_length_m : float, default 0.0
        Lateral relaxation length σ [m] of a first-order lag of the lateral force,
        dF_y/dt = (|v_x|/σ)(F_y,steady − F_y); 0 means none (the seed's tyre responds at once).
        Used by the dynamic model (:mod:`cornering.bike.dynamics`); steady states do not see it.
    rolling_resistance_model : {"shifted-normal", "axle-moment"}, default "shifted-normal"
        How rolling resistance acts (:func:`rolling_resistance_moments`): the seed's normal force
        shifted f_w·r ahead of the contact, or a pure moment about the axle.
    """

    d1: float
    d2: float
    d4: float
    d5: float
    d6: float
    d7: float
    shape_c: float
    camber_ratio: float
    trail0_m: float
    slip_max_rad: float
    twist_coeff_m_per_rad: float
    nominal_load_N: float
    rolling_resistance: float = 0.015
    long_stiffness: float = 20.0
    long_shape_c: float = 1.65
    long_peak: float = 1.2
    relaxation_length_m: float = 0.0
    rolling_resistance_model: str = SHIFTED_NORMAL

    def __post_init__(self):
        for f in _NUMERIC_FIELDS:
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise TypeError(
                    f"tyre parameter {f.name!r} must be a real number, got "
                    f"{type(value).__name__} {value!r}"
                )
            object.__setattr__(self, f.name, float(value))
        self.validate()

    def validate(self) -> None:
        """Check that the parameters are physically possible.

        Raises
        ------
        ValueError
            Naming the first offending field and the violated condition.
        """
        model = self.rolling_resistance_model
        if model not in ROLLING_RESISTANCE_MODELS:
            raise ValueError(f"tyre parameter 'rolling_resistance_model' must be one of "
                             f"{', '.join(ROLLING_RESISTANCE_MODELS)}, got {model!r}")
        for f in _NUMERIC_FIELDS:
            if not math.isfinite(getattr(self, f.name)):
                raise ValueError(f"tyre parameter {f.name!r} must be finite, got "
                                 f"{getattr(self, f.name)!r}")
        checks = (
            ("d1", self.d1 > 0.0, "must be > 0 (cornering stiffness per unit load)"),
            ("d2", self.d2 <= self.d1,
             "must not exceed d1 (else C_λ0 = d1 N0 + d2 (N − N0) is negative at small loads)"),
            ("d4", self.d4 > 0.0, "must be > 0 (peak friction coefficient)"),
            ("d5", self.d5 >= 0.0, "must be >= 0 (else 1 + d5 γ² vanishes at some camber)"),
            ("d7", self.d7 >= 0.0, "must be >= 0 (else 1 + d7 γ² vanishes at some camber)"),
            ("shape_c", 1.0 < self.shape_c < 2.0,
             "must lie in (1, 2) (no force peak for C <= 1; sign reversal for C >= 2)"),
            ("camber_ratio", self.camber_ratio >= 0.0,
             "must be >= 0 (camber thrust points toward the lean)"),
            ("trail0_m", self.trail0_m >= 0.0, "must be >= 0 (pneumatic trail)"),
            ("slip_max_rad", self.slip_max_rad > 0.0, "must be > 0"),
            ("twist_coeff_m_per_rad", self.twist_coeff_m_per_rad >= 0.0,
             "must be >= 0 (twisting moment turns the wheel toward its lean)"),
            ("nominal_load_N", self.nominal_load_N > 0.0, "must be > 0"),
            ("rolling_resistance", self.rolling_resistance >= 0.0, "must be >= 0"),
            ("long_stiffness", self.long_stiffness > 0.0, "must be > 0"),
            ("long_shape_c", 0.0 < self.long_shape_c < 2.0,
             "must lie in (0, 2) (sign reversal at large slip for C_x >= 2)"),
            ("long_peak", self.long_peak > 0.0, "must be > 0 (peak friction coefficient)"),
            ("relaxation_length_m", self.relaxation_length_m >= 0.0,
             "must be >= 0 (0: no relaxation)"),
        )
        for name, ok, condition in checks:
            if not ok:
                raise ValueError(
                    f"tyre parameter {name!r} {condition}; got {getattr(self, name)!r}")


#: The numeric fields of :class:`TyreParams` (all but ``rolling_resistance_model``).
_NUMERIC_FIELDS = tuple(f for f in fields(TyreParams) if f.name != "rolling_resistance_model")

#: The seed's front tyre (thesis Table 2-1 and tyre properties), without the nominal load.
SEED_FRONT: Mapping[str, float] = MappingProxyType({
    "d1": 14.0, "d2": 9.0, "d4": 1.2, "d5": 0.15, "d6": 0.1, "d7": 0.15, "shape_c": 1.6,
    "camber_ratio": 0.043, "trail0_m": 0.010, "slip_max_rad": 0.10, "twist_coeff_m_per_rad": 0.024,
    "rolling_resistance": 0.015, "long_stiffness": 20.0, "long_shape_c": 1.65, "long_peak": 1.2,
})

#: The seed's rear tyre (thesis Table 2-1 and tyre properties), without the nominal load.
SEED_REAR: Mapping[str, float] = MappingProxyType({
    "d1": 13.0, "d2": 4.0, "d4": 1.2, "d5": 0.4, "d6": 0.1, "d7": 0.15, "shape_c": 1.6,
    "camber_ratio": 0.04, "trail0_m": 0.009, "slip_max_rad": 0.075, "twist_coeff_m_per_rad": 0.028,
    "rolling_resistance": 0.015, "long_stiffness": 20.0, "long_shape_c": 1.65, "long_peak": 1.2,
})


def seed_front(nominal_load_N: float) -> TyreParams:
    """Return the seed's front tyre with nominal load N0 [N] (normally its static load)."""
    return TyreParams(**SEED_FRONT, nominal_load_N=nominal_load_N)


def seed_rear(nominal_load_N: float) -> TyreParams:
    """Return the seed's rear tyre with nominal load N0 [N] (normally its static load)."""
    return TyreParams(**SEED_REAR, nominal_load_N=nominal_load_N)


_FIELD_NAMES = tuple(f.name for f in fields(TyreParams))
_OPTIONAL_KEYS = frozenset({"nominal_load_N", "rolling_resistance", "long_stiffness",
                            "long_shape_c", "long_peak", "relaxation_length_m",
                            "rolling_resistance_model"})


def tyre_params_from_mapping(mapping: Mapping[str, Any],
                             nominal_load_N: float | None = None) -> TyreParams:
    """Build :class:`TyreParams` from one tyre's table of a tyre file (e.g. ``front`` of a YAML).

    Parameters
    ----------
    mapping : Mapping
        Keys are the :class:`TyreParams` field names. ``d1`` ... ``twist_coeff_m_per_rad`` are
        required; ``rolling_resistance``, ``rolling_resistance_model`` (``"shifted-normal"`` or
        ``"axle-moment"``) and the ``long_*`` keys fall back to the class defaults.
        ``nominal_load_N`` is a number [N] or the string ``"static"`` (also the default when
        absent), meaning "use the argument ``nominal_load_N``". Unknown keys are rejected.
    nominal_load_N : float, optional
        The tyre's static load [N], used where the mapping says ``"static"``.

    Returns
    -------
    TyreParams
        Validated parameters.

    Raises
    ------
    KeyError
        A required key is missing or an unknown key is present (the message names them).
    TypeError
        The mapping is not a mapping, or a value is not a real number (the message names the key).
    ValueError
        A value is physically impossible, or ``"static"`` is asked for without ``nominal_load_N``.
    """
    if not isinstance(mapping, Mapping):
        raise TypeError(f"tyre parameters must be a mapping, got {type(mapping).__name__}")
    unknown = sorted(str(k) for k in mapping if k not in _FIELD_NAMES)
    if unknown:
        raise KeyError(f"unknown tyre parameter key(s) {unknown}; expected keys are "
                       f"{list(_FIELD_NAMES)}")
    missing = [k for k in _FIELD_NAMES if k not in mapping and k not in _OPTIONAL_KEYS]
    if missing:
        raise KeyError(f"missing tyre parameter key(s) {missing}")
    values = dict(mapping)
    n0 = values.get("nominal_load_N", STATIC_LOAD)
    if isinstance(n0, str):
        if n0.strip().lower() != STATIC_LOAD:
            raise TypeError(f"tyre parameter 'nominal_load_N' must be a number [N] or "
                            f"{STATIC_LOAD!r}, got {n0!r}")
        if nominal_load_N is None:
            raise ValueError("tyre parameter 'nominal_load_N' is 'static' but no static load was "
                             "given")
        n0 = nominal_load_N
    values["nominal_load_N"] = n0
    model = values.get("rolling_resistance_model", SHIFTED_NORMAL)
    if not isinstance(model, str):
        raise TypeError(f"tyre parameter 'rolling_resistance_model' must be one of "
                        f"{', '.join(ROLLING_RESISTANCE_MODELS)}, got {model!r}")
    return TyreParams(**values)


# --------------------------------------------------------------------------------------------------
# Math backends: the formulas below are written once against one of these.
# --------------------------------------------------------------------------------------------------

_FLOAT = SimpleNamespace(sin=math.sin, cos=math.cos, atan=math.atan, sqrt=math.sqrt, abs=abs,
                         maximum=max, minimum=min, tan=math.tan, asin=math.asin)
_NUMPY = SimpleNamespace(sin=np.sin, cos=np.cos, atan=np.arctan, sqrt=np.sqrt, abs=np.abs,
                         maximum=np.maximum, minimum=np.minimum, tan=np.tan, asin=np.arcsin)

_SCALAR_TYPES = (float, int)


def _all_scalars(*args) -> bool:
    for a in args:
        if not isinstance(a, _SCALAR_TYPES):
            return False
    return True


def _arrays(*args):
    return tuple(np.asarray(a, dtype=float) for a in args)


# --------------------------------------------------------------------------------------------------
# Lateral force
# --------------------------------------------------------------------------------------------------


def _lateral_coefficients(p: TyreParams, camber, load, fx, m):
    """Return (n, c_lambda, d0, d0_div, e) for the given camber, load and F_x."""
    n = m.maximum(load * 1.0, 0.0)                     # off the ground: zero load
    g2 = camber * camber
    c_lambda = m.maximum(p.d1 * p.nominal_load_N + p.d2 * (n - p.nominal_load_N),
                         _STIFFNESS_FLOOR_N_PER_RAD) / (1.0 + p.d5 * g2)
    d0 = p.d4 * n / (1.0 + p.d7 * g2)
    d0_div = m.maximum(d0, _D0_FLOOR_N)
    q = fx / d0_div
    e = m.sqrt(m.maximum(1.0 - q * q, ELLIPSE_FLOOR * ELLIPSE_FLOOR))   # e = D / D0
    return n, c_lambda, d0, d0_div, e


def _lateral_force_impl(p: TyreParams, slip, camber, load, fx, m):
    n, c_lambda, d0, d0_div, e = _lateral_coefficients(p, camber, load, fx, m)
    sv0 = p.d6 * n * camber                            # S_V = sv0 * e
    x = (c_lambda * (slip + p.camber_ratio * camber) / e - sv0 * e) / (p.shape_c * d0_div)
    return e * (d0 * m.sin(p.shape_c * m.atan(x)) + sv0)


def _peak_impl(p: TyreParams, camber, load, fx, m):
    n, c_lambda, d0, d0_div, e = _lateral_coefficients(p, camber, load, fx, m)
    sv = p.d6 * n * camber * e                         # S_V
    x_peak = math.tan(0.5 * math.pi / p.shape_c)       # C arctan(X) = π/2
    slip = e * (p.shape_c * d0_div * x_peak + sv) / c_lambda - p.camber_ratio * camber
    force = e * d0 + sv                                # D + S_V
    return slip, force


def lateral_force(p: TyreParams, slip, camber, load, fx=0.0):
    """Lateral tyre force F_y from slip, camber, load and longitudinal force.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    slip : float or array_like
        Slip angle λ [rad], positive when the force it produces points to +y (see module docstring).
    camber : float or array_like
        Camber γ [rad], positive when the wheel top leans toward +y.
    load : float or array_like
        Normal load N [N], positive pressing the tyre on the road; N ≤ 0 gives zero force.
    fx : float or array_like, default 0.0
        Longitudinal force F_x [N] on the same tyre (sign irrelevant: it enters as F_x²).

    Returns
    -------
    float or ndarray
        F_y [N] along the tyre's +y axis, in the road plane. A float when every input is a Python
        number, else an array broadcast from the inputs.
    """
    if _all_scalars(slip, camber, load, fx):
        return _lateral_force_impl(p, slip, camber, load, fx, _FLOAT)
    return _lateral_force_impl(p, *_arrays(slip, camber, load, fx), _NUMPY)


def _lateral_slip_impl(p: TyreParams, fy, camber, load, fx, m):
    n, c_lambda, d0, d0_div, e = _lateral_coefficients(p, camber, load, fx, m)
    sv0 = p.d6 * n * camber
    q = m.minimum(m.maximum((fy / e - sv0) / d0_div, -1.0), 1.0)     # sin(C arctan X)
    x = m.tan(m.asin(q) / p.shape_c)
    return e * (p.shape_c * d0_div * x + sv0 * e) / c_lambda - p.camber_ratio * camber


def lateral_slip(p: TyreParams, fy, camber, load, fx=0.0):
    """Slip angle that gives the lateral force ``fy``: the inverse of :func:`lateral_force`.

    On the rising branch, between the force's two extrema; a force beyond an extremum
    gives the slip at that extremum (:func:`peak_slip` for the positive one).

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    fy : float or array_like
        Lateral force F_y [N] along +y.
    camber : float or array_like
        Camber γ [rad].
    load : float or array_like
        Normal load N [N].
    fx : float or array_like, default 0.0
        Longitudinal force F_x [N] on the same tyre.

    Returns
    -------
    float or ndarray
        Slip angle λ [rad].
    """
    if _all_scalars(fy, camber, load, fx):
        return _lateral_slip_impl(p, fy, camber, load, fx, _FLOAT)
    return _lateral_slip_impl(p, *_arrays(fy, camber, load, fx), _NUMPY)


def peak_slip(p: TyreParams, camber, load, fx=0.0):
    """Slip angle at which F_y reaches its positive maximum.

    Analytic: where B (λ_eq + S_H) = tan(π / (2C)), i.e. C arctan(·) = π/2. For larger slip the
    force falls ("beyond grip"). With N ≤ 0 or |F_x| ≥ D0 it tends continuously to −(C_γ/C_λ) γ.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    camber : float or array_like
        Camber γ [rad].
    load : float or array_like
        Normal load N [N].
    fx : float or array_like, default 0.0
        Longitudinal force F_x [N].

    Returns
    -------
    float or ndarray
        Slip angle λ_peak [rad] (the negative-side extremum, by oddness, is at −λ_peak(−γ)).
    """
    if _all_scalars(camber, load, fx):
        return _peak_impl(p, camber, load, fx, _FLOAT)[0]
    return _peak_impl(p, *_arrays(camber, load, fx), _NUMPY)[0]


def peak_force(p: TyreParams, camber, load, fx=0.0):
    """Positive maximum of F_y over slip, D + S_V [N], reached at :func:`peak_slip`.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    camber : float or array_like
        Camber γ [rad].
    load : float or array_like
        Normal load N [N]; N ≤ 0 gives 0.
    fx : float or array_like, default 0.0
        Longitudinal force F_x [N]; the friction ellipse gives D = sqrt(D0² − F_x²).

    Returns
    -------
    float or ndarray
        Peak lateral force [N] along +y.
    """
    if _all_scalars(camber, load, fx):
        return _peak_impl(p, camber, load, fx, _FLOAT)[1]
    return _peak_impl(p, *_arrays(camber, load, fx), _NUMPY)[1]


def outside_data(p: TyreParams, slip):
    """Whether a slip angle lies outside the tyre data, |λ| > λ_max.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    slip : float or array_like
        Slip angle λ [rad].

    Returns
    -------
    bool or ndarray of bool
        True where the point is outside the data (a warning, not a failure).
    """
    if _all_scalars(slip):
        return abs(slip) > p.slip_max_rad
    return np.abs(np.asarray(slip, dtype=float)) > p.slip_max_rad


# --------------------------------------------------------------------------------------------------
# Moments about the road normal
# --------------------------------------------------------------------------------------------------


def _trail_impl(p: TyreParams, slip, m):
    return p.trail0_m * m.maximum(1.0 - m.abs(slip) / p.slip_max_rad, 0.0)


def _twisting_impl(p: TyreParams, camber, load, m):
    return p.twist_coeff_m_per_rad * m.maximum(load * 1.0, 0.0) * camber


def pneumatic_trail(p: TyreParams, slip):
    """Pneumatic trail t = t0 (1 − |λ|/λ_max), floored at 0 [m].

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    slip : float or array_like
        Slip angle λ [rad].

    Returns
    -------
    float or ndarray
        Distance [m] by which the lateral force acts behind the contact point (≥ 0).
    """
    if _all_scalars(slip):
        return _trail_impl(p, slip, _FLOAT)
    return _trail_impl(p, np.asarray(slip, dtype=float), _NUMPY)


def aligning_moment(p: TyreParams, slip, fy):
    """Self-aligning moment −t·F_y about the road normal [N·m].

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    slip : float or array_like
        Slip angle λ [rad] (sets the trail).
    fy : float or array_like
        Lateral force F_y [N] along +y.

    Returns
    -------
    float or ndarray
        Moment about +z (road normal) on the wheel [N·m]: the force acts t behind the contact.
    """
    if _all_scalars(slip, fy):
        return -_trail_impl(p, slip, _FLOAT) * fy
    slip, fy = _arrays(slip, fy)
    return -_trail_impl(p, slip, _NUMPY) * fy


def twisting_moment(p: TyreParams, camber, load):
    """Twisting moment M1·γ about the road normal [N·m], M1 = twist_coeff · N.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    camber : float or array_like
        Camber γ [rad].
    load : float or array_like
        Normal load N [N]; N ≤ 0 gives 0.

    Returns
    -------
    float or ndarray
        Moment about +z on the wheel [N·m]; positive camber turns the wheel toward +y (its lean).
    """
    if _all_scalars(camber, load):
        return _twisting_impl(p, camber, load, _FLOAT)
    return _twisting_impl(p, *_arrays(camber, load), _NUMPY)


def normal_moment(p: TyreParams, slip, camber, load, fy):
    """Total tyre moment about the road normal: aligning −t·F_y plus twisting M1·γ [N·m].

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    slip : float or array_like
        Slip angle λ [rad].
    camber : float or array_like
        Camber γ [rad].
    load : float or array_like
        Normal load N [N].
    fy : float or array_like
        Lateral force F_y [N].

    Returns
    -------
    float or ndarray
        Moment about +z on the wheel, applied at the contact point [N·m].
    """
    if _all_scalars(slip, camber, load, fy):
        m, args = _FLOAT, (slip, camber, load, fy)
    else:
        m, args = _NUMPY, _arrays(slip, camber, load, fy)
    slip, camber, load, fy = args
    return -_trail_impl(p, slip, m) * fy + _twisting_impl(p, camber, load, m)


# --------------------------------------------------------------------------------------------------
# Longitudinal force and rolling resistance
# --------------------------------------------------------------------------------------------------


def _longitudinal_impl(p: TyreParams, kappa, load, m):
    dx = p.long_peak * m.maximum(load * 1.0, 0.0)
    bx = p.long_stiffness / (p.long_shape_c * p.long_peak)   # so Dx Cx Bx = long_stiffness · N
    return dx * m.sin(p.long_shape_c * m.atan(bx * kappa))


def longitudinal_force(p: TyreParams, kappa, load):
    """Longitudinal tyre force F_x = D_x sin(C_x arctan(B_x κ)) [N].

    D_x = long_peak · N, C_x = long_shape_c, and B_x = long_stiffness / (C_x long_peak), so the
    slope at κ = 0 is long_stiffness · N. Odd in κ; zero for N ≤ 0. Not in the seed: our documented
    law.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    kappa : float or array_like
        Longitudinal slip κ (dimensionless), positive when driving (wheel surface faster than the
        ground), e.g. κ = (ω r_roll − v_x) / |v_x|.
    load : float or array_like
        Normal load N [N].

    Returns
    -------
    float or ndarray
        F_x [N], positive forward.
    """
    if _all_scalars(kappa, load):
        return _longitudinal_impl(p, kappa, load, _FLOAT)
    return _longitudinal_impl(p, *_arrays(kappa, load), _NUMPY)


def _longitudinal_slip_impl(p: TyreParams, fx, load, m):
    dx = m.maximum(p.long_peak * m.maximum(load * 1.0, 0.0), _D0_FLOOR_N)
    bx = p.long_stiffness / (p.long_shape_c * p.long_peak)
    q = m.minimum(m.maximum(fx / dx, -1.0), 1.0)
    return m.tan(m.asin(q) / p.long_shape_c) / bx


def longitudinal_slip(p: TyreParams, fx, load):
    """Longitudinal slip κ that gives the force ``fx``: the inverse of :func:`longitudinal_force`.

    Valid on the rising branch (|κ| below the force peak); |F_x| beyond the peak D_x gives the
    slip at the peak.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    fx : float or array_like
        Longitudinal force F_x [N], positive forward.
    load : float or array_like
        Normal load N [N].

    Returns
    -------
    float or ndarray
        κ (dimensionless), positive when driving.
    """
    if _all_scalars(fx, load):
        return _longitudinal_slip_impl(p, fx, load, _FLOAT)
    return _longitudinal_slip_impl(p, *_arrays(fx, load), _NUMPY)


def rolling_resistance_moment(p: TyreParams, load, rolling_radius):
    """Magnitude f_w · N · r_roll of the axle-moment model's moment about the axle [N·m].

    Only the magnitude, for estimates (e.g. the drive torque that holds a speed); the moment
    both paths apply, in either model, is :func:`rolling_resistance_moments`.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    load : float or array_like
        Normal load N [N]; N ≤ 0 gives 0.
    rolling_radius : float or array_like
        Rolling radius r_roll, axle to contact perpendicular to the axle [m].

    Returns
    -------
    float or ndarray
        Moment magnitude (≥ 0 for r_roll ≥ 0) [N·m].
    """
    if _all_scalars(load, rolling_radius):
        m = _FLOAT
    else:
        m = _NUMPY
        load, rolling_radius = _arrays(load, rolling_radius)
    return p.rolling_resistance * m.maximum(load * 1.0, 0.0) * rolling_radius


def rolling_resistance_arm(p: TyreParams, wheel_radius):
    """Shift d = f_w · r of the normal force ahead of the contact (thesis eq. 2.26) [m].

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    wheel_radius : float or array_like
        The wheel's outer radius r = ρ + t [m].

    Returns
    -------
    float or ndarray
        d [m].
    """
    return p.rolling_resistance * wheel_radius


def _rolling_resistance_impl(f_w, shifted, wheel_radius, m, load, camber, rolling_radius):
    n = m.maximum(load * 1.0, 0.0)
    if shifted:
        # the normal force N n at d f ahead of the contact: (d f) × (N n) = −d N l
        return -f_w * wheel_radius * n, 0.0 * n
    # −f_w N r_roll a, with the axle a = cos γ l − sin γ n
    mag = f_w * n * rolling_radius
    return -mag * m.cos(camber), mag * m.sin(camber)


def rolling_resistance_moments(p: TyreParams, load, camber, wheel_radius, rolling_radius):
    """Rolling-resistance moment on a wheel rolling forward, about its contact, tyre frame [N·m].

    The one formula both paths apply, in the model ``p.rolling_resistance_model`` selects:

    * ``"shifted-normal"`` (the seed's; Cossalter's M_y = −d·N, thesis eqs. 2.25–2.26): the
      normal force acts d = f_w·r ahead of the contact along the heading x. Its moment about the
      contact is ``(d x) × (N z) = −d N y``: about the road-plane lateral axis, whatever the
      camber. On a cambered wheel that axis is not the axle: with the axle a = cos γ y − sin γ z
      and the wheel's in-plane radial line e = sin γ y + cos γ z, y = cos γ a + sin γ e, so the
      moment is −d N cos γ about the axle and −d N sin γ about e, the part that reaches the
      steering axis (about f_w·r·N·sin φ·cos ε of steering torque).
    * ``"axle-moment"``: a pure moment −f_w·N·r_roll about the axle, i.e.
      ``−f_w N r_roll (cos γ y − sin γ z)``; no part about e, so none about the steering axis.

    Either is a couple, not a force: a longitudinal force −f_w·N at the contact of a free wheel
    would be cancelled by the wheel's own slip. The moment has no component about x.

    Parameters
    ----------
    p : TyreParams
        Tyre parameters (``rolling_resistance`` f_w and ``rolling_resistance_model``).
    load : float or array_like
        Normal load N [N]; N ≤ 0 gives 0.
    camber : float or array_like
        Camber γ [rad], positive leaning toward +y.
    wheel_radius : float or array_like
        The wheel's outer radius r = ρ + t [m], which sets the shift d = f_w·r.
    rolling_radius : float or array_like
        Rolling radius r_roll, axle to contact perpendicular to the axle [m] (axle-moment model).

    Returns
    -------
    tuple
        ``(M_y, M_z)`` [N·m]: the moment about the tyre's lateral axis y (in the road plane, to
        the left) and about the road normal z, for a wheel rolling forward; the caller reverses
        it for a wheel rolling backward. Floats when every input is a Python number.
    """
    shifted = p.rolling_resistance_model == SHIFTED_NORMAL
    if _all_scalars(load, camber, wheel_radius, rolling_radius):
        return _rolling_resistance_impl(p.rolling_resistance, shifted, wheel_radius, _FLOAT,
                                        load, camber, rolling_radius)
    wheel_radius, load, camber, rolling_radius = _arrays(wheel_radius, load, camber,
                                                         rolling_radius)
    return _rolling_resistance_impl(p.rolling_resistance, shifted, wheel_radius, _NUMPY, load,
                                    camber, rolling_radius)


def rolling_resistance_kernel(p: TyreParams, wheel_radius: float):
    """A float-only :func:`rolling_resistance_moments` for one wheel, parameters bound once.

    Parameters
    ----------
    p : TyreParams
        The tyre.
    wheel_radius : float
        The wheel's outer radius r [m].

    Returns
    -------
    callable
        ``moments(load [N], camber [rad], rolling_radius [m]) -> (M_y, M_z)`` [N·m], the same
        formula (one implementation) without the per-call type dispatch.
    """
    # a partial (called from C: no extra Python frame) of the one implementation
    return functools.partial(_rolling_resistance_impl, p.rolling_resistance,
                             p.rolling_resistance_model == SHIFTED_NORMAL, float(wheel_radius),
                             _FLOAT)


# --------------------------------------------------------------------------------------------------
# Float-only entry points for per-step loops: the same formulas, without type dispatch.
# --------------------------------------------------------------------------------------------------


def tyre_forces_float(p: TyreParams, slip: float, camber: float, load: float,
                      kappa: float) -> tuple:
    """Everything a simulation step needs from one tyre, for Python floats only.

    Same formulas as :func:`longitudinal_force`, :func:`lateral_force` (with that F_x in the
    friction ellipse) and :func:`normal_moment`, skipping the per-call type dispatch (about a
    third of the cost of a call on floats).

    Returns
    -------
    tuple
        ``(F_x [N], F_y [N], M_z [N·m] about the road normal)``.
    """
    fx = _longitudinal_impl(p, kappa, load, _FLOAT)
    fy = _lateral_force_impl(p, slip, camber, load, fx, _FLOAT)
    mz = -_trail_impl(p, slip, _FLOAT) * fy + _twisting_impl(p, camber, load, _FLOAT)
    return fx, fy, mz


def tyre_forces_kernel(p: TyreParams, split: bool = False):
    """A fast float-only :func:`tyre_forces_float` for one tyre: parameters bound once.

    The returned function ``forces(slip, camber, load, kappa) -> (F_x, F_y, M_z)`` evaluates
    the same formulas as :func:`tyre_forces_float` with every parameter (and the constants
    ``d1 N0`` and ``B_x``) pre-extracted into closure variables and the backend calls written
    as :mod:`math` functions and conditional expressions, so one call costs about a third of
    :func:`tyre_forces_float` (no attribute look-ups, no backend namespace, one Python call
    instead of four). Every operation is the reference's in the same order (``max(a, b)`` as
    ``b if b > a else a``, which is what the builtin does, NaN included), so the results are
    the reference's to round-off; ``tests/test_tyre.py`` checks them on random inputs.

    Parameters
    ----------
    p : TyreParams
        The tyre.
    split : bool
        Return the moment's two parts instead of ``M_z``: ``(F_x, F_y, t, M_t)`` with the
        pneumatic trail t [m] and the twisting moment M_t [N·m], ``M_z = −t F_y + M_t`` (for a
        lateral force that lags the law's, whose aligning moment is then ``−t F_y,lagged``).

    Returns
    -------
    callable
        ``forces(slip [rad], camber [rad], load [N], kappa) -> (F_x [N], F_y [N], M_z [N·m])``
        for Python floats (signs and frame as in the module docstring).
    """
    sin, atan, sqrt = math.sin, math.atan, math.sqrt
    long_peak, long_c = p.long_peak, p.long_shape_c
    bx = p.long_stiffness / (p.long_shape_c * p.long_peak)
    d1n0, d2, n0 = p.d1 * p.nominal_load_N, p.d2, p.nominal_load_N
    d4, d5, d6, d7 = p.d4, p.d5, p.d6, p.d7
    shape_c, ratio = p.shape_c, p.camber_ratio
    trail0, slip_max, twist = p.trail0_m, p.slip_max_rad, p.twist_coeff_m_per_rad
    c_floor, d0_floor = _STIFFNESS_FLOOR_N_PER_RAD, _D0_FLOOR_N
    e_floor2 = ELLIPSE_FLOOR * ELLIPSE_FLOOR

    def forces(slip: float, camber: float, load: float, kappa: float) -> tuple:
        n = load * 1.0
        n = 0.0 if 0.0 > n else n                          # max(load, 0)
        fx = long_peak * n * sin(long_c * atan(bx * kappa))
        g2 = camber * camber
        c0 = d1n0 + d2 * (n - n0)
        c_lambda = (c_floor if c_floor > c0 else c0) / (1.0 + d5 * g2)
        d0 = d4 * n / (1.0 + d7 * g2)
        d0_div = d0_floor if d0_floor > d0 else d0
        q = fx / d0_div
        e2 = 1.0 - q * q
        e = sqrt(e_floor2 if e_floor2 > e2 else e2)
        sv0 = d6 * n * camber
        x = (c_lambda * (slip + ratio * camber) / e - sv0 * e) / (shape_c * d0_div)
        fy = e * (d0 * sin(shape_c * atan(x)) + sv0)
        tr = 1.0 - abs(slip) / slip_max
        if split:
            return fx, fy, trail0 * (0.0 if 0.0 > tr else tr), twist * n * camber
        return fx, fy, -(trail0 * (0.0 if 0.0 > tr else tr)) * fy + twist * n * camber

    return forces


# --------------------------------------------------------------------------------------------------
# Array entry point for the steady solver's batched evaluation: the same formulas.
# --------------------------------------------------------------------------------------------------


def tyre_moments_arrays(p: TyreParams, slip, camber, load, fx, wheel_radius: float,
                        rolling_radius) -> tuple:
    """Lateral force and every moment of one tyre over a batch, for float arrays only.

    The formulas of :func:`lateral_force`, :func:`aligning_moment`, :func:`twisting_moment`
    and :func:`rolling_resistance_moments` in one call, without their per-call type dispatch
    (the steady solver evaluates a few states at a time, where that dispatch is a fifth of
    the cost).

    Parameters
    ----------
    p : TyreParams
        Tyre parameters.
    slip, camber, load, fx, rolling_radius : ndarray
        Slip angle λ [rad], camber γ [rad], normal load N [N], longitudinal force F_x [N] and
        rolling radius [m], arrays of one shape.
    wheel_radius : float
        The wheel's outer radius r = ρ + t [m].

    Returns
    -------
    tuple
        ``(F_y [N], aligning moment [N·m], twisting moment [N·m], M_y [N·m], M_z [N·m])``,
        the last two the rolling-resistance moment about the tyre's lateral axis and its
        normal, as :func:`rolling_resistance_moments`.
    """
    fy = _lateral_force_impl(p, slip, camber, load, fx, _NUMPY)
    m_align = -_trail_impl(p, slip, _NUMPY) * fy
    m_twist = _twisting_impl(p, camber, load, _NUMPY)
    m_lat, m_norm = _rolling_resistance_impl(p.rolling_resistance,
                                             p.rolling_resistance_model == SHIFTED_NORMAL,
                                             wheel_radius, _NUMPY, load, camber, rolling_radius)
    return fy, m_align, m_twist, m_lat, m_norm


# --------------------------------------------------------------------------------------------------
# Complex-step entry point: the same formulas on complex arrays (cornering.bike.dynamics).
# --------------------------------------------------------------------------------------------------


def _cs_abs(x):
    return np.where(np.real(x) < 0.0, -x, x)


#: A NumPy backend whose abs decides by the real part, so that an input's imaginary part (a
#: complex-step perturbation) is carried through as a derivative; NumPy's maximum and minimum
#: already order complex numbers by their real parts first.
_COMPLEX = SimpleNamespace(**{**vars(_NUMPY), "abs": _cs_abs})


def tyre_forces_complex(p: TyreParams, slip, camber, load, kappa) -> tuple:
    """Longitudinal and lateral force, pneumatic trail and twisting moment, complex-step safe.

    The formulas of :func:`longitudinal_force`, :func:`lateral_force` (with that F_x in the
    friction ellipse), :func:`pneumatic_trail` and :func:`twisting_moment`, on NumPy arrays that
    may be complex: branches (abs, the floors) are decided by the real part, so
    ``Im f(x + i h) / h`` is the derivative of ``f`` (complex-step differentiation).

    Returns
    -------
    tuple
        ``(F_x [N], F_y [N], trail [m], M_twist [N·m])`` in the tyre frame of the module docstring.
    """
    m = _COMPLEX
    fx = _longitudinal_impl(p, kappa, load, m)
    fy = _lateral_force_impl(p, slip, camber, load, fx, m)
    return fx, fy, _trail_impl(p, slip, m), _twisting_impl(p, camber, load, m)


def rolling_resistance_complex(p: TyreParams, load, camber, wheel_radius, rolling_radius):
    """:func:`rolling_resistance_moments` on NumPy arrays that may be complex (complex step).

    Returns
    -------
    tuple
        ``(M_y, M_z)`` [N·m] about the tyre's lateral axis and the road normal, for a wheel
        rolling forward, in the model ``p.rolling_resistance_model`` names.
    """
    return _rolling_resistance_impl(p.rolling_resistance,
                                    p.rolling_resistance_model == SHIFTED_NORMAL, wheel_radius,
                                    _COMPLEX, load, camber, rolling_radius)
