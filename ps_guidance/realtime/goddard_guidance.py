"""The engine on a core problem: the COPS Goddard rocket (:mod:`ps_guidance.problems.goddard_cops`).

A vertical, normalised (h0 = v0 = m0 = g0 = 1) ascent with a bang–singular–coast thrust: the smallest
problem that exercises every engine path (shrinking free-final-time horizon, warm shifted re-solves,
deadlines, coast, terminal cutoff at apogee). The measured state carries the altitude (from the centre)
in ``position[2]``, the vertical speed in ``velocity[2]`` and the mass in ``mass``; thrust points along +Z.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from ps_guidance.problems import goddard_cops
from ps_guidance.solve import Solution, Solver, WarmStartOptions
from ps_guidance.transcription import Mesh, transcribe

from .horizon import GuidanceProblem
from .types import MeasuredState
from .vertical_ascent import attitude_pointing_x_along

UP = np.array([0.0, 0.0, 1.0])
UP_ATTITUDE = attitude_pointing_x_along(UP)


class GoddardGuidanceProblem(GuidanceProblem):
    horizon = "shrinking"

    def __init__(self, points: int = 20, segments: int = 1, warm_options: WarmStartOptions | None = None):
        self.problem = goddard_cops.setup()
        self.name = self.problem.name
        self.phase_names = ("ascent",)
        self.state_names = ("h", "v", "m")
        self.control_names = ("T",)
        self.max_thrust = goddard_cops.T_MAX
        mesh = Mesh.uniform(self.problem, points, segments)
        self.solver = Solver(transcribe(self.problem, mesh), warm_options=warm_options or WarmStartOptions.real_time())

    def states_from_measurement(self, state: MeasuredState) -> dict[str, float]:
        return {"h": max(float(state.position[2]), 1.0), "v": max(float(state.velocity[2]), 0.0),
                "m": min(max(float(state.mass), goddard_cops.M_C + 1e-9), 1.0)}

    def state_vector(self, state: MeasuredState) -> np.ndarray:
        return np.array([state.position[2], state.velocity[2], state.mass])

    def measurement_from_vector(self, template: MeasuredState, t: float, x: np.ndarray) -> MeasuredState:
        return MeasuredState(time=t, position=[0.0, 0.0, x[0]], velocity=[0.0, 0.0, x[1]], mass=float(x[2]),
                             sequence=template.sequence, frame_id=template.frame_id)

    def configure(self, t0: float, states: Mapping[str, float], previous: Solution | None, *,
                  first: bool = False) -> dict[str, tuple[float, float]]:
        self.solver.fix_initial_state("ascent", states)
        self.solver.set_time("ascent", t0=t0, tf=(t0 + 1e-3, 1.0))
        tf = self.final_time(previous) if previous is not None else 0.2
        return {"ascent": (t0, max(tf, t0 + 2e-3))}

    def node_commands(self, solution: Solution):
        phase = solution.phase()
        return phase.time, phase.controls["T"], np.tile(UP_ATTITUDE, (phase.time.size, 1))

    def thrust_direction(self, quaternion: np.ndarray) -> np.ndarray:
        return UP.copy()

    def derivative(self, t: float, x: np.ndarray, thrust: float, quaternion: np.ndarray) -> np.ndarray:
        h, v, m = x
        if m <= goddard_cops.M_C:
            thrust = 0.0
        drag = goddard_cops.D_C * v * v * np.exp(-goddard_cops.H_C * (h - 1.0))
        return np.array([v, (thrust - drag) / m - 1.0 / (h * h), -thrust / goddard_cops.C])

    def cutoff_function(self, t: float, x: np.ndarray) -> float:
        """Apogee: guidance ends when the vertical speed reaches zero."""
        return float(-x[1])


__all__ = ["GoddardGuidanceProblem"]
