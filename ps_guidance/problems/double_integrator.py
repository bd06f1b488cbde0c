"""Minimum-time double integrator, rest to rest (Bryson & Ho 1975, §7.3; Kirk 1970, Example 5.3-1).

    ẋ = v,  v̇ = u,  |u| <= 1,   x: 0 -> 1,  v: 0 -> 0,   minimise tf

Analytic optimum: tf = 2 s, bang-bang u = +1 on [0, 1), u = -1 on (1, 2], one switch at t = 1.
Written in second-order form (d x/dt = v declared) so the D² method (Rea 2001 Ch. 5.1) can drop v.
A knot at half the duration, with controls allowed to jump there, puts the switch on the knot and
makes each segment's control constant, which LGL then represents exactly.
"""
from __future__ import annotations

from ps_guidance.ocp import Free, Phase, Problem

NAME = "double_integrator"
DESCRIPTION = "Minimum-time double integrator, rest to rest: minimise tf (= 2)"
REFERENCE_VALUE = 2.0
REFERENCE_UNITS = "s"
REFERENCE_SOURCE = "Bryson & Ho (1975), Applied Optimal Control, §7.3 (analytic: tf = 2, switch at t = 1)"
OBJECTIVE_LABEL = "tf"

DISTANCE = 1.0      # m
MAX_ACCELERATION = 1.0  # m/s²


def setup() -> Problem:
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION, objective_units="s")
    move = problem.add_phase(Phase("move", t0=0.0, tf=Free(0.1, 10.0, guess=1.5), time_units="s"))
    move.add_state("x", units="m", initial=0.0, final=DISTANCE, guess=(0.0, DISTANCE), description="position")
    move.add_state("v", units="m/s", initial=0.0, final=0.0, guess=0.5, description="speed")
    move.add_control("u", units="m/s²", lower=-MAX_ACCELERATION, upper=MAX_ACCELERATION, guess=0.0,
                     description="acceleration")

    @move.dynamics
    def cart(t, x, u, p):
        return {"x": x.v, "v": u.u}

    move.declare_second_order(position="x", velocity="v")
    problem.mayer(lambda ev: ev.tf)
    return problem
