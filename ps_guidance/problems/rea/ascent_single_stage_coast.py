"""Rea (2001) Ch. 8 single-stage guidance vehicle (Table 8.1) as a **burn – coast – burn** multi-phase problem
with free switch times (Rea Ch. 8.5.2 ideas 8/9: a coast phase with simplified dynamics) [ours: the thesis
solves one 20-node phase]. Same vehicle, physics, limits, terminal orbit and objective as
:mod:`.ascent_single_stage` (see :mod:`._ascent3d`).

Phases (linked: R, V, m continuous; times ordered, t0 of each = tf of the previous):

* ``burn1`` — lift-off to main-engine cut-off: states R, V, m; controls T ∈ [MIN_THROTTLE·T_max, T_max] (floor
  [ours], default 0; see docs: a coast can still hide inside a burn phase) and the quaternion;
  q ≤ 15 kPa, |a| ≤ 4 g, |q|² = 1, mass monotonicity; node-1 state and controls fixed (eq. 6.51);
* ``coast`` — T ≡ 0, no attitude (it has no effect with T = 0 except through aero, here evaluated at zero
  angle of attack: drag along −V_rel), ṁ = 0; q ≤ 15 kPa; **no controls** (removes the attitude null space of
  the single-phase coast);
* ``burn2`` — circularisation burn, same as burn1 without the node-1 fixing; terminal rows eqs. 6.30–6.37.

Because the thrust switches sit on phase boundaries (free knots), each phase is smooth and the LGL solution
converges quickly in N (docs/rea_problems.md, "Table 8.1 converged optimum"). A phase can shrink to
``MIN_DURATION`` (then that arc is absent).

Cold start (:func:`cold_start`): the single-phase bootstrap (:mod:`.ascent_single_stage`, 20 nodes) → its
longest T ≈ 0 interval gives the switch times → the single-phase solution interpolated onto the three phases.
"""
from __future__ import annotations

import math

import numpy as np

from ps_guidance.models import (STANDARD_GRAVITY, gravity_acceleration, launch_initial_state,
                                quaternion_norm_squared, relative_velocity, sensed_acceleration_squared,
                                terminal_constraint_residuals)
from ps_guidance.ocp import Free, Phase, Problem
from ps_guidance.problems.rea import _ascent3d
from ps_guidance.problems.rea import ascent_single_stage as _single
from ps_guidance.solve import Guess, PhaseGuess

NAME = "rea_ascent_single_stage_coast"
DESCRIPTION = ("Rea Table 8.1 single-stage guidance vehicle, 3-D, burn-coast-burn phases with free switch times: "
               "maximise m_f/m_o")
MISSION = _single.MISSION
PHASES = ("burn1", "coast", "burn2")
DEFAULT_POINTS = {"burn1": 20, "coast": 8, "burn2": 10}
TF_MAX = _single.TF_MAX
MIN_DURATION = 1.0               # s, per phase [ours]
SWITCH_THRESHOLD = 0.02          # T < 2 % T_max marks the coast in the single-phase seed [ours]
MIN_THROTTLE = 0.0               # burn-phase thrust floor [ours]; 0.05 was tried: coast collapses anyway (docs)

REFERENCE_VALUE = _single.REFERENCE_VALUE
REFERENCE_UNITS = "m_o"
REFERENCE_SOURCE = _single.REFERENCE_SOURCE + " (single 20-node phase; this is our multi-phase formulation)"
OBJECTIVE_LABEL = "m_f/m_o"


