"""Problem description layer: phases, named variables with units and scales, costs, events, links.

Nothing here knows about LGL or IPOPT; :mod:`ps_guidance.transcription` turns a :class:`Problem` into
an NLP.
"""
from ps_guidance.ocp.phase import PathConstraint, Phase, SecondOrderPair, Values
from ps_guidance.ocp.problem import BoundaryConstraint, Endpoints, PhaseEndpoints, PhaseLink, Problem
from ps_guidance.ocp.variables import (
    INF,
    Control,
    Free,
    RuntimeParameter,
    State,
    StaticParameter,
    default_scale,
)

__all__ = [
    "INF", "BoundaryConstraint", "Control", "Endpoints", "Free", "PathConstraint", "Phase",
    "PhaseEndpoints", "PhaseLink", "Problem", "RuntimeParameter", "SecondOrderPair", "State",
    "StaticParameter", "Values", "default_scale",
]
