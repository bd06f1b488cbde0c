"""sim_node's truth scenarios, without ROS."""
from __future__ import annotations

import numpy as np
import pytest

from sim_node.scenarios import ReaSingleStageAscent, VerticalAscent, rk4_step


def test_rea_ascent_starts_at_the_appendix_d_launch_state():
    x0 = ReaSingleStageAscent().initial_state()
    # Rea (2001) Appendix D worked numbers (seed note): R_I and V_I at lift-off
    np.testing.assert_allclose(x0[0:3], [5_625_267.94, 0.0, 2_991_008.02], atol=0.01)
    np.testing.assert_allclose(x0[3:6], [8.8295, 409.0810, 4.6947], atol=5e-4)
    assert x0[6] == 382_990.0                      # Table 8.1 lift-off mass


def _vertical_attitude(x):
    from ps_guidance.realtime.vertical_ascent import attitude_pointing_x_along
    return attitude_pointing_x_along(x[0:3])


def test_monitor_dynamic_pressure_matches_an_independent_evaluation():
    from ps_guidance.models import UsStandardAtmosphere1976

    scenario = ReaSingleStageAscent(aero="simplified")
    x = scenario.initial_state()
    u = np.array([scenario.vehicle.max_thrust, *_vertical_attitude(x)])
    for i in range(1000):                          # 20 s straight up
        x = rk4_step(scenario.derivative, i * 0.02, x, u, 0.02)
    q_pa, accel_g = scenario.monitor(20.0, x, u)
    r, v = x[0:3], x[3:6]
    v_rel = v - np.cross([0.0, 0.0, scenario.vehicle.planet.rotation_rate], r)
    altitude = np.linalg.norm(r) - scenario.vehicle.planet.radius
    rho = UsStandardAtmosphere1976().density(altitude)
    assert q_pa == pytest.approx(0.5 * rho * v_rel @ v_rel, rel=1e-9)
    assert 1.0 < accel_g < 4.0                     # T/W = 1.2 at lift-off, rising as propellant burns


def test_no_thrust_without_propellant_and_summary_has_the_table_rows():
    scenario = ReaSingleStageAscent()
    x = scenario.initial_state()
    x[6] = scenario.burnout_mass_kg * 0.999
    u = np.array([scenario.vehicle.max_thrust, *_vertical_attitude(x)])
    assert scenario.derivative(0.0, x, u)[6] == 0.0
    summary = scenario.summary(100.0, scenario.initial_state())
    for key in ("final_altitude_km", "final_speed_km_s", "eccentricity", "inclination_deg",
                "final_mass_fraction", "trim_mass_fraction", "final_time_s"):
        assert key in summary
    assert summary["inclination_deg"] == pytest.approx(28.0, abs=1e-6)   # launched due east from 28 deg N


def test_vertical_ascent_burnout_time_matches_the_rocket_equation():
    scenario = VerticalAscent()
    x, t = scenario.initial_state(), 0.0
    thrust = np.array([15_000.0, 0.0, 0.0])
    while x[6] > scenario.dry_mass_kg:
        x = rk4_step(scenario.derivative, t, x, thrust, 0.01)
        t += 0.01
    assert t == pytest.approx(300.0 * 250.0 * 9.80665 / 15_000.0, abs=0.011)
