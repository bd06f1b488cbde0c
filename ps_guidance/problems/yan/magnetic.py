"""Geomagnetic field and attitude models of Yan (2006) Ch. III (Secs. 3.1–3.3), for numpy and CasADi.

* Tilted dipole rotating with the Earth (Eqs. 3.1–3.3): B = (μ_f/R³)[3(p̂·R̂)R̂ − p̂],
  p̂ = (sin θ'_m cos α_m, sin θ'_m sin α_m, cos θ'_m), α_m = α_G0 + ω_E t + φ'_m, t = 0 at the ascending node.
  θ'_m = 168.6°, φ'_m = 109.3° are Wertz (1978) App. H (1975 field), which Yan cites but does not print;
  α_G0 is not given anywhere (see :data:`GREENWICH_ANGLE_DEG`).
* Inertial → orbit DCM (Eq. 3.18) with the sign of row 3, column 3 corrected to −sin u sin i (the seed prints
  +; nadir is −r̂ and r̂_Z = sin u sin i).
* Orbit → body DCM from the scalar-last quaternion (Eq. 3.17) and the kinematics (Eqs. 3.13–3.16).
"""
from __future__ import annotations

import math

import numpy as np

MU_EARTH = 3.986004418e14          # m³/s² [NOT IN SEED, standard]
R_EARTH = 6378137.0                # m [NOT IN SEED, standard]
EARTH_RATE = 7.2921159e-5          # rad/s, dα_G/dt
DIPOLE_STRENGTH = 7.943e15         # Wb·m = T·m³, μ_f (Sec. 3.2.1)
DIPOLE_COELEVATION_DEG = 168.6     # θ'_m, Wertz (1978) App. H
DIPOLE_LONGITUDE_DEG = 109.3       # φ'_m, Wertz (1978) App. H
# α_G0 is epoch-dependent and not in the seed. 13.3° puts the first field maximum of the orbit at
# ≈1211 s, the t₁ = 1211.2 s Yan quotes (the other root, 95.4°, gives 233.3 s instead of 231.4 s).
GREENWICH_ANGLE_DEG = 13.3


def _ops(x):
    """(sin, cos, vertcat-like stack) for numpy or CasADi arguments."""
    try:
        import casadi as ca
        if isinstance(x, (ca.SX, ca.MX, ca.DM)):
            return ca.sin, ca.cos, lambda *v: ca.vertcat(*v)
    except ImportError:  # pragma: no cover
        pass
    return np.sin, np.cos, lambda *v: np.array(v)


def inertial_to_orbit(u, inclination, raan, sin=np.sin, cos=np.cos):
    """Rows of R_oe (Eq. 3.18, row 3 column 3 sign corrected) as nested tuples."""
    su, cu, si, ci, sO, cO = sin(u), cos(u), sin(inclination), cos(inclination), sin(raan), cos(raan)
    return ((-su * cO - cu * ci * sO, -su * sO + cu * ci * cO, cu * si),
            (-si * sO, si * cO, -ci),
            (-cu * cO + su * ci * sO, -cu * sO - su * ci * cO, -su * si))


def dipole_field_orbit(t, radius, orbit_rate, inclination, raan=0.0, greenwich_deg=GREENWICH_ANGLE_DEG,
                       coelevation_deg=DIPOLE_COELEVATION_DEG, longitude_deg=DIPOLE_LONGITUDE_DEG):
    """Field (T) in the orbit frame for a circular orbit, u = ω0 t: the tilted, rotating dipole."""
    sin, cos, stack = _ops(t)
    u = orbit_rate * t
    su, cu = sin(u), cos(u)
    si, ci, sO, cO = math.sin(inclination), math.cos(inclination), math.sin(raan), math.cos(raan)
    r_hat = (cO * cu - sO * su * ci, sO * cu + cO * su * ci, su * si)
    theta_m = math.radians(coelevation_deg)
    alpha = math.radians(greenwich_deg + longitude_deg) + EARTH_RATE * t
    p_hat = (math.sin(theta_m) * cos(alpha), math.sin(theta_m) * sin(alpha), math.cos(theta_m))
    dot = p_hat[0] * r_hat[0] + p_hat[1] * r_hat[1] + p_hat[2] * r_hat[2]
    scale = DIPOLE_STRENGTH / radius ** 3
    b_inertial = [scale * (3.0 * dot * r_hat[k] - p_hat[k]) for k in range(3)]
    rows = inertial_to_orbit(u, inclination, raan, sin, cos)
    return stack(*[rows[j][0] * b_inertial[0] + rows[j][1] * b_inertial[1] + rows[j][2] * b_inertial[2]
                   for j in range(3)])


def orbit_to_body(q1, q2, q3, q4):
    """R_bo (Eq. 3.17), scalar-last quaternion of body w.r.t. orbit, as nested tuples."""
    return ((q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4, 2 * (q1 * q2 + q3 * q4), 2 * (q1 * q3 - q2 * q4)),
            (2 * (q1 * q2 - q3 * q4), -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4, 2 * (q2 * q3 + q1 * q4)),
            (2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4), -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4))


def quaternion_rates(q1, q2, q3, q4, w1, w2, w3):
    """Eqs. 3.13–3.16 with the body rate relative to the orbit frame."""
    return (0.5 * (w1 * q4 - w2 * q3 + w3 * q2), 0.5 * (w1 * q3 + w2 * q4 - w3 * q1),
            0.5 * (-w1 * q2 + w2 * q1 + w3 * q4), 0.5 * (-w1 * q1 - w2 * q2 - w3 * q3))


def circular_orbit(altitude_m: float) -> tuple[float, float]:
    """(radius m, orbital rate rad/s) of a circular orbit."""
    radius = R_EARTH + altitude_m
    return radius, math.sqrt(MU_EARTH / radius ** 3)


__all__ = ["dipole_field_orbit", "inertial_to_orbit", "orbit_to_body", "quaternion_rates", "circular_orbit",
           "GREENWICH_ANGLE_DEG", "MU_EARTH", "R_EARTH", "EARTH_RATE", "DIPOLE_STRENGTH"]
