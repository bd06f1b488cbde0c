"""Rea Ch. 7 two-stage ascent with the closure reading of its engine: Table 7.2 masses as printed, both stages'
engine at Isp = 331 s instead of Table 7.4's 300 s.

Why a variant: as printed the vehicle cannot reach the orbit (:mod:`.ascent_two_stage`; ideal Δv 8583 m/s
against ≈ 9.30 km/s needed, docs/rea_problems.md "Two-stage 3-D ascent"). The thesis draws a converged
trajectory (Figs. 7-1…7-12), so its model must have had the Δv; the one number of Tables 7.1–7.4 that is a
modelling simplification rather than vehicle data is the constant 300 s Isp. 331 s is the vacuum Isp of the
NK-33, the first-stage engine of the Kistler K-1 the vehicle is "loosely based on"; one value for both stages
keeps Rea's "both stages are assumed to have the same engine characteristics". T_max is unchanged
(T/W 1.2 · m_o · g0). This is our reading, not the thesis'.
"""
from __future__ import annotations

from ps_guidance.problems.rea import ascent_two_stage as _printed
from ps_guidance.problems.rea.guess import cold_start_hook

SPECIFIC_IMPULSE = 331.0            # s, K-1 NK-33 vacuum Isp [ours: the closure reading]
NAME = "rea_ascent_two_stage_k1"
DESCRIPTION = ("Rea Ch. 7 two-stage 3-D ascent, Table 7.2 masses, both engines at Isp 331 s (closure reading; "
               "infeasible at the printed 300 s): maximise m_f/m_o")
MISSION = _printed.mission_with_isp(SPECIFIC_IMPULSE)
DEFAULT_POINTS = _printed.DEFAULT_POINTS
TF_MAX = _printed.TF_MAX

REFERENCE_VALUE = None              # regression values only: docs/rea_problems.md
REFERENCE_UNITS = "m_o"
REFERENCE_SOURCE = "regression (not thesis): our solve of the closure reading, docs/rea_problems.md"
OBJECTIVE_LABEL = "m_f/m_o"
BOOTSTRAP = _printed.BOOTSTRAP


def setup(*, aero: str = "simplified", path_limits: bool = True, tf_max: float = TF_MAX):
    return _printed.setup(aero=aero, path_limits=path_limits, tf_max=tf_max, specific_impulse=SPECIFIC_IMPULSE,
                          name=NAME, description=DESCRIPTION)


def initial_guess(problem, mesh):
    return _printed.initial_guess(problem, mesh, MISSION)


cold_start = cold_start_hook(__name__)
