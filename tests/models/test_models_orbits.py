"""Orbit targets, terminal constraints (Rea eqs. 6.30-6.37), elements and the Tables 8.2-8.5 trim burn."""
import math

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import (EARTH_REA, REA_TARGET_400KM_28DEG, orbital_elements, terminal_constraint_residuals,
                                trim_burn_mass_fraction)

MU = EARTH_REA.mu


def state_on_orbit(radius, speed, gamma, inclination, raan=0.3, u=0.8):
    """Inertial state at argument of latitude u with flight-path angle gamma (independent construction)."""
    p_hat = np.array([math.cos(raan), math.sin(raan), 0.0])
    q_hat = np.array([-math.sin(raan) * math.cos(inclination), math.cos(raan) * math.cos(inclination), math.sin(inclination)])
    r_hat = math.cos(u) * p_hat + math.sin(u) * q_hat
    t_hat = -math.sin(u) * p_hat + math.cos(u) * q_hat
    return radius * r_hat, speed * (math.sin(gamma) * r_hat + math.cos(gamma) * t_hat)


def test_target_table_7_7():
    assert REA_TARGET_400KM_28DEG.radius == 6_771_000.0
    assert REA_TARGET_400KM_28DEG.speed == pytest.approx(7672.61, abs=0.01)
    assert math.degrees(REA_TARGET_400KM_28DEG.inclination) == pytest.approx(28.0)


def test_terminal_residuals_vanish_on_target_and_work_in_casadi():
    t = REA_TARGET_400KM_28DEG
    r, v = state_on_orbit(t.radius, t.speed, 0.0, t.inclination)
    res = terminal_constraint_residuals(*r, *v, t)
    scale = (t.radius**2, t.speed**2, t.radius * t.speed, t.radius * t.speed)
    assert max(abs(a / s) for a, s in zip(res, scale)) < 1e-14
    x = ca.SX.sym("x", 6)
    f = ca.Function("c", [x], [ca.vertcat(*terminal_constraint_residuals(*ca.vertsplit(x), t))])
    np.testing.assert_allclose(np.array(f(np.r_[r, v])).ravel() / scale, 0.0, atol=1e-14)
    r2, v2 = state_on_orbit(t.radius, t.speed, 0.0, math.radians(30.0))
    assert abs(terminal_constraint_residuals(*r2, *v2, t)[3]) > 1e6  # inclination row sees 2 deg


def test_elements_of_known_ellipse():
    rp, e, inc = 6_650_000.0, 0.02, math.radians(51.6)
    r, v = state_on_orbit(rp, math.sqrt(MU * (1 + e) / rp), 0.0, inc)  # at perigee
    el = orbital_elements(r, v, MU)
    assert el.semi_major_axis == pytest.approx(rp / (1 - e), rel=1e-12)
    assert el.eccentricity == pytest.approx(e, rel=1e-10)
    assert el.inclination == pytest.approx(inc, abs=1e-13)
    assert el.perigee_radius == pytest.approx(rp, rel=1e-12)
    assert el.true_anomaly == pytest.approx(0.0, abs=1e-9) or el.true_anomaly == pytest.approx(2 * math.pi, abs=1e-9)
    assert el.flight_path_angle == pytest.approx(0.0, abs=1e-14)


def test_table_8_2_case_i_orbit_geometry():
    # Case I actual: 390.5578 km, 7.6475 km/s, e = 0.0086711 -> note §3.4: a alt 337.4 km, perigee 279.3 km,
    # apogee 395.6 km, gamma ~ 0.20 deg. Build the state with the gamma that gives that e, then recover.
    r = EARTH_REA.radius + 390.5578e3
    v = 7647.5
    a = 1 / (2 / r - v * v / MU)
    h = math.sqrt(MU * a * (1 - 0.0086711**2))
    gamma = math.acos(h / (r * v))
    rv, vv = state_on_orbit(r, v, gamma, math.radians(28.0020))
    el = orbital_elements(rv, vv, MU)
    assert (el.semi_major_axis - EARTH_REA.radius) / 1e3 == pytest.approx(337.4, abs=0.1)
    assert (el.perigee_radius - EARTH_REA.radius) / 1e3 == pytest.approx(279.3, abs=0.1)
    assert (el.apogee_radius - EARTH_REA.radius) / 1e3 == pytest.approx(395.6, abs=0.1)
    assert math.degrees(el.flight_path_angle) == pytest.approx(0.20, abs=0.01)
    assert el.eccentricity == pytest.approx(0.0086711, rel=1e-9)


@pytest.mark.parametrize("actual_fraction, actual_speed_kms, table_value", [
    (0.042482, 7.6475, 0.042121),  # Table 8.2
    (0.042473, 7.6619, 0.042319),  # Table 8.3
    (0.042176, 7.6725, 0.042175),  # Table 8.4
    (0.041062, 7.6122, 0.040228),  # Table 8.5
])
def test_trim_burn_reproduces_tables_8_2_to_8_5(actual_fraction, actual_speed_kms, table_value):
    # target V7: +-1 in the 6th decimal, with g0 = 9.80665 and V_target = 7.6726 km/s as printed
    m = trim_burn_mass_fraction(actual_fraction, 7672.6, actual_speed_kms * 1e3, 300.0)
    assert m == pytest.approx(table_value, abs=1.5e-6)
