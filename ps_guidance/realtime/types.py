"""Plain data exchanged between the guidance engine and its adapters.

These are the ROS-free counterparts of ``ps_guidance_msgs`` (VehicleState,
GuidanceCommand, GuidancePlan); :mod:`ps_guidance.ros.conversions` maps one to
the other. Vectors are numpy arrays in the inertial frame, SI units;
quaternions are body->inertial, Hamilton, ROS order (x, y, z, w).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from ps_guidance.models.airdata import AIR_DATA_READINGS


class CommandStatus(IntEnum):
    """What a command is based on. Values equal GuidanceCommand.STATUS_* (a test pins this)."""

    OK = 0
    FALLBACK_PREVIOUS_PLAN = 1
    SOLVER_FAILED = 2
    INFEASIBLE_RELAXED = 3
    STALE_STATE = 4
    COAST = 5
    CUTOFF = 6
    WAITING = 7
    INVALID_STATE = 8


IDENTITY_QUATERNION = np.array([0.0, 0.0, 0.0, 1.0])


def _frozen_array(values, size: int | None = None) -> np.ndarray:
    array = np.array(values, dtype=float).reshape(-1) if size is not None else np.array(values, dtype=float)
    if size is not None and array.size != size:
        raise ValueError(f"expected {size} values, got {array.size}")
    array.setflags(write=False)
    return array


OPTIONAL_READINGS = AIR_DATA_READINGS
"""``extra`` names that are optional sensor readings (the air data): NaN there means no reading, not a bad
state."""


@dataclass(frozen=True)
class MeasuredState:
    """A vehicle state as guidance receives it.

    ``time`` is the mission elapsed time, s; ``sequence`` the publisher's
    counter (0 when not from a stream).
    """

    time: float
    position: np.ndarray          # m, inertial
    velocity: np.ndarray          # m/s, inertial
    mass: float                   # kg
    sequence: int = 0
    frame_id: str = "eci"
    attitude: np.ndarray = field(default_factory=lambda: IDENTITY_QUATERNION.copy())
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))  # rad/s, body
    has_attitude: bool = False
    phase_index: int = 0
    extra: dict[str, float] = field(default_factory=dict)   # name[unit] -> value

    def __post_init__(self):
        object.__setattr__(self, "position", _frozen_array(self.position, 3))
        object.__setattr__(self, "velocity", _frozen_array(self.velocity, 3))
        object.__setattr__(self, "attitude", _frozen_array(self.attitude, 4))
        object.__setattr__(self, "angular_velocity", _frozen_array(self.angular_velocity, 3))

    def invalid_reason(self) -> str | None:
        """Why this state must not be used (None when it is usable)."""
        # optional sensor readings (air data) may be NaN: "no reading", which their user skips
        required = [v for k, v in self.extra.items() if k not in OPTIONAL_READINGS]
        numbers = np.concatenate([[self.time, self.mass], self.position, self.velocity,
                                  self.attitude, self.angular_velocity, required])
        if not np.all(np.isfinite(numbers)):
            return "state contains NaN or Inf"
        if self.mass <= 0.0:
            return f"non-positive mass {self.mass} kg"
        if self.has_attitude and abs(np.linalg.norm(self.attitude) - 1.0) > 1e-3:
            return f"attitude quaternion not unit (norm {np.linalg.norm(self.attitude):.6f})"
        return None


@dataclass(frozen=True)
class Command:
    """A guidance command (see GuidanceCommand.msg for field meanings)."""

    time: float                   # s, mission time the command is valid for
    status: CommandStatus
    thrust: float                 # N
    thrust_direction: np.ndarray  # unit, inertial
    attitude: np.ndarray          # body->inertial (x, y, z, w)
    reason: str = ""
    plan_id: int = 0
    plan_age: float = 0.0         # s
    state_sequence: int = 0
    state_age: float = 0.0        # s
    phase_index: int = 0
    controls: dict[str, float] = field(default_factory=dict)
    cutoff_time: float = float("nan")   # s mission time of the scheduled engine cutoff (NaN: none)
    engine_off_time: float = float("nan")   # s mission time the current burn ends before a coast (NaN: none)

    def __post_init__(self):
        object.__setattr__(self, "thrust_direction", _frozen_array(self.thrust_direction, 3))
        object.__setattr__(self, "attitude", _frozen_array(self.attitude, 4))
        object.__setattr__(self, "status", CommandStatus(self.status))

    @property
    def thrust_vector(self) -> np.ndarray:
        return self.thrust * self.thrust_direction


@dataclass(frozen=True)
class PlanSnapshot:
    """The trajectory of one solve at its nodes (see GuidancePlan.msg)."""

    plan_id: int
    status: CommandStatus
    problem: str
    solver_status: str
    iterations: int
    solve_time: float             # s, wall
    objective: float
    max_defect: float
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    times: np.ndarray             # (n,) s mission time
    states: np.ndarray            # (n, len(state_names))
    controls: np.ndarray          # (n, len(control_names))
    costates: np.ndarray | None = None
    phase_start_index: tuple[int, ...] = (0,)
    state_sequence: int = 0
