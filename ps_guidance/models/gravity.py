"""Inverse-square (point-mass) gravity, Rea (2001) eqs. 6.74-6.77 and 3.60 / 4.8.

All functions work on floats, numpy arrays (elementwise, e.g. one entry per LGL node) and CasADi symbols; see
:mod:`ps_guidance.models._ops`.
"""
from __future__ import annotations

from ._ops import ops_for


def gravity_acceleration(rx, ry, rz, mu, ops=None):
    """Gravitational acceleration g = -mu R / |R|^3 [m/s^2] (eqs. 6.74-6.77).

    Parameters
    ----------
    rx, ry, rz:
        Planet-centred inertial position components [m].
    mu:
        Gravitational parameter [m^3/s^2].

    Returns
    -------
    (gx, gy, gz) [m/s^2].
    """
    ops = ops or ops_for(rx, ry, rz)
    r2 = rx * rx + ry * ry + rz * rz
    # -mu / r^3 written as -mu / (r2 * sqrt(r2)): one sqrt, no power function (cheaper, same in all backends)
    factor = -mu / (r2 * ops.sqrt(r2))
    return factor * rx, factor * ry, factor * rz


def gravity_acceleration_planar(rx, ry, mu, ops=None):
    """2-D Cartesian gravity g = -mu R / |R|^3 [m/s^2] (Rea eq. 4.8)."""
    ops = ops or ops_for(rx, ry)
    r2 = rx * rx + ry * ry
    factor = -mu / (r2 * ops.sqrt(r2))
    return factor * rx, factor * ry


def gravity_magnitude(radius, mu):
    """|g| = mu / R^2 [m/s^2] at distance ``radius`` [m] from the planet centre (Rea eq. 3.60)."""
    return mu / (radius * radius)
