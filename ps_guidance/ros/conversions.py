"""Conversions between ps_guidance_msgs messages and the core's plain data.

The only place that knows both sides: the engine and its tests never see a
ROS message, and the nodes never pick fields apart themselves.
"""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Quaternion, Vector3
from ps_guidance_msgs.msg import GuidanceCommand, GuidancePlan, VehicleState

from ps_guidance.realtime.types import Command, CommandStatus, MeasuredState, PlanSnapshot


def seconds_to_time(seconds: float) -> Time:
    sec, nanosec = divmod(int(round(seconds * 1e9)), 1_000_000_000)   # carry: 0.9999999999 s -> 1 s
    return Time(sec=sec, nanosec=nanosec)


def time_to_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def _vec(v) -> Vector3:
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quat(q) -> Quaternion:
    return Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


def state_to_msg(state: MeasuredState, stamp_s: float | None = None) -> VehicleState:
    msg = VehicleState()
    msg.header.stamp = seconds_to_time(state.time if stamp_s is None else stamp_s)
    msg.header.frame_id = state.frame_id
    msg.sequence = int(state.sequence)
    msg.mission_time = float(state.time)
    msg.position = Point(x=float(state.position[0]), y=float(state.position[1]), z=float(state.position[2]))
    msg.velocity = _vec(state.velocity)
    msg.mass = float(state.mass)
    msg.has_attitude = bool(state.has_attitude)
    msg.attitude = _quat(state.attitude)
    msg.angular_velocity = _vec(state.angular_velocity)
    msg.phase_index = int(state.phase_index)
    msg.extra_state_names = list(state.extra.keys())
    msg.extra_state = [float(v) for v in state.extra.values()]
    return msg


def msg_to_state(msg: VehicleState) -> MeasuredState:
    if len(msg.extra_state_names) != len(msg.extra_state):
        raise ValueError("extra_state_names and extra_state differ in length")
    return MeasuredState(
        time=msg.mission_time,
        position=[msg.position.x, msg.position.y, msg.position.z],
        velocity=[msg.velocity.x, msg.velocity.y, msg.velocity.z],
        mass=msg.mass,
        sequence=msg.sequence,
        frame_id=msg.header.frame_id,
        attitude=[msg.attitude.x, msg.attitude.y, msg.attitude.z, msg.attitude.w],
        angular_velocity=[msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z],
        has_attitude=msg.has_attitude,
        phase_index=msg.phase_index,
        extra=dict(zip(msg.extra_state_names, (float(v) for v in msg.extra_state))),
    )


def command_to_msg(command: Command, stamp: Time, frame_id: str) -> GuidanceCommand:
    msg = GuidanceCommand()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.status = int(command.status)
    msg.status_reason = command.reason
    msg.thrust = float(command.thrust)
    msg.thrust_direction = _vec(command.thrust_direction)
    msg.thrust_vector = _vec(command.thrust_vector)
    msg.attitude = _quat(command.attitude)
    msg.plan_id = int(command.plan_id)
    msg.plan_age = float(command.plan_age)
    msg.state_sequence = int(command.state_sequence)
    msg.state_age = float(command.state_age)
    msg.phase_index = int(command.phase_index)
    msg.control_names = list(command.controls.keys())
    msg.control_values = [float(v) for v in command.controls.values()]
    msg.cutoff_time = float(command.cutoff_time)
    msg.engine_off_time = float(command.engine_off_time)
    return msg


def msg_to_command(msg: GuidanceCommand) -> Command:
    return Command(
        time=time_to_seconds(msg.header.stamp), status=CommandStatus(msg.status), thrust=msg.thrust,
        thrust_direction=[msg.thrust_direction.x, msg.thrust_direction.y, msg.thrust_direction.z],
        attitude=[msg.attitude.x, msg.attitude.y, msg.attitude.z, msg.attitude.w],
        reason=msg.status_reason, plan_id=msg.plan_id, plan_age=msg.plan_age,
        state_sequence=msg.state_sequence, state_age=msg.state_age, phase_index=msg.phase_index,
        controls=dict(zip(msg.control_names, msg.control_values)), cutoff_time=msg.cutoff_time,
        engine_off_time=msg.engine_off_time,
    )


def plan_to_msg(plan: PlanSnapshot, stamp: Time, frame_id: str) -> GuidancePlan:
    msg = GuidancePlan()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.plan_id = int(plan.plan_id)
    msg.status = int(plan.status)
    msg.solver_status = plan.solver_status
    msg.problem = plan.problem
    msg.state_sequence = int(plan.state_sequence)
    msg.iterations = int(plan.iterations)
    msg.solve_time = float(plan.solve_time)
    msg.objective = float(plan.objective)
    msg.max_defect = float(plan.max_defect)
    msg.state_names = list(plan.state_names)
    msg.control_names = list(plan.control_names)
    msg.num_nodes = int(len(plan.times))
    msg.times = np.asarray(plan.times, dtype=float).tolist()
    msg.states = np.asarray(plan.states, dtype=float).reshape(-1).tolist()
    msg.controls = np.asarray(plan.controls, dtype=float).reshape(-1).tolist()
    msg.costates = [] if plan.costates is None else np.asarray(plan.costates, dtype=float).reshape(-1).tolist()
    msg.phase_start_index = [int(i) for i in plan.phase_start_index]
    return msg
