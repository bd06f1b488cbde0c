"""Inverted pendulum on a cart, one receding-horizon window (Yan 2006, Ch. 2.4, Eqs. 2.93–2.99).

    ẋ = v
    v̇ = (U − b v − ½ m L ω² sin θ + ¾ m g cos θ sin θ) / c
    θ̇ = ω
    ω̇ = (3/(2L)) [cos θ · v̇ + g sin θ],      c = M + m − ¾ m cos²θ

(a uniform rod of full length L pivoted at its lower end, θ = 0 upright; a positive θ is corrected by a
negative force). J = ½∫(XᵀQX + R U²) dt over a fixed 10-s window, |U| ≤ 3 N, X(t0) = measured state,
X(t0 + T) = 0 (Yan: "we force terminal constraints at the end of each horizon").

Q is not in the seed: Q = I₄ (SI, rad) is our choice; it reproduces the described behaviour (force starts
at −3 N, pendulum still by ≈3 s, cart back by ≈6 s). R = 1 is stated (Sec. 2.4.3).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ps_guidance.ocp import Phase, Problem

NAME = "yan_pendulum"
DESCRIPTION = "Yan (2006) 2.4: inverted pendulum on a cart, 10-s window from 15 deg, |U| <= 3 N, X(T) = 0"
# Yan gives no objective value for the pendulum; the figures he does give are in REFERENCE_FIGURES.
REFERENCE_VALUE = None
REFERENCE_UNITS = "N s^2-weighted"
REFERENCE_SOURCE = "Yan (2006), Sec. 2.4.3 (no objective value printed)"
REFERENCE_FIGURES = {
    "initial_force_N": (-3.0, "Yan (2006) Fig. 2.5 prose: control reaches the lower limit at the first stage"),
    "pendulum_settle_s": (3.0, "Yan (2006) Fig. 2.7 prose: pendulum almost still after 3 s"),
    "cart_settle_s": (6.0, "Yan (2006) Fig. 2.7 prose: cart back to zero after 6 s"),
}

CART_MASS = 0.5         # kg, M
POLE_MASS = 0.5         # kg, m
FRICTION = 0.1          # N s/m, b
LENGTH = 0.6            # m, L (full rod length; pivot at one end)
GRAVITY = 9.8           # m/s² (Yan's value)
MAX_FORCE = 3.0         # N, |U| bound (Eq. 2.97)
HORIZON = 10.0          # s, receding window (Sec. 2.4.2)
INITIAL_ANGLE = math.radians(15.0)   # Eq. 2.98
STATE_NAMES = ("x", "v", "theta", "omega")
STATE_UNITS = ("m", "m/s", "rad", "rad/s")
CONTROL_NAME = "cart_force"
Q_DIAGONAL = (1.0, 1.0, 1.0, 1.0)    # our choice (seed gap), SI units with rad
R_WEIGHT = 1.0                       # stated, Sec. 2.4.3


def accelerations(v, theta, omega, force, sin=np.sin, cos=np.cos):
    """(v̇, ω̇) of Eqs. 2.94/2.96; ``sin``/``cos`` from numpy or casadi."""
    s, c_th = sin(theta), cos(theta)
    c = CART_MASS + POLE_MASS - 0.75 * POLE_MASS * c_th * c_th
    vdot = (force - FRICTION * v - 0.5 * POLE_MASS * LENGTH * omega * omega * s
            + 0.75 * POLE_MASS * GRAVITY * c_th * s) / c
    omegadot = 1.5 / LENGTH * (c_th * vdot + GRAVITY * s)
    return vdot, omegadot


def derivative(t: float, state: np.ndarray, force: float) -> np.ndarray:
    """Numpy state rate [ẋ, v̇, θ̇, ω̇] (prediction, filter and simulation)."""
    _, v, theta, omega = state
    vdot, omegadot = accelerations(v, theta, omega, force)
    return np.array([v, vdot, omega, omegadot])


def casadi_dynamics() -> ca.Function:
    """f(x[4], u) as a CasADi function (Jacobians for the inner loop and the filter)."""
    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u")
    vdot, omegadot = accelerations(x[1], x[2], x[3], u, ca.sin, ca.cos)
    return ca.Function("pendulum_f", [x, u], [ca.vertcat(x[1], vdot, x[3], omegadot)], ["x", "u"], ["xdot"])


def costate_control(theta, lam_v, lam_omega, r_weight: float = R_WEIGHT) -> np.ndarray:
    """Minimum-principle control, Eqs. 2.102–2.103 with the 1.5/L correction (the seed prints 1.5 L):
    U = sat(Λ), Λ = −(λ_v + (3/(2L)) cos θ λ_ω)/(R c)."""
    theta = np.asarray(theta)
    c = CART_MASS + POLE_MASS - 0.75 * POLE_MASS * np.cos(theta) ** 2
    lam = -(np.asarray(lam_v) + 1.5 / LENGTH * np.cos(theta) * np.asarray(lam_omega)) / (r_weight * c)
    return np.clip(lam, -MAX_FORCE, MAX_FORCE)


def setup(horizon: float = HORIZON, initial_angle: float = INITIAL_ANGLE, q_diagonal=Q_DIAGONAL,
          r_weight: float = R_WEIGHT, terminal_constraint: bool = True) -> Problem:
    """One window [0, horizon]; receding use moves it with ``Solver.set_time`` and
    ``Solver.fix_initial_state`` (see :mod:`ps_guidance.realtime.pendulum_guidance`)."""
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION, objective_units="-")
    window = problem.add_phase(Phase("window", t0=0.0, tf=float(horizon), time_units="s", time_scale=horizon))
    final = 0.0 if terminal_constraint else None
    initial = {"x": 0.0, "v": 0.0, "theta": float(initial_angle), "omega": 0.0}
    scales = {"x": 1.0, "v": 1.0, "theta": 0.3, "omega": 1.0}
    for name, units in zip(STATE_NAMES, STATE_UNITS):
        window.add_state(name, units=units, initial=initial[name], final=final, scale=scales[name],
                         guess=(initial[name], 0.0))
    window.add_control(CONTROL_NAME, units="N", lower=-MAX_FORCE, upper=MAX_FORCE, scale=MAX_FORCE, guess=0.0,
                       description="horizontal force on the cart")
    q = tuple(float(value) for value in q_diagonal)

    @window.dynamics
    def cart_pole(t, x, u, p):
        vdot, omegadot = accelerations(x.v, x.theta, x.omega, u.cart_force, ca.sin, ca.cos)
        return {"x": x.v, "v": vdot, "theta": x.omega, "omega": omegadot}

    @window.lagrange
    def quadratic(t, x, u, p):
        return 0.5 * (q[0] * x.x ** 2 + q[1] * x.v ** 2 + q[2] * x.theta ** 2 + q[3] * x.omega ** 2
                      + r_weight * u.cart_force ** 2)

    return problem


__all__ = ["setup", "derivative", "accelerations", "casadi_dynamics", "costate_control", "NAME", "DESCRIPTION"]
