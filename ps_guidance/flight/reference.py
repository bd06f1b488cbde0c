"""The converged open-loop optimum of a truth model: the yardstick of the closed-loop final mass.

Rea's ascent problem (:mod:`ps_guidance.problems.rea.ascent_single_stage`) with the truth model's
aerodynamics (``"tabular"``: the smooth B-spline fit of the same table the truth interpolates bilinearly)
on a fine mesh (3 segments × 20 LGL points), bootstrapped by Rea's sequence. Lift-off controls are fixed as
in the thesis (T_max, App. D attitude), like the pre-flight plan of every flight.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache


@dataclass(frozen=True)
class ConvergedOptimum:
    aero: str
    mass_fraction: float
    final_time_s: float
    status: str
    mesh: str


@lru_cache(maxsize=None)
def converged_optimum(aero: str, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    from ps_guidance.problems.rea import ascent_single_stage
    from ps_guidance.problems.rea.guess import cold_start

    start = cold_start(ascent_single_stage, points, segments=segments, setup_kwargs={"aero": aero})
    solution = start.solution
    return ConvergedOptimum(aero, float(solution.objective), float(solution.phases[-1].tf), solution.status.value,
                            solution.mesh.describe())


__all__ = ["ConvergedOptimum", "converged_optimum"]
