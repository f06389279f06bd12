"""Contact of a toroidal tyre with a surface: the geometry shared by the solver and the simulation.

A wheel has centre ``c``, unit spin axis ``a`` (the wheel's left axle), torus centre-circle radius
``rho`` and crown radius ``t`` (outer radius ``r = rho + t``). At the contact the surface has unit
normal ``n``. Then

* ``u = -(n - (n·a) a) / |n - (n·a) a|`` is the unit vector in the wheel plane pointing most
  toward the surface;
* the contact point is ``P = c + rho·u - t·n``;
* the camber γ is the angle between the wheel plane and ``n``, ``sin γ = -a·n``, positive when the
  wheel top leans toward ``+a`` (to the wheel's left);
* the rolling radius, axle to contact perpendicular to the axle, is ``rho + t·cos γ``;
* the contact frame has ``f = (a × n)/|a × n|`` (forward, in the surface plane) and
  ``l = n × f`` (lateral, to the wheel's left, in the surface plane).

Two implementations of the same formulas: :func:`torus_contact` on numpy arrays of any leading
shape (the solver evaluates many turns at once), and :func:`torus_contact_scalar` on plain tuples,
about fifty times faster per call, for the simulation's per-step loop. A test keeps them equal.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Contact(NamedTuple):
    """Contact geometry of one wheel (arrays of shape (..., 3) or (...,))."""

    point: np.ndarray      #: contact point P on the surface [m]
    down: np.ndarray       #: u, unit vector in the wheel plane toward the surface
    forward: np.ndarray    #: f, unit forward direction in the surface plane
    lateral: np.ndarray    #: l, unit lateral direction (wheel's left) in the surface plane
    camber: np.ndarray     #: γ [rad], positive leaning toward the wheel's left
    rolling_radius: np.ndarray  #: rho + t cos γ [m]


def _einsum_dot(a, b):
    return np.einsum("...i,...i->...", a, b)


#: numpy's vector-dot ufunc where there is one (numpy 2), about 2.5 times faster on small arrays
_vecdot = getattr(np, "vecdot", _einsum_dot)


def dot(a, b):
    """Dot product along the last axis of real (..., 3) arrays (broadcast)."""
    return _vecdot(a, b)


def cross(a, b):
    """Cross product along the last axis; several times faster than np.cross on (n, 3) rows."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def torus_contact(centre, axis, rho, t, normal) -> Contact:
    """Torus contact on a surface with local unit normal ``normal`` (numpy, batched).

    Parameters
    ----------
    centre, axis, normal : array_like, shape (..., 3)
        Wheel centre [m], unit spin axis (wheel's left), unit surface normal.
    rho, t : float or array_like
        Torus centre-circle radius and crown radius [m].
    """
    centre = np.asarray(centre, dtype=float)
    axis = np.asarray(axis, dtype=float)
    normal = np.asarray(normal, dtype=float)
    na = dot(normal, axis)[..., None]
    v = normal - na * axis
    # |v| = |a × n| = sqrt(1 − (n·a)²) for unit a and n: one norm serves u, f and l
    inv = 1.0 / np.sqrt(dot(v, v))[..., None]
    u = -v * inv
    point = centre + _column(rho) * u - _column(t) * normal
    f = cross(axis, normal) * inv
    lat = (axis - na * normal) * inv      # n × (a × n) = a − (n·a) n
    camber = np.arcsin(np.minimum(np.maximum(-na[..., 0], -1.0), 1.0))    # np.clip, cheaper
    return Contact(point, u, f, lat, camber, rho + t * np.cos(camber))


def _column(r):
    """A radius (float or array (...)) ready to scale vectors (..., 3)."""
    return r if isinstance(r, float) else np.asarray(r)[..., None]


def torus_contact_scalar(centre, axis, rho: float, t: float, normal):
    """Same as :func:`torus_contact` for one wheel, on 3-tuples with the ``math`` module.

    Returns
    -------
    tuple
        ``(point, forward, lateral, camber, rolling_radius)``, vectors as 3-tuples.
    """
    cx, cy, cz = centre
    ax, ay, az = axis
    nx, ny, nz = normal
    na = nx * ax + ny * ay + nz * az
    vx, vy, vz = nx - na * ax, ny - na * ay, nz - na * az
    inv = 1.0 / math.sqrt(vx * vx + vy * vy + vz * vz)
    point = (cx - rho * vx * inv - t * nx, cy - rho * vy * inv - t * ny,
             cz - rho * vz * inv - t * nz)
    fx, fy, fz = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
    inv = 1.0 / math.sqrt(fx * fx + fy * fy + fz * fz)
    fx, fy, fz = fx * inv, fy * inv, fz * inv
    lat = (ny * fz - nz * fy, nz * fx - nx * fz, nx * fy - ny * fx)
    s = -na
    camber = math.asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
    return point, (fx, fy, fz), lat, camber, rho + t * math.cos(camber)
