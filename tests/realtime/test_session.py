"""Input guarding of the guidance session (no ROS): every input gets an answer with a reason."""
from __future__ import annotations

import numpy as np

from ps_guidance.realtime.session import GuidanceSession
from ps_guidance.realtime.types import CommandStatus, MeasuredState
from ps_guidance.realtime.vertical_ascent import VerticalAscentLaw, attitude_pointing_x_along

R = 6_378_137.0


def state(t, seq, mass=400.0, vr=10.0, **kw):
    return MeasuredState(time=t, position=[R + 100.0 * t, 0, 0], velocity=[vr, 0, 0], mass=mass, sequence=seq, **kw)


def session():
    return GuidanceSession(VerticalAscentLaw(max_thrust_n=15_000.0, dry_mass_kg=200.0), stale_after_s=1.0)


def test_waiting_before_first_state():
    cmd = session().on_tick(clock_s=0.0)
    assert cmd.status is CommandStatus.WAITING and cmd.thrust == 0.0


def test_valid_state_gets_law_command_with_its_sequence():
    cmd = session().on_state(state(1.0, 1), clock_s=0.0)
    assert cmd.status is CommandStatus.OK and cmd.thrust == 15_000.0 and cmd.state_sequence == 1
    np.testing.assert_allclose(cmd.thrust_direction, [1, 0, 0])


def test_nan_state_rejected_and_last_command_repeated():
    s = session()
    s.on_state(state(1.0, 1), 0.0)
    bad = MeasuredState(time=2.0, position=[np.nan, 0, 0], velocity=[0, 0, 0], mass=400.0, sequence=2)
    cmd = s.on_state(bad, 0.1)
    assert cmd.status is CommandStatus.INVALID_STATE and "NaN" in cmd.reason
    assert cmd.thrust == 15_000.0 and cmd.state_sequence == 2
    assert s.rejected == {"state contains NaN or Inf": 1}
    assert s.last_state.sequence == 1


def test_out_of_order_and_wrong_frame_rejected():
    s = session()
    s.on_state(state(5.0, 1), 0.0)
    assert s.on_state(state(4.0, 2), 0.1).status is CommandStatus.INVALID_STATE
    assert s.on_state(state(5.0, 3), 0.1).status is CommandStatus.INVALID_STATE    # not *after*
    cmd = s.on_state(state(6.0, 4, frame_id="ecef"), 0.2)
    assert cmd.status is CommandStatus.INVALID_STATE and "frame" in cmd.reason
    assert s.on_state(state(6.0, 5), 0.3).status is CommandStatus.OK
    assert sum(s.rejected.values()) == 3


def test_stale_state_reported_on_ticks():
    s = session()
    s.on_state(state(1.0, 1), clock_s=10.0)
    assert s.on_tick(10.5).status is CommandStatus.OK
    cmd = s.on_tick(11.6)
    assert cmd.status is CommandStatus.STALE_STATE and cmd.state_age > 1.0


def test_cutoff_latches():
    s = session()
    s.on_state(state(1.0, 1, mass=150.0, vr=-1.0), 0.0)
    assert s.finished
    cmd = s.on_state(state(2.0, 2, mass=400.0, vr=50.0), 0.1)    # would be "full thrust" otherwise
    assert cmd.status is CommandStatus.CUTOFF and cmd.thrust == 0.0


def test_attitude_points_body_x_along_direction():
    for d in ([1, 0, 0], [0, 1, 0], [0, 0, -1], [-1, 0, 0], [0.3, -0.4, 0.866]):
        d = np.asarray(d, float) / np.linalg.norm(d)
        x, y, z, w = attitude_pointing_x_along(d)
        # Hamilton rotation matrix applied to body +X (first column)
        first_column = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)])
        np.testing.assert_allclose(first_column, d, atol=1e-12)


def test_the_same_state_again_is_answered_with_the_last_command_not_rejected():
    # the real-time sim repeats its first state until guidance answers it (start-up handshake)
    s = session()
    first = s.on_state(state(1.0, 1), 0.0)
    again = s.on_state(state(1.0, 1), 0.5)
    assert again is first and again.status is CommandStatus.OK and not s.rejected
    assert s.on_tick(1.2).status is CommandStatus.OK                    # the repeat refreshed the state's age
    # same time under a new sequence is still out of order
    assert s.on_state(state(1.0, 2), 0.6).status is CommandStatus.INVALID_STATE
