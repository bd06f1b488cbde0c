"""The 3-D launch guidance problem the engine re-solves: Rea's Ch. 8 single-stage ascent, built for flight.

Same physics and constraints as :mod:`ps_guidance.problems.rea.ascent_single_stage` (Rea Chs. 6–8: rotating
Earth, co-rotating US 1976 atmosphere, simplified or smooth tabular aerodynamics, q ≤ 15 kPa, |a| ≤ 4 g,
|q|² = 1, mass monotonicity, circular 400 km / 28° burnout, maximise m_f/m_o), composed from the same
model functions, plus what a re-solving guidance loop needs and the thesis builder does not offer:

* **Near-term node concentration** (Rea §8.5.2 idea 6): phase ``near`` covers the next ``near_duration``
  seconds with ``near_points`` LGL points, phase ``far`` the rest of the time-to-go with ``far_points``
  (optionally in segments); states are linked across the knot, controls may differ. The near phase keeps
  its length in seconds as the horizon shrinks (a mesh fraction would not), until it is capped at half the
  time-to-go near insertion. ``near_duration=None`` gives Rea's single 20-node phase.
* **Exact-penalty relaxation of q** (Rea lesson 2): every node has a slack control s ≥ 0 with
  q − s ≤ q_max and the objective pays ∫ w s/q_max dt. An L1 penalty is *exact*: for w above the q
  multiplier (w = 1 m_o per kPa·s-fraction, against multipliers of order 1e-3 here) the optimum has s = 0
  whenever the problem without slack is feasible, and when the current state already violates q the solve
  returns the least-violating plan instead of failing. The engine reports INFEASIBLE_RELAXED when s > 0.
* **Runtime initial state and time**: the first node is fixed by bounds (``solver.fix_initial_state``),
  the phase times by ``solver.set_time`` — nothing is rebuilt between cycles.
* Lift-off controls fixed (T_max, App. D attitude: Rea eq. 6.51) for the pre-flight solve only; re-solves
  leave the first control free (guidance assumes the commanded attitude is achieved at once, Rea Ch. 6).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from ps_guidance.models import (STANDARD_GRAVITY, AxialCorrectedAerodynamics, DensityScaledAtmosphere, MachBasis, UsStandardAtmosphere1976,
                                body_to_inertial_components, launch_initial_state, quaternion_norm_squared,
                                quaternions_from_thrust_directions, sensed_acceleration_squared,
                                thrust_direction_axes, truth_dynamics)
from ps_guidance.models.attitude import multiply, normalize, rotate
from ps_guidance.models.vehicles import AscentMission
from ps_guidance.ocp import Free, Phase, Problem
from ps_guidance.problems.rea.ascent_model import (V_UNIT, NlpExtras, add_orbit_insertion, add_roll_constraint,
                                                   aero_model, apply_extras, ascent_flight_quantities, ascent_rates,
                                                   orbit_plane_axes, smooth_atmosphere)
from ps_guidance.solve import Guess, Solution, Solver, SolverOptions, WarmStartOptions
from ps_guidance.transcription import Mesh, PhaseMesh, TranscriptionOptions, transcribe

from .attitude_interp import sign_continuous
from .horizon import GuidanceProblem, shifted_guess
from .types import MeasuredState

STATES = ("rx", "ry", "rz", "vx", "vy", "vz", "m")
COMMAND_CONTROLS = ("T", "qx", "qy", "qz", "qw")
THRUST_DIRECTION = ("ux", "uy", "uz")
"""The attitude controls of ``attitude="thrust-direction"`` NLPs: the unit thrust direction (body +X) in inertial
components; the body frame and the commanded quaternion follow from it and the launch plane
(:func:`~ps_guidance.models.thrust_direction_axes`)."""
ATTITUDES = ("quaternion", "thrust-direction")


def _checked_attitude(attitude: str) -> str:
    if attitude not in ATTITUDES:
        raise ValueError(f"attitude must be one of {ATTITUDES}, not {attitude!r}")
    return attitude
SLACK = "q_slack"
RELAXED_Q_ROW = "max dynamic pressure (relaxed by the slack)"
AIR_DENSITY = "air_density_scale"
"""Runtime parameter of the guidance NLPs: the air flown in, as a multiple of the planned density (the engine's
air-data estimate; 1 when the vehicle has no air data)."""
NEAR_Q_FACTOR = "near_q_factor"
"""Runtime parameter: the wind's present effect on q, (V_air / |V − Ω×R|)², applied to the q limit of the near
phase only (the wind a few km higher is unknown; 1 without air data)."""
AXIAL_BASIS = MachBasis()
"""The Mach basis of the in-flight axial-force correction δC_A(M) (:class:`~ps_guidance.models.MachBasis`)."""
AXIAL_CORRECTION = tuple(f"axial_correction_{k}" for k in range(AXIAL_BASIS.size))
"""Runtime parameters of the guidance NLPs: the coefficients c_k of δC_A(M) = Σ c_k φ_k(M), the engine's estimate
of what the guidance's axial force coefficient misses (:class:`~.estimation.AxialForceEstimator`; 0 before any
sample)."""
THRUST_SCALE = "thrust_scale"
"""Runtime parameter of the burn–coast–burn NLPs: delivered / commanded thrust, the engine's in-flight estimate
(the joint fit of :class:`~.estimation.AxialForceEstimator`; 1 before any sample). The NLP's dynamics, mass flow
and sensed-acceleration row fly s·T while T stays the commanded thrust, bounded by T_max."""


class _DeliveredThrust:
    """A phase's control namespace with ``T`` replaced by the delivered thrust s·T (the rest passed through)."""

    __slots__ = ("_controls", "T")

    def __init__(self, controls, scale):
        self._controls, self.T = controls, scale * controls.T

    def __getattr__(self, name):
        return getattr(self._controls, name)


