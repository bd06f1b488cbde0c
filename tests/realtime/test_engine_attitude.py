"""Attitude between nodes: unit, sign-continuous, and at least as accurate as Rea's Euler-angle splines."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from ps_guidance.lgl import lgl_nodes
from ps_guidance.models.attitude import multiply, quaternion_from_euler_zyx
from ps_guidance.realtime.attitude_interp import (EulerSpline, QuaternionSpline, attitude_error, pointing_error,
                                                  sign_continuous, smooth_slew)

T_END = 300.0


LAUNCH = quaternion_from_euler_zyx(0.0, np.radians(-28.0), np.radians(-90.0))   # App. D attitude


def rotation(vector):
    """Quaternion (x, y, z, w) of the rotation vector ``vector`` [rad]."""
    angle = np.linalg.norm(vector)
    axis = vector / angle if angle > 0 else np.array([1.0, 0.0, 0.0])
    return np.concatenate([np.sin(angle / 2) * axis, [np.cos(angle / 2)]])


def history(kind):
    """Reference attitude histories t -> quaternion, written in neither of the interpolated parametrisations
    (a rotation vector applied to a base attitude), so neither method is favoured by construction."""
    if kind == "pitch-over":      # launch-like: a 70 deg turn about a slowly wandering axis from App. D
        def q(t):
            s = t / T_END
            axis = np.array([0.2 * np.sin(3 * s), 1.0, 0.3 * s])
            return multiply(rotation(np.radians(70.0) * (1 - np.exp(-4 * s)) * axis / np.linalg.norm(axis)), LAUNCH)
        return q
    if kind == "near-gimbal-lock":   # body X swings through (almost) the inertial Z axis: Θ ≈ ±90 deg
        def q(t):
            s = t / T_END
            return multiply(rotation(np.array([0.1 * np.sin(5 * s), np.radians(170.0) * s, 0.2 * s])),
                            quaternion_from_euler_zyx(0.3, 0.0, 0.2))
        return q
    raise ValueError(kind)


def nodes_and_truth(kind, n=20):
    q_of = history(kind)
    t_nodes = 0.5 * (lgl_nodes(n) + 1.0) * T_END
    q_nodes = np.array([q_of(t) for t in t_nodes])
    t_dense = np.linspace(0.0, T_END, 2001)
    q_dense = np.array([q_of(t) for t in t_dense])
    return t_nodes, q_nodes, t_dense, q_dense


def errors(interpolator, t_dense, q_dense):
    point = max(pointing_error(interpolator(t), q) for t, q in zip(t_dense, q_dense))
    full = max(attitude_error(interpolator(t), q) for t, q in zip(t_dense, q_dense))
    return point, full


@pytest.mark.parametrize("kind", ["pitch-over", "near-gimbal-lock"])
def test_quaternion_spline_is_at_least_as_accurate_as_euler_splines(kind):
    t_nodes, q_nodes, t_dense, q_dense = nodes_and_truth(kind)
    ours = errors(QuaternionSpline(t_nodes, q_nodes), t_dense, q_dense)
    rea = errors(EulerSpline(t_nodes, q_nodes), t_dense, q_dense)
    print(kind, "pointing/attitude error [deg] ours", np.degrees(ours), "Euler splines", np.degrees(rea))
    assert ours[0] <= 1.05 * rea[0] + 1e-9 and ours[1] <= 1.05 * rea[1] + 1e-9
    assert ours[0] < np.radians(0.1)


def test_sign_flips_at_nodes_break_component_splines_but_not_ours():
    t_nodes, q_nodes, t_dense, q_dense = nodes_and_truth("pitch-over")
    flipped = q_nodes * np.where(np.arange(len(q_nodes)) % 3 == 1, -1.0, 1.0)[:, None]   # same attitudes
    naive_spline = CubicSpline(t_nodes, flipped, axis=0)

    def naive(t):
        q = naive_spline(t)
        return q / np.linalg.norm(q)

    naive_error = errors(naive, t_dense, q_dense)[0]
    ours = QuaternionSpline(t_nodes, flipped)
    assert naive_error > np.radians(5.0)           # Rea's "vehicle not pointed quite right"
    assert errors(ours, t_dense, q_dense)[0] < np.radians(0.1)
    samples = np.array([ours(t) for t in t_dense])
    assert np.allclose(np.linalg.norm(samples, axis=1), 1.0, atol=1e-12)
    assert np.min(np.sum(samples[1:] * samples[:-1], axis=1)) > 0.99       # no sign jumps between samples


def test_sign_continuous_and_coast_slew():
    q = np.array([[0, 0, 0, 1.0], [0, 0, -0.1, -1.0], [0, 0, 0.2, 1.0]])
    aligned = sign_continuous(q)
    assert np.all(np.sum(aligned[1:] * aligned[:-1], axis=1) > 0)
    a, b = quaternion_from_euler_zyx(0.0, 0.0, 0.0), quaternion_from_euler_zyx(0.0, 1.0, 0.0)
    assert attitude_error(smooth_slew(a, b, 10.0, 10.0, 20.0), a) < 1e-12
    assert attitude_error(smooth_slew(a, b, 20.0, 10.0, 20.0), b) < 1e-12
    assert attitude_error(smooth_slew(a, b, 15.0, 10.0, 20.0), quaternion_from_euler_zyx(0.0, 0.5, 0.0)) < 1e-9
