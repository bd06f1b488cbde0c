"""Garg et al. (2010) costate test: a Mayer problem whose H_u carries no costate information.

    ẏ = 5/2 (-y + y u - u²),  y(0) = 1,  t ∈ [0, 2],  minimise J = -y(2)

H_u = λ·5/2 (y - 2u) = 0 gives u = y/2 whatever λ is, so the LGL multipliers are not unique and the
raw covector mapping has an oscillating error (≈5e-3 at N = 20); the closure condition
λ(tf) = Φ_y = -1 removes it. Analytic solution (Garg, Patterson, Hager, Rao, Benson, Huntington 2010,
Automatica 46(11), Example 1):

    y*(t) = 4 / (1 + 3 e^{5t/2}),  u* = y*/2,
    λ*(t) = -exp(2 ln(1 + 3 e^{5t/2}) - 5t/2) / (e^{-5} + 6 + 9 e^{5})
"""
from __future__ import annotations

import numpy as np

from ps_guidance.ocp import Phase, Problem

NAME = "garg_costate"
DESCRIPTION = "Garg et al. 2010 Mayer costate test (degenerate H_u): minimise -y(2)"
REFERENCE_VALUE = -4.0 / (1.0 + 3.0 * np.exp(5.0))
REFERENCE_UNITS = "-"
REFERENCE_SOURCE = "Garg et al. (2010), Automatica 46(11), analytic y*(2) = 4/(1 + 3 e^5)"
OBJECTIVE_LABEL = "J = -y(2)"


def analytic(t):
    t = np.asarray(t, dtype=float)
    y = 4.0 / (1.0 + 3.0 * np.exp(2.5 * t))
    lam = -np.exp(2.0 * np.log(1.0 + 3.0 * np.exp(2.5 * t)) - 2.5 * t) / (np.exp(-5.0) + 6.0 + 9.0 * np.exp(5.0))
    return {"y": y, "u": y / 2.0, "lambda": lam}


def setup() -> Problem:
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION, objective_scale=1.0)
    arc = problem.add_phase(Phase("arc", t0=0.0, tf=2.0, time_units="-"))
    arc.add_state("y", initial=1.0, guess=(1.0, 0.0))
    arc.add_control("u", guess=(0.5, 0.0))

    @arc.dynamics
    def scalar(t, x, u, p):
        return {"y": 2.5 * (-x.y + x.y * u.u - u.u ** 2)}

    problem.mayer(lambda ev: -ev.final.y)
    return problem
