"""Time-optimal rest-to-rest magnetic slew of NPSAT1 (Yan 2006, Sec. 3.3, Table 3.1, Eqs. 3.10–3.45).

States: inertial body rates ω1..ω3 (rad/s, body axes) and the scalar-last quaternion q1..q4 of the body
w.r.t. the orbit frame (LVLH: x along-track, y = −orbit normal, z nadir). Controls: torque-rod dipoles
m1..m3, |m_i| ≤ 30 A·m². Torque m × B with B from the tilted dipole rotating with the Earth, expressed in
the body frame (Eq. 3.19); no gravity gradient in the slew model (Yan's Eqs. 3.10–3.12).

    ω̇ = I⁻¹ (m × B_b) + Euler terms,   q̇ = Ω(ω_B/O) q,   ω_B/O = ω − R_bo (0, −ω0, 0)ᵀ

Rest in the orbit frame at both ends (Eqs. 3.20–3.25): q(t0) = (0, 0, 0, 1), q(tf) = (0, 0, sin β/2, cos β/2),
β = 180°, so ω(t0) = (0, −ω0, 0) and ω(tf) = (0, +ω0, 0). Minimise tf − t0 (Eq. 3.26); t0 free in
``setup()`` (Yan's benchmark), fixed with ``Solver.set_time`` in the real-time study. No quaternion norm
constraint (the dynamics preserve it; |q_i| ≤ 1.05 bounds only). ``free_final_scalar`` leaves q4(tf) free:
with |q| preserved, four fixed final components over-determine the NLP by one (the real-time NLP uses it).
``smoothing`` adds a log-barrier control cost (evaluated for warm starts, not used by default).

Yan: 232.7 s at t0 ≈ 1098.4 s (32 LGL points, DIDO). Our field geometry (α_G0 = 13.3°, θ'_m, φ'_m from
Wertz) gives 231.4 s at t0 ≈ 1086 s (see :mod:`.magnetic`, docs/yan.md).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ps_guidance.ocp import Free, Phase, Problem

from . import magnetic

NAME = "yan_npsat1_slew"
DESCRIPTION = "Yan (2006) 3.3: NPSAT1 time-optimal 180 deg rest-to-rest magnetic slew, |m_i| <= 30 A m^2"
REFERENCE_VALUE = 232.7
REFERENCE_UNITS = "s"
REFERENCE_SOURCE = ("Yan (2006), Sec. 3.3.4.2 (32 LGL points, t0 and tf free; t0* = 1098.4 s). Field "
                    "geometry partly unstated: alpha_G0 = 13.3 deg assumed (our optimum 231.4 s)")
REFERENCE_FIGURES = {
    "minimum_time_s": (232.7, "Yan (2006) Sec. 3.3.4.2"),
    "optimal_start_s": (1098.4, "Yan (2006) Sec. 3.3.4.2"),
    "local_minimum_s": (293.7, "Yan (2006) Sec. 3.3.4.4, Fig. 3.8 (100 cold starts at t0 = 1098.4 s)"),
    "slew_time_range_s": ((232.0, 450.0), "Yan (2006) Sec. 3.3.4.5, Fig. 3.14 (start times over one orbit)"),
    "cold_mean_cpu_s": (19.0, "Yan (2006) Sec. 3.3.4.5"),
    "warm_mean_cpu_s": (0.45, "Yan (2006) Sec. 3.3.4.5"),
    "cold_feasible_only_fraction": (0.011, "Yan (2006) Sec. 3.3.4.5"),
    "warm_feasible_only_fraction": (0.008, "Yan (2006) Sec. 3.3.4.5"),
}

ALTITUDE = 560e3                   # m (Table 3.1)
INCLINATION = math.radians(35.4)   # Table 3.1
RAAN = 0.0                         # Table 3.1
INERTIA = (5.0, 5.1, 2.0)          # kg m², principal (Table 3.1)
MAX_DIPOLE = 30.0                  # A m² (Table 3.1)
SLEW_ANGLE = math.pi               # β = 180°
RADIUS, ORBIT_RATE = magnetic.circular_orbit(ALTITUDE)
ORBIT_PERIOD = 2.0 * math.pi / ORBIT_RATE
START_GUESS = 1098.4               # s, Yan's optimal start
DURATION_GUESS = 240.0             # s
RATE_NAMES = ("w1", "w2", "w3")
QUATERNION_NAMES = ("q1", "q2", "q3", "q4")
STATE_NAMES = RATE_NAMES + QUATERNION_NAMES
CONTROL_NAMES = ("m1", "m2", "m3")


def body_field(t, q, greenwich_deg=magnetic.GREENWICH_ANGLE_DEG):
    """B in body axes (T) for scalar-last q (numpy arrays of shape (4,) or (4, n), or CasADi)."""
    b_o = magnetic.dipole_field_orbit(t, RADIUS, ORBIT_RATE, INCLINATION, RAAN, greenwich_deg)
    R = magnetic.orbit_to_body(*q)
    return [R[j][0] * b_o[0] + R[j][1] * b_o[1] + R[j][2] * b_o[2] for j in range(3)]


def rates(t, w, q, m, greenwich_deg=magnetic.GREENWICH_ANGLE_DEG):
    """(ω̇, q̇) as lists; numpy or CasADi arguments."""
    I1, I2, I3 = INERTIA
    b = body_field(t, q, greenwich_deg)
    torque = (m[1] * b[2] - m[2] * b[1], m[2] * b[0] - m[0] * b[2], m[0] * b[1] - m[1] * b[0])
    wdot = [torque[0] / I1 + (I2 - I3) / I1 * w[1] * w[2],
            torque[1] / I2 + (I3 - I1) / I2 * w[2] * w[0],
            torque[2] / I3 + (I1 - I2) / I3 * w[0] * w[1]]
    R = magnetic.orbit_to_body(*q)
    w_rel = [w[k] + ORBIT_RATE * R[k][1] for k in range(3)]     # ω_B/O = ω − R_bo (0, −ω0, 0)ᵀ
    qdot = magnetic.quaternion_rates(*q, *w_rel)
    return wdot, list(qdot)


def switching_functions(t, w, q, lam_w, greenwich_deg=magnetic.GREENWICH_ANGLE_DEG):
    """s1..s3 of Eqs. 3.33–3.35 (numpy, node arrays): H = 1 + Σ s_i m_i + …; optimal m_i = −30 sign(s_i)."""
    I1, I2, I3 = INERTIA
    B1, B2, B3 = body_field(t, q, greenwich_deg)
    return (lam_w[2] / I3 * B2 - lam_w[1] / I2 * B3,
            lam_w[0] / I1 * B3 - lam_w[2] / I3 * B1,
            lam_w[1] / I2 * B1 - lam_w[0] / I1 * B2)


def end_conditions(slew_angle: float = SLEW_ANGLE):
    """(initial, final) state dicts at rest in the orbit frame."""
    initial = {"w1": 0.0, "w2": -ORBIT_RATE, "w3": 0.0, "q1": 0.0, "q2": 0.0, "q3": 0.0, "q4": 1.0}
    qf = (0.0, 0.0, math.sin(slew_angle / 2), math.cos(slew_angle / 2))
    R = magnetic.orbit_to_body(*qf)
    final = {"w1": -ORBIT_RATE * R[0][1], "w2": -ORBIT_RATE * R[1][1], "w3": -ORBIT_RATE * R[2][1]}
    final.update(dict(zip(QUATERNION_NAMES, qf)))
    return initial, final


def setup(t0: float | None = None, greenwich_deg: float = magnetic.GREENWICH_ANGLE_DEG,
          slew_angle: float = SLEW_ANGLE, start_window: tuple = (800.0, 1400.0), smoothing: float | None = None,
          free_final_scalar: bool = False) -> Problem:
    """t0 None: free in ``start_window`` (Yan's benchmark); a float fixes it (real-time study).
    smoothing: if given, the runtime parameter ``smoothing`` = ε (its initial value) weights the barrier
    ε ∫ Σ −ln(1 − (m_i/m_max)²) dt added to the slew time."""
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION, objective_units="s", objective_scale=100.0)
    if smoothing is not None:
        problem.add_runtime_parameter("smoothing", float(smoothing), units="-")
    start = Free(start_window[0], start_window[1], guess=START_GUESS) if t0 is None else float(t0)
    t_guess = START_GUESS if t0 is None else float(t0)
    finish = Free(t_guess + 60.0, t_guess + 1200.0, guess=t_guess + DURATION_GUESS)
    slew = problem.add_phase(Phase("slew", t0=start, tf=finish, time_units="s", time_scale=1000.0,
                                   min_duration=30.0))
    initial, final = end_conditions(slew_angle)
    for name in RATE_NAMES:
        slew.add_state(name, units="rad/s", lower=-0.05, upper=0.05, initial=initial[name], final=final[name],
                       scale=0.01, guess=(initial[name], final[name]), description="inertial body rate")
    for name in QUATERNION_NAMES:
        fixed_end = None if (free_final_scalar and name == "q4") else final[name]
        slew.add_state(name, units="-", lower=-1.05, upper=1.05, initial=initial[name], final=fixed_end,
                       scale=1.0, guess=(initial[name], final[name]))
    for name in CONTROL_NAMES:
        slew.add_control(name, units="A*m^2", lower=-MAX_DIPOLE, upper=MAX_DIPOLE, scale=MAX_DIPOLE, guess=0.0,
                         description="torque-rod dipole moment")

    @slew.dynamics
    def attitude(t, x, u, p):
        wdot, qdot = rates(t, [x.w1, x.w2, x.w3], [x.q1, x.q2, x.q3, x.q4], [u.m1, u.m2, u.m3], greenwich_deg)
        out = dict(zip(RATE_NAMES, wdot))
        out.update(zip(QUATERNION_NAMES, qdot))
        return out

    if smoothing is not None:
        @slew.lagrange
        def control_barrier(t, x, u, p):
            return p.smoothing * sum(-ca.log(1.0 - (u[n] / MAX_DIPOLE) ** 2) for n in CONTROL_NAMES)

    problem.mayer(lambda ev: ev.tf - ev.t0)
    return problem


def random_guess(problem: Problem, mesh, rng: np.random.Generator, t0: float | None = None,
                 duration: float = DURATION_GUESS):
    """A cold guess in Yan's manner (Sec. 3.3.4.4: arbitrary guesses): states on the straight line between
    the end conditions, every dipole node uniform in [−30, 30] A·m². Used for the local-minimum census.
    (The problem's own guess, zero dipoles, is the default cold start: it reaches the 231.4 s optimum.)"""
    from ps_guidance.solve import Guess, PhaseGuess

    phase = problem.phases[0]
    t_start = float(phase.t0) if isinstance(phase.t0, (int, float)) else (START_GUESS if t0 is None else t0)
    if t0 is not None:
        t_start = float(t0)
    fractions = mesh["slew"].collocation_fractions
    initial, final = end_conditions()
    states = {n: initial[n] + (final[n] - initial[n]) * fractions for n in STATE_NAMES}
    controls = {n: rng.uniform(-MAX_DIPOLE, MAX_DIPOLE, fractions.size) for n in CONTROL_NAMES}
    return Guess(mesh, {"slew": PhaseGuess(t_start, t_start + duration, states, controls, None)}, {}, None)


def linear_guess(mesh, t0: float, duration: float = DURATION_GUESS):
    """The problem's own guess (straight line between the end conditions, zero dipoles) at start ``t0``."""
    from ps_guidance.solve import Guess, PhaseGuess

    fractions = mesh["slew"].collocation_fractions
    initial, final = end_conditions()
    states = {n: initial[n] + (final[n] - initial[n]) * fractions for n in STATE_NAMES}
    controls = {n: np.zeros(fractions.size) for n in CONTROL_NAMES}
    return Guess(mesh, {"slew": PhaseGuess(float(t0), float(t0) + duration, states, controls, None)}, {}, None)


__all__ = ["setup", "random_guess", "linear_guess", "rates", "body_field", "switching_functions", "end_conditions",
           "NAME", "DESCRIPTION", "ORBIT_RATE", "ORBIT_PERIOD"]
