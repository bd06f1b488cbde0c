"""Attitude conventions: Hamilton quaternions in ROS order, Rea's quaternion matrix, Euler angles.

The project convention (everything that leaves the core)
--------------------------------------------------------
A quaternion is a Hamilton quaternion stored in ROS / tf2 / geometry_msgs order **(x, y, z, w)**, w the
scalar part, describing the rotation **body -> inertial**: v_I = R(q) v_B, with R(q) the usual Hamilton
rotation matrix (the one of Eigen, scipy's ``Rotation.from_quat``, tf2). Body axes: +X the thrust /
longitudinal axis ("preferred direction of travel", Rea App. D), +Z nominally "down" (App. D), +Y completes
the right-handed set.

Rea's convention (eqs. 6.56-6.64)
---------------------------------
Rea writes the body -> inertial direction-cosine matrix Q(q1, q2, q3, q4), q4 scalar, as (eq. 6.57)::

    Q = [ q1²-q2²-q3²+q4²   2(q1q2+q3q4)      2(q1q3-q2q4)     ]
        [ 2(q1q2-q3q4)      -q1²+q2²-q3²+q4²  2(q2q3+q1q4)     ]
        [ 2(q1q3+q2q4)      2(q2q3-q1q4)      -q1²-q2²+q3²+q4² ]

This is the *transpose* of the Hamilton matrix of (q1, q2, q3, q4), i.e. the Hamilton matrix of the
conjugate: Q(q1, q2, q3, q4) = R(x=-q1, y=-q2, z=-q3, w=q4). So a thesis quaternion converts to the ROS
body -> inertial quaternion as (x, y, z, w) = (-q1, -q2, -q3, q4) (:func:`ros_from_thesis`). Mixing the two
silently mirrors the thrust direction; tests/models/test_attitude.py pins the relation with the App. D
launch attitude.

Euler angles (plots and the thesis' control interpolation, eqs. 6.65-6.70): A_I/B = Rz(Psi) Ry(Theta) Rx(Phi)
(yaw Psi about inertial Z, then pitch Theta about the new Y, then roll Phi about the new X; active
right-handed elementary rotations), Psi = atan2(A21, A11), Theta = asin(-A31), Phi = atan2(A32, A33).

Functions with component arguments (``..._components``) are generic (floats, numpy arrays, CasADi) and use the
homogeneous quadratic form of the matrix, which equals |q|^2 R(q/|q|): exact for unit quaternions (the NLP
imposes |q| = 1 at every node, eq. 6.20) and a smooth function of q everywhere. Array functions work on
numpy arrays of shape (4,) or (n, 4).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._ops import ops_for

# ----------------------------------------------------------------------------------------------------------
# Generic component forms (numpy / CasADi)
# ----------------------------------------------------------------------------------------------------------


def rotation_matrix_components(qx, qy, qz, qw):
    """Hamilton body -> inertial matrix of (x, y, z, w) as a 3x3 nested tuple, homogeneous form (= |q|^2 R)."""
    xx, yy, zz, ww = qx * qx, qy * qy, qz * qz, qw * qw
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    return (
        (ww + xx - yy - zz, 2.0 * (xy - wz), 2.0 * (xz + wy)),
        (2.0 * (xy + wz), ww - xx + yy - zz, 2.0 * (yz - wx)),
        (2.0 * (xz - wy), 2.0 * (yz + wx), ww - xx - yy + zz),
    )


def body_to_inertial_components(qx, qy, qz, qw, vx, vy, vz):
    """v_I = R(q) v_B componentwise (homogeneous form). Returns (v_Ix, v_Iy, v_Iz)."""
    r = rotation_matrix_components(qx, qy, qz, qw)
    return (
        r[0][0] * vx + r[0][1] * vy + r[0][2] * vz,
        r[1][0] * vx + r[1][1] * vy + r[1][2] * vz,
        r[2][0] * vx + r[2][1] * vy + r[2][2] * vz,
    )


def inertial_to_body_components(qx, qy, qz, qw, vx, vy, vz):
    """v_B = R(q)^T v_I componentwise (Rea eq. 6.88-6.89 with Q = R). Returns (v_Bx, v_By, v_Bz)."""
    r = rotation_matrix_components(qx, qy, qz, qw)
    return (
        r[0][0] * vx + r[1][0] * vy + r[2][0] * vz,
        r[0][1] * vx + r[1][1] * vy + r[2][1] * vz,
        r[0][2] * vx + r[1][2] * vy + r[2][2] * vz,
    )


def body_x_axis_components(qx, qy, qz, qw):
    """Inertial direction of body +X, the first column of R(q): the thrust direction (Rea eq. 6.71-6.73
    with u_TB = body +X)."""
    return (
        qw * qw + qx * qx - qy * qy - qz * qz,
        2.0 * (qx * qy + qw * qz),
        2.0 * (qx * qz - qw * qy),
    )


def quaternion_norm_squared(qx, qy, qz, qw):
    """|q|^2; the NLP path constraint |q|^2 = 1 (Rea eq. 6.20)."""
    return qx * qx + qy * qy + qz * qz + qw * qw


class BodyAxes(NamedTuple):
    """A body frame given by its axes in inertial components (the columns of the body -> inertial matrix),
    each a 3-tuple of floats, numpy arrays or CasADi expressions: what the force model needs of an attitude
    when the NLP's controls are a thrust direction instead of a quaternion (:func:`thrust_direction_axes`)."""

    x: tuple
    y: tuple
    z: tuple

    def to_inertial(self, vx, vy, vz):
        """v_I = R v_B."""
        return tuple(self.x[k] * vx + self.y[k] * vy + self.z[k] * vz for k in range(3))

    def to_body(self, vx, vy, vz):
        """v_B = R^T v_I."""
        return tuple(a[0] * vx + a[1] * vy + a[2] * vz for a in (self.x, self.y, self.z))


