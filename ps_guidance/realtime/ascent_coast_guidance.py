"""Burn – Kepler coast – burn launch guidance: the converged optimum's structure flown in closed loop.

The single-phase guidance NLP (:mod:`.ascent_guidance`, Rea's 20-node set-up) represents the coast of the
Table 8.1 optimum as a thrust dip inside one polynomial. Converged, that optimum is a burn to a ~100 km
cut-off, a coast on a transfer ellipse to the 400 km apogee and a short insertion burn there
(docs/rea_problems.md, "Table 8.1 local optima"); the single polynomial cannot fly it and the flights lost
1.3–1.5 % of the final mass against it. This adapter re-solves that structure (Rea §8.5.2 ideas 8/9, "a
coast with simplified dynamics") in three **mission modes**, each its own NLP built once:

* ``boost`` (until the planned cut-off): phases ``near`` (next ``near_duration`` s, dense) and ``burn1`` (to
  the free cut-off) with q ≤ q_max (exact-penalty slack), |a| ≤ 4 g and a thrust floor; an **exact Kepler
  arc** (f and g functions of the eccentric-anomaly change ΔE, a static parameter; no nodes) to the free
  ignition; ``burn2`` in vacuum to the orbit. Cut-off altitude ≥ ``cutoff_min_altitude``, ignition ≥
  ``ignition_min_altitude``, climbing at cut-off, the arc ends before its next perigee.
* ``coast`` (cut-off to ignition): the Kepler arc from the *measured* state (runtime parameters) and
  ``burn2``; re-solved every ``coast_replan_period_s`` (the drag of the thin air above the cut-off, thrust
  and navigation errors are measured, not modelled).
* ``insertion`` (after ignition): ``burn2`` from the measured state (the same NLP with ΔE held at 0); the
  engine's terminal phase cuts off on the insertion speed.

The modes only move forward. Between re-plans the engine flies the plan: in the coast the command is zero
thrust, status COAST, with the attitude slewing smoothly from the one being commanded to the ignition
attitude. ``hold_reason`` stops re-solves in the last ``boost_hold_s`` before cut-off (the plan's cut-off
is flown; the coast re-plan that follows absorbs its error) and in the last ``ignition_hold_s`` before
ignition.

Model limits [ours]: drag between the cut-off (≥ 80 km) and ~120 km is not in the plan's coast (the offline
formulation has a 100 s glide phase for it; here the first coast re-plans see its effect in the measured
state, a few dm/s); the coast is drag-free and the Earth a point mass, like the thesis' dynamics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Mapping

import casadi as ca
import numpy as np

from ps_guidance.models import STANDARD_GRAVITY, orbital_elements
from ps_guidance.models.vehicles import AscentMission
from ps_guidance.ocp import Free, Problem
from ps_guidance.problems.rea.ascent_single_stage_coast import (GLIDE_MAX_THRUST_ACCELERATION_G,
                                                                eccentric_anomaly_change, initial_eccentric_anomaly,
                                                                kepler_arc)
from ps_guidance.problems.rea.ascent_model import V_UNIT
from ps_guidance.solve import Guess, PhaseGuess, Solution, Solver, SolverOptions, WarmStartOptions
from ps_guidance.transcription import Mesh, PhaseMesh, TranscriptionOptions, transcribe

from .ascent_guidance import (AIR_DENSITY, AXIAL_CORRECTION, NEAR_Q_FACTOR, QUATERNION, SLACK, STATES, THRUST_SCALE,
                              AscentFlightAdapter, add_air_parameters, add_flight_phase, add_orbit_insertion,
                              lift_q_slacks, recovery_options)
from .engine import engine_switches
from .horizon import shifted_guess
from .plan import PiecewiseLglInterpolant

MODES = ("boost", "coast", "insertion")
COAST_PARAMETER = "coast_dE"            # eccentric-anomaly change over the Kepler coast [rad]


@dataclass(frozen=True)
class AscentCoastGuidanceConfig:
    """Mesh, model and mode timing of the burn–coast–burn guidance (module docstring).

    near_duration, near_points : the dense near-term phase of burn 1 [s], its LGL points.
    burn1_points, burn1_segments : the rest of burn 1. burn2_points : the insertion burn.
    burn2_duration_weight : price of burn 2's length [m_o per s] in the objective (see the builder).
    q_relaxation_weight, q_limit_fraction : as :class:`~.ascent_guidance.AscentGuidanceConfig`.
    fix_roll : pin the roll about the thrust axis (a flat direction; see ``AscentGuidanceConfig``).
    min_thrust_acceleration_g : thrust floor of burn 1, T ≥ a·m (a burn cannot hide a coast).
    burn2_min_thrust_acceleration_g : burn 2's floor (default: burn 1's). Lower floors were tried: 0.02 g lets
        the insertion be a long gentle burn when the apogee ends a little below the target (over DDS, before
        ``engine_off_time``, a 0.5 g coast re-plan had jumped from 0.0429 to 0.0369 there), but parts of it
        fell below the engine's coast threshold (1e-3 T_max ≈ 0.028 g) and were commanded as COAST; with
        0.05 g the speed cutoff of the slow final burn overshot by 0.64 m/s (ours-III-coast in CI).
    cutoff_min_altitude, ignition_min_altitude : the coast's ends [m] (the arc is drag-free).
    drag_free_altitude, drag_horizon_s, drag_step_s : the drag loss after cut-off (:meth:`drag_loss`) is
        integrated until the vehicle climbs above this altitude (at most this long), in these steps (5x
        above 150 km; 4 s: within 0.004 m/s of 0.5 s steps, 0.3 ms a call). 250 km: with 130 km the flown
        apogee ended 0.7 km low (the drag between 130 and 250 km takes 0.3 km of it, ours-III-coast).
        Why a drag loss at all:
        the cut-off is near the arc's perigee at ~97 km and the vehicle climbs through thin air for ~250 s,
        losing ~3 m/s; a drag-free arc sees that only afterwards, as an apogee ~10 km low, which one
        insertion burn pays for dearly (re-planned 20–50 s burns, −7 % final mass, in the first version).
    near_fraction_cap : the near phase never exceeds this fraction of the time to cut-off.
    tf_max : upper bound on every time [s].
    drag_loss_gradient : the boost NLP's drag loss depends on the cut-off altitude and flight-path angle
        (a local exponential model fitted per re-plan, :meth:`AscentCoastGuidanceProblem.drag_loss_model`);
        False: a constant per re-plan (the loss at the previous plan's cut-off).
    drag_model_period_s : refit the model's two scales this often [s] (the loss itself every re-plan).
    cutoff_change_limit_s : a boost re-plan may move the planned cut-off by at most this from the previous plan's
        [s] (None: free). Why: the final mass is nearly flat in the cut-off time, and the undamped closed loop
        jumped between neighbouring optima (an untimed ours-III-coast flight: 320 -> 384 -> 325 -> 369 -> ...
        -> 356 s; the converged optimum cuts off at 320.5 s). Dispersions move the cut-off by a few seconds
        over the whole burn, far below this rate. 0.1 s since session 5: at 0.5 s the damped loop still drifted
        the cut-off from the pre-flight 320.5 s to 349 s over the burn (−0.36 % on ours-III-coast untimed, −0.91 %
        on ours-IV-coast); 0.1 s gave −0.29 % / −0.81 %, 0.03 s −0.26 % / −0.73 % (docs/realtime.md). 0.1 s still
        lets ~300 boost re-plans move it by 30 s for dispersions, beside the apogee cut-off's ±3 s.
    boost_hold_s : no re-solve this close to the planned cut-off. Why 15 s: the last re-plans of burn 1 move the
        cut-off by ±2 s from one cycle to the next (the mass is flat in it), and with 4 s one of them ended
        at a useless relaxed plan (J = −0.14) that the coast then started from.
    apogee_cutoff : in the boost hold, cut burn 1 off when the drag-corrected apogee predicted from the
        measured state reaches the last plan's (``refine_held_plan``), not at the plan's cut-off time. Why: the
        hold flies the last 15 s open loop, and an untimed ours-III-coast flight cut off at its planned time
        with the apogee 1.4 km below the plan's (the drag loss was predicted to 0.1 km); a low apogee costs
        the single insertion burn dearly (180 m/s instead of ~105, -3.4 % final mass).
    cutoff_max_extension_s : the apogee cut-off may extend burn 1 past the plan by at most this [s]
        (holding its last command), and otherwise cuts it short as needed.
    apogee_cutoff_margin_m : the apogee cut-off aims at least this much above the plan's apogee [m]. Why: the coast's
        apogee lands within ±2 km of the aim (the drag loss after cut-off is modelled with the nominal air and
        the guidance's aerodynamics), and the two errors cost very differently. An apogee above the target is
        cheap: the insertion burn starts a little before the apogee and removes ~20 m/s of climb rate, about
        +2 m/s. One below it is dear: the single insertion burn must lift the vehicle and runs for 25–40 s at
        its thrust floor (a dispersed ours-IV-coast flight with the apogee 1.4 km low ended −2.3 % below its
        optimum; with this margin −0.48 %). Cost on the nominal flight: −0.075 % of final mass (untimed
        ours-IV-coast, docs/realtime.md session-7 section).
    apogee_cutoff_drag_fraction : the margin is at least this fraction of the apogee the drag after cut-off is
        predicted to take (the drag-free minus the drag-corrected apogee of the plan's cut-off state) [-]. Why:
        that prediction's error grows with the loss. A dispersed flight cut off at 92.7 km, in air twice as
        dense as at another seed's 96.9 km; the drag then took 3.98 km of apogee against 2.99 km predicted, and the
        flight ended 2.6 % below its optimum (the hypersonic C_A of the in-flight estimate was 0.215 against the
        table's 0.28). With 0.67, 20 untimed dispersed ours-IV-coast flights: worst 2.58 -> 1.19 % below
        their optima, mean 0.61 -> 0.47 %, median 0.39 -> 0.42 %, within 0.5 %: 15 -> 13 of 20; nominal
        ours-IV-coast -0.436 -> -0.443 % (docs/realtime.md, session 13). Since session 14 the estimate's thin-air
        samples put that C_A at 0.28 and the prediction within 20 m of 2.79 km; the fraction was not re-tuned.
    density_scale : the planner's air: US 1976 density times this, in the NLP, the predictions and the drag
        loss (a day-of-launch atmosphere; 1: nominal). The truth's density dispersion is ±10 %; with the
        truth's own scale here a flight measures what knowing the air is worth (docs/realtime.md, session 7).
    coast_replan_period_s : re-plan the coast this often [s] (guidance cycles in between fly the plan).
    ignition_hold_s : no re-solve this close to the planned ignition.
    preflight_tf_min : the pre-flight plan is the long-coast optimum with t_f ≥ this [s] (None: the short-coast
        local optimum of the offline formulation).
    warm_mu_init, warm_push, warm_ipopt : the re-solves' IPOPT instance (``WarmStartOptions``). mu_init 1e-8 /
        push 1e-9 since session 6: at 1e-5 / 1e-6 the early exit (acceptable_tol 1e-4 after one iterate) stopped
        the re-solves with the barrier still holding the controls off their bounds, and the flights lost 0.24 %
        (III) and 0.29 % (IV) of final mass to it; full convergence gains only 0.006 % more.
    recovery_mu_init, recovery_push : the boost re-solve after a failed one runs at this initial barrier and
        push (``ascent_guidance.recovery_options``; None: no recovery instance).
    axial_correction : the boost NLP's atmospheric phases carry the runtime parameters of an axial-force
        correction δC_A(M) (``ascent_guidance.AXIAL_CORRECTION``), which the engine estimates in flight
        (``EngineConfig.estimate_axial_force``). At 0 (no estimate) the NLP is the uncorrected one.
    plan_thrust_scale : every NLP (all three modes) carries the runtime parameter ``ascent_guidance.THRUST_SCALE``,
        set to the engine's thrust estimate (the axial estimator's joint fit when it runs), in its dynamics, mass
        flow and 4 g row. Why: with the nominal thrust in the NLP a vehicle with 1.8 % more thrust than
        commanded planned 4 g and flew 4.08 g, and one with less planned a burn it could not fly (session 14;
        docs/realtime.md, session 15). False: the NLPs plan with the nominal thrust (the engine's predictions
        still use the estimate).
    thrust_scale_rate_per_s : the NLPs' THRUST_SCALE follows the engine's estimate at most this fast [1/s of
        mission time]; the predictions fly the estimate itself. Why: the first estimate lands at t = 1 s with most of
        the thrust error (1.6 % of a dispersed seed's 1.9 %), and a re-solve warm-started from the nominal-thrust plan
        then needed more than a timed budget; every following re-solve restarted from the same stale plan, and
        the first 16 cycles missed their deadlines (session 17, docs/realtime.md). None: no slew.
    compiled_derivatives : the three NLPs' ∇²L, ∂g/∂x and ∇f run as compiled C (``SolverOptions``; cached on
        disk, the first build compiles for ~2 min). Same iterates, ~2x less CPU per IPOPT iteration in the boost
        re-solves (session 18). Off in this dataclass; :data:`flight.cases.OURS_COAST_GUIDANCE` turns it on.
    q_slack_lift : the re-solves start with the q slack at the least value that meets the relaxed q row at the
        starting point (:func:`~.ascent_guidance.lift_q_slacks`; same optimum, fewer iterations in the q bucket,
        session 19). Off in this dataclass; :data:`flight.cases.OURS_COAST_GUIDANCE` turns it on.
    attitude_hessian_shift : ((phase, w), ...): the boost NLP's warm and recovery IPOPT instances step with
        w added to the Lagrangian Hessian's diagonal at that phase's quaternion controls
        (:meth:`~ps_guidance.solve.Solver.shift_warm_hessian`; the same KKT points, other steps). Why: the long
        q-bucket re-solves start with negative curvature along the near-term segment's attitude, and IPOPT's
        whole-matrix regularisation then crawls (session 22). Empty here and in
        :data:`flight.cases.OURS_COAST_GUIDANCE`; :data:`flight.cases.ATTITUDE_HESSIAN_SHIFT` holds the weights
        flown in session 22 (near 0.1, burns 1 and 2 0.03): in replays they removed the pathological re-solves,
        timed they moved the misses only within the scatter, and the recovery instance, started from a
        one-iteration iterate, crawled with them (274 iterations against 6).
    attitude : the NLPs' attitude controls (:func:`~.ascent_guidance.add_flight_phase`): "quaternion" (Rea's four
        components with the unit and roll rows) or "thrust-direction" (u = body +X, |u|² = 1, the roll from the
        launch plane; the commands are the same quaternions, built from u). Why: R(q)e_x is quadratic in q, and
        the long q-bucket re-solves began with negative curvature on the near segment's quaternions (session
        22); the thrust is linear in u. "quaternion" in this dataclass.
    """

    near_duration: float = 20.0
    near_points: int = 8
    burn1_points: int = 16
    burn1_segments: int = 1
    burn2_points: int = 6
    burn2_duration_weight: float = 1e-7
    drag_free_altitude: float = 250e3
    drag_horizon_s: float = 1500.0
    drag_step_s: float = 4.0
    aero: str = "simplified"
    q_relaxation_weight: float = 1.0
    q_limit_fraction: float = 0.99
    fix_roll: bool = True
    min_thrust_acceleration_g: float = 0.5
    burn2_min_thrust_acceleration_g: float = 0.5
    cutoff_min_altitude: float = 80e3
    ignition_min_altitude: float = 120e3
    near_fraction_cap: float = 0.5
    tf_max: float = 8000.0
    drag_loss_gradient: bool = True
    drag_model_period_s: float = 10.0
    cutoff_change_limit_s: float | None = 0.1
    boost_hold_s: float = 15.0
    apogee_cutoff: bool = True
    cutoff_max_extension_s: float = 3.0
    apogee_cutoff_margin_m: float = 1000.0
    apogee_cutoff_drag_fraction: float = 0.67
    density_scale: float = 1.0
    coast_replan_period_s: float = 10.0
    ignition_hold_s: float = 5.0
    preflight_tf_min: float | None = 1300.0
    warm_mu_init: float = 1e-8
    warm_push: float = 1e-9
    warm_ipopt: tuple = ()
    recovery_mu_init: float | None = 1e-5
    recovery_push: float = 1e-6
    axial_correction: bool = True
    plan_thrust_scale: bool = True
    thrust_scale_rate_per_s: float | None = 0.001
    compiled_derivatives: bool = False
    q_slack_lift: bool = False
    attitude_hessian_shift: tuple = ()
    attitude: str = "quaternion"


# ------------------------------------------------------------------------------------------------------
# The three NLPs
# ------------------------------------------------------------------------------------------------------
MODE_PHASES = {"boost": ("near", "burn1", "burn2"), "coast": ("burn2",), "insertion": ("burn2",)}
DRAG_LOSS = "coast_drag_dv"            # runtime (boost): predicted drag loss after cut-off [m/s]
# runtime (boost): the loss's local model around the previous plan's cut-off (``drag_loss_model``)
DRAG_MODEL = ("coast_drag_h0", "coast_drag_h_scale", "coast_drag_sin_gamma0", "coast_drag_sin_gamma_scale")
COAST_START = tuple(f"coast_start_{n}" for n in ("rx", "ry", "rz", "vx", "vy", "vz"))   # runtime (coast)
COAST_START_TIME = "coast_start_t"


def _radius(r):
    return ca.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)


def _add_kepler_coast(problem: Problem, mission: AscentMission, config: AscentCoastGuidanceConfig, start) -> None:
    """burn 2's first node = the Kepler arc of ΔE from ``start(ev) -> (R0, V0, t0)``, its time of flight; the
    ignition above ``ignition_min_altitude``."""
    planet = mission.vehicle.planet
    mu = planet.mu
    problem.add_static_parameter(COAST_PARAMETER, units="rad", lower=0.0, upper=2.0 * math.pi, scale=1.0, guess=1.0,
                                 description="eccentric-anomaly change over the coast")

    def arc(ev):
        r0, v0, _ = start(ev)
        return kepler_arc(r0, v0, ev.p[COAST_PARAMETER], mu, backend=ca)

    for k, axis in enumerate("xyz"):
        problem.add_boundary_constraint(
            f"coast: r{axis} at ignition = Kepler arc",
            (lambda k, axis: lambda ev: getattr(ev["burn2"].initial, f"r{axis}") - arc(ev)[0][k])(k, axis),
            equals=0.0, scale=planet.radius)
        problem.add_boundary_constraint(
            f"coast: v{axis} at ignition = Kepler arc",
            (lambda k, axis: lambda ev: getattr(ev["burn2"].initial, f"v{axis}") - arc(ev)[1][k])(k, axis),
            equals=0.0, scale=V_UNIT)
    problem.add_boundary_constraint("coast: time of flight on the arc",
                                    lambda ev: ev["burn2"].t0 - start(ev)[2] - arc(ev)[2], equals=0.0, scale=1000.0)
    problem.add_boundary_constraint(
        "coast: ignition above the atmosphere",
        lambda ev: _radius([ev["burn2"].initial.rx, ev["burn2"].initial.ry, ev["burn2"].initial.rz]) - planet.radius,
        lower=float(config.ignition_min_altitude), scale=1e5)


def build_guidance_problem(mission: AscentMission, config: AscentCoastGuidanceConfig, mode: str) -> Problem:
    """The NLP of ``mode`` (module docstring): its phases are :data:`MODE_PHASES` ``[mode]``, the first one
    starting from the (runtime-fixed) measured state."""
    planet = mission.vehicle.planet
    q_max = mission.limits.max_dynamic_pressure * config.q_limit_fraction
    floor = config.min_thrust_acceleration_g * STANDARD_GRAVITY
    names = MODE_PHASES[mode]
    problem = Problem(f"rea_ascent_coast_guidance_{mode}", sense="maximize", objective_units="m_o",
                      objective_scale=0.05, description=f"Rea Ch. 8 ascent re-solved in flight ({mode} mode)")
    if mode == "boost":
        add_air_parameters(problem, axial_correction=config.axial_correction)
    if config.plan_thrust_scale:
        problem.add_runtime_parameter(THRUST_SCALE, 1.0,
                                      description="delivered / commanded thrust (in-flight estimate)")
    guesses = {"near": (0.0, config.near_duration), "burn1": (config.near_duration, 350.0), "burn2": (2000.0, 2010.0)}
    for index, name in enumerate(names):
        t0 = 0.0 if index == 0 else Free(0.0, config.tf_max, guess=guesses[name][0])
        tf = config.near_duration if name == "near" else Free(0.0, config.tf_max, guess=guesses[name][1])
        atmospheric = name != "burn2"
        # the coast NLP's burn 2 starts where the Kepler arc ends (only its mass is fixed, per solve)
        fixed_start = index == 0 and mode != "coast"
        add_flight_phase(problem, name, mission, t0=t0, tf=tf, aero=config.aero, fixed_start=fixed_start,
                         q_max=q_max if atmospheric else None,
                         q_relaxation_weight=config.q_relaxation_weight if atmospheric else 0.0,
                         fix_roll=config.fix_roll, density_scale=config.density_scale,
                         air_parameter=AIR_DENSITY if atmospheric else None,
                         q_factor_parameter=NEAR_Q_FACTOR if name == "near" else None,
                         axial_correction_parameters=(AXIAL_CORRECTION if atmospheric and config.axial_correction
                                                      else None),
                         thrust_scale_parameter=THRUST_SCALE if config.plan_thrust_scale else None,
                         attitude=config.attitude,
                         min_thrust_acceleration=(floor if name != "burn2" else
                                                  config.burn2_min_thrust_acceleration_g * STANDARD_GRAVITY))
        problem.phases[-1].add_monotonic_constraint("m", "decreasing")
    if mode == "boost":
        problem.link("near", "burn1", continuous=list(STATES))
        problem.link("burn1", "burn2", continuous=["m"], time_gap=(0.0, config.tf_max))
        problem.add_runtime_parameter(DRAG_LOSS, 0.0, units="m/s",
                                      description="drag loss predicted between cut-off and the thin air")
        defaults = (100e3, 1e9, 0.0, 1e9)           # scales of 1e9: no dependence (the loss is the constant)
        for name, default in zip(DRAG_MODEL, defaults):
            problem.add_runtime_parameter(name, default, description="local model of the drag loss")

        def cutoff(ev):
            f = ev["burn1"].final
            r, v = (f.rx, f.ry, f.rz), (f.vx, f.vy, f.vz)
            speed, radius = ca.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2), _radius(r)
            # the loss depends on where burn 1 ends: L0 exp(-(h - h0)/H) exp(-(sin γ - s0)/S) (a cut-off lower,
            # or flatter, climbs through more air); with a constant loss the re-plans did not see that and
            # drifted to ever lower cut-offs (320 -> 351 s, loss 1.0 -> 3.9 m/s, -0.5 % final mass)
            h0, h_scale, s0, s_scale = (ev.p[n] for n in DRAG_MODEL)
            sin_gamma = sum(a * b for a, b in zip(r, v)) / (radius * speed)
            loss = ev.p[DRAG_LOSS] * ca.exp(-(radius - planet.radius - h0) / h_scale - (sin_gamma - s0) / s_scale)
            keep = 1.0 - loss / speed
            return r, tuple(keep * c for c in v), ev["burn1"].tf

        _add_kepler_coast(problem, mission, config, cutoff)
        problem.add_boundary_constraint("cut-off altitude", lambda ev: _radius(cutoff(ev)[0]) - planet.radius,
                                        lower=float(config.cutoff_min_altitude), scale=1e5)
        problem.add_boundary_constraint(
            "coast: climbing at cut-off (R.V >= 0)",
            lambda ev: sum(r * v for r, v in zip(*cutoff(ev)[:2])) / (planet.radius * V_UNIT), lower=0.0, scale=1.0)
        problem.add_boundary_constraint(
            "coast: ignition at or before the apogee (E0 + dE <= pi)",
            lambda ev: initial_eccentric_anomaly(*cutoff(ev)[:2], planet.mu, backend=ca) + ev.p[COAST_PARAMETER],
            upper=math.pi, scale=1.0)
    elif mode == "coast":
        for name in COAST_START + (COAST_START_TIME,):
            problem.add_runtime_parameter(name, 0.0, description="start of the Kepler coast (measured, drag-corrected)")

        def start(ev):
            p = [ev.p[n] for n in COAST_START]
            return p[:3], p[3:], ev.p[COAST_START_TIME]

        _add_kepler_coast(problem, mission, config, start)
    add_orbit_insertion(problem, mission, "burn2")
    # burn 2 is so short that its length is a flat direction (a 4 s burn on the 4 g limit and a 22 s one on
    # the thrust floor leave the same mass to 6 digits): coast re-plans wandered along it for ~100
    # iterations each. A tiny price on its length picks the short, near-impulsive burn.
    m0, weight = mission.vehicle.initial_mass, config.burn2_duration_weight
    problem.mayer(lambda ev: ev["burn2"].final.m / m0 - weight * (ev["burn2"].tf - ev["burn2"].t0))
    return problem


def mode_mesh(config: AscentCoastGuidanceConfig, mode: str) -> Mesh:
    points = {"near": (config.near_points, 1), "burn1": (config.burn1_points, config.burn1_segments),
              "burn2": (config.burn2_points, 1)}
    return Mesh(tuple((name, PhaseMesh.uniform(*points[name])) for name in MODE_PHASES[mode]))


# ------------------------------------------------------------------------------------------------------
# The pre-flight plan
# ------------------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def offline_plan(aero: str, tf_min: float | None, density_scale: float = 1.0) -> Solution:
    """The offline burn–glide–Kepler–burn optimum (:mod:`~ps_guidance.problems.rea.ascent_single_stage_coast`,
    20/8/10 points) of the guidance aerodynamics (and its air: ``density_scale``): seeded by Rea's
    single-phase bootstrap, then (``tf_min``) re-solved with t_f ≥ ``tf_min`` into the long-coast basin."""
    from ps_guidance.problems.rea import ascent_single_stage, ascent_single_stage_coast as bcb
    from ps_guidance.problems.rea.guess import cold_start
    single = cold_start(ascent_single_stage, 20, setup_kwargs={"aero": aero}).solution
    air = {} if density_scale == 1.0 else {"density_scale": float(density_scale)}
    plan = bcb.cold_start(None, plan=single, setup_kwargs={"aero": aero, **air}).solution
    if tf_min is not None:
        long, _ = bcb.solve_on_mesh(plan, bcb.DEFAULT_POINTS, 1, aero=aero, min_final_time_s=float(tf_min),
                                    setup_kwargs=air)
        if long.success:
            plan = long
    if not plan.success:
        raise RuntimeError(f"offline burn-coast-burn plan failed: {plan.summary()}")
    return plan


# ------------------------------------------------------------------------------------------------------
# The adapter
# ------------------------------------------------------------------------------------------------------
class AscentCoastGuidanceProblem(AscentFlightAdapter):
    """The engine's adapter for burn–coast–burn guidance (module docstring)."""

    def __init__(self, mission: AscentMission, config: AscentCoastGuidanceConfig = AscentCoastGuidanceConfig(), *,
                 warm_options: WarmStartOptions | None = None, solver_options: SolverOptions | None = None,
                 preflight: Solution | None = None):
        super().__init__(mission, config.aero, config.q_limit_fraction, config.density_scale, config.attitude)
        self.config = config
        self.axial_correction = config.axial_correction
        self.relaxed = config.q_relaxation_weight > 0.0
        if warm_options is None:
            warm_options = WarmStartOptions(early_exit=True, mu_init=config.warm_mu_init, push=config.warm_push,
                                            ipopt=dict(config.warm_ipopt))
        # coast and insertion re-plans are rare and small: converged, not early-exit (an "acceptable" stop,
        # re-plan after re-plan, walked the insertion into a worse local optimum)
        converged = WarmStartOptions(early_exit=False, mu_init=config.warm_mu_init, push=config.warm_push, tol=1e-8,
                                     ipopt=dict(config.warm_ipopt))
        self.problems = {mode: build_guidance_problem(mission, config, mode) for mode in MODES}
        if config.compiled_derivatives:
            solver_options = replace(solver_options or SolverOptions(), compiled_derivatives=True)
        self.solvers = {mode: Solver(transcribe(self.problems[mode], mode_mesh(config, mode), TranscriptionOptions()),
                                     solver_options, warm_options if mode == "boost" else converged,
                                     recovery_options(config) if mode == "boost" else None)
                        for mode in MODES}
        if config.q_slack_lift:
            for solver in self.solvers.values():
                lift_q_slacks(solver)
        if config.attitude_hessian_shift:
            self.solvers["boost"].shift_warm_hessian({(phase, q): float(weight)
                                                      for phase, weight in config.attitude_hessian_shift
                                                      for q in self.attitude_controls})
        self.mode = "boost"
        self._preflight = preflight
        self._last_coast_solve: float | None = None
        self._start: np.ndarray | None = None            # Kepler start (R, V) of the coast solve being set up
        self._commanded_attitude = None                  # engine.command_at: a coast plan starts from it
        self.last_drag_loss_m_s = 0.0
        self.engine_off_time: float | None = None         # burn 1's cut-off moved by the apogee cut-off
        self._apogee_target: tuple | None = None          # (plan id, drag loss, apogee radius aimed at): held plan
        self.apogee_cutoff_margin_flown_m: float | None = None   # the margin of the last apogee cut-off aim
        self._drag_model: tuple | None = None             # (time, drag-loss model) last fitted
        self._bootstrap_pending = False
        self._planned_thrust = (None, 1.0)               # (mission time, THRUST_SCALE) of the last configure
        self.name = "rea_ascent_coast_guidance"

    # -- the thrust the NLPs plan with ---------------------------------------------------------------------
    @property
    def planned_thrust_scale(self) -> float | None:
        return self._planned_thrust[1] if self.config.plan_thrust_scale else None

    def update_planned_thrust_scale(self, t0: float, *, first: bool = False) -> float:
        """Move the NLPs' thrust scale toward the engine's estimate by at most ``thrust_scale_rate_per_s``
        times the mission time since the last call (each :meth:`configure`; config docstring: why); a cold
        start (``first``) takes the estimate itself. Returns the new value."""
        target, rate = self.thrust_model_scale, self.config.thrust_scale_rate_per_s
        last_time, planned = self._planned_thrust
        if first or last_time is None or rate is None:
            planned = target                         # a cold start has no previous plan to stay near
        else:
            step = rate * max(t0 - last_time, 0.0)
            planned = float(np.clip(target, planned - step, planned + step))
        self._planned_thrust = (t0, planned)
        return planned

    # -- mode -----------------------------------------------------------------------------------------
    @property
    def solver(self) -> Solver:
        return self.solvers[self.mode]

    @property
    def phase_names(self) -> tuple[str, ...]:
        return MODE_PHASES[self.mode]

    def _mode_at(self, t: float, previous: Solution | None) -> str:
        """The mode of a solve starting at ``t`` after ``previous`` (modes only move forward)."""
        mode = self.mode
        if previous is None:
            return mode
        if mode == "boost" and t >= self._burn1_end(previous):
            mode = "coast"
        if mode == "coast" and t >= previous.phase("burn2").t0:
            mode = "insertion"
        return mode

    def bind_commands(self, command_at) -> None:
        self._commanded_attitude = command_at

    def _burn1_end(self, previous: Solution) -> float:
        """When burn 1 ends: the plan's cut-off, or where the apogee cut-off moved it."""
        return self.engine_off_time if self.engine_off_time is not None else previous.phase("burn1").tf

    def hold_reason(self, t_start: float, previous: Solution) -> str | None:
        mode = self._mode_at(t_start, previous)
        if mode == "boost":
            cutoff = self._burn1_end(previous)
            if cutoff - t_start < self.config.boost_hold_s:
                how = "apogee cut-off" if self.engine_off_time is not None else "planned cut-off"
                return f"flying burn 1 to its {how} at {cutoff:.2f} s"
        elif mode == "coast":
            ignition = previous.phase("burn2").t0
            if ignition - t_start < self.config.ignition_hold_s:
                return f"flying the coast to its planned ignition at {ignition:.2f} s"
            if self._last_coast_solve is not None and t_start - self._last_coast_solve < self.config.coast_replan_period_s:
                return "coasting: between coast re-plans"
        return None

    def refine_held_plan(self, state, plan, engine):
        """The boost hold's apogee cut-off (``config.apogee_cutoff``): from the measured ``state``, fly the
        guidance model on the held plan, its burn extended by up to ``cutoff_max_extension_s``, to where the
        drag-corrected apogee reaches the one the plan predicted at its own cut-off (same drag loss, computed
        once per plan); the plan's coast then starts there (``ActivePlan.with_engine_off``)."""
        if not self.config.apogee_cutoff or self.mode != "boost":
            return None
        solution = plan.solution
        if "burn1" not in {p.name for p in solution.phases}:
            return None
        planned = float(solution.phase("burn1").tf)
        latest = planned + self.config.cutoff_max_extension_s
        if state.time >= latest:
            return None
        mu = self.mission.vehicle.planet.mu
        if self._apogee_target is None or self._apogee_target[0] != plan.snapshot.plan_id:
            x_plan = np.array([solution.phase("burn1").final()[n] for n in STATES])
            loss = self.drag_loss(x_plan)
            planned_apogee = orbital_elements(*self._arc_start(x_plan, loss), mu).apogee_radius
            # the apogee the drag after cut-off is predicted to take away: its error grows with it
            drop = orbital_elements(*self._arc_start(x_plan, 0.0), mu).apogee_radius - planned_apogee
            margin = max(self.config.apogee_cutoff_margin_m, self.config.apogee_cutoff_drag_fraction * drop)
            self._apogee_target = (plan.snapshot.plan_id, loss, planned_apogee + margin)
            self.apogee_cutoff_margin_flown_m = margin
        _, loss, target = self._apogee_target
        try:
            extended = plan.with_engine_off(planned, latest)
        except ValueError:                       # no coast found at the cut-off (coast detection off)
            return None

        def apogee_reached(t, x):
            return orbital_elements(*self._arc_start(x, loss), mu).apogee_radius - target

        self.engine_off_time = engine.first_crossing(state, extended, apogee_reached, latest,
                                                     default=planned, switches=engine_switches(extended))
        return plan.with_engine_off(planned, self.engine_off_time)

    # -- drag after cut-off ---------------------------------------------------------------------------
    def drag_loss(self, x: np.ndarray) -> float:
        """Speed the guidance model loses to drag from state ``x`` (R, V, m; engine off, nose on the
        air-relative velocity) until it is above ``drag_free_altitude`` and climbing, at most
        ``drag_horizon_s`` [m/s]. The Kepler arc starts with this much less speed: the loss happens near the
        arc's perigee, where an impulsive loss is the first-order model of it."""
        planet, cfg = self.mission.vehicle.planet, self.config
        mu, omega, mass, radius_e = planet.mu, planet.rotation_rate, float(x[6]), planet.radius
        area = self._aero.reference_area
        air = self._atmosphere.density_and_speed_of_sound_scalar
        # plain floats, not 3-vectors: ~70 steps per call and up to three calls per re-plan; numpy's
        # per-call overhead on 3-element arrays made this 2.9 ms, floats make it ~0.5 ms (bench_realtime)
        axial_constant = None if getattr(self._aero, "uses_mach", True) else \
            float(np.ravel(self._aero.body_coefficients(1.0, 0.0, 0.0, 0.0))[0])

        def accelerations(rx, ry, rz, vx, vy, vz):
            radius = math.sqrt(rx * rx + ry * ry + rz * rz)
            gravity = -mu / (radius * radius * radius)
            ux, uy, uz = vx + omega * ry, vy - omega * rx, vz          # air-relative velocity
            speed = math.sqrt(ux * ux + uy * uy + uz * uz)
            density, sound = air(max(radius - radius_e, 0.0))
            axial = axial_constant if axial_constant is not None else \
                float(np.ravel(self._aero.body_coefficients(speed, 0.0, 0.0, speed / sound))[0])
            k = 0.5 * density * speed * area * axial / mass       # drag = k * (air-relative velocity), k <= 0
            return (gravity * rx + k * ux, gravity * ry + k * uy, gravity * rz + k * uz), -k * speed

        rx, ry, rz, vx, vy, vz = (float(c) for c in x[:6])
        loss = elapsed = 0.0
        while elapsed < cfg.drag_horizon_s:
            altitude = math.sqrt(rx * rx + ry * ry + rz * rz) - radius_e
            if altitude > cfg.drag_free_altitude and rx * vx + ry * vy + rz * vz > 0.0:
                break
            # Heun: the drag varies slowly; 5x the step once the air is thinner than at the cut-off by e^-10
            h = cfg.drag_step_s * (5.0 if altitude > 150e3 else 1.0)
            elapsed += h
            (ax, ay, az), d1 = accelerations(rx, ry, rz, vx, vy, vz)
            r2x, r2y, r2z, v2x, v2y, v2z = rx + h * vx, ry + h * vy, rz + h * vz, vx + h * ax, vy + h * ay, vz + h * az
            (bx, by, bz), d2 = accelerations(r2x, r2y, r2z, v2x, v2y, v2z)
            rx, ry, rz = rx + 0.5 * h * (vx + v2x), ry + 0.5 * h * (vy + v2y), rz + 0.5 * h * (vz + v2z)
            vx, vy, vz = vx + 0.5 * h * (ax + bx), vy + 0.5 * h * (ay + by), vz + 0.5 * h * (az + bz)
            loss += 0.5 * h * (d1 + d2)
        return loss

    def _drag_model_at(self, t0: float, x_cut: np.ndarray) -> dict[str, float]:
        """The boost NLP's drag-loss parameters for a re-plan at ``t0`` around cut-off ``x_cut``: the loss
        every time (one :meth:`drag_loss` call), its scales (two more calls) only every
        ``drag_model_period_s`` or when the cut-off altitude moved by more than 1 km (they vary slowly)."""
        cfg = self.config
        if not cfg.drag_loss_gradient:
            return {DRAG_LOSS: self.drag_loss(x_cut)}
        planet = self.mission.vehicle.planet
        altitude = float(np.linalg.norm(x_cut[:3])) - planet.radius
        cached = self._drag_model
        if (cached is None or t0 - cached[0] >= cfg.drag_model_period_s or t0 < cached[0]
                or abs(altitude - cached[1][DRAG_MODEL[0]]) > 1e3):
            self._drag_model = (t0, self.drag_loss_model(x_cut))
            return dict(self._drag_model[1])
        r, v = np.asarray(x_cut[:3], dtype=float), np.asarray(x_cut[3:6], dtype=float)
        sin_gamma = float(r @ v) / (float(np.linalg.norm(r)) * float(np.linalg.norm(v)))
        return {**cached[1], DRAG_LOSS: self.drag_loss(x_cut), DRAG_MODEL[0]: altitude, DRAG_MODEL[2]: sin_gamma}

    def drag_loss_model(self, x: np.ndarray) -> dict[str, float]:
        """The boost NLP's local drag-loss model at the cut-off state ``x`` (runtime parameters
        :data:`DRAG_LOSS` and :data:`DRAG_MODEL`): the loss there, and its e-folding scales in altitude and
        in sin γ from one finite difference each (+1 km radially; the velocity turned 0.2° up). Three
        :meth:`drag_loss` calls (~0.3 ms each). A difference that does not decrease the loss (it always does
        in the air) leaves that scale at 1e9 (no dependence)."""
        planet = self.mission.vehicle.planet
        x = np.asarray(x, dtype=float)
        r, v = x[:3], x[3:6]
        radius, speed = float(np.linalg.norm(r)), float(np.linalg.norm(v))
        up = r / radius
        sin_gamma = float(r @ v) / (radius * speed)
        loss = self.drag_loss(x)
        model = {DRAG_LOSS: loss, DRAG_MODEL[0]: radius - planet.radius, DRAG_MODEL[1]: 1e9,
                 DRAG_MODEL[2]: sin_gamma, DRAG_MODEL[3]: 1e9}
        if loss <= 1e-9:
            return model
        higher = x.copy()
        higher[:3] = r + 1e3 * up
        loss_h = self.drag_loss(higher)
        if 0.0 < loss_h < loss:
            model[DRAG_MODEL[1]] = 1e3 / math.log(loss / loss_h)
        horizontal = v - (v @ up) * up
        horizontal /= float(np.linalg.norm(horizontal))
        gamma = math.asin(max(-1.0, min(1.0, sin_gamma))) + math.radians(0.2)
        steeper = x.copy()
        steeper[3:6] = speed * (math.cos(gamma) * horizontal + math.sin(gamma) * up)
        loss_g = self.drag_loss(steeper)
        if 0.0 < loss_g < loss:
            model[DRAG_MODEL[3]] = (math.sin(gamma) - sin_gamma) / math.log(loss / loss_g)
        return model

    # -- set-up ---------------------------------------------------------------------------------------
    def _names(self) -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
        layouts = self.solver.transcribed.layouts
        return {n: (tuple(layouts[n].state_names), tuple(layouts[n].control_names)) for n in self.phase_names}

    def _cutoff_state(self, phase_guess) -> np.ndarray:
        return np.array([phase_guess.states[n][-1] for n in STATES])

    def _arc_start(self, x: np.ndarray, loss: float) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(x[3:6], dtype=float)
        return np.asarray(x[:3], dtype=float), v * (1.0 - loss / float(np.linalg.norm(v)))

    def initial_guess(self):
        """The pre-flight plan's guess. Before :meth:`configure` (first=True): :func:`offline_plan` on the boost
        mesh (primal only; ΔE of the arc from its burn-1 cut-off to its ignition). After it: that guess solved
        with the drag loss held at 0 — the offline plan's ignition point lies on the drag-free arc, and the
        cold solve from it with the ~3 m/s loss took 789 iterations, against 60 + a short warm finish."""
        if self._bootstrap_pending:
            self._bootstrap_pending = False
            loss = self.last_drag_loss_m_s
            self.solver.set_parameter(DRAG_LOSS, 0.0)
            drag_free = self.solver.solve(self._offline_guess(), warm=False, max_iter=3000, costates=False)
            self.solver.set_parameter(DRAG_LOSS, loss)
            if drag_free.success:
                return drag_free
        return self._offline_guess()

    def _offline_guess(self) -> Guess:
        plan = self._preflight if self._preflight is not None else offline_plan(
            self.config.aero, self.config.preflight_tf_min, self.config.density_scale)
        cutoff, ignition, tf = plan.phase("burn1").tf, plan.phase("burn2").t0, plan.phase("burn2").tf
        near_end = min(self.config.near_duration, self.config.near_fraction_cap * cutoff)
        times = {"near": (0.0, near_end), "burn1": (near_end, cutoff), "burn2": (ignition, tf)}
        # the offline plan flies quaternions: read them, then convert (attitude_guess)
        names = {n: (st, tuple(c for c in co if c not in self.attitude_controls) + QUATERNION)
                 for n, (st, co) in self._names().items()}
        guess = shifted_guess(plan, self.solver.transcribed.mesh, times, names)
        phases = {name: PhaseGuess(pg.t0, pg.tf, pg.states, self.attitude_guess(pg.controls), None)
                  for name, pg in guess.phases.items()}
        x = self._cutoff_state(phases["burn1"])
        r, v = self._arc_start(x, self.drag_loss(x))
        delta_e = eccentric_anomaly_change(r, v, ignition - cutoff, self.mission.vehicle.planet.mu)
        return Guess(self.solver.transcribed.mesh, phases, {COAST_PARAMETER: delta_e}, None)

    def configure(self, t0: float, states: Mapping[str, float], previous: Solution | None, *,
                  first: bool = False) -> dict[str, tuple[float, float]]:
        self.mode = "boost" if first else self._mode_at(t0, previous)
        solver, cfg = self.solver, self.config
        self.update_planned_thrust_scale(t0, first=first)
        self.apply_estimates(solver)
        reference = previous if previous is not None and not first else self._offline_guess()
        self._bootstrap_pending = bool(first)
        by_name = {name: pg for name, pg in reference.phases.items()} if isinstance(reference, Guess) else \
            {p.name: p for p in reference.phases}
        ignition, tf = float(by_name["burn2"].t0), float(by_name["burn2"].tf)
        if self.mode == "boost":
            self.engine_off_time = None          # a new boost plan: its own cut-off until its hold refines it
            burn1 = by_name["burn1"]
            cutoff = float(burn1.tf)
            x_cut = (self._cutoff_state(burn1) if isinstance(reference, Guess)
                     else np.array([burn1.final()[n] for n in STATES]))
            model = self._drag_model_at(t0, x_cut)
            for name, value in model.items():
                solver.set_parameter(name, value)
            self.last_drag_loss_m_s = model[DRAG_LOSS]
            near_end = t0 + min(cfg.near_duration, cfg.near_fraction_cap * max(cutoff - t0, 0.0))
            cutoff = max(cutoff, near_end + 0.5)
            solver.fix_initial_state("near", states)
            solver.set_time("near", t0=t0, tf=near_end)
            lower, upper = near_end + 0.5, cfg.tf_max
            if cfg.cutoff_change_limit_s is not None and not first:
                lower = max(lower, cutoff - cfg.cutoff_change_limit_s)
                upper = min(upper, max(cutoff + cfg.cutoff_change_limit_s, lower + 1e-3))
            solver.set_time("burn1", t0=(0.0, cfg.tf_max), tf=(lower, upper))
            tf_low = cfg.preflight_tf_min if first and cfg.preflight_tf_min is not None else near_end + 1.0
            solver.set_time("burn2", t0=(0.0, cfg.tf_max), tf=(tf_low, cfg.tf_max))
            self.bound_first_controls(solver, "near", first)
            return {"near": (t0, near_end), "burn1": (near_end, cutoff), "burn2": (max(ignition, cutoff), tf)}
        if self.mode == "coast":
            x = np.array([states[n] for n in STATES])
            self.last_drag_loss_m_s = self.drag_loss(x)
            r0, v0 = self._arc_start(x, self.last_drag_loss_m_s)
            self._start = np.concatenate([r0, v0])
            for name, value in zip(COAST_START, self._start):
                solver.set_parameter(name, float(value))
            solver.set_parameter(COAST_START_TIME, float(t0))
            solver.set_state_bounds("burn2", "m", states["m"], states["m"], where="initial")
            e0 = float(initial_eccentric_anomaly(r0, v0, self.mission.vehicle.planet.mu))
            solver.set_static_parameter_bounds(COAST_PARAMETER, 0.0, max(math.pi - e0, 0.0))
            solver.set_time("burn2", t0=(t0, cfg.tf_max), tf=(t0 + 0.1, cfg.tf_max))
            self._last_coast_solve = t0
            return {"burn2": (max(ignition, t0 + 0.05), max(tf, ignition + 0.1))}
        solver.fix_initial_state("burn2", states)
        solver.set_time("burn2", t0=t0, tf=(t0 + 0.05, cfg.tf_max))
        return {"burn2": (t0, max(tf, t0 + 0.1))}

    def warm_guess(self, previous: Solution, times: Mapping[str, tuple[float, float]]) -> Guess:
        if self.mode == "coast" and previous.nlp.layout_key == self.solver.transcribed.layout_key:
            # coast after coast: the same NLP, and the plan has not moved (only the arc's start has, along the
            # arc): its raw primal-dual vectors are the best warm start (10 iterations where a shifted guess
            # took 40-100)
            return previous
        guess = self.shifted(previous, times, self._names())
        if self.mode != "coast":
            return guess
        t_start = float(self.solver.parameter_values[self.solver.transcribed.runtime_index[COAST_START_TIME]])
        delta_e = eccentric_anomaly_change(self._start[:3], self._start[3:], max(times["burn2"][0] - t_start, 0.0),
                                           self.mission.vehicle.planet.mu)
        # primal only (the cold instance): the shifted duals cost 70-100 iterations per coast re-plan against
        # 10-15 from the primal alone (measured on ours-IV; the arc start moves between re-plans and the
        # Kepler rows' multipliers do not carry over)
        phases = {n: PhaseGuess(pg.t0, pg.tf, pg.states, pg.controls, None) for n, pg in guess.phases.items()}
        return Guess(guess.mesh, phases, {COAST_PARAMETER: delta_e}, None)

    def relaxation(self, solution: Solution) -> float:
        slacks = [float(np.max(p.controls[SLACK])) for p in solution.phases if SLACK in p.controls]
        return max(slacks, default=0.0) / self.q_max if self.relaxed else 0.0

    # -- commands -------------------------------------------------------------------------------------
    @staticmethod
    def _coast_start(solution: Solution) -> float | None:
        """Start of a coast plan (its Kepler arc begins at the measured state), None for the other modes."""
        value = (solution.runtime_parameters or {}).get(COAST_START_TIME)
        return None if value is None else float(value)

    def node_commands(self, solution: Solution):
        times, thrust, quats = super().node_commands(solution)
        start = self._coast_start(solution)
        if start is not None and start < times[0] - 1e-6:
            # the plan begins with the coast: zero thrust, the attitude slewing from the one commanded at its
            # start (no jump) to the ignition attitude
            q0 = quats[0] if self._commanded_attitude is None else np.asarray(
                self._commanded_attitude(start).attitude, dtype=float)
            q0 = q0 if float(q0 @ quats[0]) >= 0.0 else -q0
            times, thrust, quats = np.r_[start, times], np.r_[0.0, thrust], np.vstack([q0, quats])
        return times, thrust, quats

    def thrust_interpolant(self, solution: Solution):
        return PiecewiseLglInterpolant(solution, "T", start=self._coast_start(solution))


__all__ = ["AscentCoastGuidanceConfig", "AscentCoastGuidanceProblem", "COAST_PARAMETER", "MODES", "MODE_PHASES",
           "build_guidance_problem", "mode_mesh", "offline_plan"]
