"""Maximum-radius orbit transfer in fixed time (Bryson & Ho 1975, §2.7, Fig. 2.7.3).

Normalised so μ = r0 = m0 = 1; constant thrust T = 0.1405, mass flow ṁ = -0.0749, tf = 3.32:

    ṙ = u,  θ̇ = v/r,  u̇ = v²/r - μ/r² + T sin φ / m,  v̇ = -u v / r + T cos φ / m,  ṁ = -0.0749
    r(0) = 1, θ(0) = 0, u(0) = 0, v(0) = 1, m(0) = 1;   u(tf) = 0,  v(tf) = sqrt(μ / r(tf))

φ is the thrust angle from the local horizontal. Maximise r(tf).
Reference r(tf) = 1.525277700649 (baseline study: 4x40, 8x40, 8x60 phases agree to 12 digits;
Bryson & Ho's 1.525 is this truncated). The control turns through about π near t = 1.6, so a
single polynomial converges slowly; a few segments help a lot.
"""
from __future__ import annotations

import math

import casadi as ca

from ps_guidance.ocp import Phase, Problem

NAME = "orbit_raising"
DESCRIPTION = "Bryson-Ho orbit raising, tf = 3.32: maximise r(tf) (= 1.5252777)"
MU = 1.0
THRUST = 0.1405
MASS_FLOW = 0.0749
T_FINAL = 3.32
REFERENCE_VALUE = 1.5252777
REFERENCE_UNITS = "r0"
REFERENCE_SOURCE = ("Bryson & Ho (1975), Applied Optimal Control, §2.7 (r_f = 1.525); "
                    "7-digit value 1.5252777 from the issue / baseline multi-phase reference 1.525277700649")
OBJECTIVE_LABEL = "r(tf)"


def setup() -> Problem:
    problem = Problem(NAME, sense="maximize", description=DESCRIPTION, objective_units="r0")
    transfer = problem.add_phase(Phase("transfer", t0=0.0, tf=T_FINAL, time_units="sqrt(r0^3/mu)"))
    transfer.add_state("r", units="r0", lower=0.5, upper=5.0, initial=1.0, guess=(1.0, 1.5))
    transfer.add_state("theta", units="rad", initial=0.0, guess=(0.0, 2.5))
    transfer.add_state("u", units="sqrt(mu/r0)", initial=0.0, final=0.0, guess=0.1, scale=1.0,
                       description="radial speed")
    transfer.add_state("v", units="sqrt(mu/r0)", initial=1.0, guess=(1.0, 0.8), description="tangential speed")
    transfer.add_state("m", units="m0", initial=1.0, guess=(1.0, 1.0 - MASS_FLOW * T_FINAL))
    # Bounds [0, 2π] only pick the branch: the optimal angle turns from about 0.4 to 5.9 rad without
    # touching them, and without them the solver may hop between φ and φ ± 2π from node to node.
    transfer.add_control("phi", units="rad", lower=0.0, upper=2 * math.pi, guess=(0.5, 5.5), scale=3.0,
                         description="thrust angle from the local horizontal")

    @transfer.dynamics
    def gauss_planar(t, x, u, p):
        return {
            "r": x.u,
            "theta": x.v / x.r,
            "u": x.v ** 2 / x.r - MU / x.r ** 2 + THRUST * ca.sin(u.phi) / x.m,
            "v": -x.u * x.v / x.r + THRUST * ca.cos(u.phi) / x.m,
            "m": -MASS_FLOW,
        }

    problem.add_boundary_constraint("circular final orbit", lambda ev: ev.final.v - ca.sqrt(MU / ev.final.r),
                                    equals=0.0)
    problem.mayer(lambda ev: ev.final.r)
    return problem