def thrust_direction_axes(ux, uy, uz, normal, ops=None) -> BodyAxes:
    """The body frame of a thrust direction u (unit, inertial) with the roll convention of the launch plane
    of unit normal n: X = u, Z = n × u / |n × u| (body +Z in the plane, east at lift-off), Y = Z × X (= -n
    when u lies in the plane). The same frame as a quaternion with ``fix_roll``'s row n·Z = 0, without its
    180° twin (Z reversed). Generic components (``ops``: the sqrt of floats, numpy or CasADi); u must not be
    parallel to n (a thrust out of the launch plane by 90°)."""
    nx, ny, nz = (float(c) for c in normal)
    zx, zy, zz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
    ops = ops or ops_for(ux, uy, uz)
    inv = 1.0 / ops.sqrt(zx * zx + zy * zy + zz * zz)
    zx, zy, zz = zx * inv, zy * inv, zz * inv
    return BodyAxes((ux, uy, uz), (zy * uz - zz * uy, zz * ux - zx * uz, zx * uy - zy * ux), (zx, zy, zz))


def quaternions_from_thrust_directions(u, normal) -> np.ndarray:
    """(n, 4) unit (x, y, z, w) quaternions of the frames :func:`thrust_direction_axes` of the rows of ``u``
    (normalised first), signs continuous from row to row (q·q_prev ≥ 0)."""
    u = np.atleast_2d(np.asarray(u, dtype=float))
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    axes = thrust_direction_axes(u[:, 0], u[:, 1], u[:, 2], normal)
    matrices = np.stack([np.column_stack(axes.x), np.column_stack(axes.y), np.column_stack(axes.z)], axis=-1)
    q = quaternion_from_matrix(matrices)
    # consecutive signs: the frames are continuous in u, the matrix branch's w >= 0 is not
    signs = np.cumprod(np.r_[1.0, np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0.0, -1.0, 1.0)])
    return q * signs[:, None]


# ----------------------------------------------------------------------------------------------------------
# numpy array utilities, ROS order (x, y, z, w)
# ----------------------------------------------------------------------------------------------------------


