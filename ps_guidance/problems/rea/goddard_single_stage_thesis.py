"""Single-stage Goddard (Rea Table 3.1) with the thesis' thrust bounds -T_max ≤ T ≤ T_max.

Same problem as :mod:`.goddard_single_stage` except the thrust bound printed in Rea eq. 3.27; with
ṁ = -T/(g0 Isp), negative thrust adds mass and the solver exploits it slightly at low N.

Reference (regression, **not in the thesis**): h_f = 65.41 km, t_f = 185.0 s at N = 20 (seed note R2,
±0.1 km).
"""
from __future__ import annotations

from ps_guidance.ocp import Problem
from ps_guidance.problems.rea import goddard_single_stage as _base

NAME = "rea_goddard_single_stage_thesis_bounds"
DESCRIPTION = "Rea Table 3.1 single-stage Goddard with the thesis' -T_max <= T <= T_max: maximise h(tf)"
REFERENCE_VALUE = 65.41e3
REFERENCE_UNITS = "m"
REFERENCE_TOLERANCE = 100.0
REFERENCE_FINAL_TIME = 185.0
REFERENCE_POINTS = 20
REFERENCE_SOURCE = ("regression (not thesis): seed note Appendix R, value R2: h_f = 65.41 km, t_f = 185.0 s at "
                    "N = 20 with -T_max <= T <= T_max")
OBJECTIVE_LABEL = _base.OBJECTIVE_LABEL


def setup() -> Problem:
    return _base.setup(thrust_bounds="thesis")
