"""The converged open-loop optima of a truth model: the yardsticks of the closed-loop final mass.

Rea's ascent problem (:mod:`ps_guidance.problems.rea.ascent_single_stage`) with the truth model's
aerodynamics (``"tabular"``: the smooth B-spline fit of the same table the truth interpolates bilinearly)
on a fine mesh (3 segments × 20 LGL points), bootstrapped by Rea's sequence. Lift-off controls are fixed as
in the thesis (T_max, App. D attitude), like the pre-flight plan of every flight.

The problem has several local optima (docs/rea_problems.md, "Table 8.1 local optima"):

* :func:`converged_optimum` — Rea's bootstrap lands in the **short-coast** basin (tabular: 0.042591 at
  t_f = 814 s; simplified: 0.041767 at 1010 s).
* :func:`long_coast_optimum` — continued from it with t_f ≥ ``tf_min`` (1300 s): tabular ends at an
  *interior* t_f = 1445 s with 0.043561 (+2.3 %), a genuine local optimum; simplified stops on the bound
  (0.042090 at t_f = 1300 s), i.e. its objective still grows with the coast there.
* :func:`basin_optimum` — the yardstick of a flight: the optimum of the basin it flew (the one whose t_f is
  nearer its final time). docs/realtime.md ("mass yardstick") explains the choice.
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
    basin: str = "short-coast"
    tf_bound_active: bool = False


@lru_cache(maxsize=None)
def _short_solution(aero: str, points: int, segments: int):
    from ps_guidance.problems.rea import ascent_single_stage
    from ps_guidance.problems.rea.guess import cold_start

    return cold_start(ascent_single_stage, points, segments=segments, setup_kwargs={"aero": aero}).solution


@lru_cache(maxsize=None)
def converged_optimum(aero: str, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    solution = _short_solution(aero, points, segments)
    return ConvergedOptimum(aero, float(solution.objective), float(solution.phases[-1].tf), solution.status.value,
                            solution.mesh.describe())


@lru_cache(maxsize=None)
def long_coast_optimum(aero: str, tf_min: float = 1300.0, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    from ps_guidance.realtime.ascent_guidance import long_coast_seed

    short = _short_solution(aero, points, segments)
    solution = long_coast_seed(short, aero, tf_min, points, segments)
    tf = float(solution.phases[-1].tf)
    return ConvergedOptimum(aero, float(solution.objective), tf, solution.status.value, solution.mesh.describe(),
                            basin="long-coast", tf_bound_active=bool(tf < tf_min + 1.0))


def basin_optimum(aero: str, final_time_s: float) -> ConvergedOptimum:
    """The open-loop optimum of the basin a flight ending at ``final_time_s`` flew (nearer t_f)."""
    short, long = converged_optimum(aero), long_coast_optimum(aero)
    return short if abs(final_time_s - short.final_time_s) <= abs(final_time_s - long.final_time_s) else long


__all__ = ["ConvergedOptimum", "basin_optimum", "converged_optimum", "long_coast_optimum"]
