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


# -- the frame of a thrust direction (the guidance NLPs' attitude="thrust-direction") -----------------------
PLANE_NORMAL = np.array([0.1, -0.8, 0.55]) / np.linalg.norm([0.1, -0.8, 0.55])


def _directions(count=12, out_of_plane_deg=5.0):
    """Unit directions near the plane of PLANE_NORMAL (up to ``out_of_plane_deg`` out of it)."""
    e1 = np.cross(PLANE_NORMAL, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(PLANE_NORMAL, e1)
    angles = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    tilt = np.radians(out_of_plane_deg) * np.sin(3.0 * angles)
    u = (np.cos(tilt)[:, None] * (np.cos(angles)[:, None] * e1 + np.sin(angles)[:, None] * e2)
         + np.sin(tilt)[:, None] * PLANE_NORMAL)
    return u


def test_thrust_direction_frame_is_right_handed_with_z_in_the_plane():
    """X = u, Z ⟂ n (body +Z in the launch plane), an orthonormal right-handed frame, and Y = -n for an
    in-plane u: the frame the quaternion NLPs pin with fix_roll's row n·Z = 0."""
    for u in _directions():
        axes = att.thrust_direction_axes(*u, PLANE_NORMAL)
        r = np.column_stack([axes.x, axes.y, axes.z])
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-14)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(r[:, 0], u, atol=1e-15)
        assert abs(float(r[:, 2] @ PLANE_NORMAL)) < 1e-15
        np.testing.assert_allclose(axes.to_inertial(*axes.to_body(1.0, 2.0, 3.0)), (1.0, 2.0, 3.0), atol=1e-14)
    in_plane = _directions(out_of_plane_deg=0.0)[0]
    np.testing.assert_allclose(att.thrust_direction_axes(*in_plane, PLANE_NORMAL).y, -PLANE_NORMAL, atol=1e-15)


def test_quaternions_of_thrust_directions_point_body_x_along_u_and_keep_their_signs():
    u = _directions(40)
    q = att.quaternions_from_thrust_directions(2.0 * u, PLANE_NORMAL)      # normalised first
    r = att.rotation_matrix(q)
    np.testing.assert_allclose(r[:, :, 0], u, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,j->i", r[:, :, 2], PLANE_NORMAL), 0.0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) > 0.0)        # the matrix branch's w >= 0 is undone


def test_thrust_direction_frame_is_the_same_in_casadi():
    u = ca.SX.sym("u", 3)
    axes = att.thrust_direction_axes(u[0], u[1], u[2], PLANE_NORMAL)
    f = ca.Function("axes", [u], [ca.vertcat(*axes.x, *axes.y, *axes.z)])
    for value in _directions(5):
        numeric = att.thrust_direction_axes(*value, PLANE_NORMAL)
        np.testing.assert_allclose(np.ravel(f(value)), np.r_[numeric.x, numeric.y, numeric.z], atol=1e-15)
