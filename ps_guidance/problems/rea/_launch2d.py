"""The 2-D launch of Rea (2001) Ch. 4–5 (Table 4.1) in three coordinate systems, one builder.

Fly a single stage from 10 m altitude, 10 m/s straight up, at maximum thrust, to the 400 km circular
orbit over the non-rotating Table 7.1 Earth with Rea's exponential atmosphere, minimising the propellant
fraction F = (m_o - m_f)/m_o (eq. 4.1). Path limits: |T| ≤ T_max, q ≤ 14 kPa, |a_sensed| ≤ 3 g with
a_sensed = (T + D)/m. Node-1 states and controls are fixed (T = T_max, vertical).

Coordinates (the models in :mod:`ps_guidance.models.planar_launch`):

* ``cartesian`` (eq. 4.5): states R_x, R_y, V_x, V_y, m; controls T_x, T_y. Launch point on +x
  (up = +x at t = 0, downrange towards +y). Burnout: |R| = R_f, |V| = V_f, R·V = 0 (boundary rows).
  D²: pairs (R_x, V_x), (R_y, V_y) (eqs. 5.18–5.30).
* ``radial_transverse`` (eq. 4.35): states R, θ, V_R, V_θ, m; controls T_R, T_θ. Burnout by bounds
  R_f, V_Rf = 0, V_θf = V_f. For D² (eqs. 5.43–5.54) the transverse velocity is carried as the range
  rate ω = θ̇ = V_θ/R, so that θ̈ = ω̇ = (T_θ + D_θ)/(mR) - 2 V_R ω/R (eq. 5.34); pairs (R, V_R), (θ, ω).
* ``normal_tangential`` (eq. 4.61): states R, θ, V, γ, m; controls T ∈ [0, T_max], α (thrust angle from
  the velocity vector). Burnout by bounds R_f, V_f, γ_f = 0. No D² form exists (Ch. 5).

[ours] In the Cartesian and radial-transverse forms the mass flow |T|/(g0 Isp) is written as
T²/sqrt(T² + ε²)/(g0 Isp) with ε = 1e-3 T_max: exactly 0 in a coast, smooth at T = 0 (|T| is not
differentiable there, and a coast is part of the optimum), and within 5e-7 (relative) of |T| at full
thrust, 5e-3 at 10 % throttle.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ps_guidance.models import (REA_PLANAR_LAUNCH, STANDARD_GRAVITY, cartesian_dynamics, normal_tangential_dynamics,
                                planar_dynamic_pressure, radial_transverse_dynamics)
from ps_guidance.ocp import Free, Phase, Problem
from ps_guidance.problems.rea._nlp import NlpExtras
from ps_guidance.problems.rea.guess import BootstrapStage, phase_times, polar_ascent_guess
from ps_guidance.solve import Guess, PhaseGuess

VEHICLE = REA_PLANAR_LAUNCH
R_P = VEHICLE.planet.radius
MU = VEHICLE.planet.mu
T_MAX = VEHICLE.max_thrust
R_F = VEHICLE.target_radius
V_F = VEHICLE.target_speed
M_0 = VEHICLE.initial_mass
V_UNIT = math.sqrt(MU / R_P)          # 7909.8 m/s, Rea eq. 3.29
A_MAX = VEHICLE.max_sensed_acceleration_g * STANDARD_GRAVITY
THRUST_EPS = 1e-3 * T_MAX
COORDINATES = ("cartesian", "radial_transverse", "normal_tangential")

#: App. E free choices (not given in the thesis): final time and range-angle guesses.
GUESS_FINAL_TIME = 500.0              # s
GUESS_RANGE_ANGLE = 0.2               # rad

BOOTSTRAP = (BootstrapStage(points=12, setup_kwargs={"path_limits": False}, max_iter=500),
             BootstrapStage(points=None, setup_kwargs={"path_limits": False}, max_iter=1000))


def _mass_flow(tx, ty):
    t2 = tx * tx + ty * ty
    return -t2 / ca.sqrt(t2 + THRUST_EPS ** 2) / VEHICLE.exhaust_velocity


def setup_launch(coordinates: str, *, path_limits: bool = True, d2_form: bool = False, name: str,
                 description: str) -> Problem:
    """Build the Table 4.1 problem in ``coordinates`` (see module docstring). ``d2_form`` only changes the
    radial-transverse state set (ω instead of V_θ) so the D² pairs exist."""
    if coordinates not in COORDINATES:
        raise ValueError(f"coordinates must be one of {COORDINATES}")
    problem = Problem(name, sense="minimize", description=description, objective_units="-", objective_scale=0.1)
    phase = problem.add_phase(Phase("ascent", t0=0.0, tf=Free(50.0, 3000.0, guess=GUESS_FINAL_TIME),
                                    time_units="s", time_scale=1000.0))
    r0, v0 = R_P + VEHICLE.initial_altitude, VEHICLE.initial_speed
    mass = dict(units="kg", lower=VEHICLE.min_mass, upper=M_0, initial=M_0, scale=M_0, description="mass")
    if coordinates == "cartesian":
        phase.add_state("Rx", units="m", initial=r0, scale=R_P, description="position, launch vertical")
        phase.add_state("Ry", units="m", initial=0.0, scale=R_P, description="position, downrange")
        phase.add_state("Vx", units="m/s", initial=v0, scale=V_UNIT)
        phase.add_state("Vy", units="m/s", initial=0.0, scale=V_UNIT)
        phase.add_state("m", **mass)
        phase.add_control("Tx", units="N", lower=-T_MAX, upper=T_MAX, scale=T_MAX, initial=T_MAX)
        phase.add_control("Ty", units="N", lower=-T_MAX, upper=T_MAX, scale=T_MAX, initial=0.0)

        def rates(x, u):
            (drx, dry, dvx, dvy, _), drag = cartesian_dynamics(x.Rx, x.Ry, x.Vx, x.Vy, x.m, u.Tx, u.Ty, VEHICLE)
            return {"Rx": drx, "Ry": dry, "Vx": dvx, "Vy": dvy, "m": _mass_flow(u.Tx, u.Ty)}, drag

        def air(x, u):
            _, (dx, dy) = cartesian_dynamics(x.Rx, x.Ry, x.Vx, x.Vy, x.m, u.Tx, u.Ty, VEHICLE)
            h = ca.sqrt(x.Rx ** 2 + x.Ry ** 2) - R_P
            return (planar_dynamic_pressure(h, x.Vx ** 2 + x.Vy ** 2, VEHICLE),
                    ((u.Tx + dx) / x.m) ** 2 + ((u.Ty + dy) / x.m) ** 2, u.Tx ** 2 + u.Ty ** 2)

        problem.add_boundary_constraint("burnout radius |R|^2 = R_f^2",
                                        lambda ev: (ev.final.Rx ** 2 + ev.final.Ry ** 2) / R_F ** 2, equals=1.0)
        problem.add_boundary_constraint("burnout speed |V|^2 = V_f^2",
                                        lambda ev: (ev.final.Vx ** 2 + ev.final.Vy ** 2) / V_F ** 2, equals=1.0)
        problem.add_boundary_constraint("burnout flight-path angle R.V = 0",
                                        lambda ev: (ev.final.Rx * ev.final.Vx + ev.final.Ry * ev.final.Vy) / (R_F * V_F),
                                        equals=0.0)
        phase.declare_second_order("Rx", "Vx")   # used only with TranscriptionOptions(second_order=True)
        phase.declare_second_order("Ry", "Vy")
    elif coordinates == "radial_transverse":
        phase.add_state("R", units="m", lower=R_P, initial=r0, final=R_F, shift=R_P, scale=1e5,
                        description="radius (altitude = R - R_P)")
        phase.add_state("theta", units="rad", initial=0.0, scale=1.0, description="range angle")
        phase.add_state("VR", units="m/s", initial=v0, final=0.0, scale=V_UNIT, description="radial velocity")
        if d2_form:
            phase.add_state("omega", units="rad/s", initial=0.0, final=V_F / R_F, scale=V_UNIT / R_P,
                            description="range rate dθ/dt = V_θ/R")
        else:
            phase.add_state("Vtheta", units="m/s", initial=0.0, final=V_F, scale=V_UNIT, description="transverse velocity")
        phase.add_state("m", **mass)
        phase.add_control("TR", units="N", lower=-T_MAX, upper=T_MAX, scale=T_MAX, initial=T_MAX)
        phase.add_control("Ttheta", units="N", lower=-T_MAX, upper=T_MAX, scale=T_MAX, initial=0.0)

        def _vtheta(x):
            return x.R * x.omega if d2_form else x.Vtheta

        def rates(x, u):
            vt = _vtheta(x)
            (dr, dth, dvr, dvt, _), drag = radial_transverse_dynamics(x.R, x.theta, x.VR, vt, x.m, u.TR, u.Ttheta,
                                                                      VEHICLE)
            out = {"R": dr, "theta": dth, "VR": dvr, "m": _mass_flow(u.TR, u.Ttheta)}
            if d2_form:
                out["omega"] = (dvt - x.VR * x.omega) / x.R
            else:
                out["Vtheta"] = dvt
            return out, drag

        def air(x, u):
            vt = _vtheta(x)
            _, (dr_, dt_) = radial_transverse_dynamics(x.R, x.theta, x.VR, vt, x.m, u.TR, u.Ttheta, VEHICLE)
            return (planar_dynamic_pressure(x.R - R_P, x.VR ** 2 + vt ** 2, VEHICLE),
                    ((u.TR + dr_) / x.m) ** 2 + ((u.Ttheta + dt_) / x.m) ** 2, u.TR ** 2 + u.Ttheta ** 2)

        if d2_form:
            phase.declare_second_order("R", "VR")
            phase.declare_second_order("theta", "omega")
    else:
        if d2_form:
            raise ValueError("the normal-tangential form has no D² variant (Rea Ch. 5)")
        phase.add_state("R", units="m", lower=R_P, initial=r0, final=R_F, shift=R_P, scale=1e5)
        phase.add_state("theta", units="rad", initial=0.0, scale=1.0)
        phase.add_state("V", units="m/s", lower=1.0, initial=v0, final=V_F, scale=V_UNIT, description="speed")
        phase.add_state("gamma", units="rad", lower=-math.pi, upper=math.pi, initial=math.pi / 2, final=0.0,
                        scale=1.0, description="flight-path angle from the local horizontal")
        phase.add_state("m", **mass)
        phase.add_control("T", units="N", lower=0.0, upper=T_MAX, scale=T_MAX, initial=T_MAX,
                          description="thrust magnitude")
        phase.add_control("alpha", units="rad", lower=-math.pi, upper=math.pi, scale=1.0, initial=0.0,
                          description="thrust angle from the velocity vector")

        def rates(x, u):
            (dr, dth, dv, dg, dm), drag = normal_tangential_dynamics(x.R, x.theta, x.V, x.gamma, x.m, u.T, u.alpha,
                                                                     VEHICLE)
            return {"R": dr, "theta": dth, "V": dv, "gamma": dg, "m": dm}, drag

        def air(x, u):
            _, drag = normal_tangential_dynamics(x.R, x.theta, x.V, x.gamma, x.m, u.T, u.alpha, VEHICLE)
            return (planar_dynamic_pressure(x.R - R_P, x.V ** 2, VEHICLE),
                    ((u.T * ca.cos(u.alpha) - drag) / x.m) ** 2 + (u.T * ca.sin(u.alpha) / x.m) ** 2, None)

    @phase.dynamics
    def launch(t, x, u, p):
        return rates(x, u)[0]

    phase.add_monotonic_constraint("m", "decreasing")      # Rea eq. 6.26 (core, was an NLP-level addition)

    if coordinates != "normal_tangential":
        phase.add_path_constraint("thrust magnitude |T|^2 <= T_max^2", lambda t, x, u, p: air(x, u)[2],
                                  upper=T_MAX ** 2, units="N^2")
    if path_limits:
        phase.add_path_constraint("max dynamic pressure", lambda t, x, u, p: air(x, u)[0],
                                  upper=VEHICLE.max_dynamic_pressure, units="Pa")
        phase.add_path_constraint("max sensed acceleration |a|^2 <= (3 g0)^2", lambda t, x, u, p: air(x, u)[1],
                                  upper=A_MAX ** 2, units="m^2/s^4")
    problem.mayer(lambda ev: (M_0 - ev.final.m) / M_0)
    return problem


def initial_controls(coordinates: str) -> dict:
    """Node-1 controls (Rea Ch. 4: straight up at maximum thrust); ``setup_launch`` fixes them with the
    core's ``add_control(..., initial=...)`` (the values are repeated there)."""
    return {"cartesian": {"Tx": T_MAX, "Ty": 0.0}, "radial_transverse": {"TR": T_MAX, "Ttheta": 0.0},
            "normal_tangential": {"T": T_MAX, "alpha": 0.0}}[coordinates]


