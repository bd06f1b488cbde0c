"""Named flights: Rea's Cases I–IV (thesis settings), ours on the same truth models, dispersed variants.

Rea (2001) Ch. 8 (seed note §3.4): single-stage Table 8.1 vehicle, 20 LGL points, simplified aerodynamics
in the optimizer for all Cases; truth = eq. 8.2 integrated with commands from cubic splines (thrust) and
cubic Euler-angle splines (attitude); no winds, thrust, mass, atmosphere or navigation errors.

* ``rea-I``   open loop, simplified aero in the truth model.
* ``rea-II``  open loop, tabular aero in the truth model.
* ``rea-III`` closed loop, simplified truth: re-optimise from the current state every 50 s, 10 iterations
  per re-solve, the optimizer delivers instantly; when time-to-go < 50 s fly the rest open loop.
* ``rea-IV``  as III with tabular truth.

Ours (same truth models; converged re-solves, 1 s cycle, near-term node concentration, delay compensation,
exact-penalty q relaxation, LGL-interpolant thrust, sign-continuous quaternion splines, cutoff on the
insertion speed):

* ``ours-III``, ``ours-IV``; ``ours-III-dispersed``, ``ours-IV-dispersed`` draw thrust, Isp, density, wind,
  initial-state and navigation errors from ``seed`` (see :func:`draw_dispersions`).
* ``ours-III-coast``, ``ours-IV-coast`` (and ``-dispersed``): the same engine on the **burn – Kepler coast –
  burn** guidance NLPs (:mod:`ps_guidance.realtime.ascent_coast_guidance`): the structure of the converged
  optimum (cut-off at ~97 km, coast to the 400 km apogee, short insertion burn), t_f ≈ 2400–2700 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ps_guidance.models import AirDataSensor, AltitudeWindProfile, Dispersions, EARTH_REA
from ps_guidance.realtime.ascent_coast_guidance import AscentCoastGuidanceConfig
from ps_guidance.realtime.ascent_guidance import REA_GUIDANCE, AscentGuidanceConfig
from ps_guidance.realtime.engine import EngineConfig


@dataclass(frozen=True)
class FlightCase:
    """Everything that defines one flight.

    truth_aero : "simplified" or "tabular" (the Case II/IV model mismatch).
    guidance : mesh/model of the guidance NLP (single-phase or burn–coast–burn).
    engine : engine settings (latency, iteration cap, interpolation, cutoff).
    cycle_s : guidance period; math.inf = open loop (one pre-flight plan).
    wall_budget_s : wall-time budget per re-solve (None: unlimited, Rea).
    dispersions : truth-model dispersions.
    position_error_m, velocity_error_m_s : initial-state error (truth minus nominal), per axis.
    nav_position_sigma_m, nav_velocity_sigma_m_s, nav_mass_sigma : navigation noise on measured states.
    air_data : the vehicle's air-data sensor (dynamic pressure and airspeed readings in every measured state,
        ``MeasuredState.extra``); None: none (Rea's vehicle).
    step_s : RK4 step of the truth integration (commands re-evaluated at every stage).
    max_time_s : hard stop of the simulation.
    """

    name: str
    description: str
    truth_aero: str = "simplified"
    guidance: AscentGuidanceConfig | AscentCoastGuidanceConfig = AscentGuidanceConfig()
    engine: EngineConfig = EngineConfig()
    cycle_s: float = 1.0
    wall_budget_s: float | None = None
    dispersions: Dispersions = Dispersions()
    position_error_m: tuple = (0.0, 0.0, 0.0)
    velocity_error_m_s: tuple = (0.0, 0.0, 0.0)
    nav_position_sigma_m: float = 0.0
    nav_velocity_sigma_m_s: float = 0.0
    nav_mass_sigma: float = 0.0
    air_data: AirDataSensor | None = None
    seed: int | None = None
    step_s: float = 0.05
    max_time_s: float = 3000.0

    @property
    def closed_loop(self) -> bool:
        return math.isfinite(self.cycle_s)


REA_ENGINE_OPEN_LOOP = EngineConfig(latency_s=0.0, thrust_mode="spline", attitude_mode="euler", coast_threshold=0.0,
                                    cutoff_on_target=False, terminal_time_s=0.0)
REA_ENGINE_CLOSED_LOOP = replace(REA_ENGINE_OPEN_LOOP, max_iter=10, accept_capped_iterate=True, terminal_time_s=50.0)

OURS_LATENCY_S = 0.2          # s: compute latency allowed per cycle (= the re-solve wall budget)
OURS_GUIDANCE = AscentGuidanceConfig(near_duration=20.0, near_points=8, far_points=16, far_segments=1,
                                     q_limit_fraction=0.99, fix_roll=True, coast_attitude_weight=1e-5,
                                     warm_mu_init=1e-5, warm_push=1e-6)
"""Our single-phase guidance NLP (docs/realtime.md, "Re-solve speed"): 8 + 16 LGL points, roll pinned, prograde
hold in coasts, warm IPOPT with mu_init 1e-5 / push 1e-6 and the real-time early exit, 1 % q margin. The
burn-coast-burn guidance (:data:`OURS_COAST_GUIDANCE`) starts its barrier at 1e-8 instead: at 1e-5 the early
exit stops with the barrier still holding the controls off their bounds (thrust below T_max), which cost
ours-III-coast 0.24 % of final mass. Here 1e-8 gains 1 % (untimed: ours-III 0.041239 -> 0.041671, ours-IV
0.042430 -> 0.042863) but, timed, ours-IV's re-plans then took 61-62 ms median (session 6), over the 50 ms
target this configuration meets; docs/realtime.md, session-6 section."""
OURS_ENGINE = EngineConfig(latency_s=OURS_LATENCY_S, terminal_time_s=3.0, cutoff_on_target=True, thrust_mode="lgl",
                           attitude_mode="quaternion", coast_threshold=1e-3, soft_deadline_fraction=0.5,
                           feasibility_tol=1e-5, post_solve_reserve_fraction=0.1, estimate_thrust_scale=True,
                           estimate_air_density=True, estimate_axial_force=True, recovery_switch_fraction=0.55,
                           deadline_feasibility_tol=1e-3)
"""Our engine: 0.2 s latency = budget; past half the budget the first iterate feasible to 1e-5 (scaled) is flown
(soft deadline; measured on the wall clock at load 3.5-3.8: 1e-6 left 232 TIME_LIMIT fallbacks in a flight, 1e-5
87), 10 % of the budget is kept for
building the plan; delivered thrust estimated online for the delay and cutoff predictions; the air's density
estimated from the vehicle's air data (:data:`OURS_AIR_DATA`) and flown in the NLP and the predictions; the
guidance's axial force coefficient error δC_A(M) estimated jointly with the thrust scale in the air (for the
burn-coast-burn guidance, whose NLP carries it). A re-solve with no flyable iterate by 55 % of the budget hands
the rest to the recovery instance. It was 40 % (session 6, for fewer misses), until session 11 found that
setting feeding on itself: a recovery plan's warm start costs the next real-time re-solve 10-18 iterations
instead of 3-6 (its iterates are not feasible before they converge), so it too missed 40 %, and timed Case IV
flights flew 150-220 recovery plans, losing 0.15-0.25 points of final mass (docs/realtime.md, session 11). A
re-solve still out of time at the hard limit flies its least-violating iterate when that is within 1e-3 (scaled;
NEAR_FEASIBLE) rather than the stale plan: in session 12's timed flights misses fell from 14-18 to 1-7 (Case IV)
and from 10 to 1 (Case III), with the final mass unchanged within the run-to-run scatter."""

OURS_AIR_DATA = AirDataSensor(q_sigma=0.01, airspeed_sigma=0.005)
"""The air-data system of our flights (a flush air-data system: q to 1 %, airspeed to 0.5 %, 1-sigma per reading;
the dispersed flights add a fixed q calibration bias of up to ±1 %). Rea's vehicle has none (Cases I-IV)."""

