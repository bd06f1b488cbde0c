"""Vehicle and mission data of Rea (2001) Chs. 7-8 as frozen dataclasses.

* :data:`REA_TWO_STAGE` — the Ch. 7 two-stage vehicle "loosely based on the Kistler K-1" (Tables 7.1-7.7).
* :data:`REA_SINGLE_STAGE_GUIDANCE` — the Ch. 8 single-stage guidance vehicle (Table 8.1; everything else
  as Ch. 7).

Reading choices (the thesis is silent; see docs/models.md): maximum thrust T_max = (T/W) m_o g0 with the
lift-off mass m_o of the whole stack, the same for every stage ("Both stages are assumed to have the same
engine characteristics", Ch. 7); g0 = 9.80665 m/s^2; thrust along body +X.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .aerodynamics import SimplifiedAerodynamics
from .constants import EARTH_REA, Planet
from .launch_site import LaunchSite
from .orbits import OrbitTarget
from .propulsion import Engine


@dataclass(frozen=True)
class Stage:
    """One stage (Rea Table 7.2).

    Attributes
    ----------
    initial_mass:
        Stage total mass at ignition, without the stages above it [kg].
    propellant_fraction:
        Propellant mass over stage total mass [-].
    """

    initial_mass: float
    propellant_fraction: float

    @property
    def propellant_mass(self) -> float:
        """[kg]"""
        return self.initial_mass * self.propellant_fraction

    @property
    def dry_mass(self) -> float:
        """Burnout (structure) mass, dropped at staging [kg]."""
        return self.initial_mass * (1.0 - self.propellant_fraction)


@dataclass(frozen=True)
class PathLimits:
    """Trajectory constraints (Rea Table 7.5, applied in every stage).

    Attributes
    ----------
    max_dynamic_pressure:
        q_max [Pa] (15 kPa).
    max_sensed_acceleration_g:
        |a_sensed| limit in units of g0 [-] (4).
    """

    max_dynamic_pressure: float = 15_000.0
    max_sensed_acceleration_g: float = 4.0


@dataclass(frozen=True)
class LaunchVehicle:
    """A multi-stage launcher with one engine type, its aerodynamics and the planet it flies around.

    Attributes
    ----------
    name:
        Human-readable identifier.
    stages:
        Stages from first (bottom) to last.
    engine:
        Engine shared by all stages (Table 7.4).
    aerodynamics:
        Simplified aerodynamic model (Table 7.3); ``aerodynamics.reference_area`` is A_ref [m^2].
    planet:
        Planet model (Table 7.1).
    """

    name: str
    stages: tuple
    engine: Engine = field(default_factory=Engine)
    aerodynamics: SimplifiedAerodynamics = field(default_factory=SimplifiedAerodynamics)
    planet: Planet = EARTH_REA

    @property
    def initial_mass(self) -> float:
        """Lift-off mass m_o, sum of all stage masses [kg]."""
        return sum(s.initial_mass for s in self.stages)

    @property
    def max_thrust(self) -> float:
        """T_max = (T/W) m_o g0 [N], common to all stages (4.5070e6 N for Rea's vehicles)."""
        return self.engine.max_thrust(self.initial_mass)

    @property
    def exhaust_velocity(self) -> float:
        """V_exit = g0 Isp [m/s]."""
        return self.engine.exhaust_velocity

    @property
    def reference_area(self) -> float:
        """A_ref [m^2]."""
        return self.aerodynamics.reference_area

    def stage_initial_mass(self, index: int) -> float:
        """Stack mass at ignition of stage ``index`` (0-based): that stage plus all above it [kg]."""
        return sum(s.initial_mass for s in self.stages[index:])

    def stage_mass_bounds(self, index: int) -> tuple:
        """(min, max) mass [kg] during stage ``index`` (Rea eq. 6.49-6.50):
        m_i (1 - f_p,i) + sum_{j>i} m_j <= m <= sum_{j>=i} m_j."""
        upper = self.stage_initial_mass(index)
        return upper - self.stages[index].propellant_mass, upper

    @property
    def final_dry_mass(self) -> float:
        """Smallest possible final mass: last stage burnt out [kg]."""
        return self.stages[-1].dry_mass


@dataclass(frozen=True)
class AscentMission:
    """A vehicle, where it starts, what it must respect and where it must go.

    Attributes
    ----------
    vehicle:
        The launcher.
    launch_site:
        Table 7.6.
    limits:
        Table 7.5.
    target:
        Burnout orbit (Table 7.7 / 8.1).
    """

    vehicle: LaunchVehicle
    launch_site: LaunchSite
    limits: PathLimits
    target: OrbitTarget


REA_TWO_STAGE_VEHICLE = LaunchVehicle(
    name="Rea 2001 Ch. 7 two-stage (K-1-like)",
    stages=(Stage(248_950.0, 0.8324), Stage(134_040.0, 0.88217)),
)
"""Tables 7.1-7.4: m_o = 382,990 kg, T_max = 4.5070e6 N, Isp 300 s, A_ref 61 m^2."""

REA_SINGLE_STAGE_VEHICLE = LaunchVehicle(
    name="Rea 2001 Ch. 8 single-stage guidance vehicle",
    stages=(Stage(382_990.0, 0.99),),
)
"""Table 8.1: m_o = 382,990 kg, propellant fraction 0.99; engine, aero and planet as Ch. 7."""

REA_TARGET_400KM_28DEG = OrbitTarget.circular(400_000.0, 28.0, EARTH_REA)
"""Tables 7.7 / 8.1: circular 400 km, 28 deg (R_f = 6771 km, V_f = 7672.61 m/s)."""

REA_TWO_STAGE = AscentMission(REA_TWO_STAGE_VEHICLE, LaunchSite(), PathLimits(), REA_TARGET_400KM_28DEG)
"""The Ch. 7 problem data (Tables 7.1-7.7)."""

REA_SINGLE_STAGE_GUIDANCE = AscentMission(REA_SINGLE_STAGE_VEHICLE, LaunchSite(), PathLimits(),
                                          REA_TARGET_400KM_28DEG)
"""The Ch. 8 guidance problem data (Table 8.1 + Tables 7.1, 7.3-7.6)."""
