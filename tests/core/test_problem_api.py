"""Problem description API: named variables, parameters (static and runtime), validation."""
import math

import pytest

from ps_guidance.ocp import Free, Phase, Problem
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe


EPSILON = 1e-3


def _constant_rate_problem():
    """ẋ = k + w, x(0) = 0, x(1) = target, minimise ∫ w² dt + ε k²: the static parameter k and the
    constant control w share the work, k = target / (1 + ε). The target is a runtime parameter
    (changes without rebuilding)."""
    problem = Problem("constant_rate", sense="minimize")
    k = problem.add_static_parameter("k", lower=-10.0, upper=10.0, guess=0.5)
    problem.add_runtime_parameter("target", 2.0, units="m")
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc.add_state("x", units="m", initial=0.0)
    arc.add_control("w", lower=-1.0, upper=1.0)

    @arc.dynamics
    def rate(t, x, u, p):
        return {"x": p.k + u.w}

    arc.lagrange(lambda t, x, u, p: u.w ** 2)
    problem.mayer(lambda ev: EPSILON * ev.p.k ** 2)
    problem.add_boundary_constraint("reach target", lambda ev: ev.final.x - ev.p.target, equals=0.0)
    assert k.name == "k"
    return problem


def test_static_and_runtime_parameters():
    solver = Solver(transcribe(_constant_rate_problem(), points=6))
    first = solver.solve()
    assert first.success
    assert first.static_parameters["k"] == pytest.approx(2.0 / (1 + EPSILON), abs=1e-8)
    solver.set_parameter("target", -3.0)
    second = solver.solve(first)
    assert second.runtime_parameters["target"] == -3.0
    assert second.static_parameters["k"] == pytest.approx(-3.0 / (1 + EPSILON), abs=1e-8)
    assert second.phase().final()["x"] == pytest.approx(-3.0, abs=1e-8)


def test_boundary_bounds_change_without_rebuild():
    problem = Problem("reach", sense="minimize")
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc.add_state("x", initial=0.0)
    arc.add_control("u")
    arc.dynamics(lambda t, x, u, p: {"x": u.u})
    arc.lagrange(lambda t, x, u, p: 0.5 * u.u ** 2)
    problem.add_boundary_constraint("final x", lambda ev: ev.final.x, equals=1.0)
    solver = Solver(transcribe(problem, points=5))
    assert solver.solve().objective == pytest.approx(0.5, abs=1e-9)      # u = 1, ∫u²/2 = 1/2
    solver.set_boundary_bounds("final x", 3.0, 3.0)
    assert solver.solve().objective == pytest.approx(4.5, abs=1e-9)


def test_dynamics_must_name_every_state():
    problem = Problem("broken")
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc.add_state("x")
    arc.add_state("y")
    arc.dynamics(lambda t, x, u, p: {"x": x.y})
    with pytest.raises(ValueError, match="missing"):
        transcribe(problem, points=5)


def test_d2_declaration_is_verified():
    problem = Problem("wrong_d2")
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc.add_state("x")
    arc.add_state("v")
    arc.dynamics(lambda t, x, u, p: {"x": 2 * x.v, "v": -x.x})
    arc.declare_second_order("x", "v")
    from ps_guidance.transcription import TranscriptionOptions
    with pytest.raises(ValueError, match="D²"):
        transcribe(problem, points=5, options=TranscriptionOptions(second_order=True))


def test_validation_of_names_and_bounds():
    with pytest.raises(ValueError):
        Phase("bad name", tf=1.0)
    with pytest.raises(ValueError):
        Free(2.0, 1.0)
    arc = Phase("arc", tf=1.0)
    arc.add_state("x", lower=0.0, upper=math.inf)
    with pytest.raises(ValueError):
        arc.add_state("x")
    with pytest.raises(ValueError):
        Problem("p", sense="maximise")


def test_initial_control_and_monotonic_state():
    """Fixing the first control node and a monotonic state, both from the Problem API: a 1-D
    rocket that must start at full thrust and may not gain mass between nodes."""
    problem = Problem("hop", sense="minimize")
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc.add_state("x", initial=0.0, final=0.2)
    arc.add_state("v", initial=0.0)
    arc.add_state("m", initial=1.0, lower=0.1, upper=1.0)
    arc.add_control("T", lower=-1.0, upper=1.0, initial=1.0)
    arc.dynamics(lambda t, x, u, p: {"x": x.v, "v": u.T / x.m, "m": -0.1 * u.T})
    arc.lagrange(lambda t, x, u, p: u.T ** 2)
    arc.add_monotonic_constraint("m", "decreasing")
    solver = Solver(transcribe(problem, points=8))
    solution = solver.solve()
    assert solution.success
    assert solution.phase().controls["T"][0] == pytest.approx(1.0, abs=1e-9)
    mass = solution.phase().states["m"]
    assert all(later <= earlier + 1e-7 for earlier, later in zip(mass, mass[1:]))   # IPOPT tol
    # Without the monotonicity rows negative thrust late in the hop refuels the rocket.
    free = Problem("hop_free", sense="minimize")
    arc_free = free.add_phase(Phase("arc", t0=0.0, tf=1.0))
    arc_free.add_state("x", initial=0.0, final=0.2)
    arc_free.add_state("v", initial=0.0)
    arc_free.add_state("m", initial=1.0, lower=0.1, upper=1.0)
    arc_free.add_control("T", lower=-1.0, upper=1.0, initial=1.0)
    arc_free.dynamics(lambda t, x, u, p: {"x": x.v, "v": u.T / x.m, "m": -0.1 * u.T})
    arc_free.lagrange(lambda t, x, u, p: u.T ** 2)
    unconstrained = Solver(transcribe(free, points=8)).solve()
    assert max(unconstrained.phase().states["m"][1:] - unconstrained.phase().states["m"][:-1]) > 1e-4
    # Runtime control bounds: release the first node.
    solver.set_control_bounds("arc", "T", -1.0, 1.0, where="initial")
    assert solver.solve().phase().controls["T"][0] < 1.0 - 1e-3
