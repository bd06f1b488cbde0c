"""Resampling a solution onto another mesh: dense output and N = 10 -> 20 -> 40 bootstrapping."""
import numpy as np
import pytest

from ps_guidance.problems import brachistochrone, goddard_cops
from ps_guidance.solve import Solver
from ps_guidance.transcription import Mesh, PhaseMesh, transcribe


def test_dense_output_matches_nodes_and_is_smooth_between():
    solution = Solver(transcribe(brachistochrone.setup(), points=20)).solve()
    slide = solution.phase("slide")
    at_nodes = slide.interpolate(slide.time)
    for name in ("x", "y", "v", "theta"):
        np.testing.assert_allclose(at_nodes[name], {**slide.states, **slide.controls}[name], atol=1e-13)
    # Between nodes: the cycloid x = r(φ - sin φ), y = r(1 - cos φ), φ = t sqrt(g/r), r = x_f/π.
    t = np.linspace(slide.t0, slide.tf, 77)
    r = brachistochrone.X_FINAL / np.pi
    phi = t * np.sqrt(brachistochrone.G / r)
    dense = slide(t)
    # States converge more slowly than the superconvergent tf (4e-9): 2e-5 ft at N = 20.
    np.testing.assert_allclose(dense["x"], r * (phi - np.sin(phi)), atol=2e-5)
    np.testing.assert_allclose(dense["y"], r * (1 - np.cos(phi)), atol=2e-5)


def test_resampled_guess_reproduces_the_solution_on_a_finer_mesh():
    coarse = Solver(transcribe(brachistochrone.setup(), points=12)).solve()
    fine_mesh = Mesh.of(slide=PhaseMesh.uniform(15, 2))
    guess = coarse.resample(fine_mesh)
    t = np.asarray(guess.phases["slide"].t0 + (guess.phases["slide"].tf - guess.phases["slide"].t0)
                   * fine_mesh["slide"].collocation_fractions)
    np.testing.assert_allclose(guess.phases["slide"].states["y"], coarse.phase().interpolate(t)["y"], atol=1e-14)
    assert guess.phases["slide"].dual_densities is not None


@pytest.mark.parametrize("module", [goddard_cops, brachistochrone])
def test_bootstrap_10_20_40_uses_fewer_iterations_than_cold(module):
    # Primal and dual densities resampled from the coarser mesh, warm IPOPT options. (On orbit
    # raising this does not pay off: 28 against 22 iterations at 2x20, measured; not asserted.)
    problem = module.setup()
    previous = Solver(transcribe(problem, points=10)).solve()
    assert previous.success
    for points in (20, 40):
        solver = Solver(transcribe(problem, points=points))
        cold = solver.solve()
        boot = solver.solve(previous)
        assert boot.success and cold.success and boot.warm_started
        assert boot.objective == pytest.approx(cold.objective, rel=1e-6)
        assert boot.iterations < cold.iterations
        previous = boot
    assert previous.objective == pytest.approx(module.REFERENCE_VALUE, rel=1e-4)
