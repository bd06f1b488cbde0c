"""``Solver.shift_warm_hessian``: the warm instances step with ∇²L + σ·diag(w) on chosen controls, and still stop
at the NLP's own KKT point (IPOPT's optimality test does not use the Hessian)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from ps_guidance.problems import goddard_cops
from ps_guidance.solve import SolveStatus, Solver
from ps_guidance.transcription import transcribe


@pytest.fixture(scope="module")
def optimum():
    solver = Solver(transcribe(goddard_cops.setup(), points=20))
    return solver, solver.solve()


def _phase_and_control(solver):
    phase = solver.transcribed.problem.phases[0]
    return phase.name, phase.controls[0].name


def test_the_shifted_warm_hessian_is_the_exact_one_plus_the_diagonal_on_those_controls(optimum):
    solver, solution = optimum
    phase, control = _phase_and_control(solver)
    tp = solver.transcribed
    x, p = solution.nlp.x, solver.parameter_values
    lam_g = solution.nlp.lam_g
    exact = np.array(solver._warm.get_function("nlp_hess_l")(x, p, 0.7, lam_g).full())
    solver.shift_warm_hessian({(phase, control): 0.25})
    try:
        shifted = np.array(solver._warm.get_function("nlp_hess_l")(x, p, 0.7, lam_g).full())
        columns = tp.layouts[phase].control_index[:, tp.layouts[phase].control_names.index(control)]
        expected = exact.copy()
        expected[columns, columns] += 0.7 * 0.25          # σ = 0.7: the shift scales with the objective factor
        assert np.array_equal(shifted, expected)
        assert solver.warm_hessian_shift == {(phase, control): 0.25}
    finally:
        solver.shift_warm_hessian({})
    assert np.array_equal(np.array(solver._warm.get_function("nlp_hess_l")(x, p, 0.7, lam_g).full()), exact)


def test_a_warm_solve_with_the_shift_reaches_the_same_optimum(optimum):
    """A perturbed warm start (the thrust off its optimum by 20 % of its range at every node) re-solved with
    and without the shift: the same objective to the solver's tolerance, both converged. The shift is not free
    where the exact Hessian needs no help: here it took 345 iterations against 17 (session 22), which is why the
    ascent shifts only its attitude controls, by weights replayed on real re-solves."""
    solver, solution = optimum
    phase, control = _phase_and_control(solver)
    rng = np.random.default_rng(7)
    guess = solution.resample(solver.transcribed.mesh)            # primal and dual, on the same mesh
    start = guess.phases[phase]
    values = np.asarray(start.controls[control], dtype=float)
    controls = dict(start.controls, **{control: np.clip(values + 0.2 * goddard_cops.T_MAX *
                                                        rng.standard_normal(values.size), 0.0, goddard_cops.T_MAX)})
    perturbed = replace(guess, phases=dict(guess.phases, **{phase: replace(start, controls=controls)}))
    exact = solver.solve(perturbed, warm=True)
    solver.shift_warm_hessian({(phase, control): 0.05})
    try:
        shifted = solver.solve(perturbed, warm=True)
    finally:
        solver.shift_warm_hessian({})
    # converged both (the shifted steps lose Newton's quadratic rate near the end, so IPOPT's acceptable-level
    # stop may take the shifted solve first; the point is a KKT point of the same NLP either way)
    assert exact.status is SolveStatus.SOLVED and shifted.success, shifted.return_status
    assert shifted.objective == pytest.approx(exact.objective, rel=1e-7)
    assert shifted.objective == pytest.approx(solution.objective, rel=1e-7)
    assert shifted.max_violation < 1e-6


@pytest.mark.parametrize("shift, message", [
    ({("no such phase", "T"): 0.1}, "has no control"),
    ({("PHASE", "no such control"): 0.1}, "has no control"),
    ({("PHASE", "CONTROL"): -0.1}, "finite and >= 0"),
    ({("PHASE", "CONTROL"): float("nan")}, "finite and >= 0"),
])
def test_a_malformed_shift_is_refused_and_leaves_the_solver_as_it_was(optimum, shift, message):
    solver, _ = optimum
    phase, control = _phase_and_control(solver)
    shift = {(phase if a == "PHASE" else a, control if b == "CONTROL" else b): w for (a, b), w in shift.items()}
    warm = solver._warm
    with pytest.raises(ValueError, match=message):
        solver.shift_warm_hessian(shift)
    assert solver._warm is warm and solver.warm_hessian_shift == {}
