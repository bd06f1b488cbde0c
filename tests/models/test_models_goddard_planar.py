"""Goddard (Tables 3.1-3.2) and 2-D launch (Table 4.1) data and dynamics."""
import math

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import (GODDARD_SINGLE_STAGE, GODDARD_TWO_STAGE, REA_PLANAR_LAUNCH, cartesian_dynamics,
                                goddard_dynamics, normal_tangential_dynamics, radial_transverse_dynamics)


def test_goddard_tables():
    g1, g2 = GODDARD_SINGLE_STAGE, GODDARD_TWO_STAGE
    assert g1.initial_mass == g2.initial_mass == 5000.0
    assert g1.max_thrust == pytest.approx(98_066.5)            # note §2.1 derived
    assert g1.exhaust_velocity == pytest.approx(2941.995)
    assert g1.stage_mass_bounds(0) == pytest.approx((2000.0, 5000.0))
    assert g2.stage_mass_bounds(0) == pytest.approx((3200.0, 5000.0))
    assert g2.stage_mass_bounds(1) == pytest.approx((800.0, 2000.0))
    assert (g1.drag_coefficient, g1.reference_area, g1.specific_impulse) == (0.2, 10.0, 300.0)


def test_goddard_dynamics_closed_form_and_negative_thrust_quirk():
    g = GODDARD_SINGLE_STAGE
    r, v, m, t = g.planet.radius + 5000.0, 300.0, 4000.0, 60_000.0
    dr, dv, dm = goddard_dynamics(r, v, m, t, g)
    drag = 0.5 * 1.225 * math.exp(-5000.0 / 8500.0) * v * v * 0.2 * 10.0
    assert dv == pytest.approx((t - drag) / m - g.planet.mu / r**2, rel=1e-14)
    assert dr == v and dm == pytest.approx(-t / 2941.995)
    assert goddard_dynamics(r, v, m, -t, g)[2] > 0                          # thesis bounds: T < 0 adds mass
    assert goddard_dynamics(r, v, m, -t, g, negative_thrust_adds_mass=False)[2] < 0
    x = ca.SX.sym("x", 4)
    f = ca.Function("f", [x], [ca.vertcat(*goddard_dynamics(x[0], x[1], x[2], x[3], g))])
    np.testing.assert_allclose(np.array(f([r, v, m, t])).ravel(), [dr, dv, dm], rtol=1e-14)


def test_planar_table_4_1():
    p = REA_PLANAR_LAUNCH
    assert p.max_thrust == pytest.approx(1.4710e6, rel=1e-4)
    assert p.min_mass == pytest.approx(1000.0)
    assert p.target_speed == pytest.approx(7672.61, abs=0.01)
    assert (p.max_dynamic_pressure, p.max_sensed_acceleration_g) == (14_000.0, 3.0)


def test_three_coordinate_systems_agree():
    """The same physical state and thrust in Cartesian, radial-transverse and normal-tangential form gives the
    same inertial acceleration (an independent check of eqs. 4.5, 4.35, 4.61)."""
    veh = REA_PLANAR_LAUNCH
    r, theta, gamma, v, m = veh.planet.radius + 30e3, 0.4, math.radians(25.0), 1500.0, 60_000.0
    thrust, alpha = 1.2e6, math.radians(-3.0)
    e_r = np.array([math.cos(theta), math.sin(theta)])
    e_t = np.array([-math.sin(theta), math.cos(theta)])
    vel = v * (math.sin(gamma) * e_r + math.cos(gamma) * e_t)
    u_v = vel / v
    u_n = math.cos(gamma) * e_r - math.sin(gamma) * e_t  # normal to V, towards increasing gamma
    t_vec = thrust * (math.cos(alpha) * u_v + math.sin(alpha) * u_n)
    cart, _ = cartesian_dynamics(*(r * e_r), *vel, m, *t_vec, veh)
    acc_cart = np.array(cart[2:4])
    v_r, v_t = vel @ e_r, vel @ e_t
    rt, _ = radial_transverse_dynamics(r, theta, v_r, v_t, m, t_vec @ e_r, t_vec @ e_t, veh)
    # inertial acceleration from polar rates: a_r = dV_R - V_t^2/R, a_t = dV_t + V_R V_t / R
    acc_rt = (rt[2] - v_t**2 / r) * e_r + (rt[3] + v_r * v_t / r) * e_t
    np.testing.assert_allclose(acc_rt, acc_cart, rtol=1e-12, atol=1e-10)
    nt, _ = normal_tangential_dynamics(r, theta, v, gamma, m, thrust, alpha, veh)
    # dV along u_v; V (dgamma + dtheta) along the normal (gamma is measured from the rotating local horizontal)
    acc_nt = nt[2] * u_v + v * (nt[3] - nt[1]) * (-u_n) * -1
    np.testing.assert_allclose(acc_nt, acc_cart, rtol=1e-12, atol=1e-10)
    assert cart[4] == pytest.approx(rt[4]) and rt[4] == pytest.approx(nt[4])
