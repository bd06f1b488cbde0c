"""Costates from the covector mapping λ = -ν/w with the closure step, against analytic solutions."""
import numpy as np
import pytest

from ps_guidance.lgl import lgl_weights
from ps_guidance.problems import costate_test, garg_costate
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe


@pytest.mark.parametrize("points,segments", [(20, 1), (30, 1), (12, 2)])
def test_costates_match_analytic_solution(points, segments):
    """x1' = x2³, x2' = u, J = 4x1(2) + x2(2) + ∫4u²: λ1 = 4, λ2 = 64/(2+t)³, J = 3.35, H ≡ 0
    (analytic, see ps_guidance/problems/costate_test.py). Issue 3 asks for 1e-4 at N >= 20."""
    solution = Solver(transcribe(costate_test.setup(), points=points, segments=segments)).solve()
    assert solution.success
    arc = solution.phase("arc")
    exact = costate_test.analytic(arc.time)
    assert solution.objective == pytest.approx(3.35, abs=1e-6)
    np.testing.assert_allclose(arc.costates["x1"], exact["lambda1"], atol=1e-4)
    np.testing.assert_allclose(arc.costates["x2"], exact["lambda2"], atol=1e-4)
    np.testing.assert_allclose(arc.states["x2"], exact["x2"], atol=1e-6)
    # Autonomous, fixed tf: H constant (and zero here).
    assert np.ptp(arc.hamiltonian) < 1e-4
    assert np.max(np.abs(arc.hamiltonian)) < 1e-4


def test_closure_removes_lgl_costate_null_space_on_garg_problem():
    """Garg et al. (2010): H_u gives no λ information, the raw mapping errs by ~1e-2 at N = 20
    (baseline note §1: 4.8e-3 interior / 1.2e-2 endpoints); with the closure λ(2) = Φ_y it is exact
    to the solver tolerance."""
    transcribed = transcribe(garg_costate.setup(), points=20)
    solution = Solver(transcribed).solve()
    assert solution.success
    arc = solution.phase("arc")
    exact = garg_costate.analytic(arc.time)
    assert solution.objective == pytest.approx(garg_costate.REFERENCE_VALUE, abs=1e-9)
    np.testing.assert_allclose(arc.costates["y"], exact["lambda"], atol=1e-5)

    layout = transcribed.layouts["arc"]
    raw = -solution.nlp.lam_g[layout.defect_rows[0][:, 0]] / lgl_weights(20) * transcribed.objective_scale
    assert np.max(np.abs(raw - exact["lambda"])) > 1e-3  # the step is what makes the difference


def test_brachistochrone_hamiltonian_is_minus_one():
    """Minimum time, free tf, autonomous: H ≡ -∂Φ/∂tf = -1. Tolerance 1e-3: the optimal angle starts
    exactly on its bound θ(0) = 0 (weakly active), which leaves an O(1e-4) oscillation in the
    estimated H at N = 10-30 that does not shrink with N."""
    from ps_guidance.problems import brachistochrone

    for points, segments in ((20, 1), (15, 2)):
        solution = Solver(transcribe(brachistochrone.setup(), points=points, segments=segments)).solve()
        np.testing.assert_allclose(solution.phase().hamiltonian, -1.0, atol=1e-3)
