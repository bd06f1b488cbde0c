"""The receding-horizon engine on Yan's inverted pendulum (:mod:`ps_guidance.problems.yan.pendulum`).

Outer loop of Yan Sec. 2.4.2: the nonlinear LGL window (32 points, 10 s, X(t0 + 10) = 0) re-solved from
the (estimated) state. Named states x[m], v[m/s], theta[rad], omega[rad/s]; control cart_force[N].
"""
from __future__ import annotations

import numpy as np

from ps_guidance.problems.yan import pendulum
from ps_guidance.solve import Solver, WarmStartOptions
from ps_guidance.transcription import Mesh, transcribe

from .receding import RegulationProblem


class PendulumGuidanceProblem(RegulationProblem):
    def __init__(self, points: int = 32, horizon_s: float = pendulum.HORIZON, q_diagonal=pendulum.Q_DIAGONAL,
                 warm_options: WarmStartOptions | None = None):
        self.problem = pendulum.setup(horizon=horizon_s, q_diagonal=q_diagonal)
        self.name = self.problem.name
        self.phase = "window"
        self.state_names = pendulum.STATE_NAMES
        self.state_units = pendulum.STATE_UNITS
        self.control_names = (pendulum.CONTROL_NAME,)
        self.control_units = ("N",)
        self.control_lower = np.array([-pendulum.MAX_FORCE])
        self.control_upper = np.array([pendulum.MAX_FORCE])
        self.horizon_s = float(horizon_s)
        self.points = points
        self.solver = Solver(transcribe(self.problem, Mesh.uniform(self.problem, points, 1)),
                             warm_options=warm_options or WarmStartOptions.real_time())

    def derivative(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return pendulum.derivative(t, x, float(u[0]))


__all__ = ["PendulumGuidanceProblem"]
