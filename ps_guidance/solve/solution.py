"""Solutions as plain, immutable data: per-phase node values by name, dense output, resampling.

Grid convention: a phase's arrays live on its **collocation grid**, segment by segment, with each
segment's N_k LGL points (thesis N); a soft knot therefore appears twice (end of segment k and start of
segment k + 1, same state value, possibly different controls). ``segments`` gives the slices.

Costates are those of the problem *as minimised*, J_min = sign·J (so for a "maximize" problem they
are the costates of -J), estimated by the covector mapping λ_i = -ν_i / w_i with the closure
condition (see :mod:`ps_guidance.solve.costates`). The Hamiltonian is H = sign·L + λᵀ f.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ps_guidance.lgl import barycentric_matrix, lgl_basis
from ps_guidance.solve.status import SolveStatus


@dataclass(frozen=True)
class Segment:
    """One LGL segment of a phase: its slice in the collocation grid, N (points) and time span."""

    start: int
    stop: int
    n_points: int
    t_start: float
    t_end: float


@dataclass(frozen=True, eq=False)
class PhaseSolution:
    """One phase of a solution. Arrays are on the collocation grid (see module docstring).

    Attributes
    ----------
    time : node times.
    states, controls, costates : name -> node values (costates NaN for D² states).
    hamiltonian : H at the nodes.
    path_multipliers : name -> estimated path-constraint multiplier densities μ(t).
    units : name -> unit string, for states and controls.
    dual_densities : NLP-space multiplier densities used to build warm starts on other meshes.
    """

    name: str
    t0: float
    tf: float
    time: np.ndarray
    states: Mapping[str, np.ndarray]
    controls: Mapping[str, np.ndarray]
    costates: Mapping[str, np.ndarray]
    hamiltonian: np.ndarray
    path_multipliers: Mapping[str, np.ndarray]
    segments: tuple[Segment, ...]
    units: Mapping[str, str]
    dual_densities: Mapping[str, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(self.states)

    @property
    def control_names(self) -> tuple[str, ...]:
        return tuple(self.controls)

    def segment_of(self, t: np.ndarray) -> np.ndarray:
        """Index of the segment holding each time (right-continuous at knots, last segment at tf)."""
        starts = np.array([s.t_start for s in self.segments])
        return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.segments) - 1)

    def _interpolate_arrays(self, arrays: Mapping[str, np.ndarray], t) -> dict[str, np.ndarray]:
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t0, self.tf)
        which = self.segment_of(t)
        out = {name: np.empty(t.shape) for name in arrays}
        for k in np.unique(which):
            seg = self.segments[k]
            mask = which == k
            basis = lgl_basis(seg.n_points)
            span = seg.t_end - seg.t_start
            tau = 2.0 * (t[mask] - seg.t_start) / span - 1.0 if span > 0 else np.zeros(mask.sum())
            matrix = barycentric_matrix(basis.nodes, tau, basis.barycentric)
            for name, values in arrays.items():
                out[name][mask] = matrix @ values[seg.start:seg.stop]
        return out

    def interpolate(self, t) -> dict[str, np.ndarray]:
        """States and controls at times ``t`` by barycentric Lagrange interpolation in each segment
        (times outside [t0, tf] are clamped: LGL polynomials must not be extrapolated)."""
        return self._interpolate_arrays({**self.states, **self.controls}, t)

    __call__ = interpolate

    def interpolate_costates(self, t) -> dict[str, np.ndarray]:
        return self._interpolate_arrays(self.costates, t)

    def interpolate_densities(self, t) -> dict[str, np.ndarray]:
        return self._interpolate_arrays(self.dual_densities, t)

    def final(self) -> dict[str, float]:
        return {name: float(v[-1]) for name, v in self.states.items()}

    def initial(self) -> dict[str, float]:
        return {name: float(v[0]) for name, v in self.states.items()}


@dataclass(frozen=True, eq=False)
class NLPVectors:
    """Raw NLP vectors of a solve (scaled space), reusable as a warm start on the same NLP."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    g: np.ndarray
    layout_key: tuple


