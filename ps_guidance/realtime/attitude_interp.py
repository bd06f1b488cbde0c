"""Attitude between plan nodes: unit, sign-continuous quaternions that point where the plan points.

Rea (2001) §8.1 found that cubic splines of the four quaternion components, renormalised, mis-pointed the
vehicle, and switched to cubic splines of 3-2-1 Euler angles. The likely cause is the quaternion double
cover: q and -q are the same attitude, the NLP constrains only |q| = 1, so consecutive nodes may carry
opposite signs, and a component spline through a sign flip passes near q = 0, where the normalised result
points anywhere. Euler angles do not see the sign, which is why they "worked"; they have their own
singularity (Θ = ±90°) and atan2 wrap-arounds.

:class:`QuaternionSpline` (ours, the default) first makes the node sequence sign-continuous (flip q_i when
q_i · q_{i-1} < 0), then splines the components and normalises. Between two nodes a few degrees apart the
normalisation changes the direction only at second order, so the result is as accurate as the Euler spline
where that one is valid and stays valid through Θ = ±90° (tests/realtime/test_engine_attitude.py compares
them on analytic attitude histories). :class:`EulerSpline` is the thesis method, kept to reproduce Cases I–IV.

Both are cubic "not-a-knot" splines (scipy), evaluated cheaply and without shared mutable state, so a
guidance thread can read them while another builds the next plan.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline

from ps_guidance.models.attitude import (euler_zyx_from_quaternion, multiply, normalize,
                                         quaternion_from_euler_zyx)


def sign_continuous(quaternions) -> np.ndarray:
    """The same attitudes with signs chosen so that consecutive quaternions have a non-negative dot product."""
    q = normalize(np.array(quaternions, dtype=float))
    if q.shape[0] < 2:
        return q
    # row i flips when its dot with row i-1 *as already signed* is negative: s_i = -1 iff s_{i-1} d_i < 0,
    # with d_i the dot of the unsigned rows (one vector product instead of a numpy call per row)
    dots = np.einsum("ij,ij->i", q[1:], q[:-1]).tolist()
    signs, previous = [1.0], 1.0
    for d in dots:
        previous = -1.0 if previous * d < 0.0 else 1.0
        signs.append(previous)
    return q * np.array(signs)[:, None]


def _strictly_increasing(times, values):
    """Drop repeated times (a phase knot appears twice: keep the later entry, the right-continuous one)."""
    times = np.asarray(times, dtype=float)
    keep = np.ones(times.size, dtype=bool)
    keep[:-1] = np.diff(times) > 1e-9 * max(1.0, float(np.max(np.abs(times))))
    return times[keep], np.asarray(values)[keep]


class QuaternionSpline:
    """Cubic spline of sign-continuous quaternion components, normalised on evaluation."""

    def __init__(self, times, quaternions):
        t, q = _strictly_increasing(times, sign_continuous(quaternions))
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self._single = q[0] if t.size == 1 else None
        self._spline = None if t.size == 1 else CubicSpline(t, q, axis=0, bc_type="not-a-knot" if t.size > 3 else "natural")

    def __call__(self, t: float) -> np.ndarray:
        if self._spline is None:
            return self._single.copy()
        q = self._spline(min(max(float(t), self.t0), self.t1))
        return q / np.linalg.norm(q)


class EulerSpline:
    """Rea §8.1: cubic splines of (Ψ, Θ, Φ) (eqs. 6.65–6.70), unwrapped so atan2 jumps of 2π do not
    become spurious turns, converted back to a (unit) quaternion."""

    def __init__(self, times, quaternions):
        t, q = _strictly_increasing(times, np.asarray(quaternions, dtype=float))
        yaw, pitch, roll = euler_zyx_from_quaternion(q)
        angles = np.column_stack([np.unwrap(yaw), pitch, np.unwrap(roll)])
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self._single = q[0] / np.linalg.norm(q[0]) if t.size == 1 else None
        self._spline = None if t.size == 1 else CubicSpline(t, angles, axis=0,
                                                            bc_type="not-a-knot" if t.size > 3 else "natural")

    def __call__(self, t: float) -> np.ndarray:
        if self._spline is None:
            return self._single.copy()
        yaw, pitch, roll = self._spline(min(max(float(t), self.t0), self.t1))
        return quaternion_from_euler_zyx(yaw, pitch, roll)


def slerp(q0, q1, fraction: float) -> np.ndarray:
    """Shortest-arc spherical interpolation between two attitudes (fraction 0 → q0, 1 → q1)."""
    q0, q1 = normalize(q0), normalize(q1)
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + fraction * (q1 - q0)
        return q / np.linalg.norm(q)
    angle = math.acos(min(1.0, dot))
    s = math.sin(angle)
    return (math.sin((1.0 - fraction) * angle) * q0 + math.sin(fraction * angle) * q1) / s


def smooth_slew(q_from, q_to, t: float, t_start: float, t_end: float) -> np.ndarray:
    """Attitude during a coast: a slew from ``q_from`` to ``q_to`` with zero rate at both ends
    (smoothstep in time), so the vehicle holds its burnout attitude, turns gently and arrives at the
    next ignition attitude (Rea Ch. 8.2: "hold an inertial attitude or slowly rotate")."""
    span = t_end - t_start
    s = 0.0 if span <= 0.0 else min(max((t - t_start) / span, 0.0), 1.0)
    return slerp(q_from, q_to, s * s * (3.0 - 2.0 * s))


def pointing_error(q_a, q_b, axis=(1.0, 0.0, 0.0)) -> float:
    """Angle [rad] between body ``axis`` (thrust axis +X by default) under two attitudes."""
    from ps_guidance.models.attitude import rotate
    a, b = rotate(q_a, axis), rotate(q_b, axis)
    return float(math.acos(max(-1.0, min(1.0, float(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b))))))


def attitude_error(q_a, q_b) -> float:
    """Rotation angle [rad] of q_a⁻¹ q_b (the full attitude error, roll included)."""
    qa, qb = normalize(q_a), normalize(q_b)
    relative = multiply(qa * np.array([-1.0, -1.0, -1.0, 1.0]), qb)
    return 2.0 * math.acos(min(1.0, abs(float(relative[3]))))


__all__ = ["EulerSpline", "QuaternionSpline", "attitude_error", "pointing_error", "sign_continuous", "slerp",
           "smooth_slew"]