def normalize(q) -> np.ndarray:
    """Unit quaternion(s) q / |q|, shape (4,) or (n, 4)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def conjugate(q) -> np.ndarray:
    """Conjugate (-x, -y, -z, w): the inverse rotation for a unit quaternion."""
    q = np.asarray(q, dtype=float)
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def multiply(p, q) -> np.ndarray:
    """Hamilton product p (x) q in (x, y, z, w) order; R(p (x) q) = R(p) R(q) (apply q first)."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    px, py, pz, pw = np.moveaxis(p, -1, 0)
    qx, qy, qz, qw = np.moveaxis(q, -1, 0)
    return np.stack([
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
        pw * qw - px * qx - py * qy - pz * qz,
    ], axis=-1)


def rotation_matrix(q) -> np.ndarray:
    """Body -> inertial rotation matrix R(q) of a quaternion (normalised first), shape (3, 3) or (n, 3, 3)."""
    qx, qy, qz, qw = np.moveaxis(normalize(q), -1, 0)
    rows = rotation_matrix_components(qx, qy, qz, qw)
    return np.moveaxis(np.array(rows, dtype=float), (0, 1), (-2, -1))


def rotate(q, v_body) -> np.ndarray:
    """v_I = R(q) v_B."""
    return np.einsum("...ij,...j->...i", rotation_matrix(q), np.asarray(v_body, dtype=float))


def quaternion_from_matrix(r) -> np.ndarray:
    """Hamilton (x, y, z, w) of a body -> inertial rotation matrix, w >= 0 (largest-radicand branch, the same
    numerically safe choice as Rea eqs. 6.61-6.64)."""
    r = np.asarray(r, dtype=float)
    if r.ndim == 3:
        return np.array([quaternion_from_matrix(m) for m in r])
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    radicands = (1.0 + r[0, 0] - r[1, 1] - r[2, 2], 1.0 - r[0, 0] + r[1, 1] - r[2, 2],
                 1.0 - r[0, 0] - r[1, 1] + r[2, 2], 1.0 + trace)
    k = int(np.argmax(radicands))
    s = 0.5 * np.sqrt(radicands[k])
    if k == 0:
        q = (s, (r[0, 1] + r[1, 0]) / (4 * s), (r[0, 2] + r[2, 0]) / (4 * s), (r[2, 1] - r[1, 2]) / (4 * s))
    elif k == 1:
        q = ((r[0, 1] + r[1, 0]) / (4 * s), s, (r[1, 2] + r[2, 1]) / (4 * s), (r[0, 2] - r[2, 0]) / (4 * s))
    elif k == 2:
        q = ((r[0, 2] + r[2, 0]) / (4 * s), (r[1, 2] + r[2, 1]) / (4 * s), s, (r[1, 0] - r[0, 1]) / (4 * s))
    else:
        q = ((r[2, 1] - r[1, 2]) / (4 * s), (r[0, 2] - r[2, 0]) / (4 * s), (r[1, 0] - r[0, 1]) / (4 * s), s)
    q = np.array(q)
    return -q if q[3] < 0 else q


# ----------------------------------------------------------------------------------------------------------
# Rea's convention
# ----------------------------------------------------------------------------------------------------------


def thesis_matrix(q_thesis) -> np.ndarray:
    """Rea eq. 6.57 exactly as printed: the body -> inertial matrix Q of a thesis quaternion
    (q1, q2, q3, q4), q4 scalar. Equals ``rotation_matrix(ros_from_thesis(q_thesis))``."""
    q1, q2, q3, q4 = np.asarray(q_thesis, dtype=float)
    return np.array([
        [q1**2 - q2**2 - q3**2 + q4**2, 2 * (q1 * q2 + q3 * q4), 2 * (q1 * q3 - q2 * q4)],
        [2 * (q1 * q2 - q3 * q4), -q1**2 + q2**2 - q3**2 + q4**2, 2 * (q2 * q3 + q1 * q4)],
        [2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4), -q1**2 - q2**2 + q3**2 + q4**2],
    ])