OURS_COAST_GUIDANCE = AscentCoastGuidanceConfig(compiled_derivatives=True, q_slack_lift=True)
"""Burn–coast–burn guidance (docs/realtime.md, "Burn–coast–burn guidance"): 8 + 16 points in burn 1, an exact
Kepler coast, 6 points in burn 2, the same q margin, roll pin and warm IPOPT as :data:`OURS_GUIDANCE`. Its
derivatives run as compiled C (cached; the first build on a machine compiles for ~2 min): in 20 timed dispersed
flights the misses fell from 77 to 14 and the emulated median re-plan CPU from 55–72 to 30–41 ms (session 18).
Its re-solves start with the q slack lifted to the starting point's excess (``q_slack_lift``, session 19). The
attitude Hessian shift (``attitude_hessian_shift``, :data:`ATTITUDE_HESSIAN_SHIFT`) is not on: replayed it removed
the pathological boost re-solves, timed it moved the misses only within the scatter, and on the recovery instance
it can crawl (session 22, docs/realtime.md)."""

ATTITUDE_HESSIAN_SHIFT = (("near", 0.1), ("burn1", 0.03), ("burn2", 0.03))
"""The attitude Hessian shift replayed and flown in session 22 (``AscentCoastGuidanceConfig.attitude_hessian_shift``;
``bench_realtime.py dispersed --hessian-shift on|both``): 0.1 on the near segment's quaternions, 0.03 on burns 1
and 2, on the boost NLP's warm and recovery instances."""

