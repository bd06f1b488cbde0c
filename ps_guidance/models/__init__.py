"""Physics models shared by the guidance NLP (CasADi) and the truth simulator (numpy): Rea (2001) Chs. 3-8.

Importing this package does not import CasADi; only the smooth NLP models (:class:`SmoothAtmosphere`,
:class:`SmoothTabularAerodynamics`) and CasADi arguments do. See docs/models.md for conventions, units and
sources.
"""
from .aerodynamics import (AeroTable, AxialCorrectedAerodynamics, MachBasis, SimplifiedAerodynamics,
                           SmoothTabularAerodynamics, TabularAerodynamics)
from .airdata import (AIR_DATA_AIRSPEED, AIR_DATA_DYNAMIC_PRESSURE, AIR_DATA_READINGS, AerodynamicAngles,
                      AltitudeWindProfile, aerodynamic_angles, body_relative_velocity, dynamic_pressure,
                      local_east_north_up, mach_number, relative_velocity)
from .atmosphere import (AtmosphereState, DensityScaledAtmosphere, ExponentialAtmosphere, SmoothAtmosphere,
                         UsStandardAtmosphere1976)
from .attitude import (BodyAxes, body_to_inertial_components, body_x_axis_components, euler_zyx_from_matrix,
                       euler_zyx_from_quaternion, inertial_to_body_components, matrix_from_euler_zyx,
                       quaternion_from_euler_zyx, quaternion_from_matrix, quaternion_norm_squared,
                       ros_from_thesis, rotation_matrix, rotation_matrix_components, thesis_from_ros,
                       thesis_matrix, thesis_quaternion_from_matrix, thrust_direction_axes,
                       quaternions_from_thrust_directions)
from .constants import EARTH_REA, EARTH_REA_NON_ROTATING, STANDARD_GRAVITY, Planet
from .eom import (FlightQuantities, TranslationalRates, flight_quantities, sensed_acceleration_g,
                  sensed_acceleration_squared, translational_dynamics)
from .goddard import GODDARD_SINGLE_STAGE, GODDARD_TWO_STAGE, GoddardRocket, GoddardStage, goddard_dynamics
from .gravity import gravity_acceleration, gravity_acceleration_planar, gravity_magnitude
from .launch_site import InitialState, LaunchSite, launch_initial_state
from .orbits import (OrbitalElements, OrbitTarget, orbital_elements, terminal_constraint_residuals,
                     trim_burn_mass_fraction)
from .planar_launch import (REA_PLANAR_LAUNCH, PlanarLaunchVehicle, cartesian_dynamics, normal_tangential_dynamics,
                            planar_dynamic_pressure, radial_transverse_dynamics)
from .propulsion import Engine, thrust_vector
from .truth import NO_DISPERSIONS, AirDataSensor, Dispersions, truth_dynamics
from .vehicles import (REA_SINGLE_STAGE_GUIDANCE, REA_SINGLE_STAGE_VEHICLE, REA_TARGET_400KM_28DEG, REA_TWO_STAGE,
                       REA_TWO_STAGE_VEHICLE, AscentMission, LaunchVehicle, PathLimits, Stage)

__all__ = [
    "AIR_DATA_AIRSPEED", "AIR_DATA_DYNAMIC_PRESSURE", "AIR_DATA_READINGS", "AirDataSensor", "AeroTable",
    "AxialCorrectedAerodynamics", "MachBasis",
    "AerodynamicAngles", "AltitudeWindProfile", "BodyAxes", "AscentMission", "AtmosphereState", "Dispersions",
    "EARTH_REA", "EARTH_REA_NON_ROTATING", "Engine", "ExponentialAtmosphere", "FlightQuantities",
    "GODDARD_SINGLE_STAGE", "GODDARD_TWO_STAGE", "GoddardRocket", "GoddardStage", "InitialState", "LaunchSite",
    "LaunchVehicle", "NO_DISPERSIONS", "OrbitTarget", "OrbitalElements", "PathLimits", "Planet",
    "PlanarLaunchVehicle", "REA_PLANAR_LAUNCH", "REA_SINGLE_STAGE_GUIDANCE", "REA_SINGLE_STAGE_VEHICLE",
    "REA_TARGET_400KM_28DEG", "REA_TWO_STAGE", "REA_TWO_STAGE_VEHICLE", "STANDARD_GRAVITY",
    "SimplifiedAerodynamics", "SmoothAtmosphere", "DensityScaledAtmosphere", "SmoothTabularAerodynamics", "Stage",
    "TabularAerodynamics",
    "TranslationalRates", "UsStandardAtmosphere1976", "aerodynamic_angles", "body_relative_velocity",
    "body_to_inertial_components", "body_x_axis_components", "cartesian_dynamics", "dynamic_pressure",
    "euler_zyx_from_matrix", "euler_zyx_from_quaternion", "flight_quantities", "goddard_dynamics",
    "gravity_acceleration", "gravity_acceleration_planar", "gravity_magnitude", "inertial_to_body_components",
    "launch_initial_state", "local_east_north_up", "mach_number", "matrix_from_euler_zyx",
    "normal_tangential_dynamics", "orbital_elements", "planar_dynamic_pressure", "quaternion_from_euler_zyx",
    "quaternion_from_matrix", "quaternion_norm_squared", "radial_transverse_dynamics", "relative_velocity",
    "ros_from_thesis", "rotation_matrix", "rotation_matrix_components", "sensed_acceleration_g",
    "sensed_acceleration_squared", "terminal_constraint_residuals", "thesis_from_ros", "thesis_matrix",
    "thesis_quaternion_from_matrix", "thrust_vector", "translational_dynamics", "trim_burn_mass_fraction",
    "truth_dynamics",
    "thrust_direction_axes", "quaternions_from_thrust_directions",
]
