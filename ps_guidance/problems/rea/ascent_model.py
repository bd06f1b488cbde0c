"""The 3-D ascent model of Rea Chs. 6–8 as building blocks, public: what the thesis problems of this package
are assembled from (:mod:`._ascent3d`, :mod:`._nlp`) and what the in-flight guidance NLPs
(:mod:`ps_guidance.realtime.ascent_guidance`, :mod:`ps_guidance.realtime.ascent_coast_guidance`) reuse, so
that flight code depends on a stable interface and not on the problem modules' internals."""
from __future__ import annotations

from ._ascent3d import (CONTROLS, STATES, V_UNIT, add_roll_constraint, aero_model, ascent_flight_quantities,
                        ascent_rates, orbit_plane_axes, smooth_atmosphere)
from ._nlp import NlpExtras, apply_extras, build_solver
from .ascent_single_stage_coast import _add_orbit_insertion


def add_orbit_insertion(problem, mission, last: str) -> None:
    """The terminal rows eqs. 6.30–6.37 of ``mission``'s target at the end of phase ``last`` and the
    objective, maximise the final mass over the lift-off mass."""
    _add_orbit_insertion(problem, mission=mission, last=last)


__all__ = ["CONTROLS", "NlpExtras", "STATES", "V_UNIT", "add_orbit_insertion", "add_roll_constraint", "aero_model",
           "ascent_flight_quantities", "ascent_rates", "apply_extras", "build_solver", "orbit_plane_axes",
           "smooth_atmosphere"]
