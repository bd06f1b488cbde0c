"""A solver re-posed after build (``set_time``) packs guesses and closes costates against its *current*
bounds, not the transcription's build-time ones.

Found on the NPSAT1 slew: the build-time window was tf <= 2298 s; at a later start time every slew-time
guess was clipped to it, so the cold multi-start's three guesses were one solve."""
import numpy as np
import pytest

from ps_guidance.problems import goddard_cops
from ps_guidance.solve import Guess, Solver, pack_guess
from ps_guidance.transcription import transcribe

# Goddard (COPS form) is autonomous: moved in time, its optimum keeps the same h(tf) and duration.
SHIFT = 5.0                      # the build-time window is t0 = 0, tf in [0.01, 1]: this is far outside it


@pytest.fixture(scope="module")
def moved():
    transcribed = transcribe(goddard_cops.setup(), points=20)
    solver = Solver(transcribed)
    plan = solver.solve()
    assert plan.success
    solver.set_time("ascent", t0=SHIFT, tf=(SHIFT + 0.01, SHIFT + 1.0))
    guess = Guess.translated(plan, transcribed.mesh, SHIFT)
    return transcribed, solver, plan, guess


def test_a_guess_is_clipped_to_the_solvers_current_bounds(moved):
    transcribed, solver, plan, guess = moved
    layout = transcribed.layouts["ascent"]
    stale, _, _ = pack_guess(transcribed, guess)                        # the transcription's own bounds
    current, _, _ = pack_guess(transcribed, guess, bounds=(solver.lbx, solver.ubx))
    assert stale[layout.tf_index] * layout.time_scale <= 1.0 + 1e-12   # clipped into the old window
    assert current[layout.tf_index] * layout.time_scale == pytest.approx(plan.phase().tf + SHIFT, abs=1e-12)
    assert current[layout.t0_index] * layout.time_scale == pytest.approx(SHIFT, abs=1e-12)


def test_the_moved_problem_solves_to_the_moved_optimum_with_costates(moved):
    transcribed, solver, plan, guess = moved
    again = solver.solve(guess, warm=False)
    assert again.success
    ascent, reference = again.phase("ascent"), plan.phase("ascent")
    assert ascent.t0 == pytest.approx(SHIFT, abs=1e-12)
    assert ascent.tf - ascent.t0 == pytest.approx(reference.tf - reference.t0, rel=1e-6)
    assert again.objective == pytest.approx(plan.objective, rel=1e-8)
    # the costates (closure on the current active sets) are those of the unmoved optimum
    for name in ("h", "v", "m"):
        assert np.allclose(ascent.costates[name], reference.costates[name], rtol=1e-4, atol=1e-6 * np.max(
            np.abs(reference.costates[name])))
