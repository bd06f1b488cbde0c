"""Rea (2001) Ch. 8 single-stage guidance vehicle (Table 8.1) as a **burn – coast – burn** multi-phase problem
with free switch times (Rea Ch. 8.5.2 ideas 8/9: a coast with simplified dynamics) [ours: the thesis solves
one 20-node phase]. Same vehicle, physics, limits, terminal orbit and objective as :mod:`.ascent_single_stage`
(see :mod:`._ascent3d`).

Phases, in time order (R, V, m continuous; times ordered):

* ``burn1`` — lift-off to main-engine cut-off: controls T and the quaternion; q ≤ 15 kPa, |a| ≤ 4 g,
  |q|² = 1, mass monotonicity; node-1 state and controls fixed (eq. 6.51); a thrust-acceleration floor;
* ``glide`` — the first ``GLIDE_S`` = 100 s of the coast, through the top of the atmosphere: an LGL phase with
  the full dynamics (drag) and the same controls, the engine limited to a trickle T ≤ 10⁻⁴ g0·m (an LGL phase
  needs a free control to absorb its collocation residual, see below; what it burns is accounted and
  reported); its length is fixed (a free one would trade against the Kepler arc along a flat direction);
* the **exo-atmospheric coast** — no nodes: an exact Kepler arc (:func:`kepler_arc`, f and g functions in the
  eccentric-anomaly change ΔE, a static parameter ≥ 0) from the end of ``glide`` to the start of ``burn2``,
  with its time of flight; both ends above ``COAST_MIN_ALTITUDE`` (drag there < 0.1 m/s over a half orbit:
  :func:`coast_drag_check`), climbing at its start and ending before the next perigee, so its lowest point is
  an end;
* ``burn2`` — the insertion burn: burn 1's controls and limits with a floor, the terminal rows eqs. 6.30–6.37.

**Why this is well posed** [ours]. A first version had an LGL coast phase *without controls*: an LGL phase
with no free control is over-determined (N collocation rows per state plus the linked initial value for N
nodal values; the LGL differentiation matrix is singular), so IPOPT never converged and the coast collapsed
into burn 2. Here the only control-free piece is exact (Kepler), and each burn has a floor on the thrust
acceleration, T ≥ a_min·m (a linear row), so a burn cannot hide a coast; the floor is far below what the
optimum flies (lift-off 1.2 g, the burns end on the 4 g limit) and :func:`phase_summary` reports its slack.
The thrust switches sit on phase boundaries (free knots), so each phase is smooth apart from the
constraint-arc junctions of burn 1 and the mass fraction converges quickly in N (docs/rea_problems.md,
"Table 8.1 local optima").

The total coast (``COAST_ROW`` = ignition − cut-off, ≥ 0) can be held per solve (:func:`fix_coast_duration`)
without a rebuild: :func:`coast_continuation` maps the mass fraction against the coast length, whose local
maxima are the basins of the free problem. :func:`cold_start` seeds from the single-phase bootstrap
(:mod:`.ascent_single_stage`, 20 nodes) split at its longest low-thrust run.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ps_guidance.models import (STANDARD_GRAVITY, launch_initial_state, orbital_elements,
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
PHASES = ("burn1", "glide", "burn2")   # LGL phases; the Kepler coast lies between glide and burn2
DEFAULT_POINTS = {"burn1": 20, "glide": 8, "burn2": 10}
TF_MAX = 8000.0                  # s [ours]: well beyond a half-orbit coast, so t_f is never held by its bound
MIN_BURN1_S = 100.0              # s: burn 1 is the atmospheric ascent, it cannot be shorter
MIN_PHASE_S = 1.0                # s: glide and burn 2 (a finite LGL time map; 1 s means "absent")
GLIDE_S = 100.0                  # s: glide length (row ``GLIDE_ROW``) [ours]: from a ~95 km cut-off the
                                 # vehicle is then above ~140 km, where the Kepler coast neglects < 0.05 m/s
GLIDE_ROW = "glide length"
MIN_THRUST_ACCELERATION_G = 0.5  # g0: floor T >= a·m in burn 1 and burn 2 (module docstring) [ours]
GLIDE_MAX_THRUST_ACCELERATION_G = 1e-4   # g0: the glide's engine trickle T <= a·m (module docstring) [ours]
COAST_MIN_ALTITUDE = 120e3       # m: the Kepler coast is above this (US 1976: 2.2e-8 kg/m³, q < 1 Pa) [ours]
COAST_PARAMETER = "coast_dE"     # static parameter: eccentric-anomaly change over the Kepler coast [rad]
COAST_ROW = "coast duration"     # boundary row: ignition - cut-off [s]
SWITCH_THRESHOLD_G = 1.0         # g0: T/m below this marks the coast in a single-phase seed [ours]

REFERENCE_VALUE = _single.REFERENCE_VALUE
REFERENCE_UNITS = "m_o"
REFERENCE_SOURCE = _single.REFERENCE_SOURCE + " (single 20-node phase; this is our multi-phase formulation)"
OBJECTIVE_LABEL = "m_f/m_o"


def _states(phase, start, *, mission=None, stage: int = 0, stacked_start: bool | None = None):
    """R, V, m of a phase of ``mission`` (default :data:`MISSION`) flying on ``stage``'s mass bounds; R, V
    fixed to ``start`` if given; ``stacked_start``: the first node's mass is the stage's stacked mass (default:
    when ``start`` is given; a later stage's first phase sets it to True: the staging mass jump)."""
    mission = MISSION if mission is None else mission
    vehicle, planet = mission.vehicle, mission.vehicle.planet
    stacked_start = start is not None if stacked_start is None else stacked_start
    for k, axis in enumerate("xyz"):
        phase.add_state(f"r{axis}", units="m", initial=None if start is None else float(start.position[k]),
                        scale=planet.radius)
    for k, axis in enumerate("xyz"):
        phase.add_state(f"v{axis}", units="m/s", initial=None if start is None else float(start.velocity[k]),
                        scale=_ascent3d.V_UNIT)
    m_low, m_high = vehicle.stage_mass_bounds(stage)
    phase.add_state("m", units="kg", lower=m_low, upper=m_high, initial=m_high if stacked_start else None,
                    scale=vehicle.initial_mass)
    for axis in "xyz":
        phase.declare_second_order(f"r{axis}", f"v{axis}")


def _burn_phase(problem, name, *, t0, tf, first, atmosphere, aerodynamics, path_limits, fix_roll,
                min_thrust_acceleration, min_duration, max_thrust_acceleration=None, mission=None, stage: int = 0,
                stacked_start: bool | None = None, wind=None):
    """One LGL phase of the 3-D ascent of ``mission`` (default :data:`MISSION`) on ``stage``'s mass bounds
    (see :func:`_states`); ``first``: lift-off state and controls fixed (eq. 6.51); ``wind``: None (still air)
    or a profile with ``components(rx, ry, rz)`` (a dispersed truth's wind, for its open-loop optimum)."""
    mission = MISSION if mission is None else mission
    vehicle, planet = mission.vehicle, mission.vehicle.planet
    t_max, v_exit = vehicle.max_thrust, vehicle.exhaust_velocity
    start = launch_initial_state(mission.launch_site, planet)
    liftoff = _ascent3d.liftoff_controls(mission) if first else {}
    phase = problem.add_phase(Phase(name, t0=t0, tf=tf, time_units="s", time_scale=1000.0,
                                    min_duration=min_duration))
    _states(phase, start if first else None, mission=mission, stage=stage, stacked_start=stacked_start)
    phase.add_control("T", units="N", lower=0.0, upper=t_max, scale=t_max, initial=liftoff.get("T"),
                      description="thrust along body +X")
    for c in ("qx", "qy", "qz", "qw"):
        phase.add_control(c, units="-", lower=-1.0, upper=1.0, scale=1.0, initial=liftoff.get(c),
                          description="Hamilton body→inertial quaternion (ROS order)")

    def _fq(x, u):
        return _ascent3d.ascent_flight_quantities(x, u, planet=planet, atmosphere=atmosphere,
                                                  aerodynamics=aerodynamics, wind=wind)

    phase.dynamics(lambda t, x, u, p: _ascent3d.ascent_rates(x, u, planet=planet, atmosphere=atmosphere,
                                                             aerodynamics=aerodynamics, exhaust_velocity=v_exit,
                                                             wind=wind))
    phase.add_monotonic_constraint("m", "decreasing")
    phase.add_path_constraint("unit quaternion |q|^2 = 1",
                              lambda t, x, u, p: quaternion_norm_squared(u.qx, u.qy, u.qz, u.qw), lower=1.0, upper=1.0)
    if min_thrust_acceleration > 0.0:
        # linear in (T, m): a burn phase cannot hide a coast
        phase.add_path_constraint("burn: thrust acceleration T/m >= a_min",
                                  lambda t, x, u, p: u.T - min_thrust_acceleration * x.m, lower=0.0,
                                  units="N", scale=t_max)
    if max_thrust_acceleration is not None:
        # the glide is a coast: the engine may only trickle (the LGL residual a control-free phase lacks)
        phase.add_path_constraint("glide: thrust acceleration T/m <= a_glide",
                                  lambda t, x, u, p: u.T - max_thrust_acceleration * x.m, upper=0.0,
                                  units="N", scale=max_thrust_acceleration * vehicle.initial_mass)
    if fix_roll:
        _ascent3d.add_roll_constraint(phase, mission)
    if path_limits:
        phase.add_path_constraint("max dynamic pressure", lambda t, x, u, p: _fq(x, u).dynamic_pressure,
                                  upper=mission.limits.max_dynamic_pressure, units="Pa")
        a_max = mission.limits.max_sensed_acceleration_g * STANDARD_GRAVITY
        phase.add_path_constraint("max sensed acceleration |a|^2 <= (4 g0)^2",
                                  lambda t, x, u, p: sensed_acceleration_squared(_fq(x, u)), upper=a_max ** 2,
                                  units="m^2/s^4")
    return phase


# ------------------------------------------------------------------------------------------------------
# The coast: an exact Kepler arc (f and g functions in the eccentric-anomaly change)
# ------------------------------------------------------------------------------------------------------
def kepler_arc(r0, v0, delta_e, mu, *, backend=np):
    """(R, V, Δt) after an elliptic Kepler arc of eccentric-anomaly change ``delta_e`` from (``r0``, ``v0``)
    (3-sequences; floats or CasADi expressions with ``backend=casadi``). Battin's f and g functions:
    1/a = 2/r0 − v0²/μ, σ0 = R0·V0/√μ,
    √(μ/a³) Δt = ΔE − (1 − r0/a) sin ΔE + σ0/√a (1 − cos ΔE),  r = a + (r0 − a) cos ΔE + σ0 √a sin ΔE,
    f = 1 − a/r0 (1 − cos ΔE), g = Δt − √(a³/μ)(ΔE − sin ΔE), ḟ = −√(μa) sin ΔE/(r r0), ġ = 1 − a/r (1 − cos ΔE).
    Smooth in everything and exact at ΔE = 0 (a coast of zero length)."""
    sqrt, sin, cos = backend.sqrt, backend.sin, backend.cos
    radius0 = sqrt(r0[0] ** 2 + r0[1] ** 2 + r0[2] ** 2)
    speed0_sq = v0[0] ** 2 + v0[1] ** 2 + v0[2] ** 2
    a = 1.0 / _elliptic(2.0 / radius0 - speed0_sq / mu, backend)
    sigma0 = (r0[0] * v0[0] + r0[1] * v0[1] + r0[2] * v0[2]) / math.sqrt(mu)
    s_e, c_e = sin(delta_e), cos(delta_e)
    mean_motion = sqrt(mu / a ** 3)
    dt = (delta_e - (1.0 - radius0 / a) * s_e + sigma0 / sqrt(a) * (1.0 - c_e)) / mean_motion
    radius = a + (radius0 - a) * c_e + sigma0 * sqrt(a) * s_e
    f = 1.0 - a / radius0 * (1.0 - c_e)
    g = dt - (delta_e - s_e) / mean_motion
    f_dot = -sqrt(mu * a) * s_e / (radius * radius0)
    g_dot = 1.0 - a / radius * (1.0 - c_e)
    r = [f * r0[k] + g * v0[k] for k in range(3)]
    v = [f_dot * r0[k] + g_dot * v0[k] for k in range(3)]
    return r, v, dt


def _elliptic(inverse_semi_major_axis, backend):
    """1/a, kept positive in the NLP: an iterate may wander onto a hyperbola (no feasible point is one; the
    coast orbits are sub-orbital or transfer ellipses) and must not produce NaN there."""
    if backend is np:
        return inverse_semi_major_axis
    return backend.fmax(inverse_semi_major_axis, 1e-12)


def initial_eccentric_anomaly(r0, v0, mu, *, backend=np):
    """Eccentric anomaly E0 ∈ (−π, π] of (``r0``, ``v0``): e cos E0 = 1 − r0/a, e sin E0 = σ0/√a."""
    radius0 = backend.sqrt(r0[0] ** 2 + r0[1] ** 2 + r0[2] ** 2)
    a = 1.0 / _elliptic(2.0 / radius0 - (v0[0] ** 2 + v0[1] ** 2 + v0[2] ** 2) / mu, backend)
    sigma0 = (r0[0] * v0[0] + r0[1] * v0[1] + r0[2] * v0[2]) / math.sqrt(mu)
    return backend.arctan2(sigma0 / backend.sqrt(a), 1.0 - radius0 / a) if backend is np else \
        backend.atan2(sigma0 / backend.sqrt(a), 1.0 - radius0 / a)


def eccentric_anomaly_change(r0, v0, duration_s: float, mu: float) -> float:
    """ΔE ≥ 0 of a coast of ``duration_s`` from (``r0``, ``v0``) (numpy Newton on Kepler's equation)."""
    if duration_s <= 0.0:
        return 0.0
    delta_e = duration_s * math.sqrt(mu / (1.0 / (2.0 / np.linalg.norm(r0) - np.dot(v0, v0) / mu)) ** 3)
    for _ in range(50):
        _, _, dt = kepler_arc(r0, v0, delta_e, mu)
        r_now = np.linalg.norm(kepler_arc(r0, v0, delta_e, mu)[0])
        a = 1.0 / (2.0 / np.linalg.norm(r0) - np.dot(v0, v0) / mu)
        step = (dt - duration_s) / (r_now / math.sqrt(mu / a))      # dΔt/dΔE = r √(a/μ)
        delta_e -= step
        if abs(step) < 1e-13:
            break
    return float(delta_e)


def kepler_start(solution):
    """(R, V) at the start of the Kepler coast (end of the glide) of a burn–coast–burn solution."""
    x = solution.phase("glide").final()
    return np.array([x["rx"], x["ry"], x["rz"]]), np.array([x["vx"], x["vy"], x["vz"]])


def coast_samples(solution, count: int = 60):
    """(t, R (count×3), V (count×3)) along the Kepler coast of a burn–coast–burn solution (exact arc)."""
    mu = MISSION.vehicle.planet.mu
    r0, v0 = kepler_start(solution)
    t_start = solution.phase("glide").tf
    delta_e = float(solution.static_parameters[COAST_PARAMETER])
    t, rs, vs = [], [], []
    for de in np.linspace(0.0, delta_e, count):
        r, v, dt = kepler_arc(r0, v0, de, mu)
        t.append(t_start + float(dt)); rs.append(np.array(r, dtype=float)); vs.append(np.array(v, dtype=float))
    return np.array(t), np.array(rs), np.array(vs)


def _add_coast(problem, *, tf_max, min_altitude, mission=None):
    """The exo-atmospheric coast between ``glide`` and ``burn2``: mass continuous, times ordered, R and V of
    burn 2's first node = the Kepler arc from the end of the glide with ΔE = ``COAST_PARAMETER`` and its time
    of flight, both ends above ``min_altitude`` (drag neglected on the arc: :func:`coast_drag_check`)."""
    import casadi as ca
    planet = (MISSION if mission is None else mission).vehicle.planet
    mu = planet.mu
    problem.add_static_parameter(COAST_PARAMETER, units="rad", lower=0.0, upper=2.0 * math.pi, scale=1.0,
                                 guess=1.0, description="eccentric-anomaly change over the coast")
    problem.link("glide", "burn2", continuous=["m"], time_gap=(0.0, tf_max))

    def _cutoff(ev):
        f = ev["glide"].final
        return (f.rx, f.ry, f.rz), (f.vx, f.vy, f.vz)

    def _arc(ev):
        r0, v0 = _cutoff(ev)
        return kepler_arc(r0, v0, ev.p[COAST_PARAMETER], mu, backend=ca)

    for k, axis in enumerate("xyz"):
        problem.add_boundary_constraint(
            f"coast: r{axis} at ignition = Kepler arc",
            (lambda k, axis: lambda ev: getattr(ev["burn2"].initial, f"r{axis}") - _arc(ev)[0][k])(k, axis),
            equals=0.0, scale=planet.radius)
        problem.add_boundary_constraint(
            f"coast: v{axis} at ignition = Kepler arc",
            (lambda k, axis: lambda ev: getattr(ev["burn2"].initial, f"v{axis}") - _arc(ev)[1][k])(k, axis),
            equals=0.0, scale=_ascent3d.V_UNIT)
    problem.add_boundary_constraint("coast: time of flight on the arc",
                                    lambda ev: ev["burn2"].t0 - ev["glide"].tf - _arc(ev)[2], equals=0.0,
                                    scale=1000.0)
    problem.add_boundary_constraint(COAST_ROW, lambda ev: ev["burn2"].t0 - ev["burn1"].tf, lower=0.0,
                                    scale=1000.0)
    if min_altitude is not None:
        # the lowest point of an arc that starts climbing (γ ≥ 0) and ends before the next perigee
        # (E0 + ΔE ≤ 2π) is one of its ends
        def _radius(x):
            return ca.sqrt(x.rx ** 2 + x.ry ** 2 + x.rz ** 2)
        problem.add_boundary_constraint("coast: start above the atmosphere",
                                        lambda ev: _radius(ev["glide"].final) - planet.radius,
                                        lower=float(min_altitude), scale=1e5)
        problem.add_boundary_constraint("coast: ignition above the atmosphere",
                                        lambda ev: _radius(ev["burn2"].initial) - planet.radius,
                                        lower=float(min_altitude), scale=1e5)
        problem.add_boundary_constraint(
            "coast: climbing at its start (R.V >= 0)",
            lambda ev: sum(r * v for r, v in zip(*_cutoff(ev))) / (planet.radius * _ascent3d.V_UNIT),
            lower=0.0, scale=1.0)
        problem.add_boundary_constraint(
            "coast: ends before the next perigee (E0 + dE <= 2 pi)",
            lambda ev: initial_eccentric_anomaly(*_cutoff(ev), mu, backend=ca) + ev.p[COAST_PARAMETER],
            upper=2.0 * math.pi, scale=1.0)


def dispersed_mission(thrust_scale: float = 1.0, isp_scale: float = 1.0, mission=None):
    """``mission`` (default :data:`MISSION`) whose engine delivers ``thrust_scale`` × T_max at ``isp_scale`` ×
    Isp: the planning model of a truth with those dispersions (the truth scales the commanded thrust and the
    Isp the same way, models/truth.py). The lift-off mass is unchanged."""
    mission = MISSION if mission is None else mission
    if thrust_scale == 1.0 and isp_scale == 1.0:
        return mission
    engine = mission.vehicle.engine
    engine = replace(engine, thrust_to_weight=engine.thrust_to_weight * float(thrust_scale),
                     specific_impulse=engine.specific_impulse * float(isp_scale))
    return replace(mission, vehicle=replace(mission.vehicle, engine=engine))


def setup(*, aero: str = "simplified", path_limits: bool = True, tf_max: float = TF_MAX, fix_roll: bool = True,
          switch_guesses: tuple = (350.0, 900.0), final_time_guess: float = 960.0,
          min_thrust_acceleration_g: float = MIN_THRUST_ACCELERATION_G,
          coast_min_altitude: float | None = COAST_MIN_ALTITUDE, thrust_scale: float = 1.0,
          isp_scale: float = 1.0, density_scale: float = 1.0, wind=None) -> Problem:
    """The burn–coast–burn problem (module docstring). ``tf_max`` bounds every time;
    ``min_thrust_acceleration_g``: the burn floor in g0 (one value, or (burn 1, burn 2)); the coast row
    ``COAST_ROW`` is ≥ 0 here and can be fixed per solve (:func:`fix_coast_duration`).
    ``thrust_scale``/``isp_scale``/``density_scale``: the vehicle and air of a dispersed truth model
    (:class:`~ps_guidance.models.truth.Dispersions`; :func:`dispersed_mission`), for its open-loop optimum;
    ``wind``: its wind (an :class:`~ps_guidance.models.airdata.AltitudeWindProfile`; None: still air), in the
    dynamics and the q and sensed-acceleration limits of every burn and the glide."""
    mission = dispersed_mission(thrust_scale, isp_scale)
    atmosphere, aerodynamics = _ascent3d.smooth_atmosphere(density_scale), _ascent3d.aero_model(aero)
    problem = Problem(NAME, sense="maximize", description=DESCRIPTION, objective_units="m_o", objective_scale=0.05)
    floors = (min_thrust_acceleration_g if isinstance(min_thrust_acceleration_g, tuple)
              else (min_thrust_acceleration_g, min_thrust_acceleration_g))
    t1, t2 = switch_guesses
    _burn_phase(problem, "burn1", t0=0.0, tf=Free(MIN_BURN1_S, tf_max, guess=t1), first=True, mission=mission,
                atmosphere=atmosphere, aerodynamics=aerodynamics, path_limits=path_limits, fix_roll=fix_roll,
                min_thrust_acceleration=floors[0] * STANDARD_GRAVITY, min_duration=MIN_BURN1_S, wind=wind)
    _burn_phase(problem, "glide", t0=Free(MIN_BURN1_S, tf_max, guess=t1),
                tf=Free(MIN_BURN1_S, tf_max, guess=t1 + GLIDE_S), first=False, mission=mission, atmosphere=atmosphere,
                aerodynamics=aerodynamics, path_limits=path_limits, fix_roll=fix_roll, min_thrust_acceleration=0.0,
                min_duration=MIN_PHASE_S, max_thrust_acceleration=GLIDE_MAX_THRUST_ACCELERATION_G * STANDARD_GRAVITY,
                wind=wind)
    problem.link("burn1", "glide", continuous=list(_ascent3d.STATES))
    # a fixed length: the glide and the Kepler arc describe the same motion above the atmosphere, so a free
    # split between them would be a flat direction of the NLP
    problem.add_boundary_constraint(GLIDE_ROW, lambda ev: ev["glide"].tf - ev["glide"].t0, equals=GLIDE_S,
                                    scale=GLIDE_S)
    _burn_phase(problem, "burn2", t0=Free(MIN_BURN1_S, tf_max, guess=t2),
                tf=Free(MIN_BURN1_S, tf_max, guess=final_time_guess), first=False, mission=mission,
                atmosphere=atmosphere,
                aerodynamics=aerodynamics, path_limits=path_limits, fix_roll=fix_roll, wind=wind,
                min_thrust_acceleration=floors[1] * STANDARD_GRAVITY, min_duration=MIN_PHASE_S)
    _add_coast(problem, tf_max=tf_max, min_altitude=coast_min_altitude, mission=mission)
    _add_orbit_insertion(problem, mission=mission)
    return problem


def _add_orbit_insertion(problem, *, mission=None, last: str = "burn2") -> None:
    """The terminal rows eqs. 6.30–6.37 of ``mission``'s target (default :data:`MISSION`) at the end of phase
    ``last`` and the objective, maximise its final mass over the lift-off mass."""
    mission = MISSION if mission is None else mission
    target = mission.target
    scales = (target.radius ** 2, target.speed ** 2, target.radius * target.speed, target.radius * target.speed)
    labels = ("burnout radius |R|^2 = R_f^2", "burnout speed |V|^2 = V_f^2",
              "burnout flight-path angle R.V = R_f V_f sin(gamma_f)",
              "burnout inclination h_z = R_f V_f cos(gamma_f) cos(i_f)")
    for k, (label, scale) in enumerate(zip(labels, scales)):
        problem.add_boundary_constraint(
            label, (lambda k, scale: lambda ev: terminal_constraint_residuals(
                ev[last].final.rx, ev[last].final.ry, ev[last].final.rz, ev[last].final.vx,
                ev[last].final.vy, ev[last].final.vz, target)[k] / scale)(k, scale), equals=0.0, scale=1.0)
    m0 = mission.vehicle.initial_mass
    problem.mayer(lambda ev: ev[last].final.m / m0)


def fix_coast_duration(solver, duration_s: float | None) -> None:
    """Hold the coast at ``duration_s`` for the next solves of ``solver`` (None: free again, ≥ 0)."""
    if duration_s is None:
        solver.set_boundary_bounds(COAST_ROW, 0.0, math.inf)
    else:
        solver.set_boundary_bounds(COAST_ROW, float(duration_s), float(duration_s))


# ------------------------------------------------------------------------------------------------------
# Guess from a single-phase solution, cold start
# ------------------------------------------------------------------------------------------------------
def coast_interval(single_solution, threshold_g: float = SWITCH_THRESHOLD_G):
    """(t_cutoff, t_ignition) of a single-phase plan: the first and last node of its longest run of
    consecutive nodes with thrust acceleration T/m < ``threshold_g``·g0 (node values: a single polynomial
    tapers the thrust around a cut-off, and its tapered tail is what the burn floor excludes)."""
    ph = single_solution.phases[-1]
    low = np.asarray(ph.controls["T"]) / np.asarray(ph.states["m"]) < threshold_g * STANDARD_GRAVITY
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


def _plan_times(plan):
    """(cut-off, Kepler start, ignition, t_f, {phase: (source phase, t0, tf)}) of a seed plan: a single-phase
    plan (split at :func:`coast_interval`, the glide its first ``GLIDE_S``) or a burn–coast–burn one."""
    if len(plan.phases) == len(PHASES):
        b1, gl, b2 = (plan.phase(n) for n in PHASES)
        return b1.tf, gl.tf, b2.t0, b2.tf, {"burn1": (b1, 0.0, b1.tf), "glide": (gl, gl.t0, gl.tf),
                                            "burn2": (b2, b2.t0, b2.tf)}
    single = plan.phases[0]
    t1, t2 = coast_interval(plan)
    tg = t1 + GLIDE_S
    return t1, tg, t2, single.tf, {"burn1": (single, 0.0, t1), "glide": (single, t1, tg),
                                   "burn2": (single, t2, single.tf)}


def seed_phase_guesses(mesh, sources, names, *, shift: float, max_thrust: float,
                       min_thrust_acceleration_g: float = MIN_THRUST_ACCELERATION_G) -> dict:
    """Per-phase primal guesses from seed pieces ``sources[name] = (source phase, t_a, t_b)`` on ``mesh``:
    unit quaternions, the burns' thrust clipped to [floor, T_max], the glide's engine at half its trickle,
    ``burn2`` moved by ``shift`` seconds (the coast continuation)."""
    phases = {}
    for name in names:
        source, a, b = sources[name]
        v = source.interpolate(a + (b - a) * mesh[name].collocation_fractions)
        states = {n: np.asarray(v[n], dtype=float) for n in _ascent3d.STATES}
        controls = {n: np.asarray(v[n], dtype=float) for n in _ascent3d.CONTROLS}
        q = np.vstack([controls[c] for c in ("qx", "qy", "qz", "qw")])
        q /= np.linalg.norm(q, axis=0)
        controls.update({c: q[i] for i, c in enumerate(("qx", "qy", "qz", "qw"))})
        if name == "glide":
            controls["T"] = 0.5 * GLIDE_MAX_THRUST_ACCELERATION_G * STANDARD_GRAVITY * states["m"]
        else:
            floor = min_thrust_acceleration_g * STANDARD_GRAVITY * states["m"]
            controls["T"] = np.clip(controls["T"], np.minimum(floor, max_thrust), max_thrust)
        offset = shift if name == "burn2" else 0.0
        phases[name] = PhaseGuess(a + offset, b + offset, states, controls)
    return phases


def guess_from_plan(problem, mesh, plan, *, coast_duration: float | None = None) -> Guess:
    """A seed plan (single-phase or burn–coast–burn, see :func:`_plan_times`) interpolated onto ``mesh``
    (primal only), the coast's ΔE from Kepler's equation. ``coast_duration`` sets the coast (ignition −
    cut-off) to that length by shifting burn 2 in time: the continuation step."""
    t1, tg, t2, tf, sources = _plan_times(plan)
    shift = 0.0 if coast_duration is None else max(t1 + coast_duration, tg + MIN_PHASE_S) - t2
    t_max = MISSION.vehicle.max_thrust
    phases = seed_phase_guesses(mesh, sources, PHASES, shift=shift, max_thrust=t_max)
    start = sources["glide"][0].interpolate(np.array([tg]))
    r0 = np.array([float(np.ravel(start[f"r{a}"])[0]) for a in "xyz"])
    v0 = np.array([float(np.ravel(start[f"v{a}"])[0]) for a in "xyz"])
    delta_e = eccentric_anomaly_change(r0, v0, (t2 + shift) - tg, MISSION.vehicle.planet.mu)
    return Guess(mesh, phases, {COAST_PARAMETER: delta_e})


def make_mesh(problem=None, points=None, segments=1):
    """``points``: {phase: N} (older callers' ``"coast"`` entry is taken as the glide's), or one N for burn 1
    (glide 8, burn 2 N/2, at least 10); ``segments``: int (burn 1) or {phase: segments}."""
    from ps_guidance.transcription import Mesh, PhaseMesh
    points = dict(DEFAULT_POINTS) if points is None else points
    if not isinstance(points, dict):
        points = {"burn1": int(points), "glide": DEFAULT_POINTS["glide"], "burn2": max(10, int(points) // 2)}
    points = dict(points)
    points.setdefault("glide", points.pop("coast", DEFAULT_POINTS["glide"]))
    seg = segments if isinstance(segments, dict) else {"burn1": segments}
    return Mesh(tuple((name, PhaseMesh.uniform(int(points[name]), int(seg.get(name, 1)))) for name in PHASES))


def build_solver(points=None, *, segments=1, setup_kwargs=None, second_order: bool = False,
                 continuous_controls: bool = True, solver_options=None):
    """(problem, solver) on the mesh of ``points``/``segments`` (see :func:`make_mesh`); cold solves use
    IPOPT's adaptive barrier update unless ``solver_options`` says otherwise (from a single-phase seed:
    76 instead of 858 iterations at 20/8/10, same objective to 4 digits after the N continuation)."""
    from ps_guidance.solve import Solver, SolverOptions
    from ps_guidance.transcription import TranscriptionOptions, transcribe
    if solver_options is None:
        solver_options = SolverOptions(ipopt={"mu_strategy": "adaptive"})
    problem = setup(**dict(setup_kwargs or {}))
    mesh = make_mesh(problem, points, segments)
    return problem, Solver(transcribe(problem, mesh, TranscriptionOptions(second_order=second_order,
                                                                          continuous_controls=continuous_controls)),
                           solver_options)


def solve_from(solver, problem, plan, *, coast_duration: float | None = None, max_iter: int = 3000,
               attempts: int = 3, history=None, label: str = "", verbose: bool = False,
               guess_builder=None, phases: tuple = PHASES, formulation: str = "burn-coast-burn"):
    """Solve ``solver`` from ``plan`` (any phase structure), feeding an unconverged result back as its own
    guess (Rea Ch. 7.2 step 4). ``coast_duration``: fix the coast (continuation) or None (free).
    ``guess_builder``/``phases``/``formulation``: another chain built on this coast (the two-stage one in
    :mod:`.ascent_two_stage_coast`) passes its own guess function, phase names and history label."""
    from ps_guidance.problems.rea.guess import StageRecord
    guess_builder = guess_builder or guess_from_plan
    fix_coast_duration(solver, coast_duration)
    mesh = solver.transcribed.mesh
    guess = guess_builder(problem, mesh, plan,
                          coast_duration=coast_duration if len(plan.phases) == len(phases) else None)
    solution = None
    for attempt in range(attempts):
        solution = solver.solve(guess, max_iter=max_iter)
        if history is not None:
            history.append(StageRecord(f"{formulation} {mesh.describe()} {label} try {attempt + 1}",
                                       solution.status.value, solution.objective, solution.iterations,
                                       solution.solve_time_s))
        if verbose:
            print(f"  {mesh.describe()} {label} try {attempt + 1}: {solution.summary()}", flush=True)
        if solution.success:
            break
        guess = guess_builder(problem, mesh, solution)
    return solution


def cold_start(points=None, *, segments=1, second_order: bool = False, continuous_controls: bool = True,
               plan=None, setup_kwargs=None, max_iter: int = 3000, solver_options=None, verbose: bool = False):
    """Solve from nothing (module docstring); ``plan`` = a seed plan (single- or multi-phase) instead of the
    single-phase bootstrap. Returns a :class:`~.guess.ColdStart`."""
    from ps_guidance.problems.rea.guess import ColdStart, cold_start as single_cold_start

    history = []
    setup_kwargs = dict(setup_kwargs or {})
    if plan is None:
        aero = setup_kwargs.get("aero", "simplified")
        seed = single_cold_start(_single, 20, second_order=False, setup_kwargs={"aero": aero})
        plan, history = seed.solution, list(seed.history)
    problem, solver = build_solver(points, segments=segments, setup_kwargs=setup_kwargs, second_order=second_order,
                                   continuous_controls=continuous_controls, solver_options=solver_options)
    solution = solve_from(solver, problem, plan, max_iter=max_iter, history=history, verbose=verbose)
    return ColdStart(solution, solver, problem, tuple(history), seed=plan)


def coast_continuation(solver, problem, plan, durations, *, max_iter: int = 1500, verbose: bool = False):
    """Continuation over the coast length: solve with the coast held at each of ``durations`` in turn,
    each step seeded by the last converged one (stretched coast). Returns [(duration, solution)]; the
    mass-vs-coast curve, whose local maxima are the basins of the free problem."""
    out, previous = [], plan
    for duration in durations:
        solution = solve_from(solver, problem, previous, coast_duration=duration, max_iter=max_iter,
                              attempts=2, label=f"coast={duration:.0f}s", verbose=verbose)
        out.append((float(duration), solution))
        if solution.success:
            previous = solution
    fix_coast_duration(solver, None)
    return out


def phase_summary(solution, *, mission=None) -> dict:
    """Figures of a burn–coast–burn solution: mass fraction, t_f, engine cut-off and ignition times, coast
    (ignition − cut-off; glide and Kepler parts) and burn-2 lengths, the coast's sweep in orbit angle
    (180° = half an orbit); the osculating orbit at the start of the Kepler coast (altitude, flight-path
    angle, perigee/apogee altitudes, half its period); the smallest slack of the burn thrust floors (T/m −
    a_min in g0; > 0: the floor does not bind) and the propellant the glide uses; and the **patched-conic
    check**: the impulsive Δv that circularises that orbit at its apogee and the mass fraction it would
    leave, m·exp(−Δv/V_exit)/m_o, against the finite insertion burn. ``mission``: the vehicle flown (default
    :data:`MISSION`; a multi-stage one flies these three phases as its last stage)."""
    b1, gl, b2 = (solution.phase(n) for n in PHASES)
    vehicle = (MISSION if mission is None else mission).vehicle
    planet = vehicle.planet
    mu, m0 = planet.mu, vehicle.initial_mass
    r0, v0 = kepler_start(solution)
    m_coast = float(gl.final()["m"])
    el = orbital_elements(r0, v0, mu)
    r_a, a = el.apogee_radius, el.semi_major_axis
    dv_insertion = math.sqrt(mu / r_a) - math.sqrt(mu * (2.0 / r_a - 1.0 / a))
    floor = MIN_THRUST_ACCELERATION_G * STANDARD_GRAVITY
    slack = [float(np.min(np.asarray(p.controls["T"]) / np.asarray(p.states["m"]) - floor)) for p in (b1, b2)]
    x1, y = b1.final(), b2.initial()
    r_cut = np.array([x1["rx"], x1["ry"], x1["rz"]])
    r_ign = np.array([y["rx"], y["ry"], y["rz"]])
    normal = np.cross(r0, v0)
    cross = np.cross(r_cut, r_ign)
    sweep = math.atan2(float(np.linalg.norm(cross)) * math.copysign(1.0, float(cross @ normal)),
                       float(r_cut @ r_ign)) % (2.0 * math.pi)
    _, rs, _ = coast_samples(solution)
    return dict(mass_fraction=float(solution.objective), final_time_s=float(b2.tf), cutoff_s=float(b1.tf),
                ignition_s=float(b2.t0), coast_s=float(b2.t0 - b1.tf), glide_s=float(gl.tf - gl.t0),
                kepler_coast_s=float(b2.t0 - gl.tf), burn2_s=float(b2.tf - b2.t0),
                coast_sweep_deg=math.degrees(sweep),
                coast_delta_e_rad=float(solution.static_parameters[COAST_PARAMETER]),
                cutoff_mass_fraction=float(x1["m"] / m0),
                cutoff_altitude_km=(float(np.linalg.norm(r_cut)) - planet.radius) / 1e3,
                glide_propellant_kg=float(x1["m"]) - m_coast,
                coast_start_altitude_km=(el.radius - planet.radius) / 1e3,
                coast_start_flight_path_deg=math.degrees(el.flight_path_angle),
                coast_perigee_km=(el.perigee_radius - planet.radius) / 1e3,
                coast_apogee_km=(r_a - planet.radius) / 1e3,
                half_period_s=math.pi * math.sqrt(a ** 3 / mu),
                impulsive_insertion_dv_m_s=dv_insertion,
                impulsive_mass_fraction=m_coast / m0 * math.exp(-dv_insertion / vehicle.exhaust_velocity),
                burn1_floor_slack_g=slack[0] / STANDARD_GRAVITY, burn2_floor_slack_g=slack[1] / STANDARD_GRAVITY,
                min_coast_altitude_km=float(np.min(np.linalg.norm(rs, axis=1)) - planet.radius) / 1e3)


def coast_drag_check(solution, *, aero: str = "simplified", rtol: float = 1e-10) -> dict:
    """What neglecting drag on the Kepler coast costs: that coast flown on the truth model (exact US 1976,
    co-rotating atmosphere, ``aero`` at zero angle of attack, no thrust) from the planned start for the
    planned length, against the Kepler arc of the plan. Returns the position and velocity differences at
    ignition, the drag Δv (∫|D|/m dt) and the peak q on the coast."""
    from scipy.integrate import solve_ivp
    from ps_guidance.models import UsStandardAtmosphere1976
    planet = MISSION.vehicle.planet
    mu, omega = planet.mu, planet.rotation_rate
    atmosphere, aerodynamics = UsStandardAtmosphere1976(), _ascent3d.aero_model(aero, smooth=False)
    gl, b2 = solution.phase("glide"), solution.phase("burn2")
    r0, v0 = kepler_start(solution)
    mass = float(gl.final()["m"])

    def drag(r, v):
        altitude = float(np.linalg.norm(r)) - planet.radius
        vrel = np.array(relative_velocity(*r, *v, omega), dtype=float)
        speed = float(np.linalg.norm(vrel))
        q_dyn = 0.5 * float(atmosphere.density(altitude)) * speed ** 2
        mach = speed / float(atmosphere.speed_of_sound(altitude))
        cb = aerodynamics.body_coefficients(speed, 0.0, 0.0, mach)
        return q_dyn, q_dyn * aerodynamics.reference_area * float(np.ravel(cb)[0]) / speed * vrel

    def rhs(t, y):
        r, v = y[0:3], y[3:6]
        _, force = drag(r, v)
        return np.concatenate([v, -mu * r / np.linalg.norm(r) ** 3 + force / mass, [np.linalg.norm(force) / mass]])

    flown = solve_ivp(rhs, (gl.tf, b2.t0), np.concatenate([r0, v0, [0.0]]), method="DOP853", rtol=rtol, atol=1e-6,
                      dense_output=True)
    y = b2.initial()
    planned = np.array([y["rx"], y["ry"], y["rz"], y["vx"], y["vy"], y["vz"]])
    peak_q = max(drag(flown.sol(t)[0:3], flown.sol(t)[3:6])[0] for t in np.linspace(gl.tf, b2.t0, 400))
    return dict(position_error_m=float(np.linalg.norm(flown.y[0:3, -1] - planned[0:3])),
                velocity_error_m_s=float(np.linalg.norm(flown.y[3:6, -1] - planned[3:6])),
                drag_delta_v_m_s=float(flown.y[6, -1]), max_dynamic_pressure_pa=float(peak_q))


# ------------------------------------------------------------------------------------------------------
# Converging an optimum in N, holding t_f or the coast (the local-optima study and the flight yardsticks)
# ------------------------------------------------------------------------------------------------------
#: burn-1 points × segments, glide and burn-2 points of the N continuation (docs: 4 significant digits
#: are stable from 3 × 20 on)
N_CONTINUATION = (({"burn1": 20, "glide": 8, "burn2": 10}, 1), ({"burn1": 20, "glide": 8, "burn2": 10}, 3),
                  ({"burn1": 30, "glide": 10, "burn2": 12}, 3), ({"burn1": 40, "glide": 10, "burn2": 12}, 3))


def hold(solver, *, final_time_s: float | None = None, coast_duration_s: float | None = None,
         min_final_time_s: float = MIN_BURN1_S) -> None:
    """Hold t_f and/or the coast length for the next solves of ``solver`` (None: free; a free t_f is
    bounded below by ``min_final_time_s``)."""
    solver.set_time("burn2", tf=(final_time_s, final_time_s) if final_time_s is not None
                    else (min_final_time_s, TF_MAX))
    fix_coast_duration(solver, coast_duration_s)


def solve_on_mesh(plan, points, segments=1, *, aero: str = "simplified", final_time_s: float | None = None,
                  coast_duration_s: float | None = None, min_final_time_s: float = MIN_BURN1_S,
                  max_iter: int = 1500, setup_kwargs: dict | None = None):
    """``plan`` (any phase structure or mesh) re-solved on the mesh ``points``/``segments`` of burn 1, with t_f
    and/or the coast held if given: first warm (primal and dual resampled onto the new mesh: stays in the
    plan's basin), then, if that fails, cold from the interpolated primal. ``setup_kwargs``: more
    :func:`setup` arguments (e.g. a dispersed model). Returns (solution, CPU s)."""
    import time
    problem, solver = build_solver(points, segments={"burn1": segments},
                                   setup_kwargs={"aero": aero, **dict(setup_kwargs or {})})
    hold(solver, final_time_s=final_time_s, coast_duration_s=coast_duration_s, min_final_time_s=min_final_time_s)
    start = time.process_time()
    solution = None
    if len(plan.phases) == len(PHASES) and final_time_s is None and coast_duration_s is None:
        solution = solver.solve(plan, max_iter=max_iter)
    if solution is None or not solution.success:
        guess_plan = plan
        if final_time_s is not None and len(plan.phases) == len(PHASES):
            # move burn 2 to the held t_f (the coast absorbs the shift)
            coast_duration_s = coast_duration_s if coast_duration_s is not None else max(
                plan.phase("burn2").t0 - plan.phase("burn1").tf + final_time_s - plan.phase("burn2").tf,
                GLIDE_S + MIN_PHASE_S)
        fix_coast_duration(solver, coast_duration_s)
        solution = solve_from(solver, problem, guess_plan, coast_duration=coast_duration_s, max_iter=max_iter,
                              attempts=2)
        if final_time_s is not None:        # release the coast used to place burn 2, keep t_f held
            hold(solver, final_time_s=final_time_s, coast_duration_s=None)
            released = solver.solve(solution, max_iter=max_iter)
            if released.success or not solution.success:
                solution = released
    return solution, time.process_time() - start


def converge_in_n(plan, *, aero: str = "simplified", meshes=N_CONTINUATION, final_time_s: float | None = None,
                  coast_duration_s: float | None = None, min_final_time_s: float = MIN_BURN1_S,
                  max_iter: int = 1500, setup_kwargs: dict | None = None):
    """The N continuation of one basin: ``plan`` re-solved on each of ``meshes`` in turn (each seeded by the
    last converged one, t_f / coast held if given; ``setup_kwargs`` as :func:`solve_on_mesh`). Returns
    [(mesh description, solution, CPU s)]."""
    rows, previous = [], plan
    for points, segments in meshes:
        solution, cpu = solve_on_mesh(previous, points, segments, aero=aero, final_time_s=final_time_s,
                                      coast_duration_s=coast_duration_s, min_final_time_s=min_final_time_s,
                                      max_iter=max_iter, setup_kwargs=setup_kwargs)
        rows.append((solution.mesh.describe(), solution, cpu))
        if solution.success:
            previous = solution
    return rows