def _burn_phase(problem, name, *, t0, tf, first, atmosphere, aerodynamics, path_limits, fix_roll):
    vehicle, planet = MISSION.vehicle, MISSION.vehicle.planet
    m0, t_max, v_exit = vehicle.initial_mass, vehicle.max_thrust, vehicle.exhaust_velocity
    start = launch_initial_state(MISSION.launch_site, planet)
    liftoff = _ascent3d.liftoff_controls(MISSION) if first else {}
    phase = problem.add_phase(Phase(name, t0=t0, tf=tf, time_units="s", time_scale=1000.0,
                                    min_duration=MIN_DURATION))
    _states(phase, start if first else None)
    phase.add_control("T", units="N", lower=MIN_THROTTLE * t_max, upper=t_max, scale=t_max, initial=liftoff.get("T"),
                      description="thrust along body +X")
    for c in ("qx", "qy", "qz", "qw"):
        phase.add_control(c, units="-", lower=-1.0, upper=1.0, scale=1.0, initial=liftoff.get(c),
                          description="Hamilton body→inertial quaternion (ROS order)")

    def _fq(x, u):
        return _ascent3d.ascent_flight_quantities(x, u, planet=planet, atmosphere=atmosphere,
                                                  aerodynamics=aerodynamics)

    phase.dynamics(lambda t, x, u, p: _ascent3d.ascent_rates(x, u, planet=planet, atmosphere=atmosphere,
                                                             aerodynamics=aerodynamics, exhaust_velocity=v_exit))

    phase.add_monotonic_constraint("m", "decreasing")
    phase.add_path_constraint("unit quaternion |q|^2 = 1",
                              lambda t, x, u, p: quaternion_norm_squared(u.qx, u.qy, u.qz, u.qw), lower=1.0, upper=1.0)
    if fix_roll:
        _ascent3d.add_roll_constraint(phase, MISSION)
    if path_limits:
        phase.add_path_constraint("max dynamic pressure", lambda t, x, u, p: _fq(x, u).dynamic_pressure,
                                  upper=MISSION.limits.max_dynamic_pressure, units="Pa")
        a_max = MISSION.limits.max_sensed_acceleration_g * STANDARD_GRAVITY
        phase.add_path_constraint("max sensed acceleration |a|^2 <= (4 g0)^2",
                                  lambda t, x, u, p: sensed_acceleration_squared(_fq(x, u)), upper=a_max ** 2,
                                  units="m^2/s^4")
    for axis in "xyz":
        phase.declare_second_order(f"r{axis}", f"v{axis}")
    return phase


def _states(phase, start):
    vehicle, planet = MISSION.vehicle, MISSION.vehicle.planet
    for k, axis in enumerate("xyz"):
        phase.add_state(f"r{axis}", units="m", initial=None if start is None else float(start.position[k]),
                        scale=planet.radius)
    for k, axis in enumerate("xyz"):
        phase.add_state(f"v{axis}", units="m/s", initial=None if start is None else float(start.velocity[k]),
                        scale=_ascent3d.V_UNIT)
    m_low, m_high = vehicle.stage_mass_bounds(0)
    phase.add_state("m", units="kg", lower=m_low, upper=m_high, initial=m_high if start is not None else None,
                    scale=vehicle.initial_mass)


def _coast_phase(problem, *, atmosphere, aerodynamics, path_limits):
    vehicle, planet = MISSION.vehicle, MISSION.vehicle.planet
    phase = problem.add_phase(Phase("coast", t0=Free(1.0, TF_MAX, guess=200.0), tf=Free(1.0, TF_MAX, guess=600.0),
                                    time_units="s", time_scale=1000.0, min_duration=MIN_DURATION))
    _states(phase, None)

    def _drag(x):
        import casadi as ca
        radius = ca.sqrt(x.rx ** 2 + x.ry ** 2 + x.rz ** 2)
        altitude = radius - planet.radius
        vrel = relative_velocity(x.rx, x.ry, x.rz, x.vx, x.vy, x.vz, planet.rotation_rate)
        speed = ca.sqrt(vrel[0] ** 2 + vrel[1] ** 2 + vrel[2] ** 2)
        density = atmosphere.density(altitude)
        q_dyn = 0.5 * density * speed ** 2
        mach = speed / atmosphere.speed_of_sound(altitude) if aerodynamics.uses_mach else None
        cb = aerodynamics.body_coefficients(speed, 0.0, 0.0, mach)      # zero angle of attack: body X along V_rel
        force = q_dyn * aerodynamics.reference_area * cb[0] / speed
        return q_dyn, tuple(force * v for v in vrel)

    @phase.dynamics
    def ballistic(t, x, u, p):
        g = gravity_acceleration(x.rx, x.ry, x.rz, planet.mu)
        _, drag = _drag(x)
        out = {"rx": x.vx, "ry": x.vy, "rz": x.vz, "m": 0.0 * x.m}
        out.update({f"v{a}": g[k] + drag[k] / x.m for k, a in enumerate("xyz")})
        return out

    if path_limits:
        phase.add_path_constraint("max dynamic pressure", lambda t, x, u, p: _drag(x)[0],
                                  upper=MISSION.limits.max_dynamic_pressure, units="Pa")
    for axis in "xyz":
        phase.declare_second_order(f"r{axis}", f"v{axis}")
    return phase


