"""Air data: co-rotating atmosphere, wind-relative velocity, Mach number, dynamic pressure and the
aerodynamic angles of Rea (2001) §6.6 (eqs. 6.80-6.106).

All component functions are generic (floats, numpy arrays, CasADi).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._ops import ops_for
from .attitude import inertial_to_body_components

AIR_DATA_DYNAMIC_PRESSURE = "dynamic_pressure[Pa]"
"""Name of an air-data reading in ``MeasuredState.extra`` (and ``VehicleState.extra_state_names``): the
measured dynamic pressure [Pa]. Optional: a state without it, or with it NaN (no reading), is still a state."""
AIR_DATA_AIRSPEED = "airspeed[m/s]"
"""The measured true airspeed [m/s] (wind-relative), the air-data reading that goes with the dynamic pressure:
together they give the density the vehicle flies in, rho = 2 q / V_air^2, free of the wind."""
AIR_DATA_READINGS = (AIR_DATA_DYNAMIC_PRESSURE, AIR_DATA_AIRSPEED)


def relative_velocity(rx, ry, rz, vx, vy, vz, rotation_rate, wind=(0.0, 0.0, 0.0)):
    """Velocity relative to the local air, V_rel = V - Omega x R - W [m/s] (Rea eqs. 6.81-6.86 plus wind).

    The atmosphere co-rotates with the planet about inertial +Z at ``rotation_rate`` [rad/s]:
    Omega x R = (-Omega R_y, Omega R_x, 0). ``wind`` is the air velocity relative to that co-rotating
    atmosphere, in inertial components [m/s] (Rea models none: 6.6.7).
    """
    return (vx + rotation_rate * ry - wind[0], vy - rotation_rate * rx - wind[1], vz - wind[2])


def speed(vx, vy, vz, ops=None):
    """|V| [m/s]."""
    ops = ops or ops_for(vx, vy, vz)
    return ops.sqrt(vx * vx + vy * vy + vz * vz)


def dynamic_pressure(density, vx, vy, vz):
    """q = 1/2 rho |V_rel|^2 [Pa] (Rea eq. 6.80; smooth, no square root)."""
    return 0.5 * density * (vx * vx + vy * vy + vz * vz)


def mach_number(vx, vy, vz, speed_of_sound, ops=None):
    """M = |V_rel| / a (Rea eq. 6.91)."""
    return speed(vx, vy, vz, ops) / speed_of_sound


def body_relative_velocity(qx, qy, qz, qw, vrx, vry, vrz):
    """V_B = R(q)^T V_rel (Rea eqs. 6.88-6.89), with q the ROS (x, y, z, w) body -> inertial quaternion."""
    return inertial_to_body_components(qx, qy, qz, qw, vrx, vry, vrz)


class AerodynamicAngles(NamedTuple):
    """Aerodynamic angles [rad] of a body-frame relative velocity (Rea eqs. 6.92-6.103)."""

    angle_of_attack: float
    """alpha: tan alpha = V_Bz / V_Bx."""
    sideslip: float
    """beta: sin beta = V_By / |V_B|."""
    total_angle_of_attack: float
    """alpha_tot: cos alpha_tot = V_Bx / |V_B|, in [0, pi]."""
    aerodynamic_roll: float
    """phi: tan phi = V_By / V_Bz (the direction of the crossflow in the body Y-Z plane)."""


def aerodynamic_angles(vbx, vby, vbz, ops=None) -> AerodynamicAngles:
    """alpha = atan2(V_Bz, V_Bx), beta = asin(V_By/|V_B|), alpha_tot = atan2(sqrt(V_By²+V_Bz²), V_Bx),
    phi = atan2(V_By, V_Bz).

    These satisfy cos alpha_tot = cos alpha cos beta and tan phi = tan beta / sin alpha (eqs. 6.105-6.106).
    alpha_tot and phi are not differentiable at zero crossflow, so the NLP force models avoid them (see
    :mod:`.aerodynamics`); alpha and beta are smooth wherever V_Bx > 0, Rea's assumption (§6.6).
    alpha_tot uses atan2 rather than acos for accuracy near 0 and pi.
    """
    ops = ops or ops_for(vbx, vby, vbz)
    v = ops.sqrt(vbx * vbx + vby * vby + vbz * vbz)
    crossflow = ops.sqrt(vby * vby + vbz * vbz)
    return AerodynamicAngles(
        ops.atan2(vbz, vbx),
        ops.asin(vby / v),
        ops.atan2(crossflow, vbx),
        ops.atan2(vby, vbz),
    )


def local_east_north_up(rx, ry, rz):
    """Unit vectors (east, north, up) in inertial components at inertial position R, for a planet spinning
    about +Z (numpy; undefined on the spin axis)."""
    r = np.array([rx, ry, rz], dtype=float)
    up = r / np.linalg.norm(r)
    east = np.array([-up[1], up[0], 0.0])
    east /= np.linalg.norm(east)
    north = np.cross(up, east)
    return east, north, up


class AltitudeWindProfile:
    """Horizontal wind vs altitude, relative to the co-rotating atmosphere (a truth-simulator dispersion;
    Rea models no wind).

    Parameters
    ----------
    altitudes:
        Increasing geometric altitudes [m].
    east, north:
        Wind velocity components towards east and north [m/s] at those altitudes (linear interpolation,
        held constant outside).
    planet_radius:
        R_P [m] for h = |R| - R_P.

    Calling ``profile(t, rx, ry, rz)`` returns the wind in inertial components [m/s]: the signature the truth
    dynamics expect of any wind model.
    """

    def __init__(self, altitudes, east, north, planet_radius: float):
        self.altitudes = np.asarray(altitudes, dtype=float)
        self.east = np.asarray(east, dtype=float)
        self.north = np.asarray(north, dtype=float)
        self.planet_radius = float(planet_radius)

    def __call__(self, t, rx, ry, rz):
        r = (rx * rx + ry * ry + rz * rz) ** 0.5
        h = r - self.planet_radius
        w_east = float(np.interp(h, self.altitudes, self.east))
        w_north = float(np.interp(h, self.altitudes, self.north))
        e, n, _ = local_east_north_up(rx, ry, rz)
        return tuple((w_east * e + w_north * n).tolist())

    @property
    def key(self) -> tuple:
        """The profile as nested tuples of floats (hashable: a cache key for the open-loop yardsticks)."""
        return (tuple(self.altitudes.tolist()), tuple(self.east.tolist()), tuple(self.north.tolist()),
                self.planet_radius)

    @classmethod
    def from_key(cls, key: tuple) -> "AltitudeWindProfile":
        altitudes, east, north, radius = key
        return cls(altitudes, east, north, radius)

    def _interpolate(self, h, values, ops):
        """``np.interp(h, altitudes, values)`` written as a sum of ramps (held constant outside the knots), in
        the elementary functions of ``ops``: the same function on every backend, so the NLP of an open-loop
        yardstick flies exactly the truth's profile (its kinks included)."""
        knots, result = self.altitudes, float(values[0])
        slope_before = 0.0
        for k in range(len(knots)):
            slope_after = (float((values[k + 1] - values[k]) / (knots[k + 1] - knots[k]))
                           if k + 1 < len(knots) else 0.0)
            change = slope_after - slope_before
            if change != 0.0:
                result = result + change * ops.fmax(h - float(knots[k]), 0.0)
            slope_before = slope_after
        return result

    def components(self, rx, ry, rz, ops=None):
        """The wind in inertial components at R, on any backend (floats, numpy arrays, CasADi symbols): the
        profile's east/north speeds at h = |R| − R_P along the local east (Ω̂ × R̂, normalised) and north."""
        ops = ops or ops_for(rx, ry, rz)
        r = ops.sqrt(rx * rx + ry * ry + rz * rz)
        rho = ops.sqrt(rx * rx + ry * ry)            # distance from the spin axis
        h = r - self.planet_radius
        w_east = self._interpolate(h, self.east, ops)
        w_north = self._interpolate(h, self.north, ops)
        east = (-ry / rho, rx / rho, 0.0)
        # north = up × east with up = R / r
        north = (-rz * rx / (r * rho), -rz * ry / (r * rho), rho / r)
        return tuple(w_east * east[k] + w_north * north[k] for k in range(3))
