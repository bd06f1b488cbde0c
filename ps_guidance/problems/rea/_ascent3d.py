"""3-D Cartesian ascent of Rea (2001) Chs. 6–8, one builder for the two-stage (Ch. 7) and the single-stage
guidance (Ch. 8) vehicles.

Per phase (stage): states R = (rx, ry, rz) [m], V = (vx, vy, vz) [m/s] planet-centred inertial, m [kg];
controls T [N] and the attitude quaternion (qx, qy, qz, qw), **Hamilton, ROS order, body → inertial**
(the project convention of :mod:`ps_guidance.models.attitude`; Rea's (q1..q4) = (-qx, -qy, -qz, qw)).
Dynamics: :func:`ps_guidance.models.translational_dynamics` (eqs. 6.2, 6.6), rotating Earth and
co-rotating atmosphere (US 1976, smooth B-spline), simplified (Table 7.3) or smooth tabular aerodynamics.

Path constraints at every node (Table 7.5): q ≤ 15 kPa (eq. 6.21), |a_sensed| ≤ 4 g with a_sensed =
(T + A)/m (eq. 6.22, the form of Ch. 8.5.1), |q|² = 1 (eq. 6.20), and mass monotonicity m_{i+1} ≤ m_i
(eq. 6.26, core ``add_monotonic_constraint``). Node-1 state and controls fixed (eq. 6.51): App. D
launch state, T = T_max, App. D attitude. Staging (Ch. 6.4): R, V continuous, mass jump by bounds (the
next stage starts at its stacked mass), times ordered. Terminal (eqs. 6.30–6.37): |R| = R_f, |V| = V_f,
R·V = R_f V_f sin γ_f, h_z = R_f V_f cos γ_f cos i_f (node free). Objective: maximise m_f/m_o (Rea does
not write the 3-D cost; everything reported is the final mass fraction).

D² (Ch. 5.1, 6.14–6.18): the pairs (rx, vx), (ry, vy), (rz, vz) are declared, so
``TranscriptionOptions(second_order=True)`` drops V from the decision vector (9 n + 1 per phase).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ps_guidance.models import (EARTH_REA, STANDARD_GRAVITY, SimplifiedAerodynamics, body_to_inertial_components,
                                flight_quantities,
                                launch_initial_state, quaternion_from_matrix, quaternion_norm_squared,
                                sensed_acceleration_squared, terminal_constraint_residuals, translational_dynamics)
from ps_guidance.ocp import Free, Phase, Problem
from ps_guidance.problems.rea._nlp import NlpExtras
from ps_guidance.problems.rea.guess import cubic, phase_times, polar_ascent_guess
from ps_guidance.solve import Guess, PhaseGuess

STATES = ("rx", "ry", "rz", "vx", "vy", "vz", "m")
CONTROLS = ("T", "qx", "qy", "qz", "qw")
V_UNIT = math.sqrt(EARTH_REA.mu / EARTH_REA.radius)   # 7909.8 m/s (Rea eq. 3.29)


@lru_cache(maxsize=None)
def _smooth_us1976():
    from ps_guidance.models import SmoothAtmosphere
    return SmoothAtmosphere()


def smooth_atmosphere(density_scale: float = 1.0):
    """The CasADi US 1976 B-spline (built once per process, ~40 ms), its density times ``density_scale`` (a
    dispersed truth's air, or the planner's day-of-launch air)."""
    from ps_guidance.models import DensityScaledAtmosphere
    base = _smooth_us1976()
    return base if density_scale == 1.0 else DensityScaledAtmosphere(base, density_scale)


@lru_cache(maxsize=None)
def smooth_tabular_aero():
    from ps_guidance.models import SmoothTabularAerodynamics
    return SmoothTabularAerodynamics()


@lru_cache(maxsize=None)
def exact_atmosphere():
    from ps_guidance.models import UsStandardAtmosphere1976
    return UsStandardAtmosphere1976()


def aero_model(kind: str, *, smooth: bool = True):
    """"simplified" (Table 7.3) or "tabular" (generic launcher table; smooth CasADi or bilinear numpy)."""
    if kind == "simplified":
        return SimplifiedAerodynamics()
    if kind == "tabular":
        if smooth:
            return smooth_tabular_aero()
        from ps_guidance.models import TabularAerodynamics
        return TabularAerodynamics()
    raise ValueError("aero must be 'simplified' or 'tabular'")


def stage_names(mission) -> tuple:
    n = len(mission.vehicle.stages)
    return ("ascent",) if n == 1 else tuple(f"stage{i + 1}" for i in range(n))


def liftoff_controls(mission) -> dict:
    """Node-1 controls of Rea eq. 6.51: T = T_max and the App. D attitude (Hamilton, ROS order)."""
    q = launch_initial_state(mission.launch_site, mission.vehicle.planet).quaternion
    return {"T": mission.vehicle.max_thrust, "qx": float(q[0]), "qy": float(q[1]), "qz": float(q[2]),
            "qw": float(q[3])}


def _wind_at(x, wind):
    """The air's velocity relative to the co-rotating atmosphere at the node (``wind``: an object with
    ``components(rx, ry, rz)``, e.g. :class:`~ps_guidance.models.airdata.AltitudeWindProfile`; None: still air,
    Rea's model)."""
    return (0.0, 0.0, 0.0) if wind is None else wind.components(x.rx, x.ry, x.rz)