OURS_COAST_ENGINE = replace(OURS_ENGINE, wind_factor_forgetting=0.9, wind_factor_trend=True,
                            axial_estimate_after_publish=True)
"""The engine of the burn–coast–burn flights: :data:`OURS_ENGINE` with the wind factor a line fitted over the
air-data readings with forgetting 0.9 (``EngineConfig.wind_factor_trend``) instead of a mean of the last 2–3.
Why (session 19): the hard q-bucket re-solves followed rises of the factor, half of them from the airspeed noise
alone. Untimed over 40–100 s of six dispersed seeds, with the slack lift, the re-solves above 26 iterations fell
from 85 to 48 and the relaxed ones from 51 to 24; max q 14.99 kPa in that window (15.01 before). A slower mean
(0.8) did as well on the iterations but lagged the jets: seed 12's q 15.16 kPa untimed, 15.17 timed, above
1.01 × 15 kPa; the line 15.12 kPa (the mean of 2–3 readings 15.14).

Since session 21 its axial-force sample runs after the plan is published (``axial_estimate_after_publish``): ~11 ms
of the boost re-plan's thread CPU leave the path from measurement to plan, and each re-solve flies the estimate of
one cycle earlier. Untimed, nominal: −0.445 % against −0.438 % (a different flight from the first changed
cycle on, t_f 2087.3 / 2087.9 s). Dispersed seeds 0–5, untimed, the 360 re-solves of 40–100 s: over 26
iterations 60 → 56, relaxed 26 → 24, mean iterations 21.3 → 14.5, the longest 1006 → 119 (docs/realtime.md,
session 21)."""

CASES: dict[str, FlightCase] = {
    "rea-I": FlightCase("rea-I", "Rea Case I: open loop, simplified aero in optimizer and truth",
                        truth_aero="simplified", guidance=REA_GUIDANCE, engine=REA_ENGINE_OPEN_LOOP, cycle_s=math.inf),
    "rea-II": FlightCase("rea-II", "Rea Case II: open loop, simplified optimizer / tabular truth",
                         truth_aero="tabular", guidance=REA_GUIDANCE, engine=REA_ENGINE_OPEN_LOOP, cycle_s=math.inf),
    "rea-III": FlightCase("rea-III", "Rea Case III: closed loop, 50 s cycle, 10 iterations, simplified/simplified",
                          truth_aero="simplified", guidance=REA_GUIDANCE, engine=REA_ENGINE_CLOSED_LOOP, cycle_s=50.0),
    "rea-IV": FlightCase("rea-IV", "Rea Case IV: closed loop, 50 s cycle, 10 iterations, simplified/tabular",
                         truth_aero="tabular", guidance=REA_GUIDANCE, engine=REA_ENGINE_CLOSED_LOOP, cycle_s=50.0),
    "ours-III": FlightCase("ours-III", "ours: converged re-solves every 1 s, near-term concentration, "
                           "simplified/simplified", truth_aero="simplified", guidance=OURS_GUIDANCE,
                           engine=OURS_ENGINE, cycle_s=1.0, wall_budget_s=OURS_LATENCY_S, air_data=OURS_AIR_DATA),
    "ours-IV": FlightCase("ours-IV", "ours: converged re-solves every 1 s, near-term concentration, "
                          "simplified/tabular", truth_aero="tabular", guidance=OURS_GUIDANCE, engine=OURS_ENGINE,
                          cycle_s=1.0, wall_budget_s=OURS_LATENCY_S, air_data=OURS_AIR_DATA),
    "ours-III-coast": FlightCase("ours-III-coast", "ours, burn-coast-burn guidance: converged re-solves every 1 s, "
                                 "Kepler coast to the apogee, simplified/simplified", truth_aero="simplified",
                                 guidance=OURS_COAST_GUIDANCE, engine=OURS_COAST_ENGINE, cycle_s=1.0,
                                 wall_budget_s=OURS_LATENCY_S, air_data=OURS_AIR_DATA),
    "ours-IV-coast": FlightCase("ours-IV-coast", "ours, burn-coast-burn guidance: converged re-solves every 1 s, "
                                "Kepler coast to the apogee, simplified/tabular", truth_aero="tabular",
                                guidance=OURS_COAST_GUIDANCE, engine=OURS_COAST_ENGINE, cycle_s=1.0,
                                wall_budget_s=OURS_LATENCY_S, air_data=OURS_AIR_DATA),
}
DISPERSED = ("ours-III-dispersed", "ours-IV-dispersed", "ours-III-coast-dispersed", "ours-IV-coast-dispersed")


