"""The interface package: constants agree with the core, conversions are lossless."""
from __future__ import annotations

import numpy as np
import pytest

from ps_guidance.realtime.types import Command, CommandStatus, MeasuredState, PlanSnapshot


def test_status_constants_match_the_core_enum():
    from ps_guidance_msgs.msg import GuidanceCommand

    constants = {name[len("STATUS_"):]: getattr(GuidanceCommand, name)
                 for name in dir(GuidanceCommand) if name.startswith("STATUS_")}
    assert constants == {s.name: s.value for s in CommandStatus}


def test_state_round_trip_through_cdr():
    from rclpy.serialization import deserialize_message, serialize_message
    from ps_guidance_msgs.msg import VehicleState

    from ps_guidance.ros.conversions import msg_to_state, state_to_msg

    state = MeasuredState(time=12.5, position=[6.4e6, 1.0, -2.0], velocity=[10.0, 400.0, 4.5], mass=12345.6,
                          sequence=7, has_attitude=True, attitude=[0.0, 0.0, np.sin(0.3), np.cos(0.3)],
                          angular_velocity=[0.01, -0.02, 0.03], phase_index=1, extra={"cart_position[m]": 0.25})
    wire = serialize_message(state_to_msg(state))
    back = msg_to_state(deserialize_message(wire, VehicleState))
    assert back.time == state.time and back.sequence == 7 and back.phase_index == 1
    np.testing.assert_array_equal(back.position, state.position)
    np.testing.assert_array_equal(back.attitude, state.attitude)
    assert back.extra == {"cart_position[m]": 0.25}


def test_command_round_trip_keeps_status_and_controls():
    from ps_guidance.ros.conversions import command_to_msg, msg_to_command, seconds_to_time

    command = Command(time=3.25, status=CommandStatus.FALLBACK_PREVIOUS_PLAN, thrust=1.5e6,
                      thrust_direction=[0.0, 0.6, 0.8], attitude=[0.1, 0.2, 0.3, np.sqrt(1 - 0.14)],
                      reason="solve timed out", plan_id=42, plan_age=0.7, state_sequence=9, state_age=0.1,
                      controls={"cart_force[N]": -3.0})
    msg = command_to_msg(command, seconds_to_time(command.time), "eci")
    assert msg.thrust_vector.z == pytest.approx(1.2e6)
    back = msg_to_command(msg)
    assert back.status is CommandStatus.FALLBACK_PREVIOUS_PLAN
    assert back.time == pytest.approx(3.25) and back.plan_id == 42 and back.controls == {"cart_force[N]": -3.0}


def test_plan_message_flattens_row_major():
    from ps_guidance.ros.conversions import plan_to_msg, seconds_to_time

    times = np.linspace(0.0, 10.0, 5)
    states = np.arange(15.0).reshape(5, 3)
    plan = PlanSnapshot(plan_id=3, status=CommandStatus.OK, problem="demo", solver_status="Solve_Succeeded",
                        iterations=12, solve_time=0.02, objective=-1.0, max_defect=1e-9,
                        state_names=("h[m]", "v[m/s]", "m[kg]"), control_names=("T[N]",), times=times,
                        states=states, controls=np.ones((5, 1)), phase_start_index=(0, 3))
    msg = plan_to_msg(plan, seconds_to_time(1.0), "eci")
    assert msg.num_nodes == 5
    np.testing.assert_array_equal(np.reshape(msg.states, (5, 3)), states)
    assert list(msg.phase_start_index) == [0, 3] and list(msg.costates) == []


def test_seconds_time_conversion_is_exact_to_the_nanosecond():
    from ps_guidance.ros.conversions import seconds_to_time, time_to_seconds

    for t in (0.0, 0.5, 1.999999999, 237.99999999992852, 12345.000000001):
        assert abs(time_to_seconds(seconds_to_time(t)) - t) < 1.5e-9
