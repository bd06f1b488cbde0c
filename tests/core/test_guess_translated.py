"""Guess.translated: a solution moved in time keeps its node values and duals (warm starts of epoch-dependent
problems such as the NPSAT1 slew in a rotating field)."""
import numpy as np

from ps_guidance.problems import get
from ps_guidance.solve import Guess


def test_translated_keeps_values_and_moves_times():
    entry = get("brachistochrone")
    solver, solution = entry.solve(10, 1)
    moved = Guess.translated(solution, solver.transcribed.mesh, 5.0)
    for phase in solution.phases:
        guess = moved.phases[phase.name]
        assert guess.t0 == phase.t0 + 5.0 and guess.tf == phase.tf + 5.0
        for name, values in phase.states.items():
            np.testing.assert_array_equal(guess.states[name], values)
        for name, values in phase.controls.items():
            np.testing.assert_array_equal(guess.controls[name], values)
    assert dict(moved.static_parameters) == dict(solution.static_parameters)
    # Translating back to the original times and solving again is a warm start at the optimum.
    back = Guess.translated(solution, solver.transcribed.mesh, 0.0)
    again = solver.solve(back)
    assert again.success and abs(again.objective - solution.objective) < 1e-8