@dataclass(frozen=True)
class AscentGuidanceConfig:
    """Mesh and model of the guidance NLP.

    near_duration : s covered by the dense near-term phase (None: one phase, Rea's set-up).
    near_points : LGL points of the near phase.
    far_points, far_segments : LGL points per segment and segments of the rest of the horizon.
    aero : guidance aerodynamics, "simplified" (Rea: all Cases) or "tabular".
    q_relaxation_weight : w of the exact penalty ∫ w s/q_max dt [m_o per s]; 0 disables the slack.
    near_fraction_cap : the near phase never exceeds this fraction of the time-to-go.
    tf_max : upper bound on the insertion time [s].
    q_limit_fraction : the planner's q limit as a fraction of the vehicle's (a margin for the tracking
        error between re-plans; Rea planned to the limit itself).
    tf_rate_limit : on re-solves the insertion time may move by at most this many seconds per second of
        mission time since the previous plan (None: free). Why: with burn-coast-burn optima whose value
        keeps improving as the coast lengthens, every converged re-solve can postpone the second burn a
        little; unbounded, insertion then recedes as fast as time passes and never comes (seen over DDS:
        1500 s of coast, no cutoff). A limit below 1 guarantees the time-to-go shrinks.
    fix_roll : one equality per node, n·Z_body = 0 (body +Z in the launch plane, n its normal), as
        ``problems.rea._ascent3d.setup_ascent(fix_roll=True)``: the roll about the thrust axis is a flat
        direction of the NLP (near-axisymmetric aerodynamics) that costs IPOPT tens of regularised
        iterations; the lift-off attitude (Z east) satisfies the row, and the pointing of body +X is free.
    coast_attitude_weight : w of ∫ w (1 − T/T_max) |X_body − V/|V||² dt [m_o per s]: in a coast (T = 0)
        the whole attitude is a flat direction (the engine slews between burnout and ignition attitudes
        anyway); this makes it a prograde hold and the Hessian regular there; 0 disables it.
    warm_mu_init, warm_push, warm_ipopt : the re-solves' IPOPT instance, ``WarmStartOptions.real_time()``
        (early exit: tol 1e-6, acceptable_tol 1e-4, acceptable_iter 1) with this initial barrier, warm-start
        push/frac and extra IPOPT options ((name, value) pairs, e.g. ``(("acceptable_tol", 1e-3),)``).
    recovery_mu_init, recovery_push : the re-solve after a failed one runs at this initial barrier and push
        (:func:`recovery_options`; None: no recovery instance).
    preflight_tf_min : seed the pre-flight plan in the long-coast basin: after Rea's bootstrap (short-coast
        optimum, t_f ≈ 960 s) re-solve the thesis problem with t_f ≥ this bound, continued from it. The
        problem has several local optima (docs/rea_problems.md); with t_f ≥ 1300 s the solve ends at an
        interior t_f ≈ 1445 s (tabular) with 2.3 % more final mass, and the closed loop then stays in that
        basin (``tf_rate_limit``); the pre-flight guidance solve keeps the same bound (re-solves do not).
        None: Rea's short-coast seed.
    compiled_derivatives : the NLP's ∇²L, ∂g/∂x and ∇f run as compiled C (``SolverOptions``; cached on disk, the
        first build compiles). Same iterates, less CPU per IPOPT iteration (session 18). Off by default.
    q_slack_lift : every re-solve starts with the q slack at the least value that meets the relaxed q row
        at the starting point (:func:`lift_q_slacks`). The optimum does not change, only where IPOPT starts.
        Off by default.
    """

    near_duration: float | None = 20.0
    near_points: int = 8
    far_points: int = 20
    far_segments: int = 1
    aero: str = "simplified"
    q_relaxation_weight: float = 1.0
    near_fraction_cap: float = 0.5
    tf_max: float = 3000.0
    q_limit_fraction: float = 1.0
    tf_rate_limit: float | None = 0.5
    fix_roll: bool = False
    coast_attitude_weight: float = 0.0
    warm_mu_init: float = 1e-7
    warm_push: float = 1e-9
    warm_ipopt: tuple = ()
    preflight_tf_min: float | None = None
    recovery_mu_init: float | None = None
    recovery_push: float = 1e-6
    compiled_derivatives: bool = False
    q_slack_lift: bool = False



def lift_q_slacks(solver: Solver) -> None:
    """Every solve of ``solver`` starts with the q slack of each relaxed phase at the least value that meets the
    relaxed q row (:data:`RELAXED_Q_ROW`) at the starting point (``Solver.add_slack_lift``).

    Why (session 19): the hard q-bucket re-solves follow a rise of the wind factor. The plan rode the limit, so
    the pinned first node and its neighbours now exceed it, and the warm start carries a slack of zero. Replayed
    from the same starts, untimed, over 40-100 s of two dispersed timed flights (162 re-solves), the lift cut
    the mean iterations from 19.4 to 16.2 and the 90th percentile from 39 to 30. The objectives agreed to 1e-6."""
    for name, layout in solver.transcribed.layouts.items():
        if RELAXED_Q_ROW in layout.path_names and SLACK in layout.control_names:
            solver.add_slack_lift(name, RELAXED_Q_ROW, SLACK)

def recovery_options(config) -> WarmStartOptions | None:
    """The warm instance of the re-solve after a failed one (``recovery_mu_init``; None: no such instance):
    the same early exit at a higher initial barrier. Why: at the low barrier the flights need (1e-8), a
    re-solve from a state the plans did not foresee (Case IV's q bucket) can need 30-80 iterations, and the
    next one, warm-started from an older plan, is harder still; misses came in runs of 2-4. At 1e-5 the same
    re-solves take 5-10 iterations, and one cycle's plan with the thrust a little off its bound costs little."""
    if config.recovery_mu_init is None:
        return None
    return WarmStartOptions(early_exit=True, mu_init=config.recovery_mu_init, push=config.recovery_push,
                            ipopt=dict(config.warm_ipopt))


