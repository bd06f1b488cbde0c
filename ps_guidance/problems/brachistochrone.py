"""Brachistochrone with free final height (Bernoulli 1696; the classic GPOPS/PSOPT test variant).

    ẋ = v sin θ,  ẏ = v cos θ,  v̇ = g cos θ      (y positive downwards, θ from the vertical)
    x(0) = y(0) = v(0) = 0,  x(tf) = 1 ft,  y(tf), v(tf) free,  0 <= θ <= π/2,  minimise tf

With y(tf) free the optimal cycloid x = r(φ - sin φ), y = r(1 - cos φ) ends horizontal at φ = π,
so r = x_f/π and tf = π sqrt(r/g) = sqrt(π x_f / g) = 0.312480130708665 s for g = 32.174 ft/s².
The solution is smooth, so LGL converges spectrally (rel. 1e-9 at a dozen points).
"""
from __future__ import annotations

import math

import casadi as ca

from ps_guidance.ocp import Free, Phase, Problem

NAME = "brachistochrone"
DESCRIPTION = "Brachistochrone, x(tf) = 1 ft, y(tf) free: minimise tf"
G = 32.174          # gravity, ft/s²
X_FINAL = 1.0       # ft
REFERENCE_VALUE = math.sqrt(math.pi * X_FINAL / G)   # 0.312480130708665 s
REFERENCE_UNITS = "s"
REFERENCE_SOURCE = "analytic cycloid, tf = sqrt(pi x_f / g) = 0.312480130708665 s (e.g. PSOPT/GPOPS-II examples)"
OBJECTIVE_LABEL = "tf"


def setup() -> Problem:
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION, objective_units="s")
    slide = problem.add_phase(Phase("slide", t0=0.0, tf=Free(0.01, 2.0, guess=0.5), time_units="s"))
    slide.add_state("x", units="ft", initial=0.0, final=X_FINAL, guess=(0.0, X_FINAL))
    slide.add_state("y", units="ft", initial=0.0, guess=(0.0, 0.3), description="depth (down positive)")
    slide.add_state("v", units="ft/s", initial=0.0, guess=(0.0, 4.0))
    slide.add_control("theta", units="rad", lower=0.0, upper=math.pi / 2, guess=(0.2, math.pi / 2),
                      description="path angle from the vertical")

    @slide.dynamics
    def bead(t, x, u, p):
        return {"x": x.v * ca.sin(u.theta), "y": x.v * ca.cos(u.theta), "v": G * ca.cos(u.theta)}

    problem.mayer(lambda ev: ev.tf)
    return problem
