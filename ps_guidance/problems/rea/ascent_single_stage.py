"""Rea (2001) Ch. 8 single-stage guidance vehicle (Table 8.1; Tables 7.1, 7.3–7.6): 3-D ascent to the
400 km / 28° circular orbit, maximise the final mass fraction m_f/m_o. See :mod:`._ascent3d` for the model.

Vehicle: m_o = 382 990 kg, propellant fraction 0.99, T/W = 1.2 (T_max = 4.5070e6 N), Isp 300 s,
simplified aero (C_Bx = -0.6, slopes -4/rad, A_ref 61 m²), q ≤ 15 kPa, |a| ≤ 4 g, launch 28° N / 0° E,
10 m, 10 m/s up. Rea used 20 LGL points, simplified aero, and (most likely) the D² method.

Published value (thesis, Tables 8.2–8.5 "Predicted"): m_f/m_o = 0.042077 at t_f = 956 s, 20 nodes.
It is a 20-node optimum of one polynomial through a cut-off and a re-ignition, which moves with N; the
converged optima (burn–coast–burn formulation, :mod:`.ascent_single_stage_coast`: the best is a long coast
to the apogee of a transfer ellipse) are in docs/rea_problems.md, "Table 8.1 local optima". t_f is bounded
by ``tf_max`` (default 3000 s).
"""
from __future__ import annotations

from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE
from ps_guidance.ocp import Free
from ps_guidance.problems.rea import _ascent3d
from ps_guidance.problems.rea.guess import BootstrapStage, cold_start_hook

NAME = "rea_ascent_single_stage"
DESCRIPTION = "Rea Table 8.1 single-stage guidance vehicle, 3-D, q <= 15 kPa, a <= 4 g: maximise m_f/m_o"
MISSION = REA_SINGLE_STAGE_GUIDANCE
DEFAULT_POINTS = 20
TF_MAX = 3000.0                 # s, upper bound on t_f [ours]
GUESS_FINAL_TIME = 700.0        # s, App. E guess [ours: not given in the thesis]
GUESS_RANGE_ANGLE = 0.35        # rad, App. E guess [ours]

REFERENCE_VALUE = 0.042077
REFERENCE_UNITS = "m_o"
REFERENCE_FINAL_TIME = 956.0
REFERENCE_POINTS = 20
REFERENCE_TOLERANCE = 0.03 * 0.042077   # seed note V8: ±3 % (modelling choices the thesis leaves open)
REFERENCE_SOURCE = "Rea (2001) Tables 8.2-8.5 'Predicted (LGL Solution)': m_f/m_o = 0.042077, t_f = 956 s, 20 nodes"
OBJECTIVE_LABEL = "m_f/m_o"

BOOTSTRAP = (BootstrapStage(points=10, setup_kwargs={"path_limits": False}, max_iter=300),
             BootstrapStage(points=None, setup_kwargs={"path_limits": False}, max_iter=500))


def setup(*, aero: str = "simplified", path_limits: bool = True, tf_max: float = TF_MAX, tf_min: float = 100.0,
          fix_roll: bool = False, fix_liftoff_controls: bool = True):
    return _ascent3d.setup_ascent(MISSION, name=NAME, description=DESCRIPTION, aero=aero, path_limits=path_limits,
                                  final_time=Free(tf_min, tf_max, guess=GUESS_FINAL_TIME), fix_roll=fix_roll,
                                  fix_liftoff_controls=fix_liftoff_controls)


def initial_guess(problem, mesh, *, final_time: float = GUESS_FINAL_TIME, range_angle: float = GUESS_RANGE_ANGLE):
    return _ascent3d.appendix_e_guess(problem, mesh, MISSION, final_time=final_time, range_angle=range_angle)



cold_start = cold_start_hook(__name__)   # registry hook: `ps-guidance solve` bootstraps like `report`
