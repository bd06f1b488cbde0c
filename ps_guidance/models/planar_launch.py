"""2-D launch to a circular orbit (Rea 2001 Ch. 4-5, Table 4.1): data and dynamics in the three coordinate
systems Rea compared. Generic (floats / numpy / CasADi).

Model: planar flight over a spherical, non-rotating Table 7.1 Earth, exponential atmosphere (App. C.1),
constant C_D, no lift, perfectly expanded engine (dm/dt = -|T| / (g0 Isp)). Drag opposes the Earth-relative
(= inertial, non-rotating) velocity. Sensed acceleration = (T + D) / m.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ._ops import ops_for
from .atmosphere import ExponentialAtmosphere
from .constants import EARTH_REA_NON_ROTATING, STANDARD_GRAVITY, Planet
from .gravity import gravity_acceleration_planar


@dataclass(frozen=True)
class PlanarLaunchVehicle:
    """Rea Table 4.1 ("(P_c)" in the dynamic-pressure row is a PDF garble for Pa).

    Attributes
    ----------
    initial_altitude:
        [m] (10).
    initial_speed:
        [m/s] (10, vertical; the normal-tangential form is singular at V = 0).
    initial_mass:
        m_o [kg] (100,000).
    propellant_fraction:
        [-] (0.99).
    drag_coefficient:
        C_D [-] (0.6).
    reference_area:
        A_ref [m^2] (40).
    specific_impulse:
        Isp [s] (300).
    thrust_to_weight:
        T_max / (m_o g0) [-] (1.5).
    max_dynamic_pressure:
        [Pa] (14,000).
    max_sensed_acceleration_g:
        [-] (3).
    target_altitude:
        Circular orbit altitude [m] (400 km).
    planet, atmosphere:
        Non-rotating Table 7.1 Earth; App. C.1 exponential atmosphere.
    """

    initial_altitude: float = 10.0
    initial_speed: float = 10.0
    initial_mass: float = 100_000.0
    propellant_fraction: float = 0.99
    drag_coefficient: float = 0.6
    reference_area: float = 40.0
    specific_impulse: float = 300.0
    thrust_to_weight: float = 1.5
    max_dynamic_pressure: float = 14_000.0
    max_sensed_acceleration_g: float = 3.0
    target_altitude: float = 400_000.0
    planet: Planet = EARTH_REA_NON_ROTATING
    atmosphere: ExponentialAtmosphere = field(default_factory=ExponentialAtmosphere)

    @property
    def max_thrust(self) -> float:
        """[N] (1.4710e6)."""
        return self.thrust_to_weight * self.initial_mass * STANDARD_GRAVITY

    @property
    def exhaust_velocity(self) -> float:
        """g0 Isp [m/s]."""
        return STANDARD_GRAVITY * self.specific_impulse

    @property
    def min_mass(self) -> float:
        """(1 - f_p) m_o [kg] (1000)."""
        return self.initial_mass * (1.0 - self.propellant_fraction)

    @property
    def target_radius(self) -> float:
        """[m]"""
        return self.planet.radius + self.target_altitude

    @property
    def target_speed(self) -> float:
        """Circular speed at the target [m/s] (7672.61)."""
        return (self.planet.mu / self.target_radius) ** 0.5


REA_PLANAR_LAUNCH = PlanarLaunchVehicle()
"""Rea Table 4.1."""


def _drag_factor(vehicle, altitude, ops):
    return -0.5 * vehicle.atmosphere.density(altitude, ops=ops) * vehicle.drag_coefficient * vehicle.reference_area


def cartesian_dynamics(rx, ry, vx, vy, m, tx, ty, vehicle: PlanarLaunchVehicle, ops=None):
    """Rea eq. 4.5 (Cartesian): returns (dRx, dRy, dVx, dVy, dm) and the drag (Dx, Dy) [N] (eq. 4.6)."""
    ops = ops or ops_for(rx, ry, vx, vy, m, tx, ty)
    r = ops.sqrt(rx * rx + ry * ry)
    v = ops.sqrt(vx * vx + vy * vy)
    k = _drag_factor(vehicle, r - vehicle.planet.radius, ops) * v
    dx, dy = k * vx, k * vy
    gx, gy = gravity_acceleration_planar(rx, ry, vehicle.planet.mu, ops=ops)
    mdot = -ops.sqrt(tx * tx + ty * ty) / vehicle.exhaust_velocity
    return (vx, vy, (tx + dx) / m + gx, (ty + dy) / m + gy, mdot), (dx, dy)


def radial_transverse_dynamics(r, theta, v_r, v_theta, m, t_r, t_theta, vehicle: PlanarLaunchVehicle, ops=None):
    """Rea eq. 4.35 (radial-transverse polar): (dR, dtheta, dV_R, dV_theta, dm) and drag (D_R, D_theta)."""
    ops = ops or ops_for(r, theta, v_r, v_theta, m, t_r, t_theta)
    v = ops.sqrt(v_r * v_r + v_theta * v_theta)
    k = _drag_factor(vehicle, r - vehicle.planet.radius, ops) * v
    d_r, d_t = k * v_r, k * v_theta
    g = vehicle.planet.mu / (r * r)
    mdot = -ops.sqrt(t_r * t_r + t_theta * t_theta) / vehicle.exhaust_velocity
    return (v_r, v_theta / r, (t_r + d_r) / m - g + v_theta * v_theta / r,
            (t_theta + d_t) / m - v_r * v_theta / r, mdot), (d_r, d_t)


def normal_tangential_dynamics(r, theta, v, gamma, m, thrust, alpha, vehicle: PlanarLaunchVehicle, ops=None):
    """Rea eq. 4.61 (normal-tangential; eq. 4.58's "V cos theta / R" misprint corrected to V cos gamma / R):
    (dR, dtheta, dV, dgamma, dm) and the drag magnitude D [N]. Singular at V = 0."""
    ops = ops or ops_for(r, theta, v, gamma, m, thrust, alpha)
    drag = -_drag_factor(vehicle, r - vehicle.planet.radius, ops) * v * v
    g = vehicle.planet.mu / (r * r)
    cg, sg = ops.cos(gamma), ops.sin(gamma)
    return (v * sg, v * cg / r, thrust * ops.cos(alpha) / m - drag / m - g * sg,
            thrust * ops.sin(alpha) / (m * v) - g * cg / v + v * cg / r, -thrust / vehicle.exhaust_velocity), drag


def planar_dynamic_pressure(altitude, speed_squared, vehicle: PlanarLaunchVehicle, ops=None):
    """q = 1/2 rho V^2 [Pa] (eq. 4.7)."""
    return 0.5 * vehicle.atmosphere.density(altitude, ops=ops) * speed_squared
