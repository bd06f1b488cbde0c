"""Rea (2001) Ch. 7 two-stage ascent, closure reading (both engines at Isp 331 s, :mod:`.ascent_two_stage_k1`),
with stage 2 flown **burn – coast – burn** [ours: the thesis flies each stage as one phase]. Same vehicle,
physics, limits, terminal orbit and objective (maximise m_f/m_o) as :mod:`.ascent_two_stage_k1`.

Why: with t_f free the single-polynomial stage 2 does not converge in N (0.043100 at 1719 s on 20/30 points,
0.043214 at 2249 s on 40/60, 0.043188 at 2629 s on 60/90): the optimum wants a long engine-off coast inside
stage 2, and one polynomial cannot carry a cut-off and a re-ignition. This puts both switches on phase
boundaries, as :mod:`.ascent_single_stage_coast` does for the Table 8.1 vehicle, and reuses its pieces (phase
builder, exact Kepler arc, coast rows, orbit rows, summary).

Phases, in time order (R, V continuous; times ordered):

* ``stage1`` — lift-off to staging: q ≤ 15 kPa, |a| ≤ 4 g, |q|² = 1, mass monotonicity, node-1 state and
  controls fixed (eq. 6.51), the burn thrust floor; mass on stage 1's bounds (248 950 kg of stage 1 over
  134 040 kg of stage 2, down to 175 764 kg: stage 1 dry);
* **staging** — R, V continuous, the mass jumps to stage 2's stacked 134 040 kg (the first node of
  ``burn1`` is fixed there; the link allows any drop), staging time free (as :func:`._ascent3d.setup_ascent`);
* ``burn1``, ``glide``, Kepler coast, ``burn2`` — stage 2's first burn, the fixed-length glide through the
  top of the atmosphere (engine trickle), the exact Kepler arc (a static parameter ΔE, no nodes) and the
  insertion burn with the terminal rows, exactly as in :mod:`.ascent_single_stage_coast` (its module
  docstring explains why this is well posed), on stage 2's mass bounds. The phase names are the
  single-stage module's, so its coast rows and helpers (:func:`~.ascent_single_stage_coast.kepler_start`,
  ``coast_samples``, ``coast_drag_check``, ``fix_coast_duration``, ``hold``) apply unchanged.

:func:`cold_start` seeds from the free-t_f single-phase solution of the closure reading
(``ascent_two_stage.setup(specific_impulse=331, tf_max=4000)``, App. E guess + Rea's bootstrap) with stage 2
split at its longest low-thrust run; :func:`converge_in_n` continues an optimum over meshes.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ps_guidance.models import STANDARD_GRAVITY
from ps_guidance.ocp import Free, Problem
from ps_guidance.problems.rea import _ascent3d
from ps_guidance.problems.rea import ascent_single_stage_coast as _bcb
from ps_guidance.problems.rea import ascent_two_stage as _printed
from ps_guidance.problems.rea import ascent_two_stage_k1 as _k1
from ps_guidance.solve import Guess

NAME = "rea_ascent_two_stage_k1_coast"
DESCRIPTION = ("Rea Ch. 7 two-stage 3-D ascent, closure reading (Isp 331 s), stage 2 burn-coast-burn with free "
               "switch times: maximise m_f/m_o")
MISSION = _k1.MISSION
PHASES = ("stage1",) + _bcb.PHASES        # stage1, then stage 2: burn1, glide, (Kepler coast), burn2
STAGE2_PHASES = _bcb.PHASES
DEFAULT_POINTS = {"stage1": 20, "burn1": 20, "glide": 8, "burn2": 10}
TF_MAX = _bcb.TF_MAX                      # s: far beyond a half-orbit coast, t_f is never held by its bound
MIN_STAGE1_S = 100.0                      # s: stage 1 is the atmospheric ascent (full-thrust burn 149 s)
GLIDE_S = _bcb.GLIDE_S
MIN_THRUST_ACCELERATION_G = _bcb.MIN_THRUST_ACCELERATION_G
COAST_PARAMETER, COAST_ROW = _bcb.COAST_PARAMETER, _bcb.COAST_ROW

#: the single-phase seed: Rea's two phases (stage1, stage2), closure reading, t_f free up to 4000 s
SEED_POINTS = {"stage1": 20, "stage2": 30}
SEED_TF_MAX = 4000.0

REFERENCE_VALUE = None              # regression values only: docs/rea_problems.md
REFERENCE_UNITS = "m_o"
REFERENCE_SOURCE = ("regression (not thesis): our solve of the closure reading with a burn-coast-burn stage 2, "
                    "docs/rea_problems.md")
OBJECTIVE_LABEL = "m_f/m_o"


def setup(*, aero: str = "simplified", path_limits: bool = True, tf_max: float = TF_MAX, fix_roll: bool = True,
          staging_guess: float = 150.0, switch_guesses: tuple = (400.0, 1500.0), final_time_guess: float = 1700.0,
          min_thrust_acceleration_g: float = MIN_THRUST_ACCELERATION_G,
          coast_min_altitude: float | None = _bcb.COAST_MIN_ALTITUDE) -> Problem:
    """The stage 1 – staging – burn–coast–burn problem (module docstring). ``tf_max`` bounds every time;
    ``min_thrust_acceleration_g``: the floor of stage 1 and both stage-2 burns [g0]; ``fix_roll`` pins the
    roll about the thrust axis (a flat direction, :func:`._ascent3d.add_roll_constraint`);
    ``min_thrust_acceleration_g`` may also be a (stage 1, burn 1, burn 2) tuple."""
    atmosphere, aerodynamics = _ascent3d.smooth_atmosphere(), _ascent3d.aero_model(aero)
    problem = Problem(NAME, sense="maximize", description=DESCRIPTION, objective_units="m_o", objective_scale=0.05)
    floors_g = (min_thrust_acceleration_g if isinstance(min_thrust_acceleration_g, tuple)
                else (min_thrust_acceleration_g,) * 3)
    floors = tuple(g * STANDARD_GRAVITY for g in floors_g)
    common = dict(atmosphere=atmosphere, aerodynamics=aerodynamics, path_limits=path_limits, fix_roll=fix_roll,
                  mission=MISSION)
    t1, t2 = switch_guesses
    _bcb._burn_phase(problem, "stage1", t0=0.0, tf=Free(MIN_STAGE1_S, tf_max, guess=staging_guess), first=True,
                     min_thrust_acceleration=floors[0], min_duration=MIN_STAGE1_S, stage=0, **common)
    _bcb._burn_phase(problem, "burn1", t0=Free(MIN_STAGE1_S, tf_max, guess=staging_guess),
                     tf=Free(MIN_STAGE1_S, tf_max, guess=t1), first=False, min_thrust_acceleration=floors[1],
                     min_duration=_bcb.MIN_PHASE_S, stage=1, stacked_start=True, **common)
    # staging (Ch. 6.4): R, V continuous; burn 1's first node is fixed at stage 2's stacked mass
    problem.link("stage1", "burn1", continuous=["rx", "ry", "rz", "vx", "vy", "vz"], jumps={"m": (-math.inf, 0.0)})
    _bcb._burn_phase(problem, "glide", t0=Free(MIN_STAGE1_S, tf_max, guess=t1),
                     tf=Free(MIN_STAGE1_S, tf_max, guess=t1 + GLIDE_S), first=False, min_thrust_acceleration=0.0,
                     min_duration=_bcb.MIN_PHASE_S,
                     max_thrust_acceleration=_bcb.GLIDE_MAX_THRUST_ACCELERATION_G * STANDARD_GRAVITY, stage=1,
                     **common)
    problem.link("burn1", "glide", continuous=list(_ascent3d.STATES))
    # fixed length: a free split between glide and Kepler arc would be a flat direction (single-stage module)
    problem.add_boundary_constraint(_bcb.GLIDE_ROW, lambda ev: ev["glide"].tf - ev["glide"].t0, equals=GLIDE_S,
                                    scale=GLIDE_S)
    _bcb._burn_phase(problem, "burn2", t0=Free(MIN_STAGE1_S, tf_max, guess=t2),
                     tf=Free(MIN_STAGE1_S, tf_max, guess=final_time_guess), first=False,
                     min_thrust_acceleration=floors[2], min_duration=_bcb.MIN_PHASE_S, stage=1, **common)
    _bcb._add_coast(problem, tf_max=tf_max, min_altitude=coast_min_altitude, mission=MISSION)
    _bcb._add_orbit_insertion(problem, mission=MISSION, last="burn2")
    return problem


# ------------------------------------------------------------------------------------------------------
# Seed and guess
# ------------------------------------------------------------------------------------------------------
def single_phase_seed(points=None, *, aero: str = "simplified", verbose: bool = False):
    """The free-t_f two-phase (one polynomial per stage) optimum of the closure reading, from nothing (App. E
    guess + Rea's bootstrap, :func:`.guess.cold_start`); a :class:`~.guess.ColdStart`."""
    from ps_guidance.problems.rea.guess import cold_start as bootstrap
    return bootstrap(_printed, dict(SEED_POINTS) if points is None else points, second_order=False,
                     setup_kwargs={"specific_impulse": _k1.SPECIFIC_IMPULSE, "tf_max": SEED_TF_MAX, "aero": aero},
                     verbose=verbose)


def _plan_times(plan):
    """(staging, cut-off, Kepler start, ignition, {phase: (source phase, t0, tf)}) of a seed plan: a two-phase
    plan (stage 2 split at :func:`~.ascent_single_stage_coast.coast_interval`, the glide its first ``GLIDE_S``)
    or one of this problem's."""
    if len(plan.phases) == len(PHASES):
        s1, b1, gl, b2 = (plan.phase(n) for n in PHASES)
        return s1.tf, b1.tf, gl.tf, b2.t0, {"stage1": (s1, 0.0, s1.tf), "burn1": (b1, b1.t0, b1.tf),
                                            "glide": (gl, gl.t0, gl.tf), "burn2": (b2, b2.t0, b2.tf)}
    stage1, stage2 = plan.phases
    t1, t2 = _bcb.coast_interval(plan)          # the last phase: stage 2
    tg = t1 + GLIDE_S
    return stage1.tf, t1, tg, t2, {"stage1": (stage1, 0.0, stage1.tf), "burn1": (stage2, stage2.t0, t1),
                                   "glide": (stage2, t1, tg), "burn2": (stage2, t2, stage2.tf)}


def guess_from_plan(problem, mesh, plan, *, coast_duration: float | None = None) -> Guess:
    """A seed plan (see :func:`_plan_times`) interpolated onto ``mesh`` (primal only): unit quaternions, the
    burns' thrust clipped to [floor, T_max], the glide's engine at half its trickle, the coast's ΔE from
    Kepler's equation. ``coast_duration`` sets the coast (ignition − cut-off) by shifting burn 2 in time."""
    _, t1, tg, t2, sources = _plan_times(plan)
    shift = 0.0 if coast_duration is None else max(t1 + coast_duration, tg + _bcb.MIN_PHASE_S) - t2
    vehicle = MISSION.vehicle
    phases = _bcb.seed_phase_guesses(mesh, sources, PHASES, shift=shift, max_thrust=vehicle.max_thrust,
                                     min_thrust_acceleration_g=MIN_THRUST_ACCELERATION_G)
    start = sources["glide"][0].interpolate(np.array([tg]))
    r0 = np.array([float(np.ravel(start[f"r{a}"])[0]) for a in "xyz"])
    v0 = np.array([float(np.ravel(start[f"v{a}"])[0]) for a in "xyz"])
    delta_e = _bcb.eccentric_anomaly_change(r0, v0, (t2 + shift) - tg, vehicle.planet.mu)
    return Guess(mesh, phases, {COAST_PARAMETER: delta_e})


# ------------------------------------------------------------------------------------------------------
# Solver, cold start, N continuation
# ------------------------------------------------------------------------------------------------------
def make_mesh(problem=None, points=None, segments=1):
    """``points``: {phase: N} (missing phases take :data:`DEFAULT_POINTS`) or one N for stage 1 and burn 1
    (glide 8, burn 2 N/2, at least 10); ``segments``: int (stage 1 and burn 1) or {phase: segments}."""
    from ps_guidance.transcription import Mesh, PhaseMesh
    if points is None:
        points = dict(DEFAULT_POINTS)
    elif not isinstance(points, dict):
        points = {"stage1": int(points), "burn1": int(points), "glide": DEFAULT_POINTS["glide"],
                  "burn2": max(10, int(points) // 2)}
    points = {**DEFAULT_POINTS, **points}
    seg = segments if isinstance(segments, dict) else {"stage1": segments, "burn1": segments}
    return Mesh(tuple((name, PhaseMesh.uniform(int(points[name]), int(seg.get(name, 1)))) for name in PHASES))


def build_solver(points=None, *, segments=1, setup_kwargs=None, second_order: bool = False,
                 continuous_controls: bool = True, solver_options=None):
    """(problem, solver) on the mesh of ``points``/``segments`` (:func:`make_mesh`); IPOPT's adaptive barrier
    update unless ``solver_options`` says otherwise (as the single-stage module: far fewer iterations from a
    single-phase seed)."""
    from ps_guidance.solve import Solver, SolverOptions
    from ps_guidance.transcription import TranscriptionOptions, transcribe
    if solver_options is None:
        solver_options = SolverOptions(ipopt={"mu_strategy": "adaptive"})
    problem = setup(**dict(setup_kwargs or {}))
    mesh = make_mesh(problem, points, segments)
    options = TranscriptionOptions(second_order=second_order, continuous_controls=continuous_controls)
    return problem, Solver(transcribe(problem, mesh, options), solver_options)


def solve_from(solver, problem, plan, *, coast_duration: float | None = None, max_iter: int = 3000,
               attempts: int = 3, history=None, label: str = "", verbose: bool = False):
    """Solve ``solver`` from ``plan`` (two-phase seed or this problem's), feeding an unconverged result back as
    its own guess (Rea Ch. 7.2 step 4). ``coast_duration``: hold the coast, or None (free)."""
    return _bcb.solve_from(solver, problem, plan, coast_duration=coast_duration, max_iter=max_iter,
                           attempts=attempts, history=history, label=label, verbose=verbose,
                           guess_builder=guess_from_plan, phases=PHASES, formulation="stage 1 + burn-coast-burn")


def cold_start(points=None, *, segments=1, second_order: bool = False, continuous_controls: bool = True,
               plan=None, setup_kwargs=None, max_iter: int = 3000, solver_options=None, verbose: bool = False):
    """Solve from nothing (module docstring); ``plan``: a seed plan instead of :func:`single_phase_seed`.
    Returns a :class:`~.guess.ColdStart` whose ``seed`` is the plan it started from."""
    from ps_guidance.problems.rea.guess import ColdStart
    history = []
    setup_kwargs = dict(setup_kwargs or {})
    if plan is None:
        seed = single_phase_seed(aero=setup_kwargs.get("aero", "simplified"), verbose=verbose)
        plan, history = seed.solution, list(seed.history)
    problem, solver = build_solver(points, segments=segments, setup_kwargs=setup_kwargs, second_order=second_order,
                                   continuous_controls=continuous_controls, solver_options=solver_options)
    solution = solve_from(solver, problem, plan, max_iter=max_iter, history=history, verbose=verbose)
    return ColdStart(solution, solver, problem, tuple(history), seed=plan)


#: (points, segments) of the N continuation: stage 1 and stage-2 burn 1 on 1 × 20, 3 × 20, 3 × 30, 3 × 40
N_CONTINUATION = (({"stage1": 20, "burn1": 20, "glide": 8, "burn2": 10}, 1),
                  ({"stage1": 20, "burn1": 20, "glide": 8, "burn2": 10}, 3),
                  ({"stage1": 30, "burn1": 30, "glide": 10, "burn2": 12}, 3),
                  ({"stage1": 40, "burn1": 40, "glide": 10, "burn2": 12}, 3))


def solve_on_mesh(plan, points, segments=1, *, aero: str = "simplified", final_time_s: float | None = None,
                  max_iter: int = 1500):
    """``plan`` re-solved on the mesh ``points``/``segments``, t_f held if given (None: free, ≥ 100 s): first
    warm (primal and dual resampled: stays in the plan's basin), then, if that fails or the plan has another
    phase structure, from the interpolated primal. Returns (solution, CPU s, IPOPT iterations of all tries)."""
    problem, solver = build_solver(points, segments=segments, setup_kwargs={"aero": aero})
    _bcb.hold(solver, final_time_s=final_time_s)
    start = time.process_time()
    solution, iterations = None, 0
    if len(plan.phases) == len(PHASES):
        solution = solver.solve(plan, max_iter=max_iter)
        iterations += solution.iterations
    if solution is None or not solution.success:
        history = []
        solution = solve_from(solver, problem, plan, max_iter=max_iter, attempts=2, history=history)
        iterations += sum(r.iterations for r in history)
    return solution, time.process_time() - start, iterations


def converge_in_n(plan, *, aero: str = "simplified", meshes=N_CONTINUATION, final_time_s: float | None = None,
                  max_iter: int = 1500):
    """The N continuation of one optimum: ``plan`` re-solved on each of ``meshes`` in turn, each seeded by
    the last converged one. Returns [(mesh description, solution, CPU s, iterations)]."""
    rows, previous = [], plan
    for points, segments in meshes:
        solution, cpu, iterations = solve_on_mesh(previous, points, segments, aero=aero, final_time_s=final_time_s,
                                                  max_iter=max_iter)
        rows.append((solution.mesh.describe(), solution, cpu, iterations))
        if solution.success:
            previous = solution
    return rows


# ------------------------------------------------------------------------------------------------------
# Figures of a solution
# ------------------------------------------------------------------------------------------------------
def phase_summary(solution) -> dict:
    """:func:`.ascent_single_stage_coast.phase_summary` of stage 2 (cut-off, coast, glide and Kepler parts,
    burn 2, the coast orbit, the floors' slack, the patched-conic check with this vehicle's exhaust velocity)
    plus the staging figures: staging time, stage 1's propellant left at staging (0: burnt out), the
    staging altitude and speed, and the smallest slack of stage 1's thrust floor."""
    out = _bcb.phase_summary(solution, mission=MISSION)
    s1 = solution.phase("stage1")
    vehicle, planet = MISSION.vehicle, MISSION.vehicle.planet
    x = s1.final()
    floor = MIN_THRUST_ACCELERATION_G * STANDARD_GRAVITY
    out.update(staging_s=float(s1.tf),
               stage1_propellant_left_kg=float(x["m"]) - vehicle.stage_mass_bounds(0)[0],
               staging_altitude_km=(float(np.linalg.norm([x["rx"], x["ry"], x["rz"]])) - planet.radius) / 1e3,
               staging_speed_m_s=float(np.linalg.norm([x["vx"], x["vy"], x["vz"]])),
               stage1_floor_slack_g=float(np.min(np.asarray(s1.controls["T"]) / np.asarray(s1.states["m"]) - floor))
               / STANDARD_GRAVITY,
               final_mass_kg=float(solution.phase("burn2").final()["m"]),
               dry_mass_margin_kg=float(solution.phase("burn2").final()["m"]) - vehicle.final_dry_mass)
    return out


kepler_start, coast_samples, coast_drag_check = _bcb.kepler_start, _bcb.coast_samples, _bcb.coast_drag_check
fix_coast_duration, hold = _bcb.fix_coast_duration, _bcb.hold
