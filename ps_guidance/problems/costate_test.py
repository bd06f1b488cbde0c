"""Costate test problem with an analytic solution (used to verify the covector mapping).

    ẋ1 = x2³,  ẋ2 = u,  x(0) = (0, 1),  t ∈ [0, 2],  minimise J = 4 x1(2) + x2(2) + ∫₀² 4 u² dt

Pontryagin: H = 4u² + λ1 x2³ + λ2 u, λ1 = 4 (x1 absent from H, λ1(2) = 4), H_u = 0 gives u = -λ2/8,
λ̇2 = -12 x2², λ2(2) = 1. Solution: x2 = 4/(2+t)², u = -8/(2+t)³, λ2 = 64/(2+t)³,
x1 = (64/5)(2^-5 - (2+t)^-5), J = 3.35, H ≡ 0.
(Variant of the example in Fahroo & Ross 2001, "Costate estimation by a Legendre pseudospectral
method", J. Guid. Control Dyn. 24(2); analytic values as stated in issue 3.)
"""
from __future__ import annotations

import numpy as np

from ps_guidance.ocp import Phase, Problem

NAME = "costate_test"
DESCRIPTION = "Analytic costate test: x1' = x2^3, x2' = u, J = 4x1(2) + x2(2) + int 4u^2 (= 3.35)"
REFERENCE_VALUE = 3.35
REFERENCE_UNITS = "-"
REFERENCE_SOURCE = "analytic (Pontryagin), see module docstring; after Fahroo & Ross (2001)"
OBJECTIVE_LABEL = "J"


def analytic(t):
    """Analytic (x1, x2, u, λ1, λ2) at times t."""
    t = np.asarray(t, dtype=float)
    s = 2.0 + t
    return {"x1": 64.0 / 5.0 * (2.0 ** -5 - s ** -5.0), "x2": 4.0 / s ** 2, "u": -8.0 / s ** 3,
            "lambda1": np.full_like(t, 4.0), "lambda2": 64.0 / s ** 3}


def setup() -> Problem:
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION)
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=2.0, time_units="-"))
    arc.add_state("x1", initial=0.0, guess=(0.0, 0.4))
    arc.add_state("x2", initial=1.0, guess=(1.0, 0.25))
    arc.add_control("u", guess=-0.5)

    @arc.dynamics
    def cubic(t, x, u, p):
        return {"x1": x.x2 ** 3, "x2": u.u}

    arc.lagrange(lambda t, x, u, p: 4.0 * u.u ** 2)
    problem.mayer(lambda ev: 4.0 * ev.final.x1 + ev.final.x2)
    return problem
