"""Rea Table 8.1 single-stage guidance vehicle, 3-D, 20 nodes, D² (published: Rea Tables 8.2–8.5)."""
import numpy as np
import pytest

from ps_guidance.models import (REA_SINGLE_STAGE_GUIDANCE as MISSION, STANDARD_GRAVITY, body_x_axis_components,
                                launch_initial_state, orbital_elements)
from ps_guidance.problems.rea import REA_BY_NAME, ascent_single_stage, solve_entry
from ps_guidance.problems.rea.checks import between_node_check

#: our 20-node D² solve (regression, not thesis), same local optimum as Rea's (t_f ≈ 960 s vs 956 s)
REGRESSION_20 = 0.0418344
REGRESSION_20_TF = 960.28


@pytest.fixture(scope="module")
def solved():
    return solve_entry(REA_BY_NAME["rea_ascent_single_stage"]).solution


def test_rea_20_node_prediction(solved):
    """V8: Rea's 'Predicted' m_f/m_o = 0.042077 (±3 %: modelling choices the thesis leaves open) at
    t_f = 956 s (±10 %, same local optimum)."""
    assert solved.success
    assert solved.objective == pytest.approx(ascent_single_stage.REFERENCE_VALUE, abs=ascent_single_stage.REFERENCE_TOLERANCE)
    assert solved.phase().tf == pytest.approx(ascent_single_stage.REFERENCE_FINAL_TIME, rel=0.10)


def test_regression_20_nodes(solved):
    assert solved.objective == pytest.approx(REGRESSION_20, abs=2e-6)
    assert solved.phase().tf == pytest.approx(REGRESSION_20_TF, abs=1.0)


def test_terminal_orbit_and_path_limits(solved):
    ph = solved.phase()
    x = ph.final()
    el = orbital_elements([x["rx"], x["ry"], x["rz"]], [x["vx"], x["vy"], x["vz"]], MISSION.vehicle.planet.mu)
    assert el.radius == pytest.approx(MISSION.target.radius, abs=1.0)
    assert el.speed == pytest.approx(MISSION.target.speed, abs=1e-3)
    assert abs(el.flight_path_angle) < 1e-7
    assert np.degrees(el.inclination) == pytest.approx(28.0, abs=1e-6)
    check = between_node_check(solved)
    assert check.node_max_dynamic_pressure <= 15e3 * (1 + 1e-6)
    assert check.node_max_sensed_acceleration_g <= 4.0 * (1 + 1e-6)
    assert check.node_max_dynamic_pressure > 0.999 * 15e3          # q limit active
    assert check.node_max_sensed_acceleration_g > 0.999 * 4.0      # acceleration limit active
    q = np.vstack([ph.controls[c] for c in ("qx", "qy", "qz", "qw")])
    assert np.allclose(np.sum(q * q, axis=0), 1.0, atol=1e-8)
    assert np.all(np.diff(ph.states["m"]) <= 1e-2)   # kg: IPOPT tol 1e-8 on rows scaled by m_o
    t_max = MISSION.vehicle.max_thrust   # IPOPT relaxes bounds by ~1e-8 (scaled)
    assert np.all(ph.controls["T"] >= -1e-6 * t_max) and np.all(ph.controls["T"] <= t_max * (1 + 1e-6))


def test_ros_quaternion_points_the_thrust(solved):
    """The published quaternion is ROS Hamilton body→inertial: at node 1 it is the App. D attitude and body +X
    (the thrust axis) is the local vertical; at every node the thrust it implies is along body +X."""
    ph = solved.phase()
    start = launch_initial_state(MISSION.launch_site, MISSION.vehicle.planet)
    q0 = np.array([ph.controls[c][0] for c in ("qx", "qy", "qz", "qw")])
    assert np.allclose(q0, start.quaternion, atol=1e-12)
    x_axis = np.array(body_x_axis_components(*q0))
    assert np.allclose(x_axis, start.position / np.linalg.norm(start.position), atol=1e-9)


def test_between_node_check(solved):
    """Open-loop truth flight (exact US 1976, simplified aero) of the 20-node plan, Rea Case I analogue
    (thesis: 390.6 km, q violated between nodes). Stated tolerances: q violation < 5 kPa, |a| violation
    < 0.05 g, final altitude within 40 km, speed within 20 m/s, inclination within 0.1°, eccentricity < 0.01,
    flown final mass fraction within 1e-5 of the plan."""
    check = between_node_check(solved)
    e = check.terminal_errors
    assert check.dynamic_pressure_violation < 5e3
    assert check.sensed_acceleration_violation_g < 0.05
    assert abs(e["altitude_m"]) < 40e3
    assert abs(e["speed_m_s"]) < 20.0
    assert abs(e["inclination_deg"]) < 0.1
    assert e["eccentricity"] < 0.01
    assert e["final_mass_fraction"] == pytest.approx(e["planned_mass_fraction"], abs=1e-5)
