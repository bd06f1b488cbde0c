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

Each takes ``model``, the (thrust, Isp, density[, wind]) of a **dispersed** truth model (:func:`model_of` a
:class:`~ps_guidance.models.truth.Dispersions`; default nominal): its optimum is the yardstick of a dispersed
flight. It is solved warm from the nominal optimum of the same basin on the fine mesh. The wind (an
:class:`~ps_guidance.models.airdata.AltitudeWindProfile`, as its :attr:`key`) is flown in the dynamics and in
the q and acceleration limits, exactly as the truth interpolates it. Why it is in: along the easterly ascent
the jet's east component moved dispersed flights' mass by ~0.02 % per m/s against a still-air yardstick
(session 13: seeds with a 35 m/s tail wind ended 0.4 % *above* it, with a 33 m/s head wind 1.0 % below).
The initial-state errors (10 m, 0.5 m/s) and the navigation noise are not in it (the lift-off state is the
nominal one; 0.5 m/s is worth ~0.005 % of final mass).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

NOMINAL_MODEL = (1.0, 1.0, 1.0)     # (thrust, Isp, density) scales of the undispersed truth model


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
    model: tuple = NOMINAL_MODEL        # the truth model solved (:func:`model_of`)


def model_of(dispersions, *, wind: bool = True) -> tuple:
    """The truth model of ``dispersions`` (None: nominal) as a cache key: its (thrust, Isp, density) scales
    rounded to 1e-9, and, if it has a wind and ``wind`` is true, the wind profile's :attr:`key` as a fourth
    element (``wind=False``: the still-air yardstick of sessions 7-12)."""
    if dispersions is None:
        return NOMINAL_MODEL
    scales = tuple(round(float(v), 9) for v in (dispersions.thrust_scale, dispersions.isp_scale,
                                                 dispersions.density_scale))
    if not wind or dispersions.wind is None:
        return scales
    key = getattr(dispersions.wind, "key", None)
    if key is None:
        raise ValueError(f"the open-loop yardstick models altitude wind profiles only, not "
                         f"{type(dispersions.wind).__name__}; pass wind=False for a still-air yardstick")
    return scales + (key,)


def has_wind(model: tuple) -> bool:
    """Whether ``model`` (see :func:`model_of`) carries a wind profile."""
    return len(model) > 3 and model[3] is not None


def _model_kwargs(model: tuple) -> dict:
    thrust, isp, density = model[:3]
    kwargs = {"thrust_scale": thrust, "isp_scale": isp, "density_scale": density}
    if has_wind(model):
        from ps_guidance.models.airdata import AltitudeWindProfile
        kwargs["wind"] = AltitudeWindProfile.from_key(model[3])
    return kwargs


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


def _optimum(solution, aero: str, basin: str, tf_bound_active: bool, model: tuple) -> ConvergedOptimum:
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    summary = bcb.phase_summary(solution)
    return ConvergedOptimum(aero, float(solution.objective), summary["final_time_s"], solution.status.value,
                            solution.mesh.describe(), basin=basin, tf_bound_active=tf_bound_active,
                            coast_s=summary["coast_s"], model=model)


def _converged(aero: str, model: tuple, points: int, segments: int, nominal_solution, **hold):
    """The last solution of the N continuation (nominal model: from the bootstrap seed) or, for a dispersed
    model, the fine-mesh re-solve from ``nominal_solution()`` (the nominal optimum of the same basin)."""
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    if model == NOMINAL_MODEL:
        _, start = _seed(aero)
        meshes = _meshes(points, segments)
    else:
        start = nominal_solution()
        meshes = _meshes(points, segments)[-1:]
    return bcb.converge_in_n(start, aero=aero, meshes=meshes, setup_kwargs=_model_kwargs(model), **hold)[-1][1]


@lru_cache(maxsize=None)
def _fixed_final_time_solution(aero: str, final_time_s: float, points: int, segments: int, model: tuple):
    return _converged(aero, model, points, segments,
                      lambda: _fixed_final_time_solution(aero, final_time_s, points, segments, NOMINAL_MODEL),
                      final_time_s=float(final_time_s))


@lru_cache(maxsize=None)
def _long_coast_solution(aero: str, tf_min: float, points: int, segments: int, model: tuple):
    return _converged(aero, model, points, segments,
                      lambda: _long_coast_solution(aero, tf_min, points, segments, NOMINAL_MODEL),
                      min_final_time_s=float(tf_min))


def fixed_final_time_optimum(aero: str, final_time_s: float, points: int = 20, segments: int = 3,
                             model: tuple = NOMINAL_MODEL) -> ConvergedOptimum:
    """The best trajectory reaching the orbit at ``final_time_s`` (converged in N, t_f held)."""
    solution = _fixed_final_time_solution(aero, float(final_time_s), int(points), int(segments), tuple(model))
    return _optimum(solution, aero, f"t_f = {final_time_s:.0f} s", True, tuple(model))


def converged_optimum(aero: str, points: int = 20, segments: int = 3,
                      model: tuple = NOMINAL_MODEL) -> ConvergedOptimum:
    """Short-coast yardstick: the best trajectory with the t_f of Rea's single-phase 20-node optimum."""
    single, _ = _seed(aero)
    held = fixed_final_time_optimum(aero, round(float(single.phase().tf), 1), points, segments, model)
    return replace(held, basin="short-coast", tf_bound_active=True)


def long_coast_optimum(aero: str, tf_min: float = 1300.0, points: int = 20, segments: int = 3,
                       model: tuple = NOMINAL_MODEL) -> ConvergedOptimum:
    """The free optimum with t_f ≥ ``tf_min``: the long coast to the apogee of a transfer ellipse."""
    solution = _long_coast_solution(aero, float(tf_min), int(points), int(segments), tuple(model))
    optimum = _optimum(solution, aero, "long-coast", False, tuple(model))
    return replace(optimum, tf_bound_active=bool(optimum.final_time_s < tf_min + 1.0))


def basin_optimum(aero: str, final_time_s: float, *, points: int = 20, segments: int = 3,
                  model: tuple = NOMINAL_MODEL) -> ConvergedOptimum:
    """The open-loop yardstick of a flight ending at ``final_time_s`` on the truth ``model``: the long-coast
    optimum if its t_f is nearer, else the best trajectory with the flight's t_f (rounded to 10 s). The
    basin is chosen on the nominal model's optima (a dispersion moves them by tens of seconds)."""
    long = long_coast_optimum(aero, points=points, segments=segments)
    short = converged_optimum(aero, points, segments)
    if abs(final_time_s - long.final_time_s) < abs(final_time_s - short.final_time_s):
        return long if tuple(model) == NOMINAL_MODEL else long_coast_optimum(aero, points=points, segments=segments,
                                                                             model=model)
    held = fixed_final_time_optimum(aero, float(round(final_time_s, -1)), points, segments, model)
    return replace(held, basin="short-coast", tf_bound_active=True)


__all__ = ["NOMINAL_MODEL", "ConvergedOptimum", "basin_optimum", "converged_optimum", "fixed_final_time_optimum",
           "has_wind", "long_coast_optimum", "model_of"]
