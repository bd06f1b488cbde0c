"""Constants (Rea Table 7.1) and inverse-square gravity (eqs. 6.74-6.77)."""
import math

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import EARTH_REA, STANDARD_GRAVITY, gravity_acceleration, gravity_magnitude


def test_table_7_1_planet():
    assert EARTH_REA.radius == 6_371_000.0
    assert EARTH_REA.mu == 3.986012e14
    # Table 7.1 prints 7.2722e-5 = 2 pi / 86400 s (note V5); the defining expression is kept.
    assert EARTH_REA.rotation_rate == pytest.approx(7.2722e-5, abs=1e-9)
    assert EARTH_REA.rotation_rate == 2 * math.pi / 86400
    assert STANDARD_GRAVITY == 9.80665


def test_circular_speed_400km_matches_tables_8_2_to_8_5():
    # "Predicted" final velocity 7.6726 km/s (Tables 8.2-8.5; note V4, tolerance 1e-4 km/s).
    assert EARTH_REA.circular_speed(400e3) / 1e3 == pytest.approx(7.6726, abs=1e-4)


def test_surface_gravity_is_the_nondimensional_acceleration_unit():
    # Note §1.5: mu / R_P^2 = 9.82027 m/s^2.
    assert EARTH_REA.surface_gravity == pytest.approx(9.82027, abs=1e-5)


def test_gravity_vector_points_to_centre_with_inverse_square_magnitude():
    r = np.array([4.0e6, -3.0e6, 5.5e6])
    g = np.array(gravity_acceleration(*r, EARTH_REA.mu))
    rn = np.linalg.norm(r)
    np.testing.assert_allclose(g, -EARTH_REA.mu * r / rn**3, rtol=1e-14)
    assert np.linalg.norm(g) == pytest.approx(gravity_magnitude(rn, EARTH_REA.mu), rel=1e-14)


def test_gravity_same_in_numpy_arrays_and_casadi():
    rng = np.random.default_rng(1)
    r = rng.normal(size=(3, 5)) * 7e6
    g_np = np.array(gravity_acceleration(*r, EARTH_REA.mu))
    x = ca.SX.sym("r", 3, 5)
    f = ca.Function("g", [x], [ca.vertcat(*gravity_acceleration(x[0, :], x[1, :], x[2, :], EARTH_REA.mu))])
    np.testing.assert_allclose(np.array(f(r)), g_np, rtol=1e-13)
