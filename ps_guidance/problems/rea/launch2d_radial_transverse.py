"""Rea (2001) Ch. 4 2-D launch (Table 4.1), radial-transverse coordinates; the model is in :mod:`ps_guidance.problems.rea._launch2d`.

The D² variant (Ch. 5) is the same module transcribed with TranscriptionOptions(second_order=True)
(registry entry ``rea_launch2d_radial_transverse_d2``).

Reference (regression, **not in the thesis**, which gives plots only): our own solves, see
docs/rea_problems.md and REFERENCE_VALUE below (propellant fraction (m_o - m_f)/m_o).
"""
from __future__ import annotations

from ps_guidance.problems.rea import _launch2d
from ps_guidance.problems.rea.guess import cold_start_hook

COORDINATES = "radial_transverse"
NAME = "rea_launch2d_radial_transverse"
DESCRIPTION = "Rea Table 4.1 2-D launch to 400 km circular, radial-transverse coordinates: minimise (m_o - m_f)/m_o"
DEFAULT_POINTS = 20
BOOTSTRAP = _launch2d.BOOTSTRAP
REFERENCE_VALUE = None
REFERENCE_UNITS = "-"
REFERENCE_SOURCE = "regression (not thesis): our converged solve, see docs/rea_problems.md"
OBJECTIVE_LABEL = "(m_o - m_f)/m_o"


def setup(*, path_limits: bool = True, d2_form: bool = False):
    return _launch2d.setup_launch(COORDINATES, path_limits=path_limits, d2_form=d2_form, name=NAME,
                                  description=DESCRIPTION)


def initial_guess(problem, mesh):
    return _launch2d.appendix_e_guess(problem, mesh, COORDINATES)



cold_start = cold_start_hook(__name__)   # registry hook: `ps-guidance solve` bootstraps like `report`
