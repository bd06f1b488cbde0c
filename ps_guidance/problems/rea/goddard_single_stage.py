"""Rea's single-stage Goddard rocket in real units (Rea 2001, Ch. 3.1, Table 3.1, eq. 3.1).

Vertical flight over the non-rotating Table 7.1 Earth, exponential atmosphere (App. C.1):

    Ṙ = V,   V̇ = (T - D)/m - μ/R²,   ṁ = -T / (g0 Isp),   D = ½ ρ0 exp(-(R - R_P)/H) V² C_D A

Bounds (eqs. 3.16–3.27): R ≥ R_P, V ≥ 0, m_o - m_p ≤ m ≤ m_o, node 1 fixed (R_P, 0, m_o), t_f free.
Maximise the final altitude R(t_f) - R_P.

Two thrust variants:

* ``thrust_bounds="physical"`` (default): 0 ≤ T ≤ T_max.
* ``thrust_bounds="thesis"``: -T_max ≤ T ≤ T_max as printed in the thesis. Then ṁ = -T/(g0 Isp) > 0
  for T < 0, i.e. negative thrust *adds* mass (seed note §2.1); the solver exploits this a little
  with negative-thrust chatter on the singular arc, which raises h_f slightly at low N.

Values (Table 3.1): m_o = 5000 kg, m_p/m_o = 0.6, C_D = 0.2, A = 10 m², Isp = 300 s, T_max/(m_o g0) = 2
(T_max = 98 066.5 N with g0 = 9.80665 m/s²). Data from :data:`ps_guidance.models.GODDARD_SINGLE_STAGE`.

Optimal structure (Bryson; Seywald & Cliff): full thrust → singular arc (thrust ≈ drag + weight) →
coast (T = 0) to apogee; thrust is discontinuous at both switches, so LGL converges only
algebraically in N (seed note App. R: 65.41 km at 20, 65.55 at 40, 65.58 at 80 points).

Reference (regression, **not in the thesis**, which shows figures only): h_f = 65.575 km at t_f ≈ 187.6 s,
m_f = 2000 kg, N = 80, 0 ≤ T ≤ T_max (seed note Table R1, CasADi + IPOPT, same formulation).
"""
from __future__ import annotations

import casadi as ca

from ps_guidance.models import GODDARD_SINGLE_STAGE, goddard_dynamics
from ps_guidance.ocp import Free, Phase, Problem

NAME = "rea_goddard_single_stage"
DESCRIPTION = "Rea Table 3.1 single-stage Goddard, real units, 0 <= T <= T_max: maximise h(tf)"

ROCKET = GODDARD_SINGLE_STAGE
R_P = ROCKET.planet.radius                   # m
T_MAX = ROCKET.max_thrust                    # N (98 066.5)
M_0 = ROCKET.initial_mass                    # kg (5000)
M_MIN = ROCKET.stage_mass_bounds(0)[0]       # kg (2000)

REFERENCE_VALUE = 65.575e3                   # m, N = 80, T >= 0 (regression, seed note R1)
REFERENCE_UNITS = "m"
REFERENCE_TOLERANCE = 50.0                   # m (seed note: ±0.05 km)
REFERENCE_FINAL_TIME = 187.6                 # s (seed note R1, "≈")
REFERENCE_POINTS = 80
REFERENCE_SOURCE = ("regression (not thesis): seed note Appendix R, value R1: h_f = 65.575 km, t_f ≈ 187.6 s "
                    "at N = 80 with 0 <= T <= T_max (Rea 2001 Table 3.1 problem)")
OBJECTIVE_LABEL = "R(tf) - R_P"


def setup(*, thrust_bounds: str = "physical") -> Problem:
    """The Table 3.1 problem; ``thrust_bounds`` is "physical" (T ≥ 0) or "thesis" (|T| ≤ T_max)."""
    if thrust_bounds not in ("physical", "thesis"):
        raise ValueError("thrust_bounds must be 'physical' or 'thesis'")
    thesis = thrust_bounds == "thesis"
    name = NAME + ("_thesis_bounds" if thesis else "")
    problem = Problem(name, sense="maximize", objective_units="m",
                      description=DESCRIPTION if not thesis else DESCRIPTION.replace("0 <= T", "-T_max <= T"))
    ascent = problem.add_phase(Phase("ascent", t0=0.0, tf=Free(10.0, 600.0, guess=150.0), time_units="s",
                                     time_scale=100.0))
    ascent.add_state("R", units="m", lower=R_P, initial=R_P, shift=R_P, scale=1e5, guess=(R_P, R_P + 6e4),
                     description="radius from the planet centre; altitude = R - R_P")
    ascent.add_state("V", units="m/s", lower=0.0, initial=0.0, scale=1e3, guess=(0.0, 0.0),
                     description="vertical speed (never falls: V >= 0)")
    ascent.add_state("m", units="kg", lower=M_MIN, upper=M_0, initial=M_0, guess=(M_0, M_MIN), description="mass")
    ascent.add_control("T", units="N", lower=-T_MAX if thesis else 0.0, upper=T_MAX, scale=T_MAX,
                       guess=0.5 * T_MAX, description="thrust (vertical)")

    @ascent.dynamics
    def goddard(t, x, u, p):
        r_dot, v_dot, m_dot = goddard_dynamics(x.R, x.V, x.m, u.T, ROCKET, negative_thrust_adds_mass=True,
                                               ops=None)
        return {"R": r_dot, "V": v_dot, "m": m_dot}

    problem.mayer(lambda ev: ev.final.R - R_P)
    return problem


__all__ = ["setup", "NAME", "DESCRIPTION", "REFERENCE_VALUE", "T_MAX"]