def thesis_quaternion_from_matrix(q_matrix) -> np.ndarray:
    """Rea eqs. 6.61-6.64: (q1, q2, q3, q4) from the matrix Q, using the set with the largest radicand and
    the positive root."""
    m = np.asarray(q_matrix, dtype=float)
    radicands = (1 + m[0, 0] - m[1, 1] - m[2, 2], 1 - m[0, 0] + m[1, 1] - m[2, 2],
                 1 - m[0, 0] - m[1, 1] + m[2, 2], 1 + m[0, 0] + m[1, 1] + m[2, 2])
    k = int(np.argmax(radicands))
    s = 0.5 * np.sqrt(radicands[k])
    if k == 0:  # Set 1
        return np.array([s, (m[0, 1] + m[1, 0]) / (4 * s), (m[0, 2] + m[2, 0]) / (4 * s), (m[1, 2] - m[2, 1]) / (4 * s)])
    if k == 1:  # Set 2
        return np.array([(m[1, 0] + m[0, 1]) / (4 * s), s, (m[1, 2] + m[2, 1]) / (4 * s), (m[2, 0] - m[0, 2]) / (4 * s)])
    if k == 2:  # Set 3
        return np.array([(m[2, 0] + m[0, 2]) / (4 * s), (m[2, 1] + m[1, 2]) / (4 * s), s, (m[0, 1] - m[1, 0]) / (4 * s)])
    return np.array([(m[1, 2] - m[2, 1]) / (4 * s), (m[2, 0] - m[0, 2]) / (4 * s), (m[0, 1] - m[1, 0]) / (4 * s), s])


def ros_from_thesis(q_thesis) -> np.ndarray:
    """ROS (x, y, z, w) body -> inertial quaternion of a Rea quaternion (q1, q2, q3, q4): (-q1, -q2, -q3, q4)."""
    return np.asarray(q_thesis, dtype=float) * np.array([-1.0, -1.0, -1.0, 1.0])


def thesis_from_ros(q_ros) -> np.ndarray:
    """Rea (q1, q2, q3, q4) of a ROS (x, y, z, w) body -> inertial quaternion: (-x, -y, -z, w)."""
    return np.asarray(q_ros, dtype=float) * np.array([-1.0, -1.0, -1.0, 1.0])


# ----------------------------------------------------------------------------------------------------------
# Euler angles, Rea eqs. 6.65-6.70
# ----------------------------------------------------------------------------------------------------------


def matrix_from_euler_zyx(yaw, pitch, roll) -> np.ndarray:
    """A_I/B = Rz(Psi) Ry(Theta) Rx(Phi) [rad] (eq. 6.65); arrays broadcast to (..., 3, 3)."""
    cps, sps = np.cos(yaw), np.sin(yaw)
    cth, sth = np.cos(pitch), np.sin(pitch)
    cph, sph = np.cos(roll), np.sin(roll)
    m = np.array([
        [cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph],
        [sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph],
        [-sth + 0 * cps, cth * sph, cth * cph],
    ], dtype=float)
    return np.moveaxis(m, (0, 1), (-2, -1))


def euler_zyx_from_matrix(r):
    """(Psi, Theta, Phi) [rad] from A_I/B: atan2(A21, A11), asin(-A31), atan2(A32, A33) (eqs. 6.68-6.70).
    Theta = +-90 deg is the gimbal singularity of this set."""
    r = np.asarray(r, dtype=float)
    return (np.arctan2(r[..., 1, 0], r[..., 0, 0]),
            np.arcsin(np.clip(-r[..., 2, 0], -1.0, 1.0)),
            np.arctan2(r[..., 2, 1], r[..., 2, 2]))


def quaternion_from_euler_zyx(yaw, pitch, roll) -> np.ndarray:
    """ROS (x, y, z, w) of A_I/B = Rz(yaw) Ry(pitch) Rx(roll): q = qz(yaw) (x) qy(pitch) (x) qx(roll)."""
    cy, sy = np.cos(0.5 * np.asarray(yaw)), np.sin(0.5 * np.asarray(yaw))
    cp, sp = np.cos(0.5 * np.asarray(pitch)), np.sin(0.5 * np.asarray(pitch))
    cr, sr = np.cos(0.5 * np.asarray(roll)), np.sin(0.5 * np.asarray(roll))
    return np.stack([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ], axis=-1)


def euler_zyx_from_quaternion(q):
    """(Psi, Theta, Phi) [rad] of a ROS (x, y, z, w) body -> inertial quaternion (eqs. 6.68-6.70)."""
    return euler_zyx_from_matrix(rotation_matrix(q))

