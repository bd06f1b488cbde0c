"""Bryson–Denham problem: double integrator with a state inequality (Bryson, Denham & Dreyfus 1963;
Bryson & Ho 1975, §3.11, Example 1).

    ẋ = v,  v̇ = u,  x(0) = 0, v(0) = 1,  x(1) = 0, v(1) = -1,  x <= ℓ = 1/9,  minimise J = ∫₀¹ u²/2 dt

For ℓ <= 1/6 the constraint is active on [3ℓ, 1 - 3ℓ] and J = 4/(9ℓ) = 4 for ℓ = 1/9.
The constrained arc makes u only continuous (corners at t = 1/3 and 2/3): algebraic convergence.
"""
from __future__ import annotations

from ps_guidance.ocp import Phase, Problem

NAME = "bryson_denham"
DESCRIPTION = "Bryson-Denham, x <= 1/9: minimise integral u^2/2 (= 4)"
ELL = 1.0 / 9.0
REFERENCE_VALUE = 4.0 / (9.0 * ELL)
REFERENCE_UNITS = "-"
REFERENCE_SOURCE = "Bryson & Ho (1975), §3.11 Example 1: J = 4/(9 l) = 4 for l = 1/9"
OBJECTIVE_LABEL = "J"


def setup() -> Problem:
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION)
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=1.0, time_units="-"))
    arc.add_state("x", upper=ELL, initial=0.0, final=0.0, guess=0.05, scale=ELL)
    arc.add_state("v", initial=1.0, final=-1.0, guess=(1.0, -1.0))
    arc.add_control("u", guess=-2.0, scale=6.0)

    @arc.dynamics
    def cart(t, x, u, p):
        return {"x": x.v, "v": u.u}

    arc.lagrange(lambda t, x, u, p: 0.5 * u.u ** 2)
    arc.declare_second_order(position="x", velocity="v")
    return problem