def extras_for(coordinates: str) -> NlpExtras:
    """Nothing left to add at NLP level: node-1 controls and mass monotonicity are declared in the problem
    (core API). Kept for callers of the old bootstrap hook."""
    return NlpExtras()


def appendix_e_guess(problem: Problem, mesh, coordinates: str, *, final_time: float = GUESS_FINAL_TIME,
                     range_angle: float = GUESS_RANGE_ANGLE) -> Guess:
    """Rea App. E cubic guess converted to ``coordinates``."""
    t = phase_times(mesh, "ascent", 0.0, final_time)
    k = 0.5 * VEHICLE.drag_coefficient * VEHICLE.reference_area
    g = polar_ascent_guess(t, final_time, planet_radius=R_P, mu=MU, h0=VEHICLE.initial_altitude,
                           v_r0=VEHICLE.initial_speed, v_theta0=0.0, h_f=VEHICLE.target_altitude, theta_f=range_angle,
                           m0=M_0, m_final=VEHICLE.min_mass, max_thrust=T_MAX,
                           exhaust_velocity=VEHICLE.exhaust_velocity,
                           drag_per_speed_squared=lambda h: k * VEHICLE.atmosphere.density(np.maximum(h, 0.0)))
    c, s = np.cos(g.theta), np.sin(g.theta)
    names = problem.phase("ascent").state_names
    if coordinates == "cartesian":
        states = {"Rx": g.r * c, "Ry": g.r * s, "Vx": g.v_r * c - g.v_theta * s, "Vy": g.v_r * s + g.v_theta * c}
        controls = {"Tx": g.t_r * c - g.t_theta * s, "Ty": g.t_r * s + g.t_theta * c}
    elif coordinates == "radial_transverse":
        states = {"R": g.r, "theta": g.theta, "VR": g.v_r}
        states["omega" if "omega" in names else "Vtheta"] = g.v_theta / g.r if "omega" in names else g.v_theta
        controls = {"TR": g.t_r, "Ttheta": g.t_theta}
    else:
        gamma = g.flight_path_angle
        alpha = np.angle(np.exp(1j * (np.arctan2(g.t_r, g.t_theta) - gamma)))
        states = {"R": g.r, "theta": g.theta, "V": np.maximum(g.speed, VEHICLE.initial_speed), "gamma": gamma}
        controls = {"T": g.thrust, "alpha": alpha}
    states["m"] = g.m
    return Guess(mesh, {"ascent": PhaseGuess(0.0, final_time, states, controls)}, {})


