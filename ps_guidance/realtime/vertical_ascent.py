"""Vertical-ascent guidance law for the smoke demo and DDS plumbing tests.

Not an optimiser: full thrust along the local vertical until the propellant
is gone, then a coast (status COAST) until apogee, then CUTOFF. It exercises
every field of the command with physically meaningful values and needs no
solver, so the ROS stack can be tested on its own. The pseudospectral engine
(:mod:`ps_guidance.realtime.engine`) replaces it in the launch demo.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .types import Command, CommandStatus, MeasuredState


def attitude_pointing_x_along(direction: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of the shortest rotation taking body +X onto ``direction``."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    x_axis = np.array([1.0, 0.0, 0.0])
    cos_angle = float(np.dot(x_axis, d))
    if cos_angle < -1.0 + 1e-12:          # opposite: turn 180 deg about body Z
        return np.array([0.0, 0.0, 1.0, 0.0])
    axis = np.cross(x_axis, d)
    q = np.array([axis[0], axis[1], axis[2], 1.0 + cos_angle])
    return q / np.linalg.norm(q)


@dataclass(frozen=True)
class VerticalAscentLaw:
    max_thrust_n: float = 15_000.0     # N
    dry_mass_kg: float = 200.0         # kg: below this there is no propellant left

    def command(self, state: MeasuredState) -> Command:
        r = np.asarray(state.position)
        up = r / np.linalg.norm(r) if np.linalg.norm(r) > 0 else np.array([0.0, 0.0, 1.0])
        attitude = attitude_pointing_x_along(up)
        radial_speed = float(np.dot(state.velocity, up))
        if state.mass > self.dry_mass_kg:
            status, thrust, reason = CommandStatus.OK, self.max_thrust_n, ""
        elif radial_speed > 0.0:
            status, thrust, reason = CommandStatus.COAST, 0.0, "propellant depleted: coasting to apogee"
        else:
            status, thrust, reason = CommandStatus.CUTOFF, 0.0, "apogee reached"
        return Command(time=state.time, status=status, thrust=thrust, thrust_direction=up,
                       attitude=attitude, reason=reason, state_sequence=state.sequence,
                       phase_index=state.phase_index)
