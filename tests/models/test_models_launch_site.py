"""Rea App. D initial state and attitude (Table 7.6), worked numbers from the note §2.7 (target V6)."""
import math

import numpy as np
import pytest

from ps_guidance.models import (EARTH_REA, LaunchSite, SimplifiedAerodynamics, aerodynamic_angles,
                                body_relative_velocity, launch_initial_state, relative_velocity, rotation_matrix,
                                thesis_matrix)

STATE = launch_initial_state(LaunchSite(), EARTH_REA)


def test_initial_position_and_velocity():
    # tolerances of V6: 1e-3 m, 1e-3 m/s (note's numbers printed to 0.01 m / 1e-4 m/s)
    np.testing.assert_allclose(STATE.position, [5_625_267.94, 0.0, 2_991_008.02], atol=1e-2)
    np.testing.assert_allclose(STATE.velocity, [8.8295, 409.0810, 4.6947], atol=1e-4)
    assert np.linalg.norm(STATE.position) - EARTH_REA.radius == pytest.approx(10.0, abs=1e-8)
    assert np.linalg.norm(STATE.velocity) == pytest.approx(409.203, abs=1e-3)


def test_initial_attitude_matrix_and_quaternions():
    expected = np.array([[0.882948, 0.469472, 0.0], [0.0, 0.0, 1.0], [0.469472, -0.882948, 0.0]])
    np.testing.assert_allclose(STATE.attitude_matrix, expected, atol=1e-6)
    # thesis Set 1 quaternion ±(0.686103, 0.171065, 0.171065, 0.686103), and ROS = (-q1, -q2, -q3, q4)
    np.testing.assert_allclose(STATE.thesis_quaternion, [0.686103, 0.171065, 0.171065, 0.686103], atol=1e-6)
    np.testing.assert_allclose(thesis_matrix(STATE.thesis_quaternion), STATE.attitude_matrix, atol=1e-14)
    np.testing.assert_allclose(rotation_matrix(STATE.quaternion), STATE.attitude_matrix, atol=1e-14)
    np.testing.assert_allclose(STATE.quaternion, [-0.686103, -0.171065, -0.171065, 0.686103], atol=1e-6)


def test_body_axes_point_up_south_east():
    up = STATE.position / np.linalg.norm(STATE.position)
    np.testing.assert_allclose(STATE.attitude_matrix[:, 0], up, atol=1e-15)           # body X up (thrust)
    lat = math.radians(28.0)
    np.testing.assert_allclose(STATE.attitude_matrix[:, 1], [math.sin(lat), 0, -math.cos(lat)], atol=1e-15)  # south
    np.testing.assert_allclose(STATE.attitude_matrix[:, 2], [0, 1, 0], atol=1e-15)    # east


def test_initial_euler_angles():
    np.testing.assert_allclose(np.degrees(STATE.euler_zyx), [0.0, -28.0, -90.0], atol=1e-6)


def test_initial_air_relative_velocity_is_along_body_x():
    vrel = relative_velocity(*STATE.position, *STATE.velocity, EARTH_REA.rotation_rate)
    vb = body_relative_velocity(*STATE.quaternion, *vrel)
    np.testing.assert_allclose(vb, [10.0, 0.0, 0.0], atol=1e-9)
    angles = aerodynamic_angles(*vb)
    assert abs(angles.angle_of_attack) < 1e-10 and abs(angles.sideslip) < 1e-10
    cb = SimplifiedAerodynamics().body_coefficients(*vb)
    assert cb[0] == -0.6 and abs(cb[1]) < 1e-9 and abs(cb[2]) < 1e-9
