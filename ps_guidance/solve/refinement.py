"""ph mesh refinement driven by the between-node error (:mod:`ps_guidance.solve.accuracy`).

Each pass solves on the current mesh (warm-started from the previous pass, resampled), measures the
scaled between-node error e_k of every segment and, for each segment with e_k > tolerance:

* p-refinement first: N_k <- N_k + max(2, ceil(log10(e_k / tolerance)) · 2), up to ``max_points``
  (Patterson & Hager's rule of thumb: the error of a smooth segment falls geometrically in N);
* h-refinement when N_k would exceed ``max_points``: the segment is split in two halves of
  ``min_points`` each, which is what a non-smooth solution (a switch, a corner) needs.

Segments meeting the tolerance are kept. Stops when every segment meets the tolerance or after
``max_passes`` passes. Every pass rebuilds the NLP (the mesh changes its size).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ps_guidance.solve.accuracy import AccuracyReport, check_accuracy
from ps_guidance.solve.solver import Solver, SolverOptions
from ps_guidance.transcription import Mesh, PhaseMesh, TranscriptionOptions, transcribe


@dataclass(frozen=True)
class RefinementResult:
    """Final solution, its mesh and accuracy, and the (mesh description, max error, objective) history."""

    solution: object
    mesh: Mesh
    accuracy: AccuracyReport
    history: tuple
    converged: bool


def _refine_phase(mesh: PhaseMesh, errors, tolerance: float, max_points: int, min_points: int) -> PhaseMesh:
    points, breaks = [], [0.0]
    for k, error in enumerate(errors):
        n, start, end = mesh.points[k], mesh.breaks[k], mesh.breaks[k + 1]
        if error <= tolerance:
            points.append(n)
            breaks.append(end)
            continue
        increase = max(2, 2 * math.ceil(math.log10(max(error / tolerance, 10.0))))
        if n + increase <= max_points:
            points.append(n + increase)
            breaks.append(end)
        else:
            middle = 0.5 * (start + end)
            points += [min_points, min_points]
            breaks += [middle, end]
    breaks[-1] = 1.0
    return PhaseMesh(tuple(points), tuple(breaks))


def refine_mesh(problem, mesh: Mesh | None = None, *, tolerance: float = 1e-6, max_passes: int = 5,
                max_points: int = 30, min_points: int = 8, options: TranscriptionOptions | None = None,
                solver_options: SolverOptions | None = None, samples: int = 25) -> RefinementResult:
    """Solve ``problem`` and refine its mesh until the between-node error is below ``tolerance``."""
    mesh = mesh or Mesh.uniform(problem, points=min_points, segments=2)
    history, previous = [], None
    solution = report = None
    for _ in range(max_passes):
        transcribed = transcribe(problem, mesh, options)
        solver = Solver(transcribed, solver_options)
        # Primal-only bootstrap from the previous pass: resampled duals from a coarser mesh are
        # a poor warm start for IPOPT's interior point (warm=False keeps the cold options).
        solution = solver.solve(previous.resample(mesh) if previous is not None else None, warm=False)
        report = check_accuracy(solution, transcribed, samples=samples)
        history.append((mesh.describe(), report.max_error, solution.objective))
        if not solution.success or report.max_error <= tolerance:
            break
        for name, phase_mesh in mesh.phases:
            mesh = mesh.replace(name, _refine_phase(phase_mesh, report.segment_errors[name], tolerance,
                                                    max_points, min_points))
        previous = solution
    converged = bool(solution.success and report.max_error <= tolerance)
    return RefinementResult(solution, solution.mesh, report, tuple(history), converged)
