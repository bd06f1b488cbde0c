"""The predictions' scalar paths give the same numbers as the general ones they replace (session 20).

The engine's delay, cut-off and estimator predictions evaluate the flown commands at some 10^4 RK4 stages a
flight; they now take (thrust, attitude) without building a Command, the LGL thrust without array masks, the
thrust axis without a batched rotation, and the Mach basis from knots computed once. Each shortcut must be the
same arithmetic as the path it bypasses: equal to the last bit, not merely close, so that an untimed flight
(deterministic) is unchanged by it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ps_guidance.models.aerodynamics import MachBasis
from ps_guidance.models.attitude import multiply, normalize, rotate
from ps_guidance.realtime.ascent_guidance import _ROLL_180, continuous_quaternion_array
from ps_guidance.realtime.attitude_interp import sign_continuous
from ps_guidance.realtime.horizon import GuidanceProblem
from ps_guidance.realtime.plan import PiecewiseLglInterpolant

from .test_plan_gaps import _active_burn_coast_burn, burn_coast_burn


def _times(plan_end: float, count: int = 400) -> np.ndarray:
    rng = np.random.default_rng(5)
    return np.concatenate([rng.uniform(-5.0, plan_end + 5.0, count), [0.0, 350.0, 2350.0, 2353.0, plan_end + 1]])


def test_lgl_thrust_at_one_time_is_the_vector_path_to_the_bit():
    interpolant = PiecewiseLglInterpolant(burn_coast_burn(), "T")
    for t in _times(2353.0):
        one = interpolant(float(t))
        assert one.shape == (1,)
        assert one[0] == interpolant(np.array([t]))[0]          # an array: the masked path, same arithmetic
        # (a batch of several points in one segment may differ in the last bit: a matrix product rounds its
        # own way; what must not change is what one time gives)
        assert one[0] == pytest.approx(interpolant(np.array([t, t + 0.25]))[0], rel=1e-14, abs=1e-6)


@pytest.mark.parametrize("variant", ["as solved", "cutoff", "throttle", "engine off earlier", "engine off later"])
def test_thrust_and_attitude_are_the_commands_values_to_the_bit(variant):
    plan = _active_burn_coast_burn()
    plan = {"as solved": plan, "cutoff": plan.with_cutoff(2352.0), "throttle": plan.with_throttle(0.97, 100.0),
            "engine off earlier": plan.with_engine_off(plan.coasts[0].start, plan.coasts[0].start - 20.0),
            "engine off later": plan.with_engine_off(plan.coasts[0].start, plan.coasts[0].start + 20.0)}[variant]
    kinds = set()
    for t in _times(2353.0):
        command = plan.command(float(t))
        thrust, attitude = plan.thrust_and_attitude(float(t))
        kinds.add(command.status.name)
        assert thrust == command.thrust
        np.testing.assert_array_equal(attitude, command.attitude)
        assert plan.thrust(float(t)) == float(np.atleast_1d(plan.thrust(np.array([t])))[0])
    assert {"COAST"} < kinds                     # both the coast and a powered branch were evaluated


def test_one_thrust_axis_is_the_batched_rotation_to_the_bit():
    rng = np.random.default_rng(11)
    batch = rng.normal(size=(500, 4))
    axes = GuidanceProblem.thrust_direction(None, batch)
    for q, axis in zip(batch, axes):
        np.testing.assert_array_equal(GuidanceProblem.thrust_direction(None, q), rotate(q, (1.0, 0.0, 0.0)))
        np.testing.assert_array_equal(axis, rotate(q, (1.0, 0.0, 0.0)))


def test_the_mach_basis_knots_computed_once_are_the_formulas():
    basis = MachBasis()
    lo, hi = math.log(basis.first + basis.offset), math.log(basis.last + basis.offset)
    knots = np.linspace(lo, hi, int(round((hi - lo) / basis.spacing)) + 1)
    np.testing.assert_array_equal(basis.knots_xi, knots)
    basis.knots_xi[0] = 99.0                     # a caller's copy: the cached knots stay as they are
    np.testing.assert_array_equal(basis.knots_xi, knots)
    other = MachBasis(spacing=0.3)               # a different basis has its own knots
    assert other.size != basis.size and other.size == len(other.values(1.0))
    for mach in (0.0, 0.5, 1.0, 2.5, 8.0, 40.0):
        values = basis.values(mach)
        assert abs(sum(values) - 1.0) < 1e-14
        assert basis.evaluate([2.0] * basis.size, mach) == pytest.approx(2.0, rel=1e-14)


def _reference_continuity(q, previous=None):
    """The per-row loops the vectorised forms replaced."""
    q = np.array(q, dtype=float, copy=True)
    previous_z = None if previous is None else rotate(previous, (0.0, 0.0, 1.0))
    for k in range(q.shape[0]):
        body_z = rotate(q[k], (0.0, 0.0, 1.0))
        if previous_z is not None and body_z @ previous_z < 0.0:
            q[k] = multiply(q[k], _ROLL_180)
            body_z = -body_z
        previous_z = body_z
    rows = q if previous is None else np.vstack([previous, q])
    rows = normalize(rows)
    for i in range(1, rows.shape[0]):
        if np.dot(rows[i], rows[i - 1]) < 0.0:
            rows[i] = -rows[i]
    return rows if previous is None else rows[1:]


def test_vectorised_quaternion_continuity_is_the_row_loop_to_the_bit():
    rng = np.random.default_rng(3)
    for trial in range(300):
        n = int(rng.integers(1, 25))
        q = normalize(normalize(rng.normal(size=4)) + 0.3 * rng.normal(size=(n, 4)))
        q[rng.random(n) < 0.3] *= -1.0
        flip = rng.random(n) < 0.3
        q[flip] = multiply(q[flip], _ROLL_180)
        previous = None if trial % 2 else normalize(rng.normal(size=4))
        np.testing.assert_array_equal(continuous_quaternion_array(q, previous), _reference_continuity(q, previous))
        np.testing.assert_array_equal(sign_continuous(q), _sign_only(q))


def _sign_only(q):
    rows = normalize(np.array(q, dtype=float))
    for i in range(1, rows.shape[0]):
        if np.dot(rows[i], rows[i - 1]) < 0.0:
            rows[i] = -rows[i]
    return rows
