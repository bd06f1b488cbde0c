"""Orbit raising (Bryson & Ho 1975, §2.7: μ = r0 = m0 = 1, T = 0.1405, ṁ = -0.0749, tf = 3.32;
maximise r(tf) with a circular final orbit).
Value: r(tf) = 1.5252777 r0 (issue 3; baseline multi-phase reference 1.525277700649); tolerance
rel 1e-6 as stated in issue 3. Variant: ps_guidance/problems/orbit_raising.py."""
import math

import pytest

from ps_guidance.problems import orbit_raising
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe

R_FINAL = 1.5252777


def test_final_radius_with_two_segments():
    # The control turns through ~π near t = 1.6: two segments of 30 points reach rel 1e-8
    # (one polynomial of 40 points only reaches ~1e-4).
    solution = Solver(transcribe(orbit_raising.setup(), points=30, segments=2)).solve()
    assert solution.success
    assert solution.objective == pytest.approx(R_FINAL, rel=1e-6)
    final = solution.phase("transfer").final()
    assert final["u"] == pytest.approx(0.0, abs=1e-8)
    assert final["v"] == pytest.approx(math.sqrt(1.0 / final["r"]), abs=1e-8)
