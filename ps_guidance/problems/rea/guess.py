"""Initial guesses and the bootstrap for Rea's launch problems (Rea 2001 App. E and Ch. 7.2).

* :func:`cubic` — the App. E polynomial y(t) = C1 + C2 t + C3 t² + C4 t³ through (y_o, ẏ_o) at t = 0 and
  (y_f, ẏ_f) at t_f (eqs. E.11–E.12, solved in closed form), with its first two derivatives.
* :func:`polar_ascent_guess` — App. E in an inertial polar frame: cubic altitude (0 → target, ḣ = 0 at
  both ends), cubic range angle (θ̇_o = initial transverse rate, θ̇_f = V_circ/R_f) and cubic mass
  (m_o → m_o - m_p, ṁ_o = -T_max/V_exit, ṁ_f = 0); the thrust is whatever the radial-transverse
  dynamics need (eq. E.25, drag from E.27), clipped to [0, T_max]. The mass ODE is not enforced by the
  guess (as in the thesis).
* :func:`bootstrap` — Rea's Ch. 7.2 sequence as a library function: few nodes, simplified aero and no
  path limits → interpolate to more nodes → add the limits → (tabular aero), each step seeded with the
  previous solution interpolated onto the new mesh (barycentric Lagrange on the LGL nodes, the core's
  interpolation, instead of the thesis' cubic spline). A step that stops short of convergence is fed
  back as its own guess (Ch. 7.2 step 4: "repeatedly feeding the infeasible result back").

A problem module that supports the bootstrap exposes ``setup(**kwargs)``, ``initial_guess(problem,
mesh)`` and ``BOOTSTRAP`` (a tuple of :class:`BootstrapStage`); :func:`cold_start` runs it. Node-1 controls
and mass monotonicity are part of the problem (core API); an optional ``extras(problem)`` returning
:class:`._nlp.NlpExtras` is still honoured for anything the core cannot express. ``cold_start =
cold_start_hook(__name__)`` in the module makes the registry (``ProblemEntry.solve``, ``ps-guidance solve``)
use the bootstrap too.
"""
from __future__ import annotations

import importlib
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from ps_guidance.problems.rea._nlp import NlpExtras, build_solver
from ps_guidance.solve import Guess, PhaseGuess, Solver, SolverOptions
from ps_guidance.transcription import Mesh, PhaseMesh, TranscriptionOptions


# ---------------------------------------------------------------------------------------------------
# App. E polynomials
# ---------------------------------------------------------------------------------------------------
def cubic(t, tf: float, y0: float, yd0: float, yf: float, ydf: float):
    """(y, ẏ, ÿ) of the cubic through y(0) = y0, ẏ(0) = yd0, y(tf) = yf, ẏ(tf) = ydf (Rea eqs. E.11–E.12)."""
    t = np.asarray(t, dtype=float)
    c1, c2 = y0, yd0
    c3 = (3.0 * (yf - y0) - (2.0 * yd0 + ydf) * tf) / tf ** 2
    c4 = (-2.0 * (yf - y0) + (yd0 + ydf) * tf) / tf ** 3
    return (c1 + c2 * t + c3 * t ** 2 + c4 * t ** 3, c2 + 2.0 * c3 * t + 3.0 * c4 * t ** 2, 2.0 * c3 + 6.0 * c4 * t)


@dataclass(frozen=True)
class PolarGuess:
    """App. E guess sampled at times ``t`` (SI): radius, range angle, their rates, mass, thrust components
    (radial, transverse) and magnitude."""

    t: np.ndarray
    r: np.ndarray
    theta: np.ndarray
    v_r: np.ndarray
    v_theta: np.ndarray
    m: np.ndarray
    t_r: np.ndarray
    t_theta: np.ndarray

    @property
    def thrust(self) -> np.ndarray:
        return np.hypot(self.t_r, self.t_theta)

    @property
    def speed(self) -> np.ndarray:
        return np.hypot(self.v_r, self.v_theta)

    @property
    def flight_path_angle(self) -> np.ndarray:
        return np.arctan2(self.v_r, self.v_theta)