def ascent_flight_quantities(x, u, *, planet, atmosphere, aerodynamics, wind=None, attitude=None):
    """Force-model quantities (q, sensed acceleration, ...) at one node of a 3-D ascent phase: ``x``/``u``
    are the phase's state/control namespaces (rx..vz, m / T, qx..qw); ``wind`` see :func:`_wind_at`;
    ``attitude``: the body frame when the controls carry no quaternion (a :class:`~ps_guidance.models.BodyAxes`)."""
    attitude = (u.qx, u.qy, u.qz, u.qw) if attitude is None else attitude
    return flight_quantities((x.rx, x.ry, x.rz), (x.vx, x.vy, x.vz), x.m, u.T, attitude,
                             planet=planet, atmosphere=atmosphere, aerodynamics=aerodynamics, wind=_wind_at(x, wind))


def ascent_rates(x, u, *, planet, atmosphere, aerodynamics, exhaust_velocity, wind=None, attitude=None) -> dict:
    """Named derivatives of the Ch. 6 Cartesian equations of motion, for ``phase.dynamics`` (``attitude``: see
    :func:`ascent_flight_quantities`)."""
    attitude = (u.qx, u.qy, u.qz, u.qw) if attitude is None else attitude
    rates = translational_dynamics((x.rx, x.ry, x.rz), (x.vx, x.vy, x.vz), x.m, u.T, attitude,
                                   planet=planet, atmosphere=atmosphere, aerodynamics=aerodynamics,
                                   exhaust_velocity=exhaust_velocity, wind=_wind_at(x, wind))
    out = dict(zip(("rx", "ry", "rz"), rates.position_rate))
    out.update(zip(("vx", "vy", "vz"), rates.velocity_rate))
    out["m"] = rates.mass_rate
    return out


def add_roll_constraint(phase, mission) -> None:
    """Pin the roll about the thrust axis (a flat direction of the NLP): body +Z in the launch plane."""
    normal = orbit_plane_axes(mission)[2]
    phase.add_path_constraint(
        "roll: body Z in the launch plane",
        lambda t, x, u, p, n=normal: sum(float(n[k]) * c for k, c in enumerate(
            body_to_inertial_components(u.qx, u.qy, u.qz, u.qw, 0.0, 0.0, 1.0))),
        lower=0.0, upper=0.0, scale=1.0)


