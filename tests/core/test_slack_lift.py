"""``Solver.add_slack_lift``: a relaxed path row (h − s ≤ upper, exact L1 penalty on s) starts each solve with its
slack at the least value that meets the row at the starting point; the optimum is the same.

The problem: ẋ = u from x(0) = 1.3 to x(1) = 0.5, minimise ∫ ½u² + 10 s dt with x − s ≤ 1, s ≥ 0. The first node
starts above the limit (as a re-solve in the q bucket starts from a measured state above the q limit), so a guess
with zero slack violates the row there by 0.3."""
import numpy as np
import pytest

from ps_guidance.ocp import Phase, Problem
from ps_guidance.solve import Guess, PhaseGuess, Solver, pack_guess
from ps_guidance.transcription import transcribe

ROW = "x <= 1 (relaxed by s)"
POINTS = 12


def _relaxed_problem() -> Problem:
    problem = Problem("relaxed_descent", sense="minimize")
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc.add_state("x", initial=1.3, final=0.5)
    arc.add_control("u", lower=-5.0, upper=5.0)
    arc.add_control("s", lower=0.0, upper=10.0, scale=0.1)
    arc.dynamics(lambda t, x, u, p: {"x": u.u})
    arc.lagrange(lambda t, x, u, p: 0.5 * u.u ** 2 + 10.0 * u.s)
    arc.add_path_constraint(ROW, lambda t, x, u, p: x.x - u.s, upper=1.0)
    return problem


@pytest.fixture(scope="module")
def built():
    transcribed = transcribe(_relaxed_problem(), points=POINTS)
    return transcribed, Solver(transcribed), Solver(transcribed)


def _guess(transcribed, slack: float) -> Guess:
    """A straight line from 1.3 to 0.5 with a constant slack (the lift must raise it where x > 1 and lower it to
    zero elsewhere)."""
    fractions = transcribed.mesh["arc"].collocation_fractions
    x = 1.3 + (0.5 - 1.3) * fractions
    return Guess(transcribed.mesh, {"arc": PhaseGuess(0.0, 1.0, {"x": x},
                                                      {"u": np.full_like(x, -0.8), "s": np.full_like(x, slack)})}, {})


@pytest.mark.parametrize("slack", [0.0, 0.5])
def test_the_lift_sets_the_least_slack_that_meets_the_row(built, slack):
    transcribed, _, lifted = built
    lifted._slack_lifts.clear()
    lifted.add_slack_lift("arc", ROW, "s")
    layout = transcribed.layouts["arc"]
    x0, _, _ = pack_guess(transcribed, _guess(transcribed, slack), bounds=(lifted.lbx, lifted.ubx))
    start = lifted._lift_slacks(x0)
    rows = layout.path_rows[:, layout.path_names.index(ROW)]
    columns = layout.control_index[:, layout.control_names.index("s")]
    g = np.asarray(lifted._g_function(start, lifted.parameter_values)).ravel()
    s = layout.control_shift[1] + layout.control_scale[1] * start[columns]
    x = np.asarray(lifted._g_function(x0, lifted.parameter_values)).ravel()[rows] * layout.path_scale[
        layout.path_names.index(ROW)] + (layout.control_shift[1] + layout.control_scale[1] * x0[columns])   # h = x
    above = x > 1.0
    assert above.any() and (~above).any()
    assert np.all(g[rows] <= lifted.ubg[rows] + 1e-12)                 # every relaxed row feasible
    assert s[above] == pytest.approx(x[above] - 1.0, abs=1e-12)        # active where the state is above
    assert np.all(s[~above] == 0.0)                                    # no slack where it is not needed
    others = np.setdiff1d(np.arange(start.size), columns)
    assert np.array_equal(start[others], x0[others])                   # nothing else moves


def test_same_optimum_with_and_without_the_lift(built):
    transcribed, plain, lifted = built
    lifted._slack_lifts.clear()
    lifted.add_slack_lift("arc", ROW, "s")
    guess = _guess(transcribed, 0.0)
    a, b = plain.solve(guess), lifted.solve(guess)
    assert a.success and b.success
    assert b.objective == pytest.approx(a.objective, rel=1e-8)
    assert np.max(b.phase().controls["s"]) > 0.1                      # the optimum uses the relaxation
    # and the warm re-solve from that optimum (its slack already right) ends at the same point (to IPOPT's tol)
    again = lifted.solve(b)
    assert again.success and again.objective == pytest.approx(b.objective, rel=1e-5)


def test_an_unknown_row_or_slack_is_a_clear_error(built):
    _, _, lifted = built
    with pytest.raises(ValueError, match="no path constraint 'q <= q_max'"):
        lifted.add_slack_lift("arc", "q <= q_max", "s")
    with pytest.raises(ValueError, match="no phase 'boost'"):
        lifted.add_slack_lift("boost", ROW, "s")