def setup(*, aero: str = "simplified", path_limits: bool = True, tf_max: float = TF_MAX, fix_roll: bool = False,
          switch_guesses: tuple = (200.0, 600.0), final_time_guess: float = 960.0) -> Problem:
    atmosphere, aerodynamics = _ascent3d.smooth_atmosphere(), _ascent3d.aero_model(aero)
    problem = Problem(NAME, sense="maximize", description=DESCRIPTION, objective_units="m_o", objective_scale=0.05)
    t1, t2 = switch_guesses
    _burn_phase(problem, "burn1", t0=0.0, tf=Free(1.0, tf_max, guess=t1), first=True, atmosphere=atmosphere,
                aerodynamics=aerodynamics, path_limits=path_limits, fix_roll=fix_roll)
    _coast_phase(problem, atmosphere=atmosphere, aerodynamics=aerodynamics, path_limits=path_limits)
    _burn_phase(problem, "burn2", t0=Free(1.0, tf_max, guess=t2), tf=Free(100.0, tf_max, guess=final_time_guess),
                first=False, atmosphere=atmosphere, aerodynamics=aerodynamics, path_limits=path_limits,
                fix_roll=fix_roll)
    problem.link("burn1", "coast", continuous=list(_ascent3d.STATES))
    problem.link("coast", "burn2", continuous=list(_ascent3d.STATES))
    target = MISSION.target
    scales = (target.radius ** 2, target.speed ** 2, target.radius * target.speed, target.radius * target.speed)
    labels = ("burnout radius |R|^2 = R_f^2", "burnout speed |V|^2 = V_f^2",
              "burnout flight-path angle R.V = R_f V_f sin(gamma_f)",
              "burnout inclination h_z = R_f V_f cos(gamma_f) cos(i_f)")
    for k, (label, scale) in enumerate(zip(labels, scales)):
        problem.add_boundary_constraint(
            label, (lambda k, scale: lambda ev: terminal_constraint_residuals(
                ev["burn2"].final.rx, ev["burn2"].final.ry, ev["burn2"].final.rz, ev["burn2"].final.vx,
                ev["burn2"].final.vy, ev["burn2"].final.vz, target)[k] / scale)(k, scale), equals=0.0, scale=1.0)
    m0 = MISSION.vehicle.initial_mass
    problem.mayer(lambda ev: ev["burn2"].final.m / m0)
    return problem


# ------------------------------------------------------------------------------------------------------
# Guess from a single-phase solution, cold start
# ------------------------------------------------------------------------------------------------------
def coast_interval(single_solution, threshold: float = SWITCH_THRESHOLD):
    """(t_cutoff, t_ignition) of a single-phase plan: the first and last node of its longest run of
    consecutive nodes with T < threshold·T_max (node values: the interpolant wiggles around 0 in a coast)."""
    ph = single_solution.phases[-1]
    low = np.asarray(ph.controls["T"]) < threshold * MISSION.vehicle.max_thrust
    best, start = (0, -1), None
    for i, flag in enumerate(np.append(low, False)):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            if i - 1 - start > best[1] - best[0]:
                best = (start, i - 1)
            start = None
    if best[1] <= best[0]:
        raise ValueError("the plan has no coast")
    return float(ph.time[best[0]]), float(ph.time[best[1]])


