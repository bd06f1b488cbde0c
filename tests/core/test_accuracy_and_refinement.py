"""Between-node re-integration check and ph mesh refinement."""
import pytest

from ps_guidance.problems import brachistochrone, double_integrator, orbit_raising
from ps_guidance.solve import Solver, check_accuracy, refine_mesh
from ps_guidance.transcription import Mesh, PhaseMesh, transcribe


def test_smooth_solution_is_accurate_between_nodes():
    transcribed = transcribe(brachistochrone.setup(), points=20)
    report = check_accuracy(Solver(transcribed).solve(), transcribed)
    assert report.max_error < 1e-6
    assert set(report.state_errors["slide"]) == {"x", "y", "v"}


def test_linear_dynamics_are_exact_between_nodes():
    # Oracle: for ẋ = v, v̇ = u collocation forces the interpolated u to equal v' (both degree N-1
    # through the same N values), so re-integration reproduces the polynomials to round-off,
    # however poor the bang-bang fit is.
    transcribed = transcribe(double_integrator.setup(), points=10)
    report = check_accuracy(Solver(transcribed).solve(), transcribed)
    assert report.max_error < 1e-8


def test_nonlinear_error_between_nodes_is_seen_and_shrinks_with_n():
    errors = []
    for points in (5, 10):
        transcribed = transcribe(brachistochrone.setup(), points=points)
        errors.append(check_accuracy(Solver(transcribed).solve(), transcribed).max_error)
    assert errors[0] > 1e-4 > errors[1]


def test_refinement_reaches_the_tolerance_on_orbit_raising():
    start = Mesh.of(transfer=PhaseMesh.uniform(8, 2))
    result = refine_mesh(orbit_raising.setup(), start, tolerance=1e-4, max_points=20, min_points=10,
                         max_passes=5)
    assert result.converged, result.history
    assert result.accuracy.max_error <= 1e-4
    assert len(result.history) >= 2 and result.history[0][1] > 1e-4   # it did refine
    assert result.solution.objective == pytest.approx(orbit_raising.REFERENCE_VALUE, rel=2e-4)
