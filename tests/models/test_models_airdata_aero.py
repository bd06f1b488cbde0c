"""Air data (Rea eqs. 6.80-6.106) and aerodynamic coefficient models (Table 7.3, eq. 6.104, generic table)."""
import math

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import (AeroTable, SimplifiedAerodynamics, SmoothTabularAerodynamics, TabularAerodynamics,
                                aerodynamic_angles, dynamic_pressure, relative_velocity)
from ps_guidance.models.aero_table import build_generic_launcher_table


def test_relative_velocity_is_v_minus_omega_cross_r():
    r, v, omega = np.array([4e6, 3e6, 2e6]), np.array([100.0, -50.0, 30.0]), 7.2722e-5
    expected = v - np.cross([0, 0, omega], r)
    np.testing.assert_allclose(relative_velocity(*r, *v, omega), expected, rtol=1e-15)
    np.testing.assert_allclose(relative_velocity(*r, *v, omega, wind=(1.0, 2.0, 3.0)), expected - [1, 2, 3])


def test_dynamic_pressure():
    assert dynamic_pressure(0.5, 100.0, 0.0, 0.0) == 2500.0


def test_aerodynamic_angle_identities_6_105_6_106():
    rng = np.random.default_rng(3)
    vb = rng.normal(size=(3, 50)) * [[300.0], [40.0], [40.0]] + [[400.0], [0], [0]]
    a = aerodynamic_angles(*vb)
    np.testing.assert_allclose(np.cos(a.total_angle_of_attack), np.cos(a.angle_of_attack) * np.cos(a.sideslip), atol=1e-14)
    np.testing.assert_allclose(np.tan(a.aerodynamic_roll), np.tan(a.sideslip) / np.sin(a.angle_of_attack), rtol=1e-9)


def test_simplified_model_table_7_3():
    aero = SimplifiedAerodynamics()
    assert (aero.axial_coefficient, aero.sideforce_slope, aero.normal_force_slope, aero.reference_area) == (-0.6, -4.0, -4.0, 61.0)
    alpha, beta = math.radians(3.0), math.radians(-2.0)
    vb = (100 * math.cos(beta) * math.cos(alpha), 100 * math.sin(beta), 100 * math.cos(beta) * math.sin(alpha))
    cx, cy, cz = aero.body_coefficients(*vb)
    assert (cx, cy, cz) == pytest.approx((-0.6, -4.0 * beta, -4.0 * alpha), rel=1e-12)


def test_shipped_table_is_the_documented_generator_output():
    mach, alpha, c_a, c_n = build_generic_launcher_table()
    table = AeroTable.generic_launcher()
    np.testing.assert_array_equal(table.mach, mach)
    np.testing.assert_array_equal(table.alpha_total_deg, alpha)
    np.testing.assert_allclose(table.axial, c_a, atol=1e-12)
    np.testing.assert_allclose(table.normal, c_n, atol=1e-12)
    assert table.reference_area == 61.0


def test_table_is_physically_plausible():
    t = AeroTable.generic_launcher()
    c_a0 = t.axial[:, 0]
    peak = t.mach[np.argmax(c_a0)]
    assert 1.0 <= peak <= 1.3 and c_a0.max() / c_a0[0] > 2.0        # transonic drag rise
    assert np.all(t.axial[:, t.alpha_total_deg == 90.0] == 0.0)       # no axial force broadside
    assert np.all(t.axial[:, -1] < 0)                                 # base-first flow reverses C_A
    slope = t.normal[:, 1] / math.radians(1.0)                        # C_N_alpha per rad
    assert np.all((slope > 2.0) & (slope < 4.0))
    assert t.mach[np.argmax(slope)] == pytest.approx(1.1)             # transonic peak of the normal-force slope
    assert np.all(t.normal[:, 1:-1] > 0)


def test_tabular_body_coefficients_direction_eq_6_104():
    aero = TabularAerodynamics()
    alpha_tot, phi, mach = math.radians(6.0), math.radians(30.0), 2.0
    vb = (300 * math.cos(alpha_tot), 300 * math.sin(alpha_tot) * math.sin(phi), 300 * math.sin(alpha_tot) * math.cos(phi))
    c_a, c_n = aero.axial_normal(mach, alpha_tot)
    np.testing.assert_allclose(aero.body_coefficients(*vb, mach), (-c_a, -c_n * math.sin(phi), -c_n * math.cos(phi)), rtol=1e-12)
    # table node value exactly: M = 2, alpha_tot = 6 deg
    t = AeroTable.generic_launcher()
    assert c_n == pytest.approx(t.normal[t.mach == 2.0, t.alpha_total_deg == 6.0][0], rel=1e-12)
    assert aero.body_coefficients(50.0, 0.0, 0.0, 0.5) == (-0.3, 0.0, 0.0)


@pytest.fixture(scope="module")
def smooth_aero():
    return SmoothTabularAerodynamics()


def test_smooth_table_reproduces_nodes_and_stays_near_bilinear(smooth_aero):
    t = AeroTable.generic_launcher()
    m, a = np.meshgrid(t.mach, np.radians(t.alpha_total_deg), indexing="ij")
    c_a, c_n = smooth_aero.axial_normal(m.ravel(), a.ravel())
    np.testing.assert_allclose(c_a, t.axial.ravel(), atol=1e-9)
    np.testing.assert_allclose(c_n, t.normal.ravel(), atol=1e-9)
    # mid-cells: spline vs bilinear differ by the interpolation error only
    mm = 0.5 * (t.mach[1:] + t.mach[:-1])
    aa = np.radians(0.5 * (t.alpha_total_deg[1:] + t.alpha_total_deg[:-1]))
    m2, a2 = np.meshgrid(mm, aa, indexing="ij")
    lin = TabularAerodynamics()
    ref = np.array([lin.axial_normal(x, y) for x, y in zip(m2.ravel(), a2.ravel())])
    s_a, s_n = smooth_aero.axial_normal(m2.ravel(), a2.ravel())
    assert np.max(np.abs(s_a - ref[:, 0])) < 0.03
    assert np.max(np.abs(s_n - ref[:, 1])) < 0.15


def test_smooth_table_derivatives_finite_at_zero_crossflow(smooth_aero):
    x = ca.SX.sym("x", 4)
    c = ca.vertcat(*smooth_aero.body_coefficients(x[0], x[1], x[2], x[3]))
    f = ca.Function("f", [x], [c, ca.jacobian(c, x), ca.hessian(c[2], x)[0]])
    for point in ([10.0, 0.0, 0.0, 0.03], [300.0, 0.0, 0.0, 1.0], [2000.0, 50.0, -80.0, 6.0]):
        for out in f(point):
            assert np.all(np.isfinite(np.array(out)))
    # at zero crossflow dC_Bz/dV_Bz = -C_N_alpha / |V_B|
    jac = np.array(f([300.0, 0.0, 0.0, 1.0])[1])
    t = AeroTable.generic_launcher()
    slope = t.normal[t.mach == 1.0, 1][0] / math.radians(1.0)
    assert -jac[2, 2] * 300.0 == pytest.approx(slope, rel=0.01)


def test_smooth_and_simplified_agree_on_sign_conventions(smooth_aero):
    vb = (300.0, 5.0, 10.0)
    simple = SimplifiedAerodynamics().body_coefficients(*vb)
    smooth = smooth_aero.body_coefficients(*vb, 0.9)
    assert np.all(np.sign(simple) == np.sign(smooth))