def polar_ascent_guess(t, tf: float, *, planet_radius: float, mu: float, h0: float, v_r0: float, v_theta0: float,
                       h_f: float, theta_f: float, m0: float, m_final: float, max_thrust: float,
                       exhaust_velocity: float, drag_per_speed_squared: Callable | None = None) -> PolarGuess:
    """Rea App. E (see the module docstring). ``drag_per_speed_squared(h)`` [kg/m] gives D = k(h) V²
    along -V (eq. E.27); None ignores drag."""
    t = np.asarray(t, dtype=float)
    r_f = planet_radius + h_f
    h, hd, hdd = cubic(t, tf, h0, v_r0, h_f, 0.0)
    r = planet_radius + h
    theta, thd, thdd = cubic(t, tf, 0.0, v_theta0 / (planet_radius + h0), theta_f, math.sqrt(mu / r_f) / r_f)
    m, _, _ = cubic(t, tf, m0, -max_thrust / exhaust_velocity, m_final, 0.0)
    m = np.clip(m, m_final, m0)
    v_r, v_theta = hd, r * thd
    # radial-transverse accelerations (a_R = r̈ - r θ̇², a_θ = r θ̈ + 2 ṙ θ̇) = T/m + D/m + g
    a_r = hdd - r * thd ** 2 + mu / r ** 2
    a_t = r * thdd + 2.0 * hd * thd
    d_r = d_t = 0.0
    if drag_per_speed_squared is not None:
        k = drag_per_speed_squared(h)
        v = np.hypot(v_r, v_theta)
        d_r, d_t = -k * v * v_r, -k * v * v_theta
    t_r, t_t = m * a_r - d_r, m * a_t - d_t
    magnitude = np.hypot(t_r, t_t)
    factor = np.where(magnitude > max_thrust, max_thrust / np.maximum(magnitude, 1e-300), 1.0)
    return PolarGuess(t, r, theta, v_r, v_theta, m, t_r * factor, t_t * factor)


# ---------------------------------------------------------------------------------------------------
# Guess plumbing
# ---------------------------------------------------------------------------------------------------
def phase_times(mesh: Mesh, phase: str, t0: float, tf: float) -> np.ndarray:
    """Times of a phase's collocation grid (the grid a :class:`PhaseGuess` lives on)."""
    return t0 + (tf - t0) * mesh[phase].collocation_fractions


def primal_guess(solution, mesh: Mesh) -> Guess:
    """A previous solution interpolated onto ``mesh``, primal values only (no duals: the next problem may
    have other constraints)."""
    phases = {}
    for phase in solution.phases:
        t = phase_times(mesh, phase.name, phase.t0, phase.tf)
        values = phase.interpolate(t)
        phases[phase.name] = PhaseGuess(phase.t0, phase.tf, {n: values[n] for n in phase.states},
                                        {n: values[n] for n in phase.controls})
    return Guess(mesh, phases, dict(solution.static_parameters))


def make_mesh(problem, points, segments: int = 1) -> Mesh:
    """``points`` N per phase (int) or {phase: N}; ``segments`` equal segments each."""
    if isinstance(points, Mapping):
        return Mesh(tuple((p.name, PhaseMesh.uniform(int(points[p.name]), segments)) for p in problem.phases))
    return Mesh.uniform(problem, int(points), segments)


# ---------------------------------------------------------------------------------------------------
# Bootstrap (Rea Ch. 7.2)
# ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BootstrapStage:
    """One step of the bootstrap.

    points : N (int or {phase: N}); None = the final requested mesh.
    setup_kwargs : passed to the module's ``setup`` for this step (e.g. ``path_limits=False``).
    max_iter : IPOPT iteration cap for the step.
    retries : how often an unconverged result is fed back as the guess (Rea Ch. 7.2 step 4).
    """

    points: object = None
    setup_kwargs: Mapping = field(default_factory=dict)
    max_iter: int = 1000
    retries: int = 2