@dataclass(frozen=True, eq=False)
class Solution:
    """Result of one solve.

    Attributes
    ----------
    status : named outcome; ``success`` is True for SOLVED/ACCEPTABLE.
    return_status : IPOPT's own string.
    objective : J in the problem's stated sense (not sign-flipped).
    iterations, solve_time_s : IPOPT iterations and wall time of the solver call.
    max_defect : max |defect| over all collocation rows, in units of the state scale (dimensionless).
    max_violation : max bound/constraint violation over all NLP rows and variables (scaled units).
    warm_started : whether the solve used a primal-dual warm start.
    phases : per-phase results, in problem order.
    static_parameters : optimised static parameter values.
    boundary_multipliers : multipliers of boundary constraints and links, by name (NLP units).
    """

    problem_name: str
    status: SolveStatus
    return_status: str
    objective: float
    iterations: int
    solve_time_s: float
    max_defect: float
    max_violation: float
    warm_started: bool
    phases: tuple[PhaseSolution, ...]
    static_parameters: Mapping[str, float]
    runtime_parameters: Mapping[str, float]
    boundary_multipliers: Mapping[str, float]
    nlp: NLPVectors = field(repr=False)
    mesh: object = field(repr=False)

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def usable(self) -> bool:
        """An optimum or a feasible iterate stopped at the soft deadline (:attr:`SolveStatus.usable`)."""
        return self.status.usable

    def phase(self, name: str | None = None) -> PhaseSolution:
        """The phase called ``name`` (or the only phase)."""
        if name is None:
            if len(self.phases) != 1:
                raise ValueError("multi-phase solution: name the phase")
            return self.phases[0]
        for p in self.phases:
            if p.name == name:
                return p
        raise KeyError(f"no phase {name!r}")

    def interpolate(self, t, phase: str | None = None) -> dict[str, np.ndarray]:
        """States and controls at ``t``; for multi-phase solutions the phase containing ``t``
        (first match in problem order) is used unless ``phase`` is given."""
        if phase is not None or len(self.phases) == 1:
            return self.phase(phase).interpolate(t)
        t = float(t)
        for p in self.phases:
            if p.t0 <= t <= p.tf:
                return p.interpolate(t)
        return (self.phases[0] if t < self.phases[0].t0 else self.phases[-1]).interpolate(t)

    def resample(self, mesh, times: Mapping[str, tuple[float, float]] | None = None) -> "Guess":
        """This solution evaluated on another mesh (and optionally other phase times), as a
        :class:`Guess` with primal values and dual densities: for bootstrapping N = 10 → 20 → 40
        and for shifting a previous solution onto a new horizon."""
        return Guess.from_solution(self, mesh, times)

    def summary(self) -> str:
        return (f"{self.problem_name}: {self.status.value} ({self.return_status}), J = {self.objective:.10g}, "
                f"{self.iterations} it, {1e3 * self.solve_time_s:.1f} ms, max defect {self.max_defect:.1e}")


@dataclass(frozen=True, eq=False)
class PhaseGuess:
    """Initial guess for one phase on a target mesh's collocation grid (arrays by name)."""

    t0: float
    tf: float
    states: Mapping[str, np.ndarray]
    controls: Mapping[str, np.ndarray]
    dual_densities: Mapping[str, np.ndarray] | None = None


@dataclass(frozen=True, eq=False)
class Guess:
    """A full initial guess (primal, optionally dual) for a given mesh."""

    mesh: object
    phases: Mapping[str, PhaseGuess]
    static_parameters: Mapping[str, float]
    boundary_multipliers: Mapping[str, float] | None = None

    @classmethod
    def from_solution(cls, solution: Solution, mesh, times=None) -> "Guess":
        phases = {}
        for phase in solution.phases:
            target = mesh[phase.name]
            t0, tf = (times or {}).get(phase.name, (phase.t0, phase.tf))
            t = t0 + (tf - t0) * target.collocation_fractions
            values = phase.interpolate(t)
            densities = phase.interpolate_densities(t) if phase.dual_densities else None
            phases[phase.name] = PhaseGuess(
                t0=float(t0), tf=float(tf),
                states={n: values[n] for n in phase.states}, controls={n: values[n] for n in phase.controls},
                dual_densities=densities)
        return cls(mesh, phases, dict(solution.static_parameters), dict(solution.boundary_multipliers))

    @classmethod
    def translated(cls, solution: Solution, mesh, dt: float) -> "Guess":
        """``solution`` moved in time by ``dt`` on its own mesh: the same node values, dual densities, static
        parameters and boundary multipliers, every phase's t0 and tf shifted. The warm start of a problem whose
        data depend on absolute time (e.g. a start epoch in a rotating field) re-posed at a later epoch."""
        phases = {p.name: PhaseGuess(float(p.t0 + dt), float(p.tf + dt), dict(p.states), dict(p.controls),
                                     dict(p.dual_densities) if p.dual_densities else None)
                  for p in solution.phases}
        return cls(mesh, phases, dict(solution.static_parameters), dict(solution.boundary_multipliers))
