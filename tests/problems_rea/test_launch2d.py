"""Rea Table 4.1 2-D launch in three coordinate systems, D and D² (regression values: our solves, N = 20)."""
import numpy as np
import pytest

from ps_guidance.models import REA_PLANAR_LAUNCH as VEHICLE
from ps_guidance.problems.rea import REA_BY_NAME, solve_entry
from ps_guidance.problems.rea._launch2d import trajectory_2d
from ps_guidance.problems.rea.checks import between_node_check

#: our own converged solves at N = 20 (regression, not thesis — the thesis gives plots only); tolerance 2e-5
#: (absolute, on the propellant fraction). Different systems reach slightly different local optima.
REGRESSION_20 = {
    "rea_launch2d_cartesian": 0.9675650,
    "rea_launch2d_cartesian_d2": 0.9675650,
    "rea_launch2d_radial_transverse": 0.9675354,
    "rea_launch2d_radial_transverse_d2": 0.9675360,
    "rea_launch2d_normal_tangential": 0.9691181,
}


@pytest.fixture(scope="module", params=sorted(REGRESSION_20))
def solved(request):
    return request.param, solve_entry(REA_BY_NAME[request.param]).solution


def test_converges_to_regression_value(solved):
    name, sol = solved
    assert sol.success
    assert sol.objective == pytest.approx(REGRESSION_20[name], abs=2e-5)


def test_terminal_orbit_and_limits_at_nodes(solved):
    """Burnout on the 400 km circular orbit; q ≤ 14 kPa and |a| ≤ 3 g at the nodes, both active (V13)."""
    _, sol = solved
    tr = trajectory_2d(sol, sol.phase().time)
    assert tr["altitude"][-1] == pytest.approx(VEHICLE.target_altitude, abs=1.0)
    assert tr["speed"][-1] == pytest.approx(VEHICLE.target_speed, abs=0.01)
    assert abs(tr["flight_path_angle"][-1]) < 1e-6
    assert tr["dynamic_pressure"].max() <= VEHICLE.max_dynamic_pressure * (1 + 1e-6)
    assert tr["sensed_acceleration_g"].max() <= VEHICLE.max_sensed_acceleration_g * (1 + 1e-6)
    assert tr["dynamic_pressure"].max() > 0.999 * VEHICLE.max_dynamic_pressure
    assert tr["sensed_acceleration_g"].max() > 0.999 * VEHICLE.max_sensed_acceleration_g
    assert np.all(np.diff(sol.phase().states["m"]) <= 1e-3)   # kg: IPOPT tol on rows scaled by m_o


def test_between_node_check(solved):
    """Open-loop truth flight (Cartesian model, planned inertial thrust) of the 20-node plans. Stated
    tolerances (measured values in docs/rea_problems.md): q violation < 1.5 kPa, |a| violation < 0.3 g,
    final altitude within 15 km, speed within 100 m/s, flight-path angle within 0.5°."""
    _, sol = solved
    check = between_node_check(sol)
    assert check.dynamic_pressure_violation < 1500.0
    assert check.sensed_acceleration_violation_g < 0.3
    assert abs(check.terminal_errors["altitude_m"]) < 15e3
    assert abs(check.terminal_errors["speed_m_s"]) < 100.0
    assert abs(check.terminal_errors["flight_path_angle_deg"]) < 0.5


def test_d2_removes_velocities():
    """V15 size bookkeeping: D² drops the two velocities per node (7n+1 → 5n+1 plus our fixed t0 variable)."""
    from ps_guidance.problems.rea import launch2d_cartesian
    from ps_guidance.transcription import TranscriptionOptions, transcribe
    problem = launch2d_cartesian.setup()
    d = transcribe(problem, points=20, options=TranscriptionOptions())
    d2 = transcribe(problem, points=20, options=TranscriptionOptions(second_order=True))
    assert d.n_variables - d2.n_variables == 2 * 20
