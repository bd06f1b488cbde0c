"""The solver's soft deadline: past it, a solve stops at the first primal-feasible iterate (FEASIBLE)."""
from __future__ import annotations

import numpy as np
import pytest

from ps_guidance.problems import goddard_cops
from ps_guidance.solve import SolveStatus, Solver
from ps_guidance.transcription import transcribe


@pytest.fixture(scope="module")
def goddard_solver():
    return Solver(transcribe(goddard_cops.setup(), points=20))


def test_soft_deadline_stops_at_a_feasible_iterate_before_the_optimum(goddard_solver):
    optimum = goddard_solver.solve()
    assert optimum.status is SolveStatus.SOLVED
    early = goddard_solver.solve(feasible_after=0.0, feasibility_tol=1e-6)
    assert early.status is SolveStatus.FEASIBLE
    assert early.usable and not early.success
    # the callback judged feasibility on the iterate IPOPT returned: the same violation, bounds included
    assert early.max_violation <= 1e-6
    assert 1 <= early.iterations < optimum.iterations
    # feasible but not optimal: no better than the optimum (maximisation)
    assert early.objective <= optimum.objective + 1e-9


def test_soft_deadline_never_reached_leaves_the_solve_alone(goddard_solver):
    normal = goddard_solver.solve(feasible_after=60.0)
    assert normal.status is SolveStatus.SOLVED


def test_an_infeasible_iterate_is_not_accepted_and_the_hard_limit_still_applies(goddard_solver):
    # tolerance no iterate can meet: the soft deadline never stops the solve, the hard limit does
    timed = goddard_solver.solve(feasible_after=0.0, feasibility_tol=-1.0, max_iter=4)
    assert timed.status is SolveStatus.MAX_ITER and not timed.usable


def test_a_warm_solve_runs_on_the_recovery_instance_only_when_asked():
    from ps_guidance.solve import WarmStartOptions
    # a recovery instance that can take a single iteration: asked for, it stops there; not asked for, the
    # ordinary warm instance converges; a cold solve never uses it
    solver = Solver(transcribe(goddard_cops.setup(), points=20),
                    recovery_options=WarmStartOptions(ipopt={"max_iter": 1}))
    assert solver.solve().status is SolveStatus.SOLVED
    start = solver.solve(feasible_after=0.0, feasibility_tol=1e-6)     # an early iterate: far from optimal
    assert start.status is SolveStatus.FEASIBLE and solver.recovery_options is not None
    ordinary = solver.solve(start, recovery=False)
    assert ordinary.status is SolveStatus.SOLVED and ordinary.iterations > 1
    recovered = solver.solve(start, recovery=True)
    assert recovered.iterations <= 1 and recovered.status is not SolveStatus.SOLVED
    assert solver.solve(None, warm=False, recovery=True).status is SolveStatus.SOLVED
    assert Solver(transcribe(goddard_cops.setup(), points=20)).recovery_options is None


def _stopped_after(solver, iterations: int, **kw):
    """A cold solve whose hard limit stops it after ``iterations`` iterations, on a clock that ticks once per
    call (deterministic: the callback reads the clock once per iteration)."""
    ticks = iter(range(10_000))
    return solver.solve(None, warm=False, max_wall_time=iterations + 0.5, clock=lambda: float(next(ticks)),
                        costates=False, **kw)


def test_a_solve_stopped_at_its_hard_limit_can_return_its_least_violating_iterate(goddard_solver):
    # the cold Goddard solve's violation is not monotone: find a stop whose last iterate is worse than an
    # earlier one, then ask for the least-violating iterate instead
    last = [_stopped_after(goddard_solver, k) for k in range(1, 16)]
    assert all(s.status is SolveStatus.TIME_LIMIT for s in last)
    violations = [s.max_violation for s in last]
    k = next(i for i in range(1, len(last)) if violations[i] > 2.0 * min(violations[:i]))
    best = _stopped_after(goddard_solver, k + 1, least_violating_at_limit=True)
    assert best.status is SolveStatus.TIME_LIMIT and not best.usable
    assert best.max_violation == pytest.approx(min(violations[:k + 1]), rel=1e-9)
    assert best.max_violation < 0.5 * violations[k]
    # primal and dual vectors of that iterate, not of the last one
    earlier = last[int(np.argmin(violations[:k + 1]))]
    np.testing.assert_allclose(best.nlp.x, earlier.nlp.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(best.nlp.lam_g, earlier.nlp.lam_g, rtol=0, atol=1e-9)
    # a solve that ends normally is never replaced
    assert goddard_solver.solve(least_violating_at_limit=True).status is SolveStatus.SOLVED


def test_stop_before_overrun_ends_a_solve_one_iteration_early_rather_than_late(goddard_solver):
    # one tick per iteration (iteration i ends at tick i + 1) and a limit at k + 0.5, half-way through
    # iteration k: the plain limit is seen when that iteration ends, half a tick late; the look-ahead stops
    # before starting it
    for k in (3, 6):
        late = _stopped_after(goddard_solver, k)
        early = _stopped_after(goddard_solver, k, stop_before_overrun=True)
        assert late.status is early.status is SolveStatus.TIME_LIMIT
        assert (late.iterations, early.iterations) == (k, k - 1)
    # a limit never approached leaves the solve alone
    assert goddard_solver.solve(max_wall_time=60.0, stop_before_overrun=True).status is SolveStatus.SOLVED


def test_the_iteration_callback_measures_violation_as_the_extraction_does(goddard_solver):
    """The callback evaluates an iterate's violation in CasADi, on the DMs IPOPT passes (session 22: numpy
    conversion cost ~4 % of a boost iteration): the same max over bounds and constraints as ``_extract``, and
    Inf, never a feasible-looking value, when an entry is NaN or Inf."""
    import math

    import casadi as ca

    solver = goddard_solver
    solution = solver.solve()
    callback = solver._callback
    callback.reset(None, None, bounds=(solver.lbx, solver.ubx, solver.lbg, solver.ubg))
    x, g = solution.nlp.x.copy(), solution.nlp.g.copy()
    rng = np.random.default_rng(3)
    for scale in (0.0, 1e-3, 0.3):
        xp, gp = x + scale * rng.standard_normal(x.size), g + scale * rng.standard_normal(g.size)
        expected = max(0.0, float(np.max(np.maximum(solver.lbx - xp, xp - solver.ubx))),
                       float(np.max(np.maximum(solver.lbg - gp, gp - solver.ubg))))
        assert callback._violation([ca.DM(xp), ca.DM(0.0), ca.DM(gp)]) == expected     # bit for bit
    for bad in (math.nan, math.inf):
        gp = g.copy()
        gp[g.size // 2] = bad
        assert callback._violation([ca.DM(x), ca.DM(0.0), ca.DM(gp)]) == math.inf
        xp = x.copy()
        xp[0] = bad
        assert callback._violation([ca.DM(xp), ca.DM(0.0), ca.DM(g)]) == math.inf
