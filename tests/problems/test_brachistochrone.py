"""Brachistochrone, g = 32.174 ft/s², start (0, 0) at rest, x(tf) = 1 ft, y(tf) free, 0 <= θ <= π/2.
Value: tf = sqrt(π x_f / g) = 0.312480130708665 s (analytic cycloid; issue 3 asks rel 1e-6).
Variant: ps_guidance/problems/brachistochrone.py."""
import math

import pytest

from ps_guidance.problems import brachistochrone
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe

TF = 0.312480130708665  # s


def test_reference_value_is_the_cycloid_time():
    assert math.sqrt(math.pi / 32.174) == pytest.approx(TF, rel=1e-14)


@pytest.mark.parametrize("points,segments", [(20, 1), (10, 3)])
def test_minimum_time(points, segments):
    solution = Solver(transcribe(brachistochrone.setup(), points=points, segments=segments)).solve()
    assert solution.success
    assert solution.objective == pytest.approx(TF, rel=1e-6)
    # Free y(tf): the path ends horizontal, θ(tf) = π/2. LGL end-point controls are the least
    # accurate values (no quadrature weight to speak of): 2e-3 rad.
    assert solution.phase().controls["theta"][-1] == pytest.approx(math.pi / 2, abs=2e-3)


def test_final_position_is_a_runtime_bound():
    # Changing x(tf) through the bounds (no rebuild) moves tf to sqrt(π x_f / g).
    solver = Solver(transcribe(brachistochrone.setup(), points=16))
    solver.set_state_bounds("slide", "x", 2.0, 2.0, where="final")
    solution = solver.solve()
    assert solution.objective == pytest.approx(math.sqrt(2.0 * math.pi / 32.174), rel=1e-6)
