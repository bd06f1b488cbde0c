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


def _active_burn_coast_burn():
    """The burn–coast–burn plan as flown (ActivePlan: coast detection, attitude spline)."""
    from ps_guidance.realtime.plan import ActivePlan
    from ps_guidance.realtime.types import PlanSnapshot
    plan = burn_coast_burn()
    thrust = PiecewiseLglInterpolant(plan, "T")
    times = np.concatenate([p.time for p in plan.phases])
    angles = np.linspace(0.0, 1.0, times.size)                   # a slow rotation about z along the plan
    quats = np.column_stack([0 * angles, 0 * angles, np.sin(angles / 2), np.cos(angles / 2)])
    snapshot = PlanSnapshot(plan_id=7, status=0, problem="test", solver_status="solved", iterations=0,
                            solve_time=0.0, objective=0.0, max_defect=0.0, state_names=(), control_names=(),
                            times=times, states=np.zeros((times.size, 0)), controls=np.zeros((times.size, 0)),
                            phase_start_index=(0, 12), state_sequence=0)
    return ActivePlan.build(snapshot, plan, times, np.concatenate([p.controls["T"] for p in plan.phases]), quats,
                            max_thrust=4e6, direction=lambda q: np.array([1.0, 0.0, 0.0]),
                            thrust_interpolant=thrust, coast_threshold=1e-3)


def test_engine_off_moved_earlier_and_later():
    """``with_engine_off``: earlier, the engine is off from the new time; later, the last burn command is
    held until it; moves never compound (each one starts from the plan as solved)."""
    import pytest
    from ps_guidance.realtime.types import CommandStatus
    flown = _active_burn_coast_burn()
    planned = flown.coasts[0].start
    assert abs(planned - 350.0) < 1e-3
    last_thrust = flown.command(planned - 1e-3).thrust
    early = flown.with_engine_off(planned, planned - 2.0)
    assert early.command(planned - 2.5).thrust == flown.command(planned - 2.5).thrust > 0.0
    assert early.command(planned - 1.0).thrust == 0.0
    assert early.command(planned - 1.0).status == CommandStatus.COAST
    assert early.coasts[0].start == planned - 2.0
    late = early.with_engine_off(planned, planned + 1.5)             # from the original, not from ``early``
    for t in (planned - 1.0, planned + 0.2, planned + 1.4):
        command = late.command(t)
        assert command.thrust > 0.0 and command.status == CommandStatus.OK
    assert late.command(planned + 1.0).thrust == pytest.approx(last_thrust, rel=1e-12)
    np.testing.assert_allclose(late.command(planned + 1.0).attitude, flown.command(planned - 1e-3).attitude)
    after = late.command(planned + 1.6)
    assert after.thrust == 0.0 and after.status == CommandStatus.COAST
    # the coast's slew starts from the held attitude: no jump at the moved cut-off
    np.testing.assert_allclose(after.attitude, late.command(planned + 1.4).attitude, atol=1e-6)
    # ignition unchanged
    assert abs(late.coasts[0].end - flown.coasts[0].end) < 1e-12
    with pytest.raises(ValueError, match="no coast"):
        flown.with_engine_off(123.0, 124.0)
