"""Rea (2001) Ch. 7 two-stage 3-D ascent ("loosely based on the Kistler K-1", Tables 7.1–7.7): launch from
28° N to the 400 km / 28° circular orbit, maximise the final mass fraction m_f/m_o. See :mod:`._ascent3d`.

Stages: 248 950 kg (propellant fraction 0.8324) and 134 040 kg (0.88217); one engine type, T/W = 1.2 on
the lift-off mass (T_max = 4.5070e6 N in both stages), Isp 300 s; q ≤ 15 kPa, |a| ≤ 4 g. Staging is a
hard knot: R, V continuous, stage 2 starts at exactly 134 040 kg, staging time free.
Rea's procedure (Ch. 7.2, D²): 10/10 points simplified aero without limits → 20/20 → 20/30 → add limits
→ tabular aero. ``setup(aero="tabular")`` is that last step; the registry default is the simplified model.

The thesis reports **no** final mass, staging time or t_f (figures only), so our values are regression
values (docs/rea_problems.md).
"""
from __future__ import annotations

import dataclasses

from ps_guidance.models import REA_TWO_STAGE
from ps_guidance.ocp import Free
from ps_guidance.problems.rea import _ascent3d
from ps_guidance.problems.rea.guess import BootstrapStage, cold_start_hook

NAME = "rea_ascent_two_stage"
DESCRIPTION = "Rea Ch. 7 two-stage (K-1-like) 3-D ascent, q <= 15 kPa, a <= 4 g: maximise m_f/m_o"
MISSION = REA_TWO_STAGE
DEFAULT_POINTS = {"stage1": 20, "stage2": 30}
TF_MAX = 1200.0                     # s [ours]: excludes the long-coast basin (see docs)
GUESS_FINAL_TIME = 500.0            # s [ours]
GUESS_STAGING_TIME = 135.0          # s, full-thrust burn time of stage 1 [ours]
GUESS_RANGE_ANGLE = 0.3             # rad [ours]

REFERENCE_VALUE = None              # set from our converged solve, see docs/rea_problems.md
REFERENCE_UNITS = "m_o"
REFERENCE_SOURCE = "regression (not thesis): our solve, see docs/rea_problems.md (the thesis reports no numbers)"
OBJECTIVE_LABEL = "m_f/m_o"

BOOTSTRAP = (BootstrapStage(points=10, setup_kwargs={"path_limits": False, "aero": "simplified"}, max_iter=300),
             BootstrapStage(points=None, setup_kwargs={"path_limits": False, "aero": "simplified"}, max_iter=500))


def mission_with_isp(specific_impulse: float | None):
    """The Ch. 7 mission with both stages' engine at ``specific_impulse`` [s] (None: Table 7.4's 300 s).
    T_max stays T/W · m_o · g0, so only the exhaust velocity changes."""
    if specific_impulse is None:
        return MISSION
    engine = dataclasses.replace(MISSION.vehicle.engine, specific_impulse=float(specific_impulse))
    return dataclasses.replace(MISSION, vehicle=dataclasses.replace(MISSION.vehicle, engine=engine))


def setup(*, aero: str = "simplified", path_limits: bool = True, tf_max: float = TF_MAX,
          final_mass_floor: float | None = None, specific_impulse: float | None = None,
          name: str = NAME, description: str = DESCRIPTION):
    """``final_mass_floor`` (kg) replaces the stage-2 dry-mass bound: the "phantom propellant" diagnostic
    (docs/rea_problems.md, two-stage finding). ``specific_impulse`` [s] overrides Table 7.4's 300 s for both
    stages (the closure reading, :mod:`.ascent_two_stage_k1`, which also gives the problem its own ``name``:
    the between-node check finds the vehicle by the problem name, so pass ``vehicle=`` to it for any other
    override)."""
    return _ascent3d.setup_ascent(mission_with_isp(specific_impulse), name=name, description=description, aero=aero,
                                  path_limits=path_limits, final_time=Free(100.0, tf_max, guess=GUESS_FINAL_TIME),
                                  stage_time_guesses=(GUESS_STAGING_TIME,), final_mass_floor=final_mass_floor)


def initial_guess(problem, mesh, mission=MISSION):
    return _ascent3d.appendix_e_guess(problem, mesh, mission, final_time=GUESS_FINAL_TIME,
                                      range_angle=GUESS_RANGE_ANGLE, stage_times=(GUESS_STAGING_TIME,))



cold_start = cold_start_hook(__name__)   # registry hook: `ps-guidance solve` bootstraps like `report`