def setup_ascent(mission, *, name: str, description: str, aero: str = "simplified", path_limits: bool = True,
                 final_time: Free, stage_time_guesses: tuple = (), fix_liftoff_controls: bool = True,
                 fix_roll: bool = False, final_mass_floor: float | None = None) -> Problem:
    """Build the Ch. 6 problem for ``mission`` (see module docstring). ``final_time`` bounds t_f;
    ``stage_time_guesses`` are the staging-time guesses of multi-stage vehicles. Node-1 controls (eq. 6.51)
    and mass monotonicity (eq. 6.26) are declared with the core API (``add_control(initial=...)``,
    ``add_monotonic_constraint``); ``fix_liftoff_controls=False`` leaves the first controls free.

    ``fix_roll`` [ours, not Rea]: the roll about body +X is (nearly) a null direction of the NLP for an
    axisymmetric vehicle (Rea Ch. 7: "the φ Euler angle is unconstrained"), one singular Hessian direction per
    node. With it, every node gets the row n·Z_body = 0 (body +Z in the launch plane, n its normal; at node 1
    Z is east, so the App. D attitude satisfies it), which fixes roll and nothing else while body +X stays
    off n. See docs/rea_problems.md (performance).

    ``final_mass_floor`` [ours]: replaces the last stage's lower mass bound (its dry mass) — a diagnostic
    relaxation ("phantom propellant") that measures how far an infeasible vehicle is from reaching the orbit."""
    vehicle, planet, target = mission.vehicle, mission.vehicle.planet, mission.target
    atmosphere, aerodynamics = smooth_atmosphere(), aero_model(aero)
    m0, t_max, v_exit = vehicle.initial_mass, vehicle.max_thrust, vehicle.exhaust_velocity
    start = launch_initial_state(mission.launch_site, planet)
    q_max = mission.limits.max_dynamic_pressure
    a_max = mission.limits.max_sensed_acceleration_g * STANDARD_GRAVITY
    problem = Problem(name, sense="maximize", description=description, objective_units="m_o", objective_scale=0.05)
    names = stage_names(mission)
    for index, phase_name in enumerate(names):
        last = index == len(names) - 1
        t0 = 0.0 if index == 0 else Free(1.0, final_time.upper, guess=stage_time_guesses[index - 1])
        tf = final_time if last else Free(1.0, final_time.upper, guess=stage_time_guesses[index])
        phase = problem.add_phase(Phase(phase_name, t0=t0, tf=tf, time_units="s", time_scale=1000.0))
        m_low, m_high = vehicle.stage_mass_bounds(index)
        if last and final_mass_floor is not None:
            m_low = float(final_mass_floor)
        first = index == 0
        for k, axis in enumerate("xyz"):
            phase.add_state(f"r{axis}", units="m", initial=float(start.position[k]) if first else None,
                            scale=planet.radius, description=f"inertial position {axis}")
        for k, axis in enumerate("xyz"):
            phase.add_state(f"v{axis}", units="m/s", initial=float(start.velocity[k]) if first else None,
                            scale=V_UNIT, description=f"inertial velocity {axis}")
        phase.add_state("m", units="kg", lower=m_low, upper=m_high, initial=m_high, scale=m0,
                        description="mass (stage + stages above)")
        liftoff = liftoff_controls(mission) if (first and fix_liftoff_controls) else {}
        phase.add_control("T", units="N", lower=0.0, upper=t_max, scale=t_max, initial=liftoff.get("T"),
                          description="thrust along body +X")
        for c in ("qx", "qy", "qz", "qw"):
            phase.add_control(c, units="-", lower=-1.0, upper=1.0, scale=1.0, initial=liftoff.get(c),
                              description="Hamilton body→inertial quaternion (ROS order)")
        for axis in "xyz":
            phase.declare_second_order(f"r{axis}", f"v{axis}")

        def _fq(x, u):
            return ascent_flight_quantities(x, u, planet=planet, atmosphere=atmosphere, aerodynamics=aerodynamics)

        phase.dynamics(lambda t, x, u, p: ascent_rates(x, u, planet=planet, atmosphere=atmosphere,
                                                       aerodynamics=aerodynamics, exhaust_velocity=v_exit))

        phase.add_monotonic_constraint("m", "decreasing")          # Rea eq. 6.26
        if fix_roll:
            add_roll_constraint(phase, mission)
        phase.add_path_constraint("unit quaternion |q|^2 = 1",
                                  lambda t, x, u, p: quaternion_norm_squared(u.qx, u.qy, u.qz, u.qw),
                                  lower=1.0, upper=1.0)
        if path_limits:
            phase.add_path_constraint("max dynamic pressure", lambda t, x, u, p: _fq(x, u).dynamic_pressure,
                                      upper=q_max, units="Pa")
            phase.add_path_constraint("max sensed acceleration |a|^2 <= (4 g0)^2",
                                      lambda t, x, u, p: sensed_acceleration_squared(_fq(x, u)),
                                      upper=a_max ** 2, units="m^2/s^4")
    if len(names) > 1:
        for a, b in zip(names[:-1], names[1:]):
            problem.link(a, b, continuous=["rx", "ry", "rz", "vx", "vy", "vz"], jumps={"m": (-math.inf, 0.0)})
    last = names[-1]
    scales = (target.radius ** 2, target.speed ** 2, target.radius * target.speed, target.radius * target.speed)
    labels = ("burnout radius |R|^2 = R_f^2", "burnout speed |V|^2 = V_f^2",
              "burnout flight-path angle R.V = R_f V_f sin(gamma_f)",
              "burnout inclination h_z = R_f V_f cos(gamma_f) cos(i_f)")
    for k, (label, scale) in enumerate(zip(labels, scales)):
        problem.add_boundary_constraint(
            label, (lambda k, scale: lambda ev: terminal_constraint_residuals(
                ev[last].final.rx, ev[last].final.ry, ev[last].final.rz, ev[last].final.vx, ev[last].final.vy,
                ev[last].final.vz, target)[k] / scale)(k, scale), equals=0.0, scale=1.0)
    problem.mayer(lambda ev: ev[last].final.m / m0)
    return problem


