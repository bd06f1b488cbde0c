"""ps_guidance: real-time Legendre pseudospectral guidance (LGL on CasADi + IPOPT).

The public surface of the numerical core, imported lazily so that ``import ps_guidance``
(done by every node at start-up) does not load CasADi until it is used::

    from ps_guidance import Problem, Phase, Free, transcribe, Solver
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "ps_guidance.ocp": ("Problem", "Phase", "Free", "State", "Control", "Values"),
    "ps_guidance.transcription": ("transcribe", "Mesh", "PhaseMesh", "TranscriptionOptions", "TranscribedProblem"),
    "ps_guidance.solve": ("Solver", "SolverOptions", "WarmStartOptions", "Solution", "PhaseSolution", "Guess",
                          "PhaseGuess", "SolveStatus", "check_accuracy", "AccuracyReport", "refine_mesh",
                          "RefinementResult"),
    "ps_guidance.realtime.types": ("CommandStatus", "MeasuredState", "Command", "PlanSnapshot"),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'ps_guidance' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + __all__)
