"""Launch-vehicle problems of Rea (2001), *A Legendre Pseudospectral Method for Rapid Optimization of
Launch Vehicle Trajectories* (issue 4). See docs/rea_problems.md.

:data:`REA_ENTRIES` lists them as :class:`ps_guidance.problems.ProblemEntry` (to be merged into the main
registry). Problems that need more than the problem's own linear guess (the 2-D and 3-D launches) are
solved from nothing with :func:`ps_guidance.problems.rea.guess.cold_start` (App. E guess + Ch. 7.2
bootstrap); :func:`solve_entry` picks the right path for any entry. The two-stage Goddard problem is the
core's ``goddard_two_stage`` (not duplicated here).
"""
from __future__ import annotations

import importlib

from ps_guidance.problems import ProblemEntry

_P = "ps_guidance.problems.rea."

REA_ENTRIES: tuple = (
    ProblemEntry("rea_goddard_single_stage", _P + "goddard_single_stage", 40),
    ProblemEntry("rea_goddard_single_stage_thesis_bounds", _P + "goddard_single_stage_thesis", 20),
    ProblemEntry("rea_launch2d_cartesian", _P + "launch2d_cartesian", 20),
    ProblemEntry("rea_launch2d_cartesian_d2", _P + "launch2d_cartesian", 20, second_order=True),
    ProblemEntry("rea_launch2d_radial_transverse", _P + "launch2d_radial_transverse", 20),
    ProblemEntry("rea_launch2d_radial_transverse_d2", _P + "launch2d_radial_transverse_d2", 20, second_order=True),
    ProblemEntry("rea_launch2d_normal_tangential", _P + "launch2d_normal_tangential", 20),
    ProblemEntry("rea_ascent_single_stage", _P + "ascent_single_stage", 20, second_order=True),
    ProblemEntry("rea_ascent_single_stage_d", _P + "ascent_single_stage", 20),
    ProblemEntry("rea_ascent_single_stage_coast", _P + "ascent_single_stage_coast",
                 (("burn1", 20), ("glide", 8), ("burn2", 10))),
    ProblemEntry("rea_ascent_two_stage", _P + "ascent_two_stage", (("stage1", 20), ("stage2", 30)), second_order=True),
    ProblemEntry("rea_ascent_two_stage_k1", _P + "ascent_two_stage_k1", (("stage1", 20), ("stage2", 30)),
                 second_order=True),
    ProblemEntry("rea_ascent_two_stage_k1_coast", _P + "ascent_two_stage_coast",
                 (("stage1", 20), ("burn1", 20), ("glide", 8), ("burn2", 10))),
)

REA_BY_NAME = {entry.name: entry for entry in REA_ENTRIES}


def find_entry(name: str) -> ProblemEntry:
    """An entry of :data:`REA_ENTRIES` or of the main registry."""
    if name in REA_BY_NAME:
        return REA_BY_NAME[name]
    from ps_guidance.problems import get
    return get(name)


def solve_entry(entry: ProblemEntry, points=None, *, second_order: bool | None = None, verbose: bool = False):
    """Solve ``entry`` from nothing; returns a :class:`~ps_guidance.problems.rea.guess.ColdStart`.

    Modules with ``initial_guess`` go through the App. E guess + bootstrap; the others are solved
    cold from their own guess. ``points``: N (int) or {phase: N}; default the entry's.
    """
    from ps_guidance.problems.rea.guess import cold_start

    module = importlib.import_module(entry.module)
    second_order = entry.second_order if second_order is None else second_order
    if points is None:
        points = (dict(entry.default_points) if isinstance(entry.default_points, tuple) else entry.default_points)
    hook = getattr(module, "cold_start", None)
    if callable(hook):          # the module's own registry hook (multi-phase seeds, App. E + bootstrap)
        return hook(points, segments=entry.default_segments, second_order=second_order,
                    continuous_controls=entry.continuous_controls, verbose=verbose)
    return cold_start(module, points, second_order=second_order, continuous_controls=entry.continuous_controls,
                      stages=None if hasattr(module, "initial_guess") else (), verbose=verbose)


__all__ = ["REA_ENTRIES", "REA_BY_NAME", "find_entry", "solve_entry"]
