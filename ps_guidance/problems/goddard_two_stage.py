"""Rea's two-stage Goddard rocket in real units (Rea 2001, Ch. 3.3, Table 3.2): a hard knot.

Two phases with the same dynamics (metres, kilograms, newtons, seconds):

    Ṙ = V,  V̇ = (T - D)/m - μ/R²,  ṁ = -T / (g0 Isp),  D = ½ ρ0 exp(-(R - R_P)/H) V² C_D A

Knot (staging): R and V continuous; the mass jumps, because the first stage's structure is dropped.
As Rea does (eqs. 3.73, 3.84–3.105) the jump is imposed through bounds: phase 2 starts with exactly the
second-stage mass, and m2(t0) - m1(tf) <= 0. Time ordering t0₂ = tf₁, tf₂ - t0₂ >= ε.
Thrust 0 <= T <= T_max (the thesis allows -T_max, which lets negative thrust "add" mass, see the
seed note §2.1). Maximise the final altitude.

Values (Table 3.2): m0 = 5000 kg (stage 1: 3000 kg, stage 2: 2000 kg), propellant fraction 0.6 per
stage, C_D = 0.2, A = 10 m², Isp = 300 s, T_max / (m0 g0) = 2. Planet: R_P = 6371 km,
μ = 3.986012e14 m³/s², ρ0 = 1.225 kg/m³, H = 8500 m, g0 = 9.80665 m/s² (seed note §2, §6).

Reference (regression, *not* in the thesis, which reports figures only): h_f = 184.42 km at 20/30
points, 185.10 km converged at 60/80 (seed note Table R3/R4, CasADi + IPOPT, same formulation).
"""
from __future__ import annotations

import casadi as ca

from ps_guidance.ocp import Free, Phase, Problem

NAME = "goddard_two_stage"
DESCRIPTION = "Rea's two-stage Goddard rocket, real units, mass jump at staging: maximise h(tf)"

R_P = 6_371_000.0           # planet radius, m
MU = 3.986012e14            # gravitational parameter, m³/s²
RHO_0 = 1.225               # sea-level density, kg/m³
H_SCALE = 8_500.0           # density scale height, m
G0 = 9.80665                # standard gravity, m/s²
ISP = 300.0                 # specific impulse, s
CD = 0.2                    # drag coefficient, -
AREA = 10.0                 # reference area, m²
M_STAGE_1 = 3_000.0         # first-stage initial mass, kg
M_STAGE_2 = 2_000.0         # second-stage initial mass, kg
PROPELLANT_FRACTION = 0.6   # per stage, -
T_MAX = 2.0 * (M_STAGE_1 + M_STAGE_2) * G0   # maximum thrust, N (both stages)

REFERENCE_VALUE = 184.42e3  # m, final altitude at 20/30 points (regression, seed note R3)
REFERENCE_UNITS = "m"
REFERENCE_SOURCE = "seed note (Rea 2001 Table 3.2 problem), Appendix R value R3: h_f = 184.42 km at 20/30 points"
OBJECTIVE_LABEL = "R(tf) - R_P"


def drag(R, V):
    """D = ½ ρ0 exp(-(R - R_P)/H) V² C_D A, N."""
    return 0.5 * RHO_0 * ca.exp(-(R - R_P) / H_SCALE) * V ** 2 * CD * AREA


def _stage(name: str, t0, tf, mass_initial: float, mass_dry: float, radius_initial=None, speed_initial=None) -> Phase:
    phase = Phase(name, t0=t0, tf=tf, time_units="s", time_scale=100.0)
    phase.add_state("R", units="m", lower=R_P, initial=radius_initial, shift=R_P, scale=1e5,
                    guess=(R_P, R_P + 1e5), description="radius; altitude = R - R_P")
    phase.add_state("V", units="m/s", lower=0.0, initial=speed_initial, guess=(0.0, 500.0), scale=1e3)
    phase.add_state("m", units="kg", lower=mass_dry, upper=mass_initial, initial=mass_initial,
                    guess=(mass_initial, mass_dry))
    phase.add_control("T", units="N", lower=0.0, upper=T_MAX, guess=0.5 * T_MAX)

    @phase.dynamics
    def rocket(t, x, u, p):
        return {"R": x.V, "V": (u.T - drag(x.R, x.V)) / x.m - MU / x.R ** 2, "m": -u.T / (G0 * ISP)}

    return phase


def setup() -> Problem:
    problem = Problem(NAME, sense="maximize", description=DESCRIPTION, objective_units="m")
    m0 = M_STAGE_1 + M_STAGE_2
    problem.add_phase(_stage("stage1", 0.0, Free(1.0, 300.0, guess=60.0), m0,
                             M_STAGE_1 * (1 - PROPELLANT_FRACTION) + M_STAGE_2, R_P, 0.0))
    problem.add_phase(_stage("stage2", Free(1.0, 300.0, guess=60.0), Free(2.0, 1000.0, guess=300.0),
                             M_STAGE_2, M_STAGE_2 * (1 - PROPELLANT_FRACTION)))
    problem.link("stage1", "stage2", continuous=["R", "V"], jumps={"m": (-float("inf"), 0.0)})
    problem.mayer(lambda ev: ev["stage2"].final.R - R_P)
    return problem