REA_GUIDANCE = AscentGuidanceConfig(near_duration=None, far_points=20, tf_rate_limit=None)
"""Rea Ch. 8: one phase of 20 LGL points, simplified aerodynamics (plus our q slack, Rea's "relax the
constraint when necessary")."""


def add_flight_phase(problem: Problem, name: str, mission: AscentMission, *, t0, tf, aero: str,
                     fixed_start: bool, q_max: float | None, q_relaxation_weight: float = 0.0,
                     fix_roll: bool = False, coast_attitude_weight: float = 0.0,
                     min_thrust_acceleration: float = 0.0, max_thrust_acceleration: float | None = None,
                     density_scale: float = 1.0, air_parameter: str | None = None,
                     q_factor_parameter: str | None = None,
                     axial_correction_parameters: tuple[str, ...] | None = None,
                     thrust_scale_parameter: str | None = None, attitude: str = "quaternion") -> Phase:
    """One LGL phase of the guidance NLP: R, V, m; T and the quaternion (plus the q slack when
    ``q_relaxation_weight`` > 0); the Ch. 6 dynamics; |q|² = 1, |a| ≤ 4 g, q ≤ ``q_max`` (None: no q row, a
    vacuum burn); ``fixed_start``: the first node's default values are the lift-off state (the engine fixes
    it per solve); ``min_thrust_acceleration`` [m/s²]: a floor T ≥ a·m (a burn phase cannot hide a coast);
    ``max_thrust_acceleration`` [m/s²]: T ≤ a·m (a glide: the engine trickles, the LGL residual a phase
    without a free control would lack; see :mod:`~ps_guidance.problems.rea.ascent_single_stage_coast`);
    ``density_scale``: the planner's air is the US 1976 density times this (a day-of-launch atmosphere);
    ``air_parameter``: and times this runtime parameter of ``problem`` (the in-flight air-data estimate);
    ``q_factor_parameter``: the q row's q is multiplied by this runtime parameter (the wind's present effect);
    ``axial_correction_parameters``: the axial force coefficient is raised by δC_A(M) = Σ p[name_k] φ_k(M)
    (:data:`AXIAL_BASIS`; the in-flight aerodynamic estimate); ``thrust_scale_parameter``: the engine delivers
    p[name] × the commanded thrust (dynamics, mass flow and the 4 g row; :data:`THRUST_SCALE`).

    ``attitude`` [ours]: "quaternion" (Rea: four components, |q|² = 1, and ``fix_roll``'s row) or
    "thrust-direction": three components u = body +X (:data:`THRUST_DIRECTION`), |u|² = 1, the body frame
    :func:`~ps_guidance.models.thrust_direction_axes` (body +Z in the launch plane: the frame ``fix_roll``
    pins, so the same model; ``fix_roll`` has nothing left to pin). Why: the thrust is linear in u, while
    R(q)e_x is quadratic in q with an indefinite Hessian, and the warm re-solves whose Lagrangian Hessian
    had negative curvature all had it on the near segment's quaternions (session 22); in u the attitude block
    of ∇²L is 2λ·I from the unit row plus the aerodynamic terms."""
    direction = _checked_attitude(attitude) == "thrust-direction"
    normal = orbit_plane_axes(mission)[2]
    vehicle, planet = mission.vehicle, mission.vehicle.planet
    planned_air, model_aero = smooth_atmosphere(density_scale), aero_model(aero)
    m0, t_max, v_exit = vehicle.initial_mass, vehicle.max_thrust, vehicle.exhaust_velocity
    m_low, m_high = vehicle.stage_mass_bounds(0)
    start = launch_initial_state(mission.launch_site, planet)
    a_max = mission.limits.max_sensed_acceleration_g * STANDARD_GRAVITY
    relax = q_relaxation_weight > 0.0 and q_max is not None
    phase = problem.add_phase(Phase(name, t0=t0, tf=tf, time_units="s", time_scale=1000.0))
    for k, axis in enumerate("xyz"):
        phase.add_state(f"r{axis}", units="m", initial=float(start.position[k]) if fixed_start else None,
                        scale=planet.radius, description=f"inertial position {axis}")
    for k, axis in enumerate("xyz"):
        phase.add_state(f"v{axis}", units="m/s", initial=float(start.velocity[k]) if fixed_start else None,
                        scale=V_UNIT, description=f"inertial velocity {axis}")
    phase.add_state("m", units="kg", lower=m_low, upper=m_high, initial=m_high if fixed_start else None,
                    scale=m0, description="mass")
    phase.add_control("T", units="N", lower=0.0, upper=t_max, scale=t_max, description="thrust along body +X")
    for c in THRUST_DIRECTION if direction else ("qx", "qy", "qz", "qw"):
        phase.add_control(c, units="-", lower=-1.0, upper=1.0, scale=1.0,
                          description=("thrust direction (body +X), inertial" if direction else
                                       "Hamilton body→inertial quaternion (ROS order)"))
    if relax:
        phase.add_control(SLACK, units="Pa", lower=0.0, upper=q_max, scale=0.01 * q_max, guess=0.0,
                          description="dynamic-pressure relaxation (exact L1 penalty)")

    def _air(p):
        return planned_air if air_parameter is None else DensityScaledAtmosphere(planned_air, p[air_parameter])

    def _aero(p):
        if axial_correction_parameters is None:
            return model_aero
        return AxialCorrectedAerodynamics(model_aero, [p[name] for name in axial_correction_parameters], AXIAL_BASIS)

    def _delivered(u, p):
        return u if thrust_scale_parameter is None else _DeliveredThrust(u, p[thrust_scale_parameter])

    def _axes(u):
        return thrust_direction_axes(u.ux, u.uy, u.uz, normal) if direction else None

    def _fq(x, u, p):
        return ascent_flight_quantities(x, _delivered(u, p), planet=planet, atmosphere=_air(p),
                                        aerodynamics=_aero(p), attitude=_axes(u))

    def _q_limited(x, u, p):
        q = _fq(x, u, p).dynamic_pressure
        return q if q_factor_parameter is None else q * p[q_factor_parameter]

    phase.dynamics(lambda t, x, u, p: ascent_rates(x, _delivered(u, p), planet=planet, atmosphere=_air(p),
                                                   aerodynamics=_aero(p), exhaust_velocity=v_exit,
                                                   attitude=_axes(u)))

    if direction:
        phase.add_path_constraint("unit thrust direction |u|^2 = 1",
                                  lambda t, x, u, p: u.ux * u.ux + u.uy * u.uy + u.uz * u.uz, lower=1.0, upper=1.0)
    else:
        phase.add_path_constraint("unit quaternion |q|^2 = 1",
                                  lambda t, x, u, p: quaternion_norm_squared(u.qx, u.qy, u.qz, u.qw),
                                  lower=1.0, upper=1.0)
    if fix_roll and not direction:
        add_roll_constraint(phase, mission)
    if min_thrust_acceleration > 0.0:
        phase.add_path_constraint("burn: thrust acceleration T/m >= a_min",
                                  lambda t, x, u, p: u.T - min_thrust_acceleration * x.m, lower=0.0,
                                  units="N", scale=t_max)
    if max_thrust_acceleration is not None:
        phase.add_path_constraint("glide: thrust acceleration T/m <= a_glide",
                                  lambda t, x, u, p: u.T - max_thrust_acceleration * x.m, upper=0.0,
                                  units="N", scale=max_thrust_acceleration * m0)
    lagrange_terms = []
    if relax:
        phase.add_path_constraint(RELAXED_Q_ROW,
                                  lambda t, x, u, p: _q_limited(x, u, p) - u.q_slack,
                                  upper=q_max, units="Pa")
        lagrange_terms.append(lambda t, x, u, p: -q_relaxation_weight * u.q_slack / q_max)
    elif q_max is not None:
        phase.add_path_constraint("max dynamic pressure", lambda t, x, u, p: _q_limited(x, u, p),
                                  upper=q_max, units="Pa")
    phase.add_path_constraint("max sensed acceleration |a|^2 <= (4 g0)^2",
                              lambda t, x, u, p: sensed_acceleration_squared(_fq(x, u, p)),
                              upper=a_max ** 2, units="m^2/s^4")
    if coast_attitude_weight > 0.0:
        def _coast_term(t, x, u, p):
            bx, by, bz = ((u.ux, u.uy, u.uz) if direction else
                          body_to_inertial_components(u.qx, u.qy, u.qz, u.qw, 1.0, 0.0, 0.0))
            speed = (x.vx * x.vx + x.vy * x.vy + x.vz * x.vz) ** 0.5
            miss = (bx - x.vx / speed) ** 2 + (by - x.vy / speed) ** 2 + (bz - x.vz / speed) ** 2
            return -coast_attitude_weight * (1.0 - u.T / t_max) * miss
        lagrange_terms.append(_coast_term)
    if len(lagrange_terms) == 1:
        phase.lagrange(lagrange_terms[0])
    elif lagrange_terms:
        phase.lagrange(lambda t, x, u, p: sum(term(t, x, u, p) for term in lagrange_terms))
    return phase