def guess_from_plan(problem, mesh, plan, switch_times=None) -> Guess:
    """A single-phase plan (split at ``switch_times``, default :func:`coast_interval`) or a burn–coast–burn
    plan (phase by phase) interpolated onto ``mesh`` (primal only)."""
    multi = len(plan.phases) == len(PHASES)
    if switch_times is None:
        switch_times = (plan.phases[0].tf, plan.phases[1].tf) if multi else coast_interval(plan)
    t1, t2 = switch_times
    spans = {"burn1": (0.0, t1), "coast": (t1, t2), "burn2": (t2, plan.phases[-1].tf)}
    phases = {}
    for k, (name, (a, b)) in enumerate(spans.items()):
        t = a + (b - a) * mesh[name].collocation_fractions
        source = plan.phases[k] if multi else plan.phases[0]
        v = source.interpolate(t)
        states = {n: np.asarray(v[n], dtype=float) for n in _ascent3d.STATES}
        controls = {}
        if name != "coast":
            controls = {n: np.asarray(v[n], dtype=float) for n in _ascent3d.CONTROLS}
            q = np.vstack([controls[c] for c in ("qx", "qy", "qz", "qw")])
            q /= np.linalg.norm(q, axis=0)
            controls.update({c: q[i] for i, c in enumerate(("qx", "qy", "qz", "qw"))})
            controls["T"] = np.clip(controls["T"], MIN_THROTTLE * MISSION.vehicle.max_thrust,
                                    MISSION.vehicle.max_thrust)
        phases[name] = PhaseGuess(a, b, states, controls)
    return Guess(mesh, phases, {})


def make_mesh(problem, points=None, segments: int = 1):
    from ps_guidance.transcription import Mesh, PhaseMesh
    points = dict(DEFAULT_POINTS) if points is None else points
    if not isinstance(points, dict):
        points = {"burn1": int(points), "coast": max(4, int(points) // 3), "burn2": max(6, int(points) // 2)}
    seg = segments if isinstance(segments, dict) else {"burn1": segments, "coast": 1, "burn2": 1}
    return Mesh(tuple((name, PhaseMesh.uniform(int(points[name]), int(seg.get(name, 1)))) for name in PHASES))


def cold_start(points=None, *, segments=1, second_order: bool = False, continuous_controls: bool = True,
               plan=None, setup_kwargs=None, max_iter: int = 3000, solver_options=None, verbose: bool = False):
    """Solve from nothing (module docstring); ``plan`` = a seed plan (single- or multi-phase) instead of the
    single-phase bootstrap. Returns a :class:`~.guess.ColdStart`."""
    from ps_guidance.problems.rea.guess import ColdStart, StageRecord, cold_start as single_cold_start
    from ps_guidance.solve import Solver
    from ps_guidance.transcription import TranscriptionOptions, transcribe

    history = []
    if plan is None:
        seed = single_cold_start(_single, 20, second_order=True)
        plan, history = seed.solution, list(seed.history)
    problem = setup(**dict(setup_kwargs or {}))
    mesh = make_mesh(problem, points, segments)
    solver = Solver(transcribe(problem, mesh, TranscriptionOptions(second_order=second_order,
                                                                   continuous_controls=continuous_controls)),
                    solver_options)
    guess = guess_from_plan(problem, mesh, plan)
    solution = None
    for attempt in range(3):
        solution = solver.solve(guess, max_iter=max_iter)
        history.append(StageRecord(f"burn-coast-burn {mesh.describe()} try {attempt + 1}", solution.status.value,
                                   solution.objective, solution.iterations, solution.solve_time_s))
        if verbose:
            print(f"  {history[-1].description}: {solution.summary()}", flush=True)
        if solution.success:
            break
        guess = guess_from_plan(problem, mesh, solution)
    return ColdStart(solution, solver, problem, tuple(history))


def phase_summary(solution) -> dict:
    """t_f, mass fraction, switch times and coast length of a burn–coast–burn solution."""
    b1, c, b2 = solution.phases
    return dict(mass_fraction=float(solution.objective), final_time_s=float(b2.tf), cutoff_s=float(b1.tf),
                ignition_s=float(c.tf), coast_s=float(c.tf - c.t0))