def extras_for(mission) -> NlpExtras:
    """Nothing left to add at NLP level: node-1 controls (eq. 6.51) and mass monotonicity (eq. 6.26) are
    declared in :func:`setup_ascent` with the core API. Kept (empty) for callers of the old hook."""
    return NlpExtras()


def orbit_plane_axes(mission):
    """(e1, e2, n): launch radial direction, the in-plane downrange direction (east at launch, the
    due-east plane whose inclination equals the launch latitude) and the plane normal."""
    start = launch_initial_state(mission.launch_site, mission.vehicle.planet)
    e1 = start.position / np.linalg.norm(start.position)
    east = np.cross([0.0, 0.0, 1.0], e1)
    e2 = east / np.linalg.norm(east)
    return e1, e2, np.cross(e1, e2), start


def appendix_e_guess(problem: Problem, mesh, mission, *, final_time: float, range_angle: float,
                     stage_times: tuple = ()) -> Guess:
    """Rea App. E for the 3-D problem: the polar cubic guess in the due-east orbit plane through the launch
    site, thrust from the radial-transverse dynamics, attitude with body +X along the thrust and body +Y
    along minus the orbit normal (App. D launch attitude at t = 0: X up, Y south, Z east). Mass: per
    stage a cubic from the stage's stacked mass to its burnout mass, ṁ = -T_max/V_exit at the start."""
    vehicle, planet = mission.vehicle, mission.vehicle.planet
    e1, e2, normal, start = orbit_plane_axes(mission)
    names = stage_names(mission)
    bounds = (0.0,) + tuple(stage_times) + (final_time,)
    k_drag = 0.5 * abs(vehicle.aerodynamics.axial_coefficient) * vehicle.reference_area
    density = exact_atmosphere()
    phases = {}
    previous_q = start.quaternion
    for index, name in enumerate(names):
        t = phase_times(mesh, name, bounds[index], bounds[index + 1])
        g = polar_ascent_guess(t, final_time, planet_radius=planet.radius, mu=planet.mu,
                               h0=mission.launch_site.altitude, v_r0=float(start.velocity @ e1),
                               v_theta0=float(start.velocity @ e2), h_f=mission.target.radius - planet.radius,
                               theta_f=range_angle, m0=vehicle.initial_mass, m_final=vehicle.final_dry_mass,
                               max_thrust=vehicle.max_thrust, exhaust_velocity=vehicle.exhaust_velocity,
                               drag_per_speed_squared=lambda h: k_drag * np.array(
                                   [density.density(max(float(x), 0.0)) for x in np.atleast_1d(h)]))
        m_low, m_high = vehicle.stage_mass_bounds(index)
        duration = bounds[index + 1] - bounds[index]
        mass, _, _ = cubic(t - bounds[index], duration, m_high, -vehicle.max_thrust / vehicle.exhaust_velocity,
                           m_low, 0.0)
        er = np.cos(g.theta)[:, None] * e1 + np.sin(g.theta)[:, None] * e2
        et = -np.sin(g.theta)[:, None] * e1 + np.cos(g.theta)[:, None] * e2
        r = g.r[:, None] * er
        v = g.v_r[:, None] * er + g.v_theta[:, None] * et
        thrust = g.t_r[:, None] * er + g.t_theta[:, None] * et
        magnitude = np.linalg.norm(thrust, axis=1)
        quaternions = np.empty((t.size, 4))
        for i in range(t.size):
            x_axis = thrust[i] / magnitude[i] if magnitude[i] > 1e-3 * vehicle.max_thrust else v[i] / np.linalg.norm(v[i])
            y_axis = -normal
            z_axis = np.cross(x_axis, y_axis)
            q = quaternion_from_matrix(np.column_stack([x_axis, y_axis, z_axis]))
            if q @ previous_q < 0.0:
                q = -q
            quaternions[i] = previous_q = q
        states = {f"r{a}": r[:, k] for k, a in enumerate("xyz")}
        states.update({f"v{a}": v[:, k] for k, a in enumerate("xyz")})
        states["m"] = np.clip(mass, m_low, m_high)
        controls = {"T": np.clip(magnitude, 0.0, vehicle.max_thrust)}
        controls.update({c: quaternions[:, k] for k, c in enumerate(("qx", "qy", "qz", "qw"))})
        phases[name] = PhaseGuess(bounds[index], bounds[index + 1], states, controls)
    return Guess(mesh, phases, {})