def add_air_parameters(problem: Problem, axial_correction: bool = False) -> None:
    """The runtime parameters of the air-data estimates (:data:`AIR_DENSITY`, :data:`NEAR_Q_FACTOR`), at 1, and
    with ``axial_correction`` those of the axial-force estimate (:data:`AXIAL_CORRECTION`), at 0."""
    problem.add_runtime_parameter(AIR_DENSITY, 1.0, description="flown / planned air density (air-data estimate)")
    problem.add_runtime_parameter(NEAR_Q_FACTOR, 1.0, description="wind's present effect on q (air-data estimate)")
    if axial_correction:
        for k, name in enumerate(AXIAL_CORRECTION):
            problem.add_runtime_parameter(name, 0.0, description=f"axial force coefficient correction at nominal Mach "
                                          f"{AXIAL_BASIS.knots_mach[k]:.2f} (in-flight estimate)")


def build_ascent_guidance_problem(mission: AscentMission, config: AscentGuidanceConfig) -> Problem:
    """The guidance NLP's :class:`~ps_guidance.ocp.Problem` (see the module docstring)."""
    q_max = mission.limits.max_dynamic_pressure * config.q_limit_fraction
    problem = Problem("rea_ascent_guidance", sense="maximize", objective_units="m_o", objective_scale=0.05,
                      description="Rea Ch. 8 single-stage ascent, re-solved in flight (near/far mesh, q slack)")
    if config.near_duration is None:
        layout = (("ascent", 0.0, Free(100.0, config.tf_max, guess=960.0)),)
    else:
        layout = (("near", 0.0, config.near_duration),
                  ("far", Free(0.0, config.tf_max, guess=config.near_duration), Free(100.0, config.tf_max, guess=960.0)))
    add_air_parameters(problem)
    for name, t0, tf in layout:
        add_flight_phase(problem, name, mission, t0=t0, tf=tf, aero=config.aero, fixed_start=name != "far",
                         q_max=q_max, q_relaxation_weight=config.q_relaxation_weight, fix_roll=config.fix_roll,
                         coast_attitude_weight=config.coast_attitude_weight, air_parameter=AIR_DENSITY,
                         q_factor_parameter=NEAR_Q_FACTOR if name == "near" else None)
    names = [name for name, _, _ in layout]
    if len(names) == 2:
        problem.link("near", "far", continuous=list(STATES))
    add_orbit_insertion(problem, mission, names[-1])
    return problem


