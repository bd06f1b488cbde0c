"""Goddard rocket data and dynamics (Rea 2001 Ch. 3, Tables 3.1-3.2, eqs. 3.1, 3.57, 3.60).

Vertical flight over a spherical, non-rotating Table 7.1 Earth with Rea's exponential atmosphere (App. C.1):

    dR/dt = V,   dV/dt = (T - D)/m - mu/R^2,   dm/dt = -T / (g0 Isp),   D = 1/2 rho V^2 C_D A_ref
    (Rea writes D = 1/2 rho V^2 C_D A_ref, i.e. drag always opposing an upward V; with V >= 0 enforced by
    the bounds this equals 1/2 rho V|V| C_D A_ref, which is what :func:`goddard_dynamics` uses.)

Note the thesis bounds allow -T_max <= T <= T_max, and then dm/dt = -T/(g0 Isp) > 0 for T < 0: negative
thrust *adds* mass. :func:`goddard_dynamics` takes ``negative_thrust_adds_mass`` to choose (default True =
thesis). Problems should normally bound T >= 0.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ._ops import ops_for
from .atmosphere import ExponentialAtmosphere
from .constants import EARTH_REA_NON_ROTATING, STANDARD_GRAVITY, Planet


@dataclass(frozen=True)
class GoddardStage:
    """One Goddard stage.

    Attributes
    ----------
    initial_mass:
        Stage mass at ignition without upper stages [kg].
    propellant_fraction:
        Propellant / stage mass [-].
    """

    initial_mass: float
    propellant_fraction: float

    @property
    def dry_mass(self) -> float:
        """[kg]"""
        return self.initial_mass * (1.0 - self.propellant_fraction)


@dataclass(frozen=True)
class GoddardRocket:
    """Rea Tables 3.1 / 3.2 (aero, engine and T_max shared by all stages).

    Attributes
    ----------
    stages:
        Stages, first to last.
    drag_coefficient:
        C_D [-] (0.2).
    reference_area:
        A_ref [m^2] (10).
    specific_impulse:
        Isp [s] (300).
    thrust_to_weight:
        T_max / (m_o g0) [-] (2).
    planet, atmosphere:
        Non-rotating Table 7.1 Earth; App. C.1 exponential atmosphere.
    """

    stages: tuple
    drag_coefficient: float = 0.2
    reference_area: float = 10.0
    specific_impulse: float = 300.0
    thrust_to_weight: float = 2.0
    planet: Planet = EARTH_REA_NON_ROTATING
    atmosphere: ExponentialAtmosphere = field(default_factory=ExponentialAtmosphere)

    @property
    def initial_mass(self) -> float:
        """m_o [kg] (5000)."""
        return sum(s.initial_mass for s in self.stages)

    @property
    def max_thrust(self) -> float:
        """T_max = (T/W) m_o g0 [N] (98,066.5 N)."""
        return self.thrust_to_weight * self.initial_mass * STANDARD_GRAVITY

    @property
    def exhaust_velocity(self) -> float:
        """g0 Isp [m/s] (2941.995)."""
        return STANDARD_GRAVITY * self.specific_impulse

    def stage_mass_bounds(self, index: int) -> tuple:
        """(min, max) mass [kg] in stage ``index`` (Rea eqs. 3.84-3.105): phase 1 [3200, 5000], phase 2
        [800, 2000] for Table 3.2; [2000, 5000] for Table 3.1."""
        upper = sum(s.initial_mass for s in self.stages[index:])
        return upper - self.stages[index].initial_mass * self.stages[index].propellant_fraction, upper


GODDARD_SINGLE_STAGE = GoddardRocket(stages=(GoddardStage(5000.0, 0.6),))
"""Rea Table 3.1."""

GODDARD_TWO_STAGE = GoddardRocket(stages=(GoddardStage(3000.0, 0.6), GoddardStage(2000.0, 0.6)))
"""Rea Table 3.2 (each stage propellant fraction 0.6: "Each stage has the same mass fraction of propellant")."""


def goddard_dynamics(radius, speed, mass, thrust, rocket: GoddardRocket, negative_thrust_adds_mass: bool = True,
                     ops=None):
    """(dR/dt, dV/dt, dm/dt) of Rea eq. 3.1; generic (floats / numpy / CasADi).

    ``negative_thrust_adds_mass=False`` uses |T| in the mass equation (smooth sqrt(T^2 + eps) is left to the
    problem, since |T| is not differentiable at 0).
    """
    ops = ops or ops_for(radius, speed, mass, thrust)
    rho = rocket.atmosphere.density(radius - rocket.planet.radius, ops=ops)
    drag = 0.5 * rho * speed * ops.fabs(speed) * rocket.drag_coefficient * rocket.reference_area
    gravity = rocket.planet.mu / (radius * radius)
    burn = thrust if negative_thrust_adds_mass else ops.fabs(thrust)
    return speed, (thrust - drag) / mass - gravity, -burn / rocket.exhaust_velocity
