"""Goddard rocket, COPS normalised form (Dolan, Moré & Munson 2004, COPS 3.0, problem 10).

Maximise the final altitude of a vertically ascending rocket, normalised so that h0 = v0 = m0 = g0 = 1:

    ḣ = v,   v̇ = (T - D(h, v)) / m - 1/h²,   ṁ = -T / c
    D(h, v) = D_c v² exp(-h_c (h - 1)),   0 <= T <= T_max,   m(tf) = m_c,   tf free

Published value: h(tf) = 1.01283 (COPS 3.0, Table 10.1, all meshes from 100 to 800 points).
Independent reference from the baseline study: 1.0128369 (bang/singular/coast phases, ±2e-8).
The optimal thrust is bang (T_max) – singular – coast (T = 0), so LGL converges only algebraically.
"""
from __future__ import annotations

import casadi as ca

from ps_guidance.ocp import Free, Phase, Problem

NAME = "goddard_cops"
DESCRIPTION = "Goddard rocket, COPS normalised form: maximise h(tf)"

T_MAX = 3.5            # maximum thrust, m0·g0
C = 0.5                # exhaust speed c = 0.5 sqrt(g0 h0)
V_C = 620.0            # drag speed scale
H_C = 500.0            # drag altitude decay, 1/h0
M_C = 0.6              # final mass fraction, m0
D_C = 0.5 * V_C        # drag coefficient D_c = 0.5 v_c m0/g0 = 310

REFERENCE_VALUE = 1.01283
REFERENCE_UNITS = "h0"
REFERENCE_SOURCE = "Dolan, Moré & Munson (2004), COPS 3.0, §10 Goddard rocket, Table 10.1"
OBJECTIVE_LABEL = "h(tf)"


def drag(h, v):
    """D = D_c v² exp(-h_c (h - 1)), in m0·g0 (CasADi's exp works on numbers and expressions)."""
    return D_C * v ** 2 * ca.exp(-H_C * (h - 1.0))


def setup(*, thrust_guess: float = T_MAX / 2) -> Problem:
    problem = Problem(NAME, sense="maximize", description=DESCRIPTION, objective_units="h0")
    ascent = problem.add_phase(Phase("ascent", t0=0.0, tf=Free(0.01, 1.0, guess=0.2),
                                     time_units="sqrt(h0/g0)"))
    ascent.add_state("h", units="h0", lower=1.0, initial=1.0, guess=(1.0, 1.01), description="altitude from centre")
    ascent.add_state("v", units="sqrt(g0 h0)", lower=0.0, initial=0.0, guess=(0.0, 0.0), scale=0.1,
                     description="vertical speed")
    ascent.add_state("m", units="m0", lower=M_C, upper=1.0, initial=1.0, final=M_C, description="mass")
    ascent.add_control("T", units="m0 g0", lower=0.0, upper=T_MAX, guess=thrust_guess, description="thrust")

    @ascent.dynamics
    def rocket(t, x, u, p):
        return {
            "h": x.v,
            "v": (u.T - drag(x.h, x.v)) / x.m - 1.0 / x.h ** 2,
            "m": -u.T / C,
        }

    problem.mayer(lambda ev: ev.final.h)
    return problem


__all__ = ["setup", "drag", "NAME", "DESCRIPTION", "REFERENCE_VALUE"]
