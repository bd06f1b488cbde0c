"""Rea (2001) Ch. 5 2-D launch (Table 4.1), radial-transverse coordinates, D² form (eqs. 5.43–5.54).

Same problem as :mod:`.launch2d_radial_transverse`, but the transverse velocity is carried as the range
rate ω = θ̇ = V_θ/R so that both (R, V_R) and (θ, ω) are second-order pairs: transcribed with
``TranscriptionOptions(second_order=True)`` the decision vector holds R, θ, m, T_R, T_θ (5 n + 1 with t_f,
Rea Ch. 5) and θ̈ = T_θ/(mR) + D_θ/(mR) - 2 V_R V_θ/R² (eq. 5.34).
"""
from __future__ import annotations

from ps_guidance.problems.rea import _launch2d
from ps_guidance.problems.rea.guess import cold_start_hook

COORDINATES = "radial_transverse"
NAME = "rea_launch2d_radial_transverse_d2"
DESCRIPTION = "Rea Table 4.1 2-D launch, radial-transverse D² form (θ̇ state): minimise (m_o - m_f)/m_o"
DEFAULT_POINTS = 20
BOOTSTRAP = _launch2d.BOOTSTRAP
REFERENCE_VALUE = None
REFERENCE_UNITS = "-"
REFERENCE_SOURCE = "regression (not thesis): our converged solve, see docs/rea_problems.md"
OBJECTIVE_LABEL = "(m_o - m_f)/m_o"


def setup(*, path_limits: bool = True):
    return _launch2d.setup_launch(COORDINATES, path_limits=path_limits, d2_form=True, name=NAME,
                                  description=DESCRIPTION)


def initial_guess(problem, mesh):
    return _launch2d.appendix_e_guess(problem, mesh, COORDINATES)



cold_start = cold_start_hook(__name__)   # registry hook: `ps-guidance solve` bootstraps like `report`
