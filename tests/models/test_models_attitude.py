"""Attitude conventions: ROS Hamilton (x, y, z, w) body -> inertial vs Rea's eq. 6.57 matrix."""
import math

import casadi as ca
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ps_guidance.models import attitude as att

RNG = np.random.default_rng(7)
RANDOM_Q = att.normalize(RNG.normal(size=(20, 4)))


def test_hamilton_matrix_matches_scipy_as_independent_oracle():
    # scipy's from_quat takes (x, y, z, w) scalar-last Hamilton quaternions: the ROS convention.
    np.testing.assert_allclose(att.rotation_matrix(RANDOM_Q), Rotation.from_quat(RANDOM_Q).as_matrix(), atol=1e-14)


def test_thesis_matrix_is_hamilton_matrix_of_the_conjugate():
    # Note §2.5.1: Q(q1, q2, q3, q4) = R_Hamilton(x=-q1, y=-q2, z=-q3, w=q4) = R_Hamilton(q)^T.
    for q in RANDOM_Q:
        q_thesis = att.thesis_from_ros(q)
        np.testing.assert_allclose(att.thesis_matrix(q_thesis), att.rotation_matrix(q), atol=1e-14)
        np.testing.assert_allclose(att.thesis_matrix(q), att.rotation_matrix(q).T, atol=1e-14)


def test_known_attitude_rotates_body_x_onto_expected_direction():
    # +90 deg about inertial Z: body +X -> inertial +Y, body +Y -> inertial -X. A sign error would give -Y.
    q = np.array([0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)])
    np.testing.assert_allclose(att.rotate(q, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(att.rotate(q, [0.0, 1.0, 0.0]), [-1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(att.body_x_axis_components(*q), [0.0, 1.0, 0.0], atol=1e-15)
    # and the thesis quaternion of the same attitude is the conjugate: (0, 0, -sin 45, cos 45)
    np.testing.assert_allclose(att.thesis_quaternion_from_matrix(att.rotation_matrix(q)),
                               [0.0, 0.0, -math.sin(math.pi / 4), math.cos(math.pi / 4)], atol=1e-15)


def test_component_forms_are_homogeneous_and_casadi_compatible():
    q = RANDOM_Q[0] * 1.3  # non-unit: homogeneous form = |q|^2 R
    r = np.array(att.rotation_matrix_components(*q))
    np.testing.assert_allclose(r, 1.69 * att.rotation_matrix(q), atol=1e-14)
    sym = ca.SX.sym("q", 4)
    v = ca.SX.sym("v", 3)
    f = ca.Function("f", [sym, v], [ca.vertcat(*att.body_to_inertial_components(*ca.vertsplit(sym), *ca.vertsplit(v)))])
    vb = np.array([0.3, -2.0, 1.1])
    np.testing.assert_allclose(np.array(f(RANDOM_Q[3], vb)).ravel(), att.rotate(RANDOM_Q[3], vb), atol=1e-14)
    back = att.inertial_to_body_components(*RANDOM_Q[3], *att.rotate(RANDOM_Q[3], vb))
    np.testing.assert_allclose(back, vb, atol=1e-14)


def test_matrix_quaternion_roundtrips():
    for q in RANDOM_Q:
        q_pos = q if q[3] >= 0 else -q
        np.testing.assert_allclose(att.quaternion_from_matrix(att.rotation_matrix(q)), q_pos, atol=1e-13)
        qt = att.thesis_quaternion_from_matrix(att.thesis_matrix(att.thesis_from_ros(q)))
        assert abs(abs(np.dot(qt, att.thesis_from_ros(q))) - 1) < 1e-13  # same up to sign (eqs. 6.61-6.64)


def test_euler_zyx_sequence_and_inverse():
    yaw, pitch, roll = 0.7, -0.4, 2.1
    expected = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()  # intrinsic Z-Y'-X'' = Rz Ry Rx
    np.testing.assert_allclose(att.matrix_from_euler_zyx(yaw, pitch, roll), expected, atol=1e-14)
    q = att.quaternion_from_euler_zyx(yaw, pitch, roll)
    np.testing.assert_allclose(att.rotation_matrix(q), expected, atol=1e-14)
    np.testing.assert_allclose(att.euler_zyx_from_quaternion(q), (yaw, pitch, roll), atol=1e-13)


def test_multiply_composes_rotations():
    p, q = RANDOM_Q[4], RANDOM_Q[5]
    np.testing.assert_allclose(att.rotation_matrix(att.multiply(p, q)), att.rotation_matrix(p) @ att.rotation_matrix(q),
                               atol=1e-14)
    np.testing.assert_allclose(att.multiply(q, att.conjugate(q)), [0, 0, 0, 1], atol=1e-15)


@pytest.mark.parametrize("q", RANDOM_Q[:3])
def test_ros_thesis_conversions_are_inverse(q):
    np.testing.assert_allclose(att.thesis_from_ros(att.ros_from_thesis(q)), q)
