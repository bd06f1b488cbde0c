"""The converged open-loop optima of a truth model: the yardsticks of the closed-loop final mass.

Rea's Table 8.1 problem with the truth model's aerodynamics (``"tabular"``: the smooth B-spline fit of the
same table the truth interpolates bilinearly, or ``"simplified"``), solved in the **burn–coast–burn**
formulation (:mod:`ps_guidance.problems.rea.ascent_single_stage_coast`: each thrust switch on a phase
boundary, an exact Kepler coast), converged in N: burn 1 on ``segments`` × ``points`` LGL points (default
3 × 20; the mass fraction then agrees with 3 × 40 to 4 significant digits, docs/rea_problems.md "Table 8.1
local optima"). Lift-off controls are fixed as in the thesis (T_max, App. D attitude), like the pre-flight
plan of every flight. Seed: Rea's bootstrap of the single-phase problem (20 nodes).

In this formulation the mass fraction grows with the coast length up to the long-coast optimum (a transfer
ellipse from a ~100 km cut-off to the 400 km apogee, insertion there); the single-phase problem's
short-coast optimum (t_f ≈ 960 s) is not a local optimum once converged in N, it is a t_f the closed
loop may end at. So:

* :func:`long_coast_optimum` — the free optimum (the best known), with t_f ≥ ``tf_min``.
* :func:`fixed_final_time_optimum` — the best trajectory with a given t_f.
* :func:`converged_optimum` — the **short-coast** yardstick: the best trajectory with the t_f of Rea's
  single-phase 20-node optimum (simplified ≈ 960 s, tabular ≈ 727 s).
* :func:`basin_optimum` — the yardstick of a flight: the long-coast optimum if the flight's t_f is nearer
  its t_f, else the best trajectory with the flight's own t_f (rounded to 10 s), i.e. the best a flight of
  that duration could have flown. docs/realtime.md ("mass yardstick") explains the choice.
"""
from __future__ import annotations

import math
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
    tf_bound_active: bool = False       # t_f held (a fixed-t_f yardstick) or on its lower bound
    coast_s: float = math.nan           # engine off between cut-off and the insertion burn [s]


@lru_cache(maxsize=None)
def _seed(aero: str):
    """(single-phase 20-node solution, burn–coast–burn 20/8/10 free solution seeded by it)."""
    from ps_guidance.problems.rea import ascent_single_stage, ascent_single_stage_coast as bcb
    from ps_guidance.problems.rea.guess import cold_start

    single = cold_start(ascent_single_stage, 20, setup_kwargs={"aero": aero}).solution
    return single, bcb.cold_start(None, plan=single, setup_kwargs={"aero": aero}).solution


def _meshes(points: int, segments: int):
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    coarse = bcb.N_CONTINUATION[0]
    fine = ({"burn1": int(points), "glide": 10, "burn2": 12}, int(segments))
    return (fine,) if (int(points), int(segments)) == (coarse[0]["burn1"], coarse[1]) else (coarse, fine)


def _optimum(solution, aero: str, basin: str, tf_bound_active: bool) -> ConvergedOptimum:
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    summary = bcb.phase_summary(solution)
    return ConvergedOptimum(aero, float(solution.objective), summary["final_time_s"], solution.status.value,
                            solution.mesh.describe(), basin=basin, tf_bound_active=tf_bound_active,
                            coast_s=summary["coast_s"])


@lru_cache(maxsize=None)
def fixed_final_time_optimum(aero: str, final_time_s: float, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    """The best trajectory reaching the orbit at ``final_time_s`` (converged in N, t_f held)."""
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    _, start = _seed(aero)
    solution = bcb.converge_in_n(start, aero=aero, meshes=_meshes(points, segments),
                                 final_time_s=float(final_time_s))[-1][1]
    return _optimum(solution, aero, f"t_f = {final_time_s:.0f} s", True)


@lru_cache(maxsize=None)
def converged_optimum(aero: str, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    """Short-coast yardstick: the best trajectory with the t_f of Rea's single-phase 20-node optimum."""
    single, _ = _seed(aero)
    held = fixed_final_time_optimum(aero, round(float(single.phase().tf), 1), points, segments)
    return ConvergedOptimum(held.aero, held.mass_fraction, held.final_time_s, held.status, held.mesh,
                            basin="short-coast", tf_bound_active=True, coast_s=held.coast_s)


@lru_cache(maxsize=None)
def long_coast_optimum(aero: str, tf_min: float = 1300.0, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    """The free optimum with t_f ≥ ``tf_min``: the long coast to the apogee of a transfer ellipse."""
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    _, start = _seed(aero)
    solution = bcb.converge_in_n(start, aero=aero, meshes=_meshes(points, segments),
                                 min_final_time_s=float(tf_min))[-1][1]
    optimum = _optimum(solution, aero, "long-coast", False)
    return ConvergedOptimum(optimum.aero, optimum.mass_fraction, optimum.final_time_s, optimum.status,
                            optimum.mesh, basin="long-coast", tf_bound_active=bool(optimum.final_time_s < tf_min + 1.0),
                            coast_s=optimum.coast_s)


def basin_optimum(aero: str, final_time_s: float, *, points: int = 20, segments: int = 3) -> ConvergedOptimum:
    """The open-loop yardstick of a flight ending at ``final_time_s``: the long-coast optimum if its t_f is
    nearer, else the best trajectory with the flight's t_f (rounded to 10 s)."""
    long = long_coast_optimum(aero, points=points, segments=segments)
    short = converged_optimum(aero, points, segments)
    if abs(final_time_s - long.final_time_s) < abs(final_time_s - short.final_time_s):
        return long
    held = fixed_final_time_optimum(aero, float(round(final_time_s, -1)), points, segments)
    return ConvergedOptimum(held.aero, held.mass_fraction, held.final_time_s, held.status, held.mesh,
                            basin="short-coast", tf_bound_active=True, coast_s=held.coast_s)


__all__ = ["ConvergedOptimum", "basin_optimum", "converged_optimum", "fixed_final_time_optimum",
           "long_coast_optimum"]