def trajectory_2d(solution, t) -> dict:
    """Altitude, speed, flight-path angle, mass, thrust magnitude, q and |a_sensed| (in g) at times ``t``
    from any of the three coordinate forms (numpy; for reports)."""
    phase = solution.phase("ascent")
    v = phase.interpolate(t)
    if "Rx" in v:
        r = np.hypot(v["Rx"], v["Ry"])
        speed = np.hypot(v["Vx"], v["Vy"])
        thrust = np.hypot(v["Tx"], v["Ty"])
        vr = (v["Rx"] * v["Vx"] + v["Ry"] * v["Vy"]) / r
        gamma = np.arcsin(np.clip(vr / speed, -1, 1))
        tvec = (v["Tx"], v["Ty"]); vvec = (v["Vx"], v["Vy"])
    elif "VR" in v:
        r = v["R"]
        vt = v["R"] * v["omega"] if "omega" in v else v["Vtheta"]
        speed = np.hypot(v["VR"], vt)
        thrust = np.hypot(v["TR"], v["Ttheta"])
        gamma = np.arctan2(v["VR"], vt)
        tvec = (v["TR"], v["Ttheta"]); vvec = (v["VR"], vt)
    else:
        r, speed, gamma, thrust = v["R"], v["V"], v["gamma"], v["T"]
        tvec = (thrust * np.cos(v["alpha"]), thrust * np.sin(v["alpha"])); vvec = (speed, 0.0 * speed)
    rho = VEHICLE.atmosphere.density(r - R_P)
    q = 0.5 * rho * speed ** 2
    k = 0.5 * rho * VEHICLE.drag_coefficient * VEHICLE.reference_area * speed
    ax = (tvec[0] - k * vvec[0]) / v["m"]
    ay = (tvec[1] - k * vvec[1]) / v["m"]
    return {"altitude": r - R_P, "speed": speed, "flight_path_angle": gamma, "mass": v["m"], "thrust": thrust,
            "dynamic_pressure": q, "sensed_acceleration_g": np.hypot(ax, ay) / STANDARD_GRAVITY}
