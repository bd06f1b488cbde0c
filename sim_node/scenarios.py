"""Truth models the simulator integrates.

Each scenario owns its state vector, its right-hand side and its end
conditions. Guidance never imports these: it sees only the VehicleState
messages the simulator publishes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MU_EARTH = 3.986004418e14      # m^3/s^2 (WGS-84)
R_EARTH = 6_378_137.0          # m (WGS-84 equatorial radius)
G0 = 9.80665                   # m/s^2, standard gravity (Isp conversion)


@dataclass(frozen=True)
class VerticalAscent:
    """Point-mass rocket in inverse-square gravity, no atmosphere.

    State x = (r[3] m, v[3] m/s, m kg) in the inertial frame; control = thrust
    vector (N, inertial). Starts at rest on the surface on the inertial +X axis.
    Ends at apogee after burnout, on ground impact, or at ``t_final_s``.
    """

    initial_mass_kg: float = 500.0
    dry_mass_kg: float = 200.0
    isp_s: float = 250.0
    t_final_s: float = 120.0

    def initial_state(self) -> np.ndarray:
        return np.array([R_EARTH, 0.0, 0.0, 0.0, 0.0, 0.0, self.initial_mass_kg])

    def derivative(self, t: float, x: np.ndarray, thrust_vector: np.ndarray) -> np.ndarray:
        r, v, m = x[0:3], x[3:6], x[6]
        thrust = float(np.linalg.norm(thrust_vector))
        if m <= self.dry_mass_kg:          # engine cannot burn without propellant
            thrust, thrust_vector = 0.0, np.zeros(3)
        gravity = -MU_EARTH * r / np.linalg.norm(r) ** 3
        accel = gravity + thrust_vector / m
        mdot = -thrust / (self.isp_s * G0)
        return np.concatenate([v, accel, [mdot]])

    def end_reason(self, t: float, x: np.ndarray, burnt_out: bool) -> str | None:
        r, v = x[0:3], x[3:6]
        altitude = np.linalg.norm(r) - R_EARTH
        if t >= self.t_final_s - 1e-9:
            return "time limit"
        if t > 1.0 and altitude < 0.0:
            return "ground impact"
        if burnt_out and float(np.dot(r, v)) <= 0.0:
            return "apogee"
        return None

    def summary(self, t: float, x: np.ndarray) -> dict:
        r, v = x[0:3], x[3:6]
        return {"final_time_s": t, "final_altitude_km": (np.linalg.norm(r) - R_EARTH) / 1e3,
                "final_speed_km_s": np.linalg.norm(v) / 1e3, "final_mass_kg": float(x[6]),
                "final_mass_fraction": float(x[6]) / self.initial_mass_kg}


def rk4_step(f, t: float, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    k1 = f(t, x, u)
    k2 = f(t + h / 2, x + h / 2 * k1, u)
    k3 = f(t + h / 2, x + h / 2 * k2, u)
    k4 = f(t + h, x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


SCENARIOS = {"vertical_ascent": VerticalAscent}