@dataclass(frozen=True)
class StageRecord:
    description: str
    status: str
    objective: float
    iterations: int
    solve_time_s: float


@dataclass(frozen=True, eq=False)
class ColdStart:
    """Result of :func:`cold_start`: the final solution, its (reusable) solver and problem, what each
    bootstrap step did, and the plan a multi-phase cold start was seeded from (``seed``, else None)."""

    solution: object
    solver: Solver
    problem: object
    history: tuple
    seed: object = None

    @property
    def total_iterations(self) -> int:
        return sum(r.iterations for r in self.history)

    @property
    def total_solve_time_s(self) -> float:
        return sum(r.solve_time_s for r in self.history)


def cold_start(module, points=None, *, second_order: bool = False, segments: int = 1,
               continuous_controls: bool = True, setup_kwargs: Mapping | None = None, stages=None,
               solver_options: SolverOptions | None = None, verbose: bool = False, max_iter: int = 3000) -> ColdStart:
    """Solve ``module``'s problem from nothing: App. E guess on the first bootstrap step, then the
    module's ``BOOTSTRAP`` steps, then the requested problem (``setup(**setup_kwargs)`` on ``points``)."""
    setup_kwargs = dict(setup_kwargs or {})
    stages = tuple(getattr(module, "BOOTSTRAP", ()) if stages is None else stages)
    final_points = points if points is not None else getattr(module, "DEFAULT_POINTS", 20)
    steps = [(s.points if s.points is not None else final_points, {**setup_kwargs, **s.setup_kwargs}, s.max_iter,
              s.retries) for s in stages]
    steps.append((final_points, setup_kwargs, max_iter, 3))
    options = TranscriptionOptions(second_order=second_order, continuous_controls=continuous_controls)
    extras_of = getattr(module, "extras", lambda problem: NlpExtras())
    previous, history, solver, problem = None, [], None, None
    for number, (step_points, kwargs, step_max_iter, retries) in enumerate(steps):
        problem = module.setup(**kwargs)
        mesh = make_mesh(problem, step_points, segments if number == len(steps) - 1 else 1)
        solver = build_solver(problem, mesh, options, extras_of(problem), solver_options)
        if previous is not None:
            guess = primal_guess(previous, mesh)
        else:
            first_guess = getattr(module, "initial_guess", None)
            guess = first_guess(problem, mesh) if first_guess is not None else None
        for attempt in range(retries + 1):
            solution = solver.solve(guess, max_iter=step_max_iter)
            label = f"step {number + 1}/{len(steps)} {mesh.describe()} {kwargs or ''} try {attempt + 1}"
            history.append(StageRecord(label, solution.status.value, solution.objective, solution.iterations,
                                       solution.solve_time_s))
            if verbose:
                print(f"  {label}: {solution.summary()}", flush=True)
            if solution.success:
                break
            guess = primal_guess(solution, mesh)
        previous = solution
    return ColdStart(previous, solver, problem, tuple(history))


def cold_start_hook(module_name: str):
    """The registry's ``cold_start`` hook for a problem module (see :mod:`ps_guidance.problems`)."""
    def hook(points=None, *, segments: int = 1, second_order: bool = False, continuous_controls: bool = True,
             **kwargs) -> ColdStart:
        return cold_start(importlib.import_module(module_name), points, second_order=second_order,
                          segments=segments, continuous_controls=continuous_controls, **kwargs)
    hook.__doc__ = f"Solve {module_name} from nothing: App. E guess + Rea Ch. 7.2 bootstrap (:func:`cold_start`)."
    return hook


__all__ = ["BootstrapStage", "cold_start_hook", "ColdStart", "PolarGuess", "StageRecord", "bootstrap", "cold_start", "cubic",
           "make_mesh", "phase_times", "polar_ascent_guess", "primal_guess"]
bootstrap = cold_start
