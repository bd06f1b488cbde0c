"""Numpy "truth" dynamics for the simulator: ``truth_dynamics(t, x, u, vehicle, atmosphere, aero_model,
dispersions)``.

The same physics as :mod:`.eom` (which it calls on the scalar ``math`` backend, so the guidance model and the
truth model cannot drift apart), plus dispersion hooks. Numpy/float only: importing or calling this never
imports CasADi. Cost: about 20-30 us per call on this machine (tests/models/test_truth.py measures it).

State x = [R_x, R_y, R_z, V_x, V_y, V_z, m] (SI, planet-centred inertial). Control u = [T, q_x, q_y, q_z,
q_w]: thrust magnitude [N] and the ROS body -> inertial quaternion (normalised here, since interpolated
commands need not be unit). Staging (mass drop) is an event for the simulator, not part of the RHS.

Dispersions (all default to "none"):

* ``thrust_scale``: delivered thrust = T_cmd * thrust_scale (mass flow follows the delivered thrust);
* ``isp_scale``: delivered Isp = Isp * isp_scale (mass flow = T / (g0 Isp isp_scale));
* ``density_scale``: rho = rho_model * density_scale (so q scales too; Mach is unaffected);
* ``axial_force_scale``, ``normal_force_scale``: multiply C_Bx and (C_By, C_Bz) ("aero coefficients off",
  Rea's test plan 8.5.2);
* ``nozzle_exit_area``: A_e [m^2] of a fixed nozzle: thrust loses p_inf A_e (Rea eq. 6.4 with p_exit = 0
  reference), i.e. the engine is *not* perfectly expanded; 0 = Rea's perfectly expanded engine;
* ``wind``: callable (t, R_x, R_y, R_z) -> inertial wind components [m/s] relative to the co-rotating
  atmosphere (e.g. :class:`~.airdata.AltitudeWindProfile`); None = no wind (Rea).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ._ops import MATH
from .airdata import AIR_DATA_AIRSPEED, AIR_DATA_DYNAMIC_PRESSURE, relative_velocity
from .constants import STANDARD_GRAVITY
from .eom import flight_quantities


@dataclass(frozen=True)
class Dispersions:
    """Truth-model perturbations (see the module docstring); the defaults reproduce the nominal model."""

    thrust_scale: float = 1.0
    isp_scale: float = 1.0
    density_scale: float = 1.0
    axial_force_scale: float = 1.0
    normal_force_scale: float = 1.0
    nozzle_exit_area: float = 0.0
    wind: Optional[Callable] = None


NO_DISPERSIONS = Dispersions()


class _ScaledAtmosphere:
    """Scalar adapter: density x scale, speed of sound unchanged, pressure cached for the nozzle term."""

    __slots__ = ("base", "scale", "pressure_needed", "last_pressure")

    def __init__(self, base, scale, pressure_needed):
        self.base, self.scale, self.pressure_needed, self.last_pressure = base, scale, pressure_needed, 0.0

    def density(self, h):
        if self.pressure_needed:
            self.last_pressure = self.base.pressure(h)
        return self.base.density(h) * self.scale

    def speed_of_sound(self, h):
        return self.base.speed_of_sound(h)


class _FastStandardAtmosphere:
    """Scalar adapter for UsStandardAtmosphere1976: one lookup serves density and speed of sound."""

    __slots__ = ("base", "scale", "_h", "_rho", "_a", "pressure_needed", "last_pressure")

    def __init__(self, base, scale, pressure_needed):
        self.base, self.scale, self._h = base, scale, None
        self.pressure_needed, self.last_pressure = pressure_needed, 0.0

    def _lookup(self, h):
        if h != self._h:
            self._rho, self._a = self.base.density_and_speed_of_sound_scalar(h)
            self._h = h
            if self.pressure_needed:
                self.last_pressure = self.base.pressure(h)

    def density(self, h):
        self._lookup(h)
        return self._rho * self.scale

    def speed_of_sound(self, h):
        self._lookup(h)
        return self._a


class _ScaledAero:
    """Coefficient scaling wrapper."""

    __slots__ = ("base", "axial", "normal", "uses_mach", "reference_area")

    def __init__(self, base, axial, normal):
        self.base, self.axial, self.normal = base, axial, normal
        self.uses_mach, self.reference_area = base.uses_mach, base.reference_area

    def body_coefficients(self, vbx, vby, vbz, mach, ops=None):
        cx, cy, cz = self.base.body_coefficients(vbx, vby, vbz, mach, ops=ops)
        return cx * self.axial, cy * self.normal, cz * self.normal


@dataclass(frozen=True)
class AirDataSensor:
    """A flush air-data system on the truth vehicle: dynamic pressure and true airspeed, with errors.

    The readings are the truth's own q = rho |V_rel|^2 / 2 and |V_rel| (dispersed density, co-rotating air,
    wind), each times (1 + bias + sigma N(0, 1)); ``q_bias`` is fixed for a flight (a calibration error), the
    noise is drawn per reading. Below ``min_q_pa`` there is no reading (the ports' pressure differences are
    lost in their noise; above ~45 km for Rea's vehicle), and :meth:`readings` returns an empty dict.
    Accuracies of 1-2 % in q are what flush air-data systems achieve in the sensible atmosphere.
    """

    q_sigma: float = 0.01
    airspeed_sigma: float = 0.005
    q_bias: float = 0.0
    min_q_pa: float = 200.0

    def readings(self, t: float, x, planet, atmosphere, dispersions: "Dispersions", rng) -> dict[str, float]:
        """``{AIR_DATA_DYNAMIC_PRESSURE: q, AIR_DATA_AIRSPEED: V}`` at truth state ``x`` (or {} below the floor)."""
        rx, ry, rz = (float(c) for c in x[:3])
        wind = (0.0, 0.0, 0.0) if dispersions.wind is None else dispersions.wind(t, rx, ry, rz)
        v_rel = relative_velocity(rx, ry, rz, float(x[3]), float(x[4]), float(x[5]), planet.rotation_rate, wind)
        airspeed_sq = sum(c * c for c in v_rel)
        altitude = math.sqrt(rx * rx + ry * ry + rz * rz) - planet.radius
        q = 0.5 * float(atmosphere.density(max(altitude, 0.0))) * dispersions.density_scale * airspeed_sq
        if q < self.min_q_pa:
            return {}
        noise_q, noise_v = (0.0, 0.0) if rng is None else rng.normal(0.0, 1.0, 2)     # rng None: exact readings
        return {AIR_DATA_DYNAMIC_PRESSURE: q * (1.0 + self.q_bias + self.q_sigma * noise_q),
                AIR_DATA_AIRSPEED: math.sqrt(airspeed_sq) * (1.0 + self.airspeed_sigma * noise_v)}


def truth_dynamics(t, x, u, vehicle, atmosphere, aero_model, dispersions: Dispersions = NO_DISPERSIONS) -> np.ndarray:
    """dx/dt of the Ch. 6 / eq. 8.2 truth model (numpy, floats), see the module docstring.

    Parameters
    ----------
    t:
        Time [s] (used only by the wind model).
    x:
        [R_x, R_y, R_z, V_x, V_y, V_z, m] (SI).
    u:
        [T, q_x, q_y, q_z, q_w]: thrust [N] and ROS body -> inertial quaternion.
    vehicle:
        :class:`~.vehicles.LaunchVehicle` (planet, engine Isp).
    atmosphere:
        Anything with float ``density(h)`` and ``speed_of_sound(h)`` (and ``pressure(h)`` if a nozzle area
        is dispersed); :class:`~.atmosphere.UsStandardAtmosphere1976` gets a fast single-lookup path.
    aero_model:
        :class:`~.aerodynamics.SimplifiedAerodynamics` or :class:`~.aerodynamics.TabularAerodynamics`.
    dispersions:
        :class:`Dispersions`.
    """
    rx, ry, rz, vx, vy, vz, m = x.tolist() if isinstance(x, np.ndarray) else (float(v) for v in x)
    thrust, qx, qy, qz, qw = u.tolist() if isinstance(u, np.ndarray) else (float(v) for v in u)
    qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / qn, qy / qn, qz / qn, qw / qn
    d = dispersions
    nozzle = d.nozzle_exit_area > 0.0
    if hasattr(atmosphere, "density_and_speed_of_sound_scalar"):
        atm = _FastStandardAtmosphere(atmosphere, d.density_scale, nozzle)
    else:
        atm = _ScaledAtmosphere(atmosphere, d.density_scale, nozzle)
    aero = aero_model
    if d.axial_force_scale != 1.0 or d.normal_force_scale != 1.0:
        aero = _ScaledAero(aero_model, d.axial_force_scale, d.normal_force_scale)
    wind = (0.0, 0.0, 0.0) if d.wind is None else d.wind(t, rx, ry, rz)
    delivered_thrust = thrust * d.thrust_scale
    mass_flow = delivered_thrust / (STANDARD_GRAVITY * vehicle.engine.specific_impulse * d.isp_scale)
    fq = flight_quantities((rx, ry, rz), (vx, vy, vz), m, delivered_thrust, (qx, qy, qz, qw), planet=vehicle.planet,
                           atmosphere=atm, aerodynamics=aero, wind=wind, ops=MATH)
    ax, ay, az = fq.sensed_acceleration
    if nozzle and delivered_thrust > 0.0:
        # back-pressure loss p_inf A_e along the thrust axis (does not change the mass flow)
        loss = atm.last_pressure * d.nozzle_exit_area / m
        tx, ty, tz = fq.thrust
        ax, ay, az = ax - loss * tx / delivered_thrust, ay - loss * ty / delivered_thrust, az - loss * tz / delivered_thrust
    gx, gy, gz = fq.gravity
    return np.array([vx, vy, vz, ax + gx, ay + gy, az + gz, -mass_flow])
