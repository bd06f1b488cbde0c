"""A real guidance_node process fed bad input keeps publishing, and says why."""
from __future__ import annotations

import math
import threading
import time

from tests.ros.helpers import guidance_argv, running, wait_until

R = 6_378_137.0


def _state(seq, t, x=R, mass=400.0, frame="eci"):
    from ps_guidance_msgs.msg import VehicleState

    from ps_guidance.ros.conversions import seconds_to_time

    msg = VehicleState()
    msg.header.stamp, msg.header.frame_id = seconds_to_time(0.0 if math.isnan(t) else t), frame
    msg.sequence, msg.mission_time = seq, t
    msg.position.x, msg.velocity.x, msg.mass = x, 10.0, mass
    return msg


def test_nan_stale_out_of_order_and_wrong_frame_states_get_explicit_statuses(ros_node):
    from ps_guidance_msgs.msg import GuidanceCommand, VehicleState

    commands, lock = [], threading.Lock()

    def on_command(msg):
        with lock:
            commands.append((time.monotonic(), msg))

    ros_node.create_subscription(GuidanceCommand, "/guidance/command", on_command, 200)
    pub = ros_node.create_publisher(VehicleState, "/vehicle/state", 10)

    def answer_to(seq, timeout_s=10.0):
        def found():
            with lock:
                return [m for _, m in commands if m.state_sequence == seq and m.header.stamp.sec >= 0]
        assert wait_until(found, timeout_s), f"no command answered state {seq}"
        return found()[0]

    with running(("guidance", guidance_argv(stale_after_s=0.5, command_rate_hz=20.0))) as (guidance,):
        guidance.wait_for_line("guidance_node up", 60.0)
        assert wait_until(lambda: pub.get_subscription_count() > 0 and commands, 30.0)
        time.sleep(0.5)
        with lock:
            assert commands[-1][1].status == GuidanceCommand.STATUS_WAITING   # alive before any state

        pub.publish(_state(1, 1.0))
        assert answer_to(1).status == GuidanceCommand.STATUS_OK
        pub.publish(_state(2, 2.0, x=float("nan")))
        bad = answer_to(2)
        assert bad.status == GuidanceCommand.STATUS_INVALID_STATE and "NaN" in bad.status_reason
        assert bad.thrust == 15_000.0                      # keeps flying the last good command
        pub.publish(_state(3, 0.5))
        assert "out of order" in answer_to(3).status_reason
        pub.publish(_state(4, 3.0, frame="ecef"))
        assert "wrong frame" in answer_to(4).status_reason
        pub.publish(_state(5, 3.0))
        assert answer_to(5).status == GuidanceCommand.STATUS_OK

        # no more states: the heartbeat goes on and turns STALE_STATE after 0.5 s
        t_last = time.monotonic()
        assert wait_until(lambda: any(m.status == GuidanceCommand.STATUS_STALE_STATE
                                      for t, m in list(commands) if t > t_last), 10.0)
        time.sleep(1.5)
        with lock:
            late = [m for t, m in commands if t > t_last + 1.0]
        assert late and all(m.status == GuidanceCommand.STATUS_STALE_STATE for m in late)
        rate = len([1 for t, _ in commands if t > t_last + 0.2]) / (time.monotonic() - t_last - 0.2)
        assert rate > 10.0                                 # 20 Hz heartbeat, never silent
