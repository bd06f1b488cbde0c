"""Rocket engine: thrust along body +X, perfectly expanded (Rea 2001 eqs. 6.4-6.6, 6.71-6.73).

Thrust equation (eq. 6.4): T = -m_dot V_exit + (p_exit - p_inf) A_exit. A *perfectly expanded* engine has
p_exit = p_inf at every altitude, so the pressure term vanishes and T = -m_dot V_exit with
V_exit = g0 Isp (eq. 6.6): for a given mass flow the thrust does not depend on altitude, and since the
thrust magnitude is the control, the whole propulsion model is the linear relation m_dot = -T / (g0 Isp).
(A real fixed nozzle loses p_inf A_exit at low altitude; the truth dynamics offer that as a dispersion.)

Direction (eq. 6.71-6.73): T_I = T R(q) u_TB with u_TB = body +X (the thesis does not print u_TB; +X is the
"preferred direction of travel" of App. D).
"""
from __future__ import annotations

from dataclasses import dataclass

from .attitude import body_x_axis_components
from .constants import STANDARD_GRAVITY


@dataclass(frozen=True)
class Engine:
    """A throttleable, perfectly expanded rocket engine (Rea Table 7.4).

    Attributes
    ----------
    thrust_to_weight:
        Maximum thrust over the vehicle's initial weight m_o g0 (1.2 for Rea's 3-D vehicles). [-]
    specific_impulse:
        Isp [s] (300).
    throttle_min, throttle_max:
        Throttle range as fractions of maximum thrust (Table 7.4: "0% to 100%").
    """

    thrust_to_weight: float = 1.2
    specific_impulse: float = 300.0
    throttle_min: float = 0.0
    throttle_max: float = 1.0

    @property
    def exhaust_velocity(self) -> float:
        """V_exit = g0 Isp [m/s] (eq. 6.6; 2941.995 m/s for 300 s)."""
        return STANDARD_GRAVITY * self.specific_impulse

    def max_thrust(self, initial_mass: float) -> float:
        """T_max = (T/W) m_o g0 [N] for lift-off mass ``initial_mass`` [kg]."""
        return self.thrust_to_weight * initial_mass * STANDARD_GRAVITY

    def mass_flow_rate(self, thrust):
        """dm/dt = -T / V_exit [kg/s] (eq. 6.6); generic (floats / numpy / CasADi)."""
        return -thrust / self.exhaust_velocity


def thrust_vector(thrust, qx, qy, qz, qw):
    """Inertial thrust T R(q) e_x [N] for thrust magnitude T [N] and ROS body -> inertial quaternion
    (homogeneous form: exact for unit q). Generic."""
    ex, ey, ez = body_x_axis_components(qx, qy, qz, qw)
    return thrust * ex, thrust * ey, thrust * ez
