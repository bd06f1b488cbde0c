"""The guidance model's air (``density_scale``, a day-of-launch atmosphere): the planner's q and drag use it."""
from __future__ import annotations

import pytest



def test_the_planner_air_scales_the_guidance_model_q():
    """``density_scale`` (a day-of-launch atmosphere) is the guidance model's air: its q, and the NLP's."""
    import numpy as np
    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE, launch_initial_state
    from ps_guidance.realtime.ascent_guidance import AscentFlightAdapter
    start = launch_initial_state(REA_SINGLE_STAGE_GUIDANCE.launch_site, REA_SINGLE_STAGE_GUIDANCE.vehicle.planet)
    x = np.concatenate([start.position * (1.0 + 1e-3), start.velocity + 300.0 * start.position / np.linalg.norm(start.position), [3e5]])
    nominal = AscentFlightAdapter(REA_SINGLE_STAGE_GUIDANCE, "simplified", 0.99)
    thin = AscentFlightAdapter(REA_SINGLE_STAGE_GUIDANCE, "simplified", 0.99, density_scale=0.9)
    assert thin.dynamic_pressure(0.0, x) == pytest.approx(0.9 * nominal.dynamic_pressure(0.0, x), rel=1e-12)
    assert nominal.dynamic_pressure(0.0, x) > 1e3