def long_coast_seed(short: Solution, aero: str, tf_min: float, points: int = 20, segments: int = 1) -> Solution:
    """Rea's thesis problem re-solved with t_f ≥ ``tf_min``, continued from the short-coast ``short``
    (primal only); ``short`` itself when that solve fails."""
    from ps_guidance.problems.rea import ascent_single_stage
    from ps_guidance.problems.rea.ascent_model import build_solver
    from ps_guidance.problems.rea.guess import make_mesh, primal_guess
    problem = ascent_single_stage.setup(aero=aero, tf_min=tf_min)
    mesh = make_mesh(problem, points, segments)
    solution = build_solver(problem, mesh, TranscriptionOptions()).solve(primal_guess(short, mesh), max_iter=1500)
    return solution if solution.success else short


def guidance_mesh(problem: Problem, config: AscentGuidanceConfig) -> Mesh:
    if config.near_duration is None:
        return Mesh.of(ascent=PhaseMesh.uniform(config.far_points, config.far_segments))
    return Mesh.of(near=PhaseMesh.uniform(config.near_points, 1),
                   far=PhaseMesh.uniform(config.far_points, config.far_segments))


QUATERNION = COMMAND_CONTROLS[1:]


def continuous_quaternions(solution: Solution) -> Solution:
    """``solution`` with each node's attitude quaternion replaced by an equivalent one that continues the
    previous node's: the roll about the thrust axis flipped by 180° where body +Z reversed, and the sign
    chosen with q·q_prev ≥ 0. Why: with the roll pinned to the launch plane (``fix_roll``) both body +Z
    up and down satisfy the row, and the NLPs' far phases carry runs of nodes with the roll flipped (seen in
    every re-plan of ours-III-coast, nodes 6-9 of burn 1, inherited from the pre-flight plan). Both attitudes
    point the thrust the same way and the guidance aerodynamics are symmetric about it, so the flip costs
    nothing at the nodes, but any interpolation between such nodes rolls the body through 90°, out of the
    plane: the shifted warm starts violated the roll row by 0.25. Only the quaternion controls change."""
    previous = None
    phases = []
    for phase in solution.phases:
        if not all(c in phase.controls for c in QUATERNION):
            phases.append(phase)
            continue
        q = continuous_quaternion_array(np.column_stack([phase.controls[c] for c in QUATERNION]), previous)
        previous = q[-1]
        controls = dict(phase.controls, **{c: q[:, i] for i, c in enumerate(QUATERNION)})
        phases.append(replace(phase, controls=controls))
    return replace(solution, phases=tuple(phases))


_ROLL_180 = np.array([1.0, 0.0, 0.0, 0.0])      # 180° about body X


def continuous_quaternion_array(q, previous=None) -> np.ndarray:
    """Rows of (x, y, z, w) body→inertial quaternions made continuous, starting from ``previous`` (a
    quaternion or None): a row whose body +Z reverses the previous row's gets the 180° roll about body X
    (thrust axis kept), then signs with q·q_prev ≥ 0 (see :func:`continuous_quaternions`)."""
    q = np.array(q, dtype=float, copy=True)
    if q.shape[0]:
        # body +Z of every row at once; a flip only reverses a row's +Z, so the sequential rule needs the dots
        # of consecutive unflipped axes and the running orientation (+1 / -1) of the previous row
        body_z = rotate(q, (0.0, 0.0, 1.0))
        dots = np.einsum("ij,ij->i", body_z[1:], body_z[:-1]).tolist()
        first = None if previous is None else float(rotate(previous, (0.0, 0.0, 1.0)) @ body_z[0])
        flipped, orientation = [], 1.0
        for k, d in enumerate([first] + dots):
            if d is not None and orientation * d < 0.0:
                flipped.append(k)
                orientation = -1.0
            else:
                orientation = 1.0
        if flipped:
            q[flipped] = multiply(q[flipped], _ROLL_180)
    if previous is None:
        return sign_continuous(q)
    return sign_continuous(np.vstack([previous, q]))[1:]


