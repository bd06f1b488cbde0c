"""Terminal orbit targets, their NLP constraints (Rea 2001 eqs. 6.30-6.37) and orbital elements for reports
(Tables 8.2-8.5).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .constants import STANDARD_GRAVITY, Planet


@dataclass(frozen=True)
class OrbitTarget:
    """Burnout conditions of Rea Ch. 6: radius, speed, flight-path angle, inclination (node free).

    Attributes
    ----------
    radius:
        |R_f| [m].
    speed:
        |V_f| [m/s] (inertial).
    flight_path_angle:
        gamma_f [rad], angle of V_f above the local horizontal.
    inclination:
        i_f [rad].
    """

    radius: float
    speed: float
    flight_path_angle: float
    inclination: float

    @classmethod
    def circular(cls, altitude: float, inclination_deg: float, planet: Planet) -> "OrbitTarget":
        """Circular orbit at ``altitude`` [m] and ``inclination_deg`` [deg]: gamma = 0,
        V = sqrt(mu / R) (Table 7.7: 400 km, e = 0, 28 deg -> R 6771 km, V 7672.61 m/s)."""
        radius = planet.radius + altitude
        return cls(radius, math.sqrt(planet.mu / radius), 0.0, math.radians(inclination_deg))


def terminal_constraint_residuals(rx, ry, rz, vx, vy, vz, target: OrbitTarget):
    """Residuals (all 0 at the target), Rea eqs. 6.30, 6.31, 6.33, 6.37, generic (numpy / CasADi):

    * |R|^2 - R_f^2                                                      (6.30)
    * |V|^2 - V_f^2                                                      (6.31)
    * R.V - R_f V_f sin gamma_f                                          (6.33)
    * (R_x V_y - R_y V_x) - R_f V_f cos gamma_f cos i_f  (h_z = h cos i)  (6.37)

    Returned unscaled [m^2, m^2/s^2, m^2/s, m^2/s]; divide by R_f^2, V_f^2, R_f V_f for O(1) NLP rows.
    """
    rv = target.radius * target.speed
    return (
        rx * rx + ry * ry + rz * rz - target.radius**2,
        vx * vx + vy * vy + vz * vz - target.speed**2,
        rx * vx + ry * vy + rz * vz - rv * math.sin(target.flight_path_angle),
        rx * vy - ry * vx - rv * math.cos(target.flight_path_angle) * math.cos(target.inclination),
    )


class OrbitalElements(NamedTuple):
    """Osculating Keplerian elements of an inertial state (angles in rad, lengths in m)."""

    semi_major_axis: float
    eccentricity: float
    inclination: float
    raan: float
    argument_of_perigee: float
    true_anomaly: float
    flight_path_angle: float
    radius: float
    speed: float
    perigee_radius: float
    apogee_radius: float


def orbital_elements(r, v, mu: float) -> OrbitalElements:
    """Elements of position ``r`` [m] and inertial velocity ``v`` [m/s] (numpy (3,)).

    a from vis-viva (1/a = 2/r - v^2/mu), e from the eccentricity vector, i = acos(h_z/|h|),
    gamma = asin(R.V / (|R||V|)). RAAN / argument of perigee / true anomaly are nan where undefined
    (equatorial / circular).
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    rn, vn = float(np.linalg.norm(r)), float(np.linalg.norm(v))
    h = np.cross(r, v)
    hn = float(np.linalg.norm(h))
    energy = 0.5 * vn * vn - mu / rn
    a = -mu / (2.0 * energy) if energy != 0.0 else math.inf
    e_vec = np.cross(v, h) / mu - r / rn
    e = float(np.linalg.norm(e_vec))
    inc = math.acos(max(-1.0, min(1.0, h[2] / hn)))
    node = np.array([-h[1], h[0], 0.0])
    nn = float(np.linalg.norm(node))
    raan = math.atan2(node[1], node[0]) % (2 * math.pi) if nn > 1e-12 * hn else math.nan
    if e > 1e-11 and nn > 1e-12 * hn:
        argp = math.atan2(np.dot(np.cross(node, e_vec), h) / hn, np.dot(node, e_vec)) % (2 * math.pi)
    else:
        argp = math.nan
    nu = math.atan2(np.dot(np.cross(e_vec, r), h) / hn, np.dot(e_vec, r)) % (2 * math.pi) if e > 1e-11 else math.nan
    gamma = math.asin(max(-1.0, min(1.0, float(np.dot(r, v)) / (rn * vn))))
    p = hn * hn / mu
    return OrbitalElements(a, e, inc, raan, argp, nu, gamma, rn, vn, p / (1.0 + e),
                           p / (1.0 - e) if e < 1.0 else math.inf)


def trim_burn_mass_fraction(mass_fraction: float, target_speed: float, actual_speed: float,
                            specific_impulse: float, g0: float = STANDARD_GRAVITY) -> float:
    """Mass fraction after an impulsive burn of dv = |V_target - V_actual| (rocket equation):
    m_trim = m exp(-dv / (g0 Isp)) — the "Mass Fraction After Impulsive Trim Burn" rows of Rea Tables
    8.2-8.5 (speeds in the same unit, m/s)."""
    return mass_fraction * math.exp(-abs(target_speed - actual_speed) / (g0 * specific_impulse))
