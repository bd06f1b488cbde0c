"""Plans with an exact (node-free) coast: the thrust interpolant is zero in the gap, never an extrapolated
polynomial, and the coast ends on the ignition knot however long the plan is."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ps_guidance.lgl import lgl_nodes
from ps_guidance.realtime.plan import PiecewiseLglInterpolant, find_coasts
from ps_guidance.solve.solution import Segment


def phase(t0, tf, n, thrust):
    nodes = t0 + 0.5 * (lgl_nodes(n) + 1.0) * (tf - t0)
    return SimpleNamespace(time=nodes, controls={"T": thrust(nodes)}, segments=(Segment(0, n, n, t0, tf),))


def burn_coast_burn():
    """Burn 1 (0–350 s), a 2000 s Kepler gap, a 3 s burn 2 with a steep thrust profile."""
    return SimpleNamespace(phases=(phase(0.0, 350.0, 12, lambda t: 4e6 - 1e4 * t),
                                   phase(2350.0, 2353.0, 5, lambda t: 6e5 + 1e5 * (t - 2350.0) ** 2)))


def test_gap_between_phases_is_unpowered_and_phases_are_their_polynomials():
    plan = burn_coast_burn()
    thrust = PiecewiseLglInterpolant(plan, "T")
    gap = np.linspace(350.5, 2349.5, 50)
    np.testing.assert_array_equal(thrust(gap), 0.0)
    # inside the phases the interpolant is the phase polynomial (exact for these low-degree profiles)
    np.testing.assert_allclose(thrust(np.array([10.0, 349.0])), [4e6 - 1e5, 4e6 - 3.49e6], rtol=1e-12)
    np.testing.assert_allclose(thrust(2351.5), 6e5 + 1e5 * 1.5 ** 2, rtol=1e-12)
    assert set(thrust.knots) >= {0.0, 350.0, 2350.0, 2353.0}


def test_plan_starting_with_a_coast_is_unpowered_until_its_first_node():
    plan = SimpleNamespace(phases=(phase(2350.0, 2353.0, 5, lambda t: 6e5 + 0 * t),))
    thrust = PiecewiseLglInterpolant(plan, "T", start=400.0)
    assert thrust(400.0)[0] == 0.0 and thrust(2349.9)[0] == 0.0
    assert abs(thrust(2351.0)[0] - 6e5) < 1e-6


def test_coast_ends_on_the_ignition_knot_of_a_long_plan():
    """600 samples over 2353 s are 3.9 s apart, longer than burn 2: without the knots burn 2 could fall
    between two samples and be flown as part of the coast."""
    plan = burn_coast_burn()
    thrust = PiecewiseLglInterpolant(plan, "T")
    attitude = lambda t: np.array([0.0, 0.0, 0.0, 1.0])   # noqa: E731
    coasts = find_coasts(thrust, attitude, 0.0, 2353.0, threshold=1e3, knots=thrust.knots)
    assert len(coasts) == 1
    assert abs(coasts[0].start - 350.0) < 5.0           # burn 1's thrust is ~0.5 MN at 350 s: the gap starts there
    assert abs(coasts[0].end - 2350.0) < 1e-5
    without_knots = find_coasts(thrust, attitude, 0.0, 2353.0, threshold=1e3)
    assert abs(without_knots[0].end - 2350.0) > 1e-3    # the sampled edge alone is off by up to a sample
