"""Physical constants and the planet used by Rea (2001).

Sources
-------
* Table 7.1 (Rea 2001, "Planet Definition"): planet radius 6371 km, gravitational parameter
  3.986012e14 m^3/s^2, rotation rate 7.2722e-5 rad/s, the last "estimated by dividing 2*pi by the number of
  seconds in 24 hours". We keep the defining expression 2*pi/86400 s = 7.2722052e-5 rad/s: it reproduces the
  Appendix D launch velocity V_I,y = 409.0810 m/s to 1e-4 m/s, the rounded 7.2722e-5 does not (409.0807).
  (The true sidereal rate is 7.292115e-5 rad/s; the thesis value is kept to reproduce the thesis.)
* Chs. 3-5 never state their planet; we use the same Table 7.1 Earth, non-rotating (the natural reading).
* g0, the standard gravity that converts specific impulse to exhaust velocity (V_exit = g0 * Isp, eq. 6.6)
  and sets thrust-to-weight ratios, is never given in the thesis. [ours] 9.80665 m/s^2 (the SI standard
  value): with it the Table 8.2-8.5 trim-burn mass fractions are reproduced to the printed 6th decimal,
  with mu/R_P^2 = 9.8203 m/s^2 they are not.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

STANDARD_GRAVITY = 9.80665
"""g0 [m/s^2]: standard gravity for Isp <-> exhaust velocity and thrust/weight ratios. [ours, SI value]"""


@dataclass(frozen=True)
class Planet:
    """A spherical, uniformly rotating planet with inverse-square gravity (Rea 2001 Ch. 6 assumption 5).

    Attributes
    ----------
    radius:
        Mean (spherical) radius R_P [m]. Altitude is h = |R| - R_P everywhere in this package.
    mu:
        Gravitational parameter mu [m^3/s^2].
    rotation_rate:
        Rotation rate Omega_P about the inertial +Z axis [rad/s] (Z = spin axis, Rea Ch. 6).
    """

    radius: float
    mu: float
    rotation_rate: float

    @property
    def surface_gravity(self) -> float:
        """mu / R_P^2 [m/s^2] (9.82027 m/s^2 for Table 7.1; the thesis' acceleration unit, eq. 3.28-3.32)."""
        return self.mu / self.radius**2

    def circular_speed(self, altitude: float) -> float:
        """Circular orbit speed sqrt(mu / (R_P + h)) [m/s] at altitude ``altitude`` [m]."""
        return math.sqrt(self.mu / (self.radius + altitude))

    def non_rotating(self) -> "Planet":
        """The same planet with Omega_P = 0 (Rea Chs. 3-5)."""
        return Planet(radius=self.radius, mu=self.mu, rotation_rate=0.0)


EARTH_REA = Planet(radius=6_371_000.0, mu=3.986012e14, rotation_rate=2.0 * math.pi / 86_400.0)
"""Rea (2001) Table 7.1 Earth: R_P = 6371 km, mu = 3.986012e14 m^3/s^2, Omega_P = 2*pi/86400 rad/s."""

EARTH_REA_NON_ROTATING = EARTH_REA.non_rotating()
"""Table 7.1 Earth without rotation: the planet of the Goddard (Ch. 3) and 2-D launch (Chs. 4-5) problems."""
