"""3-D Cartesian translational equations of motion of Rea (2001) Ch. 6, generic over floats, numpy arrays
and CasADi symbols (the guidance NLP and any vectorised post-processing use this module).

    dR/dt = V,   dV/dt = (T_I + A_I) / m + g,   dm/dt = -T / V_exit          (eqs. 6.2, 6.6; 6.2 misprints
                                                                              "R_dot = V_dot")
    T_I = T R(q) e_x                     thrust along body +X (6.71-6.73)
    A_I = q_dyn A_ref R(q) C_B           aerodynamic force (6.78-6.79, 6.90)
    g = -mu R / |R|^3                    (6.74-6.77)
    V_rel = V - Omega x R (- wind),  V_B = R(q)^T V_rel,  M = |V_rel| / a(h),  q_dyn = 1/2 rho |V_rel|^2
    a_sensed = (T_I + A_I) / m           (6.22 in the form Rea finally used, Ch. 8.5.1)

States: R = (R_x, R_y, R_z) [m], V = (V_x, V_y, V_z) [m/s] planet-centred inertial, m [kg]. Controls: thrust
magnitude T [N] and the ROS (x, y, z, w) body -> inertial quaternion (Rea's (q1..q4) = (-x, -y, -z, w)), or
[ours] the body axes themselves (:class:`~.attitude.BodyAxes`, e.g. the frame of a thrust-direction control).
Vectors are passed as 3-tuples of components (each a float, a numpy array or a CasADi expression, e.g.
the 1 x N row of one state over all LGL nodes) — the componentwise form in which Rea writes Ch. 6.

``atmosphere`` must accept the same kind of argument: :class:`~.atmosphere.SmoothAtmosphere` or
:class:`~.atmosphere.ExponentialAtmosphere` for CasADi, :class:`~.atmosphere.UsStandardAtmosphere1976`
for numbers. ``aerodynamics`` likewise (Simplified: any; SmoothTabular: CasADi or numbers; Tabular:
numbers). The speed of sound is only evaluated if ``aerodynamics.uses_mach``.
"""
from __future__ import annotations

from typing import NamedTuple

from ._ops import ops_for
from .airdata import body_relative_velocity, dynamic_pressure, relative_velocity
from .attitude import BodyAxes, body_to_inertial_components
from .constants import STANDARD_GRAVITY, Planet
from .gravity import gravity_acceleration
from .propulsion import thrust_vector


class FlightQuantities(NamedTuple):
    """Everything the EOM compute on the way (for path constraints, reports and tests)."""

    altitude: object
    """h = |R| - R_P [m]."""
    density: object
    """rho [kg/m^3]."""
    relative_velocity: tuple
    """V_rel inertial [m/s]."""
    body_velocity: tuple
    """V_B [m/s] (homogeneous rotation: scaled by |q|^2, exact for unit q)."""
    mach: object
    """Mach number (None if the aerodynamic model does not use it)."""
    dynamic_pressure: object
    """q [Pa]."""
    thrust: tuple
    """T_I [N]."""
    aerodynamic_force: tuple
    """A_I [N]."""
    gravity: tuple
    """g [m/s^2]."""
    sensed_acceleration: tuple
    """(T_I + A_I) / m [m/s^2]."""


def flight_quantities(position, velocity, mass, thrust, quaternion, *, planet: Planet, atmosphere, aerodynamics,
                      wind=(0.0, 0.0, 0.0), ops=None) -> FlightQuantities:
    """Evaluate the Ch. 6 force model at one state/control (or elementwise over many); ``quaternion``: the
    (x, y, z, w) attitude or a :class:`~.attitude.BodyAxes`."""
    rx, ry, rz = position
    vx, vy, vz = velocity
    axes = quaternion if isinstance(quaternion, BodyAxes) else None
    attitude = (*axes.x, *axes.y, *axes.z) if axes is not None else tuple(quaternion)
    ops = ops or ops_for(rx, ry, rz, vx, vy, vz, mass, thrust, *attitude)
    radius = ops.sqrt(rx * rx + ry * ry + rz * rz)
    altitude = radius - planet.radius
    vrel = relative_velocity(rx, ry, rz, vx, vy, vz, planet.rotation_rate, wind)
    if axes is None:
        qx, qy, qz, qw = quaternion
        vb = body_relative_velocity(qx, qy, qz, qw, *vrel)
    else:
        vb = axes.to_body(*vrel)
    density = atmosphere.density(altitude)
    q_dyn = dynamic_pressure(density, *vrel)
    mach = None
    if aerodynamics.uses_mach:
        mach = ops.sqrt(vrel[0] * vrel[0] + vrel[1] * vrel[1] + vrel[2] * vrel[2]) / atmosphere.speed_of_sound(altitude)
    cb = aerodynamics.body_coefficients(*vb, mach, ops=ops)
    force_scale = q_dyn * aerodynamics.reference_area
    if axes is None:
        aero = body_to_inertial_components(qx, qy, qz, qw, force_scale * cb[0], force_scale * cb[1],
                                           force_scale * cb[2])
        thrust_i = thrust_vector(thrust, qx, qy, qz, qw)
    else:
        aero = axes.to_inertial(force_scale * cb[0], force_scale * cb[1], force_scale * cb[2])
        thrust_i = tuple(thrust * c for c in axes.x)
    g = gravity_acceleration(rx, ry, rz, planet.mu, ops=ops)
    sensed = tuple((thrust_i[k] + aero[k]) / mass for k in range(3))
    return FlightQuantities(altitude, density, vrel, vb, mach, q_dyn, thrust_i, aero, g, sensed)


class TranslationalRates(NamedTuple):
    """Time derivatives of the Ch. 6 state."""

    position_rate: tuple
    """dR/dt = V [m/s]."""
    velocity_rate: tuple
    """dV/dt [m/s^2]."""
    mass_rate: object
    """dm/dt [kg/s]."""


def translational_dynamics(position, velocity, mass, thrust, quaternion, *, planet: Planet, atmosphere,
                           aerodynamics, exhaust_velocity: float, wind=(0.0, 0.0, 0.0), ops=None) -> TranslationalRates:
    """Right-hand side of Rea eqs. 6.2 and 6.6 (for the D method; for D² use ``velocity_rate`` with
    V = D_NN R). ``exhaust_velocity`` = g0 Isp [m/s]."""
    fq = flight_quantities(position, velocity, mass, thrust, quaternion, planet=planet, atmosphere=atmosphere,
                           aerodynamics=aerodynamics, wind=wind, ops=ops)
    acc = tuple(fq.sensed_acceleration[k] + fq.gravity[k] for k in range(3))
    return TranslationalRates(tuple(velocity), acc, -thrust / exhaust_velocity)


def sensed_acceleration_squared(fq: FlightQuantities):
    """|a_sensed|^2 [m^2/s^4]: the smooth path-constraint form of Rea eq. 6.25 (<= (n g0)^2)."""
    ax, ay, az = fq.sensed_acceleration
    return ax * ax + ay * ay + az * az


def sensed_acceleration_g(fq: FlightQuantities, ops=None):
    """|a_sensed| / g0 [-] (Table 7.5 limit: 4)."""
    ops = ops or ops_for(*fq.sensed_acceleration)
    return ops.sqrt(sensed_acceleration_squared(fq)) / STANDARD_GRAVITY