class AscentFlightAdapter(GuidanceProblem):
    """What every 3-D ascent adapter shares: the measured state as NLP values and vectors, and the numpy
    guidance model (same physics as the NLPs: exact US 1976 instead of its B-spline, the guidance
    aerodynamics without dispersions) for delay compensation, cutoff prediction and the q-safe fallback."""

    horizon = "shrinking"
    state_names = STATES
    control_names = COMMAND_CONTROLS
    axial_basis = AXIAL_BASIS

    def __init__(self, mission: AscentMission, aero: str, q_limit_fraction: float, density_scale: float = 1.0,
                 attitude: str = "quaternion"):
        self.mission = mission
        self.attitude = _checked_attitude(attitude)
        # the NLP's attitude controls, and the plan snapshot's columns (the commands are quaternions either way)
        self.attitude_controls = THRUST_DIRECTION if attitude == "thrust-direction" else QUATERNION
        self.control_names = ("T",) + self.attitude_controls
        self._plane_normal = orbit_plane_axes(mission)[2]
        vehicle = mission.vehicle
        self.max_thrust = vehicle.max_thrust
        self.dry_mass, self.initial_mass = vehicle.stage_mass_bounds(0)
        self.q_max = mission.limits.max_dynamic_pressure
        self.q_limit_fraction = q_limit_fraction
        self._liftoff = launch_initial_state(mission.launch_site, vehicle.planet)
        self._standard_air = UsStandardAtmosphere1976()
        self._planned_density_scale = float(density_scale)     # the planner's day-of-launch air (add_flight_phase)
        self._atmosphere = self._standard_air
        self.set_air(1.0)
        self._model_aero = self._aero = aero_model(aero, smooth=False)
        self.axial_corrections = np.zeros(AXIAL_BASIS.size)

    # -- the air ----------------------------------------------------------------------------------------
    def _wind_free_air_velocity(self, r: np.ndarray, v: np.ndarray) -> np.ndarray:
        """V − Ω×R: the velocity against the co-rotating atmosphere the guidance model flies in (no wind)."""
        omega = self.mission.vehicle.planet.rotation_rate
        return v - np.array([-omega * r[1], omega * r[0], 0.0])

    def planned_air(self, state: MeasuredState) -> tuple[float, float]:
        altitude = float(np.linalg.norm(state.position)) - self.mission.vehicle.planet.radius
        return (float(self._standard_air.density(max(altitude, 0.0))) * self._planned_density_scale,
                float(np.linalg.norm(self._wind_free_air_velocity(state.position, state.velocity))))

    def set_air(self, density_scale: float, q_factor: float = 1.0) -> None:
        """The estimates go into the predictions' air here (the wind factor into :meth:`dynamic_pressure`, which
        the near-term fallback uses) and into the NLP's runtime parameters at the next :meth:`configure`
        (:meth:`apply_estimates`)."""
        super().set_air(density_scale, q_factor)
        total = self._planned_density_scale * self.air_density_scale
        self._atmosphere = (self._standard_air if total == 1.0 else
                            DensityScaledAtmosphere(self._standard_air, total))

    @property
    def planned_thrust_scale(self) -> float | None:
        """The thrust scale this adapter's NLPs plan with (:data:`THRUST_SCALE`), None when they carry no such
        parameter (here: they plan the nominal thrust; the burn–coast–burn guidance overrides this)."""
        return None

    @property
    def derivatives(self) -> str:
        """How this adapter's NLPs evaluate their derivatives (``Solver.derivatives``: "compiled" or "virtual
        machine"; several NLPs that differ: both, comma-separated)."""
        solvers = getattr(self, "solvers", None) or {"": self.solver}
        return ", ".join(sorted({solver.derivatives for solver in solvers.values()}))

    def apply_estimates(self, solver: Solver) -> None:
        """Set the NLP's estimate parameters to the engine's current estimates: the air (when its phases fly
        through air), the axial-force correction, and the thrust scale (:attr:`planned_thrust_scale`)."""
        index = solver.transcribed.runtime_index
        if THRUST_SCALE in index:
            solver.set_parameter(THRUST_SCALE, self.planned_thrust_scale)
        if AIR_DENSITY in index:
            solver.set_parameter(AIR_DENSITY, self.air_density_scale)
        if NEAR_Q_FACTOR in index:
            solver.set_parameter(NEAR_Q_FACTOR, self.air_q_factor)
        if AXIAL_CORRECTION[0] in index:
            for name, value in zip(AXIAL_CORRECTION, self.axial_corrections.tolist()):
                solver.set_parameter(name, value)

    # -- the axial force --------------------------------------------------------------------------------
    def set_axial_correction(self, corrections) -> None:
        """Fly the predictions with C_A raised by δC_A(M) = Σ c_k φ_k(M) (:data:`AXIAL_BASIS`), and the NLP at
        its next :meth:`configure` (:meth:`apply_estimates`); the engine's :class:`~.estimation.AxialForceEstimator`."""
        self.axial_corrections = np.array(corrections, dtype=float)
        self._aero = (self._model_aero if not np.any(self.axial_corrections) else
                      AxialCorrectedAerodynamics(self._model_aero, self.axial_corrections.tolist(), AXIAL_BASIS))

    def axial_force_model(self, x: np.ndarray, quaternion: np.ndarray) -> tuple[np.ndarray, float, float, float]:
        """(X_body, q A / m [m/s² per unit C_A], nominal Mach, the model's C_A) at state ``x``: the guidance model's air
        (estimated density, co-rotating, no wind), what :class:`~.estimation.AxialForceEstimator` integrates."""
        planet = self.mission.vehicle.planet
        v_rel = self._wind_free_air_velocity(x[:3], x[3:6])
        altitude = max(float(np.linalg.norm(x[:3])) - planet.radius, 0.0)
        speed = float(np.linalg.norm(v_rel))
        q = 0.5 * float(self._atmosphere.density(altitude)) * speed * speed
        mach = speed / self.axial_basis.speed_of_sound                   # the basis' nominal Mach
        c_a = -float(self._aero.body_coefficients(max(speed, 1e-6), 0.0, 0.0, mach)[0])
        return self.thrust_direction(quaternion), q * self._aero.reference_area / x[6], mach, c_a

    def liftoff_controls(self) -> dict[str, float]:
        q = self._liftoff.quaternion
        if self.attitude == "thrust-direction":
            return {"T": self.max_thrust, **dict(zip(THRUST_DIRECTION, self.thrust_direction(q).tolist()))}
        return {"T": self.max_thrust, "qx": q[0], "qy": q[1], "qz": q[2], "qw": q[3]}

    def bound_first_controls(self, solver: Solver, phase: str, first: bool) -> None:
        """The first node's controls: fixed to the lift-off values for the pre-flight solve (Rea eq. 6.51),
        free within their bounds for re-solves."""
        for name, value in self.liftoff_controls().items():
            low, high = (value, value) if first else ((0.0, self.max_thrust) if name == "T" else (-1.0, 1.0))
            solver.set_control_bounds(phase, name, low, high, where="initial")

    # -- set-up ---------------------------------------------------------------------------------------
    def shifted(self, previous: Solution, times, names=None) -> Guess:
        """``previous`` on new phase times for a warm start: states from their polynomials, controls linear
        between their nodes (``shifted_guess(controls="linear")``: the control polynomials swing between
        nodes), the quaternions first made continuous (:func:`continuous_quaternions`) and the interpolated
        ones renormalised (a chord of unit quaternions is shorter than 1). Thrust directions need no continuity
        step (one direction, one vector) and are renormalised the same way."""
        attitude = self.attitude_controls
        source = previous if self.attitude == "thrust-direction" else continuous_quaternions(previous)
        guess = shifted_guess(source, self.solver.transcribed.mesh, times, names, controls="linear")
        for pg in guess.phases.values():
            q = normalize(np.column_stack([pg.controls[c] for c in attitude]))
            pg.controls.update({c: q[:, i] for i, c in enumerate(attitude)})
        return guess

    def warm_guess(self, previous: Solution, times) -> Guess:
        return self.shifted(previous, times)

    def states_from_measurement(self, state: MeasuredState) -> dict[str, float]:
        values = dict(zip(("rx", "ry", "rz"), map(float, state.position)))
        values.update(zip(("vx", "vy", "vz"), map(float, state.velocity)))
        # the NLP's mass bounds must hold at the fixed first node
        values["m"] = min(max(float(state.mass), self.dry_mass * (1.0 + 1e-9)), self.initial_mass)
        return values

    def state_vector(self, state: MeasuredState) -> np.ndarray:
        return np.concatenate([state.position, state.velocity, [state.mass]])

    def measurement_from_vector(self, template: MeasuredState, t: float, x: np.ndarray) -> MeasuredState:
        return MeasuredState(time=t, position=x[:3], velocity=x[3:6], mass=float(x[6]),
                             sequence=template.sequence, frame_id=template.frame_id)

    # -- commands -------------------------------------------------------------------------------------
    def node_commands(self, solution: Solution):
        times = np.concatenate([p.time for p in solution.phases])
        thrust = np.concatenate([p.controls["T"] for p in solution.phases])
        attitude = np.concatenate([np.column_stack([p.controls[c] for c in self.attitude_controls])
                                   for p in solution.phases])
        if self.attitude == "thrust-direction":
            attitude = quaternions_from_thrust_directions(attitude, self._plane_normal)
        return times, thrust, attitude

    def attitude_guess(self, controls: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """``controls`` (a plan's, with quaternions) with the attitude in this adapter's NLP controls: the
        quaternions renormalised, or body +X of each for thrust directions (the quaternions removed)."""
        q = normalize(np.column_stack([np.asarray(controls[c], dtype=float) for c in QUATERNION]))
        out = {k: v for k, v in controls.items() if k not in QUATERNION}
        if self.attitude == "thrust-direction":
            out.update(zip(THRUST_DIRECTION, rotate(q, (1.0, 0.0, 0.0)).T))
        else:
            out.update(zip(QUATERNION, q.T))
        return out

    # -- prediction and cutoff -------------------------------------------------------------------------
    def derivative(self, t: float, x: np.ndarray, thrust: float, quaternion: np.ndarray) -> np.ndarray:
        thrust = 0.0 if x[6] <= self.dry_mass else thrust * self.thrust_model_scale
        return truth_dynamics(t, x, np.concatenate([[thrust], quaternion]), self.mission.vehicle,
                              self._atmosphere, self._aero)

    def thrust_acceleration(self, x: np.ndarray, thrust: float, quaternion: np.ndarray) -> np.ndarray:
        if x[6] <= self.dry_mass:
            return np.zeros(3)
        return thrust * self.thrust_direction(quaternion) / x[6]

    def dynamic_pressure(self, t: float, x: np.ndarray, wind: bool = True) -> float:
        """q of the guidance model (exact US 1976 in the estimated air, co-rotating atmosphere, no wind) [Pa],
        times the wind's present effect (:attr:`air_q_factor`) unless ``wind`` is False: the fallback uses it
        for the next seconds; the axial estimator's gate uses the model's own q, without it."""
        v_rel = self._wind_free_air_velocity(x[:3], x[3:6])
        altitude = float(np.linalg.norm(x[:3])) - self.mission.vehicle.planet.radius
        q = 0.5 * float(self._atmosphere.density(max(altitude, 0.0))) * float(v_rel @ v_rel)
        return q * self.air_q_factor if wind else q

    def fallback_thrust_scale(self, t0: float, x0: np.ndarray, command_at, horizon_s: float, step_s: float = 0.25):
        """The largest thrust scale (bisection, 1/64 resolution) under which the guidance model, flown from
        ``x0`` at ``t0`` with the fallback plan's commands, keeps q ≤ the planner's limit over ``horizon_s``;
        when q is already above the limit, q must not grow and must shed half the excess by the end of the
        horizon (0 when even zero thrust cannot). About 2 ms outside the q bucket (one prediction), ~15 ms
        inside it."""
        q_limit = self.q_max * self.q_limit_fraction
        q0 = self.dynamic_pressure(t0, x0)
        peak_limit, final_limit = max(q_limit, q0), q_limit + 0.5 * max(q0 - q_limit, 0.0)
        steps = max(1, int(math.ceil(horizon_s / step_s)))
        h = horizon_s / steps

        def within(scale: float) -> tuple[bool, float]:
            def f(tt, xx):
                c = command_at(tt)
                return self.derivative(tt, xx, scale * c.thrust, c.attitude)
            x, t, worst = np.array(x0, dtype=float), t0, 0.0
            for _ in range(steps):
                k1 = f(t, x); k2 = f(t + 0.5 * h, x + 0.5 * h * k1); k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
                k4 = f(t + h, x + h * k3)
                x, t = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
                worst = max(worst, self.dynamic_pressure(t, x))
            return worst <= peak_limit and self.dynamic_pressure(t, x) <= final_limit, worst

        ok, q_full = within(1.0)
        if ok:
            return 1.0, f"q {q_full:.0f} Pa predicted: full thrust"
        lo, hi = 0.0, 1.0
        for _ in range(6):
            mid = 0.5 * (lo + hi)
            if within(mid)[0]:
                lo = mid
            else:
                hi = mid
        return lo, (f"thrust throttled to {100 * lo:.1f} % to keep q <= {q_limit:.0f} Pa over {horizon_s:.1f} s "
                    f"(q now {q0:.0f} Pa, {q_full:.0f} Pa predicted at full thrust)")

    def cutoff_function(self, t: float, x: np.ndarray) -> float:
        """|V| − V_f: cut off when the insertion speed is reached (the burnout speed is the condition the
        remaining burn controls most directly; radius and direction are what the last re-solves aimed)."""
        return float(np.linalg.norm(x[3:6]) - self.mission.target.speed)


class AscentGuidanceProblem(AscentFlightAdapter):
    """Adapter between the engine and the single-phase (or near/far) 3-D ascent NLP (built once here)."""

    def __init__(self, mission: AscentMission, config: AscentGuidanceConfig = AscentGuidanceConfig(), *,
                 warm_options: WarmStartOptions | None = None, solver_options: SolverOptions | None = None,
                 preflight: Solution | None = None):
        super().__init__(mission, config.aero, config.q_limit_fraction)
        self.config = config
        self.problem = build_ascent_guidance_problem(mission, config)
        self.name = self.problem.name
        self.mesh = guidance_mesh(self.problem, config)
        self.phase_names = tuple(p.name for p in self.problem.phases)
        self.relaxed = config.q_relaxation_weight > 0.0
        transcribed = transcribe(self.problem, self.mesh, TranscriptionOptions())
        apply_extras(transcribed, NlpExtras(monotone_decreasing=tuple((n, "m") for n in self.phase_names)))
        if warm_options is None:
            warm_options = WarmStartOptions(early_exit=True, mu_init=config.warm_mu_init, push=config.warm_push,
                                            ipopt=dict(config.warm_ipopt))
        if config.compiled_derivatives:
            solver_options = replace(solver_options or SolverOptions(), compiled_derivatives=True)
        self.solver = Solver(transcribed, solver_options, warm_options, recovery_options(config))
        if config.q_slack_lift:
            lift_q_slacks(self.solver)
        self._preflight = preflight

    def initial_guess(self):
        """The pre-flight plan: Rea's bootstrap (App. E guess → 10 → 20 points, limits added) on the thesis
        problem, resampled onto this mesh."""
        if self._preflight is None:
            from ps_guidance.problems.rea import ascent_single_stage
            from ps_guidance.problems.rea.guess import cold_start
            self._preflight = cold_start(ascent_single_stage, 20, setup_kwargs={"aero": self.config.aero}).solution
            if self.config.preflight_tf_min is not None:
                self._preflight = long_coast_seed(self._preflight, self.config.aero, self.config.preflight_tf_min)
        reference = self._preflight
        tf = reference.phases[-1].tf
        times = self._phase_times(0.0, tf)
        guess = shifted_guess(reference, self.mesh, times)
        for pg in guess.phases.values():      # the thesis problem has no slack control
            if self.relaxed:
                pg.controls[SLACK] = np.zeros_like(pg.controls["T"])
        # primal only: the thesis NLP's multipliers do not fit this one
        phases = {n: type(pg)(pg.t0, pg.tf, pg.states, pg.controls, None) for n, pg in guess.phases.items()}
        return type(guess)(self.mesh, phases, {}, None)

    def _near_length(self, t0: float, tf: float) -> float:
        return min(self.config.near_duration, self.config.near_fraction_cap * max(tf - t0, 0.0))

    def _phase_times(self, t0: float, tf: float) -> dict[str, tuple[float, float]]:
        if self.config.near_duration is None:
            return {"ascent": (t0, tf)}
        split = t0 + self._near_length(t0, tf)
        return {"near": (t0, split), "far": (split, tf)}

    def configure(self, t0: float, states: Mapping[str, float], previous: Solution | None, *,
                  first: bool = False) -> dict[str, tuple[float, float]]:
        solver, first_phase = self.solver, self.phase_names[0]
        self.apply_estimates(solver)
        tf_previous = self.final_time(previous) if previous is not None else 960.0
        times = self._phase_times(t0, max(tf_previous, t0 + 1.0))
        solver.fix_initial_state(first_phase, states)
        tf_bounds = (times[self.phase_names[-1]][0] + 0.05, self.config.tf_max)
        if first and self.config.preflight_tf_min is not None:
            tf_bounds = (max(tf_bounds[0], self.config.preflight_tf_min), tf_bounds[1])
        if previous is not None and not first and self.config.tf_rate_limit is not None:
            elapsed = max(t0 - float(previous.phases[0].t0), 0.0)
            window = self.config.tf_rate_limit * elapsed
            tf_bounds = (max(tf_bounds[0], tf_previous - window), min(tf_bounds[1], tf_previous + window))
            if tf_bounds[0] > tf_bounds[1]:          # the previous insertion time is already too close
                tf_bounds = (tf_bounds[0], tf_bounds[0])
        if self.config.near_duration is None:
            solver.set_time("ascent", t0=t0, tf=tf_bounds)
        else:
            solver.set_time("near", t0=t0, tf=times["near"][1])
            solver.set_time("far", t0=(0.0, self.config.tf_max), tf=tf_bounds)
        self.bound_first_controls(solver, first_phase, first)
        return times

    def relaxation(self, solution: Solution) -> float:
        if not self.relaxed:
            return 0.0
        return max(float(np.max(p.controls[SLACK])) for p in solution.phases) / self.q_max


__all__ = ["AscentFlightAdapter", "AscentGuidanceConfig", "AscentGuidanceProblem", "REA_GUIDANCE", "AIR_DENSITY",
           "AXIAL_BASIS", "AXIAL_CORRECTION", "NEAR_Q_FACTOR", "RELAXED_Q_ROW", "THRUST_SCALE", "add_air_parameters",
           "add_flight_phase", "lift_q_slacks", "add_orbit_insertion", "build_ascent_guidance_problem", "guidance_mesh",
           "long_coast_seed"]
