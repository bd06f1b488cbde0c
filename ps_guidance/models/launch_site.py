"""Launch-site initial state and attitude (Rea 2001 Appendix D, Table 7.6).

Frames: inertial I (planet-centred, Z = spin axis, X through longitude 0 at t = 0); topocentric launch
frame L with X_L south, Y_L east, Z_L up (App. D); body B with X along the direction of travel and Z
nominally "down".
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .attitude import euler_zyx_from_matrix, quaternion_from_matrix, thesis_quaternion_from_matrix
from .constants import Planet


@dataclass(frozen=True)
class LaunchSite:
    """Launch conditions (Rea Table 7.6).

    Attributes
    ----------
    latitude_deg, longitude_deg:
        Inertial latitude lambda_o and longitude L_o at t = 0 [deg] (28, 0).
    altitude:
        Initial altitude above the sphere [m] (10; the vehicle cannot start at rest, §6.6).
    vertical_velocity:
        Initial Earth-relative vertical velocity [m/s] (10).
    elevation_deg:
        Elevation E_L of body +X above the local horizontal [deg] (90 = vertical).
    azimuth_deg:
        Azimuth A_Z [deg] (90; with E_L = 90 deg it only orients body Z towards east, it does not
        force an easterly launch).
    """

    latitude_deg: float = 28.0
    longitude_deg: float = 0.0
    altitude: float = 10.0
    vertical_velocity: float = 10.0
    elevation_deg: float = 90.0
    azimuth_deg: float = 90.0


def launch_to_body_matrix(elevation: float, azimuth: float) -> np.ndarray:
    """A_L/B [-] (eq. D.1), angles in rad: maps body components into launch-frame components."""
    ce, se, ca_, sa = math.cos(elevation), math.sin(elevation), math.cos(azimuth), math.sin(azimuth)
    return np.array([[-ce * ca_, sa, -se * ca_], [ce * sa, ca_, se * sa], [se, 0.0, -ce]])


def inertial_from_launch_matrix(latitude: float, longitude: float) -> np.ndarray:
    """A_I/L [-] (eq. D.3), angles in rad: columns are south, east, up in inertial components."""
    cl, sl, cL, sL = math.cos(latitude), math.sin(latitude), math.cos(longitude), math.sin(longitude)
    return np.array([[sl * cL, -sL, cl * cL], [sl * sL, cL, cl * sL], [-cl, 0.0, sl]])


class InitialState(NamedTuple):
    """Inertial initial state and attitude at the launch site."""

    position: np.ndarray
    """R_I [m]."""
    velocity: np.ndarray
    """V_I [m/s] (includes the planet's rotation)."""
    attitude_matrix: np.ndarray
    """A_I/B body -> inertial [-]."""
    quaternion: np.ndarray
    """ROS (x, y, z, w) body -> inertial."""
    thesis_quaternion: np.ndarray
    """Rea (q1, q2, q3, q4) (eqs. 6.61-6.64)."""
    euler_zyx: tuple
    """(Psi, Theta, Phi) [rad] (eqs. 6.68-6.70)."""


def launch_initial_state(site: LaunchSite, planet: Planet) -> InitialState:
    """Rea App. D: R_I = A_I/L (R_L + R_P k_L), V_I = A_I/L V_L + Omega x R_I, A_I/B = A_I/L A_L/B
    (eqs. D.4-D.6) with R_L = (0, 0, h), V_L = (0, 0, vertical velocity)."""
    a_il = inertial_from_launch_matrix(math.radians(site.latitude_deg), math.radians(site.longitude_deg))
    a_lb = launch_to_body_matrix(math.radians(site.elevation_deg), math.radians(site.azimuth_deg))
    r_i = a_il @ np.array([0.0, 0.0, site.altitude + planet.radius])
    omega = np.array([0.0, 0.0, planet.rotation_rate])
    v_i = a_il @ np.array([0.0, 0.0, site.vertical_velocity]) + np.cross(omega, r_i)
    a_ib = a_il @ a_lb
    return InitialState(r_i, v_i, a_ib, quaternion_from_matrix(a_ib), thesis_quaternion_from_matrix(a_ib),
                        euler_zyx_from_matrix(a_ib))
