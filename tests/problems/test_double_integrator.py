"""Minimum-time double integrator, rest to rest, |u| <= 1, x: 0 -> 1.
Value: tf = 2 s, one switch at t = 1 s (analytic; Bryson & Ho 1975, §7.3).
Variant: ps_guidance/problems/double_integrator.py."""
import numpy as np
import pytest

from ps_guidance.problems import double_integrator
from ps_guidance.solve import Solver
from ps_guidance.transcription import TranscriptionOptions, transcribe

T_OPTIMAL = 2.0  # s


def test_single_polynomial_converges_algebraically():
    # Bang-bang control in one polynomial: O(1/N) accuracy only (baseline: +9e-3 at 21 points);
    # tolerance 1.5e-2 at N = 20 points.
    solution = Solver(transcribe(double_integrator.setup(), points=20)).solve()
    assert solution.success
    assert solution.objective == pytest.approx(T_OPTIMAL, abs=1.5e-2)


@pytest.mark.parametrize("second_order", [False, True])
def test_knot_at_the_switch_makes_it_exact(second_order):
    # Two segments of 10 points, controls may jump at the knot (at tf/2 = 1 s, the switch):
    # each segment's control is constant, so LGL is exact; 1e-6 leaves room for IPOPT's tol.
    options = TranscriptionOptions(continuous_controls=False, second_order=second_order)
    transcribed = transcribe(double_integrator.setup(), points=10, segments=2, options=options)
    solution = Solver(transcribed).solve()
    assert solution.success
    assert solution.objective == pytest.approx(T_OPTIMAL, abs=1e-6)
    move = solution.phase("move")
    first, second = move.segments
    assert first.t_end == pytest.approx(1.0, abs=1e-6)  # switch time
    np.testing.assert_allclose(move.controls["u"][first.start:first.stop], 1.0, atol=1e-5)
    np.testing.assert_allclose(move.controls["u"][second.start:second.stop], -1.0, atol=1e-5)
    assert move.final()["x"] == pytest.approx(1.0, abs=1e-9)


def test_d2_drops_velocity_from_the_decision_vector():
    # Rea Ch. 5.1: with D² the velocity is D_NN x, not a variable: one state row fewer per node.
    problem = double_integrator.setup()
    first_order = transcribe(problem, points=12)
    second = transcribe(problem, points=12, options=TranscriptionOptions(second_order=True))
    assert first_order.n_variables - second.n_variables == 12
    solution = Solver(second).solve()
    reference = Solver(first_order).solve()
    assert solution.objective == pytest.approx(reference.objective, rel=1e-7)
    # Velocity still reported (from D x) and meets its boundary values.
    assert solution.phase().initial()["v"] == pytest.approx(0.0, abs=1e-8)
    assert solution.phase().final()["v"] == pytest.approx(0.0, abs=1e-8)
