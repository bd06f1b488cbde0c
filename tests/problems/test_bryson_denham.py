"""Bryson–Denham, x <= ℓ = 1/9: J = ∫ u²/2 = 4/(9ℓ) = 4 (Bryson & Ho 1975, §3.11, Example 1).
Variant: ps_guidance/problems/bryson_denham.py."""
import numpy as np
import pytest

from ps_guidance.problems import bryson_denham
from ps_guidance.solve import Solver
from ps_guidance.transcription import TranscriptionOptions, transcribe

J_OPTIMAL = 4.0


def test_single_polynomial():
    # Corners at t = 1/3, 2/3 limit one polynomial to algebraic convergence (baseline: -7.1e-4 at
    # 41 points); tolerance 2e-3 at N = 30.
    solution = Solver(transcribe(bryson_denham.setup(), points=30)).solve()
    assert solution.success
    assert solution.objective == pytest.approx(J_OPTIMAL, abs=2e-3)
    assert np.all(solution.phase().states["x"] <= 1.0 / 9.0 + 1e-8)


@pytest.mark.parametrize("second_order", [False, True])
def test_three_segments_put_knots_on_the_corners(second_order):
    # Uniform thirds place the knots at the constrained-arc entry/exit (t = 3ℓ, 1 - 3ℓ): exact.
    options = TranscriptionOptions(second_order=second_order)
    solution = Solver(transcribe(bryson_denham.setup(), points=12, segments=3, options=options)).solve()
    assert solution.success
    assert solution.objective == pytest.approx(J_OPTIMAL, abs=1e-6)
    x = solution.phase().states["x"]
    assert np.max(x) == pytest.approx(1.0 / 9.0, abs=1e-7)
