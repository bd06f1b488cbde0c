"""Build once, re-solve many times: shifted problems warm-started from the previous solution."""
import pytest

from ps_guidance.problems import goddard_cops, orbit_raising
from ps_guidance.solve import Solver, SolveStatus
from ps_guidance.transcription import transcribe


def _shifted_goddard_step(solver, previous, dt):
    """Advance t0 by dt and start from the plan's predicted state, slightly perturbed (1e-3 on v and
    m, +1e-5 on h so the state stays above the h >= 1 bound)."""
    ascent = previous.phase("ascent")
    t0 = ascent.t0 + dt
    predicted = ascent.interpolate(t0)
    state = {"h": predicted["h"][0] * (1 + 1e-5), "v": predicted["v"][0] * (1 + 1e-3),
             "m": predicted["m"][0] * (1 - 1e-3)}
    solver.fix_initial_state("ascent", state)
    solver.set_time("ascent", t0=t0)
    return state


def test_warm_restart_of_shifted_goddard_needs_fewer_iterations_than_cold():
    solver = Solver(transcribe(goddard_cops.setup(), points=30))
    plan = solver.solve()
    assert plan.success and not plan.warm_started
    warm_iterations, cold_iterations = [], []
    for _ in range(3):
        _shifted_goddard_step(solver, plan, dt=0.004)
        cold = solver.solve()                    # same bounds, problem's own guess, cold options
        warm = solver.solve(plan)                # previous primal + dual vectors, warm options
        assert cold.success and warm.success and warm.warm_started
        assert warm.objective == pytest.approx(cold.objective, rel=1e-6)
        warm_iterations.append(warm.iterations)
        cold_iterations.append(cold.iterations)
        plan = warm
    assert sum(warm_iterations) < sum(cold_iterations)
    assert max(warm_iterations) < min(cold_iterations)


def test_the_solved_initial_state_is_the_one_set():
    solver = Solver(transcribe(goddard_cops.setup(), points=20))
    plan = solver.solve()
    state = _shifted_goddard_step(solver, plan, dt=0.01)
    replanned = solver.solve(plan)
    ascent = replanned.phase("ascent")
    assert ascent.t0 == pytest.approx(plan.phase().t0 + 0.01, abs=1e-12)
    for name, value in state.items():
        assert ascent.initial()[name] == pytest.approx(value, abs=1e-12)


def test_shrinking_horizon_resampled_warm_start_on_fixed_final_time():
    # Orbit raising with fixed tf: shifting t0 shrinks the horizon; resampling the previous plan
    # onto the new interval (primal + dual densities) converges faster than a cold start.
    solver = Solver(transcribe(orbit_raising.setup(), points=16, segments=2))
    plan = solver.solve()
    transfer = plan.phase("transfer")
    t0 = 0.2
    state = {k: float(v[0]) for k, v in transfer.interpolate(t0).items() if k in transfer.states}
    solver.fix_initial_state("transfer", state)
    solver.set_time("transfer", t0=t0)
    guess = plan.resample(solver.transcribed.mesh, times={"transfer": (t0, transfer.tf)})
    warm = solver.solve(guess)
    cold = solver.solve()
    assert warm.success and cold.success
    assert warm.objective == pytest.approx(cold.objective, rel=1e-7)
    assert warm.iterations < cold.iterations


def test_per_solve_limits_and_statuses():
    solver = Solver(transcribe(goddard_cops.setup(), points=20))
    limited = solver.solve(max_iter=3)
    assert limited.status is SolveStatus.MAX_ITER and limited.iterations == 3 and not limited.success
    timed = solver.solve(max_wall_time=1e-9)
    assert timed.status is SolveStatus.TIME_LIMIT
    free = solver.solve()          # limits apply to one solve only
    assert free.status is SolveStatus.SOLVED
    assert free.return_status == "Solve_Succeeded"


def test_infeasible_bounds_are_reported_as_infeasible():
    from ps_guidance.problems import double_integrator

    solver = Solver(transcribe(double_integrator.setup(), points=10))
    solver.set_time("move", tf=(0.1, 1.0))      # 1 m with |u| <= 1 needs 2 s
    assert solver.solve().status is SolveStatus.INFEASIBLE
    solver.reset_bounds()
    assert solver.solve().success
