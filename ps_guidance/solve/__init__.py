"""Solving: IPOPT built once (cold + warm instances), named statuses, frozen Solution data,
costates, between-node accuracy checks and mesh refinement."""
from ps_guidance.solve.accuracy import AccuracyReport, check_accuracy
from ps_guidance.solve.refinement import RefinementResult, refine_mesh
from ps_guidance.solve.solution import Guess, NLPVectors, PhaseGuess, PhaseSolution, Segment, Solution
from ps_guidance.solve.solver import Solver, SolverOptions, WarmStartOptions, pack_guess
from ps_guidance.solve.status import SolveStatus

__all__ = [
    "AccuracyReport", "Guess", "NLPVectors", "PhaseGuess", "PhaseSolution", "RefinementResult", "Segment",
    "Solution", "SolveStatus", "Solver", "SolverOptions", "WarmStartOptions", "check_accuracy",
    "pack_guess", "refine_mesh",
]