def draw_dispersions(case: FlightCase, seed: int) -> FlightCase:
    """A dispersed copy of ``case`` (uniform/normal draws from ``seed``, 1-sigma or bound values below):

    thrust ±2 %, Isp ±1 % (uniform); density ±10 % (uniform); wind: east/north profile with a jet of up to
    40 m/s between 8 and 15 km, zero at the ground and above 25 km; initial position 10 m and velocity
    0.5 m/s per axis (normal); navigation noise 2 m, 0.02 m/s, 0.1 % mass (normal, every measurement); a case
    with air data gets a q calibration bias of ±1 % (uniform; drawn last, so the other draws of a seed do not
    depend on it)."""
    rng = np.random.default_rng(seed)
    peak_east, peak_north = rng.uniform(-40.0, 40.0), rng.uniform(-20.0, 20.0)
    jet = rng.uniform(8e3, 15e3)
    altitudes = [0.0, 0.5 * jet, jet, jet + 5e3, 25e3, 1e6]
    shape = np.array([0.0, 0.5, 1.0, 0.5, 0.0, 0.0])
    wind = AltitudeWindProfile(altitudes, peak_east * shape, peak_north * shape, EARTH_REA.radius)
    dispersions = Dispersions(thrust_scale=1.0 + rng.uniform(-0.02, 0.02), isp_scale=1.0 + rng.uniform(-0.01, 0.01),
                              density_scale=1.0 + rng.uniform(-0.10, 0.10), wind=wind)
    position_error, velocity_error = tuple(rng.normal(0.0, 10.0, 3)), tuple(rng.normal(0.0, 0.5, 3))
    air_data = case.air_data and replace(case.air_data, q_bias=rng.uniform(-0.01, 0.01))
    return replace(case, name=f"{case.name}-dispersed", seed=seed, dispersions=dispersions,
                   description=case.description + f"; dispersed (seed {seed})",
                   position_error_m=position_error, velocity_error_m_s=velocity_error,
                   nav_position_sigma_m=2.0, nav_velocity_sigma_m_s=0.02, nav_mass_sigma=1e-3, air_data=air_data)


def case_named(name: str, seed: int | None = None) -> FlightCase:
    """``rea-I`` … ``ours-IV``, or ``ours-III-dispersed`` / ``ours-IV-dispersed`` with ``seed`` (default 0).
    A ``seed`` given for a nominal case disperses it too."""
    if name in DISPERSED:
        return draw_dispersions(CASES[name.removesuffix("-dispersed")], 0 if seed is None else seed)
    if name not in CASES:
        raise KeyError(f"unknown case {name!r}; known: {', '.join(list(CASES) + list(DISPERSED))}")
    case = CASES[name]
    return case if seed is None else draw_dispersions(case, seed)


DERIVATIVES = ("case", "compiled", "virtual-machine")
"""How a flight's guidance NLPs evaluate their derivatives: as the case says (the ``ours-*-coast`` cases compile,
the others do not), compiled C, or CasADi's virtual machine."""


def with_derivatives(case: FlightCase, derivatives: str = "compiled") -> FlightCase:
    """``case`` whose guidance NLPs evaluate ∇²L, ∂g/∂x and ∇f as ``derivatives`` (:data:`DERIVATIVES`;
    compiled: ``compiled_derivatives`` of its guidance config, cached on disk, the first build compiles, ~2 min
    for the burn–coast–burn boost NLP). ValueError for an unknown choice."""
    if derivatives not in DERIVATIVES:
        raise ValueError(f"derivatives must be one of {', '.join(DERIVATIVES)}, not {derivatives!r}")
    if derivatives == "case":
        return case
    return replace(case, guidance=replace(case.guidance, compiled_derivatives=derivatives == "compiled"))


def with_compiled_derivatives(case: FlightCase) -> FlightCase:
    """``case`` with compiled derivatives (:func:`with_derivatives`)."""
    return with_derivatives(case, "compiled")


__all__ = ["CASES", "DISPERSED", "FlightCase", "OURS_AIR_DATA", "OURS_COAST_ENGINE", "OURS_COAST_GUIDANCE", "OURS_ENGINE",
           "OURS_GUIDANCE", "DERIVATIVES", "case_named", "draw_dispersions", "with_compiled_derivatives",
           "with_derivatives"]
