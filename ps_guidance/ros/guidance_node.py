"""guidance_node: the ROS 2 adapter around a guidance law / engine.

Subscribes ``/vehicle/state`` (ps_guidance_msgs/VehicleState); answers every
state with a ``/guidance/command`` (ps_guidance_msgs/GuidanceCommand) and
republishes the current command at ``command_rate_hz`` on a steady-clock timer,
so it never goes silent: with no state yet the status is WAITING, with a state
older than ``stale_after_s`` STALE_STATE, after a rejected state INVALID_STATE.
Thrust and attitude are mirrored on ``/guidance/thrust``
(geometry_msgs/Vector3Stamped, N, inertial) and ``/guidance/attitude``
(geometry_msgs/QuaternionStamped) for generic tools.

Callbacks (state intake, command timer) only store and publish; they run on
one executor thread and never wait for a solve.
All numerics are in :mod:`ps_guidance.realtime`; this file only adapts.
"""
from __future__ import annotations

import sys
import threading
import time

from ps_guidance.ros.dds_guard import require_loopback
from ps_guidance.ros.parameters import ParameterSpec

GUIDANCE_PARAMETERS = (
    ParameterSpec("law", str, "vertical_ascent", "guidance law / engine to run", choices=("vertical_ascent",)),
    ParameterSpec("frame_id", str, "eci", "inertial frame id expected on states and stamped on commands"),
    ParameterSpec("command_rate_hz", float, 10.0, "rate of the steady command heartbeat", "Hz", 0.5, 1000.0),
    ParameterSpec("stale_after_s", float, 1.0, "state age (wall clock) after which commands say STALE_STATE",
                  "s", 0.01, 3600.0, live=True),
    ParameterSpec("max_thrust_n", float, 15_000.0, "vertical_ascent: thrust while propellant remains", "N", 0.0),
    ParameterSpec("dry_mass_kg", float, 200.0, "vertical_ascent: mass below which propellant is exhausted",
                  "kg", 0.0),
)


def main(args: list[str] | None = None) -> int:
    require_loopback()
    import rclpy
    from rclpy.clock import Clock, ClockType
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rcl_interfaces.msg import SetParametersResult
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
    from ps_guidance_msgs.msg import GuidanceCommand, VehicleState

    from ps_guidance.realtime.session import GuidanceSession
    from ps_guidance.realtime.vertical_ascent import VerticalAscentLaw
    from ps_guidance.ros import parameters
    from ps_guidance.ros.conversions import command_to_msg, msg_to_state

    class GuidanceNode(Node):
        def __init__(self):
            super().__init__("guidance_node")
            # -- parameters ---------------------------------------------------
            self.params = parameters.declare(self, GUIDANCE_PARAMETERS)
            self.add_on_set_parameters_callback(self._on_set_parameters)
            # -- guidance law -------------------------------------------------
            law = VerticalAscentLaw(self.params["max_thrust_n"], self.params["dry_mass_kg"])
            self.session = GuidanceSession(law, frame_id=self.params["frame_id"],
                                           stale_after_s=self.params["stale_after_s"])
            self.lock = threading.Lock()
            # -- publishers ---------------------------------------------------
            self.command_pub = self.create_publisher(GuidanceCommand, "/guidance/command", 10)
            self.thrust_pub = self.create_publisher(Vector3Stamped, "/guidance/thrust", 10)
            self.attitude_pub = self.create_publisher(QuaternionStamped, "/guidance/attitude", 10)
            # -- subscriptions and timer, in separate callback groups --------
            self.state_sub = self.create_subscription(
                VehicleState, "/vehicle/state", self._on_state, 50)
            self.steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.timer = self.create_timer(1.0 / self.params["command_rate_hz"], self._on_tick,
                                           clock=self.steady)
            self.commands_sent = 0
            self.get_logger().info(f"guidance_node up: law={self.params['law']} "
                                   f"command_rate={self.params['command_rate_hz']} Hz")

        def _on_set_parameters(self, changes: list[Parameter]) -> SetParametersResult:
            by_name = {s.name: s for s in GUIDANCE_PARAMETERS}
            for change in changes:
                spec = by_name.get(change.name)
                if spec is None:
                    continue  # ROS's own (use_sim_time, ...)
                if not spec.live:
                    return SetParametersResult(successful=False, reason=f"{change.name} is read-only at run time")
                reason = spec.check(change.value)
                if reason:
                    return SetParametersResult(successful=False, reason=reason)
            for change in changes:
                if change.name == "stale_after_s":
                    with self.lock:
                        self.session.stale_after_s = float(change.value)
            return SetParametersResult(successful=True)

        def _now_s(self) -> float:
            return time.monotonic()

        def _publish(self, command, stamp):
            frame = self.params["frame_id"]
            self.command_pub.publish(command_to_msg(command, stamp, frame))
            thrust = Vector3Stamped()
            thrust.header.stamp, thrust.header.frame_id = stamp, frame
            thrust.vector.x, thrust.vector.y, thrust.vector.z = (float(v) for v in command.thrust_vector)
            self.thrust_pub.publish(thrust)
            attitude = QuaternionStamped()
            attitude.header.stamp, attitude.header.frame_id = stamp, frame
            (attitude.quaternion.x, attitude.quaternion.y, attitude.quaternion.z,
             attitude.quaternion.w) = (float(v) for v in command.attitude)
            self.attitude_pub.publish(attitude)
            self.commands_sent += 1

        def _on_state(self, msg: VehicleState):
            try:
                state = msg_to_state(msg)
            except ValueError as exc:
                self.get_logger().warning(f"malformed state: {exc}", throttle_duration_sec=1.0)
                return
            with self.lock:
                command = self.session.on_state(state, self._now_s())
            if command.status.name == "INVALID_STATE":
                self.get_logger().warning(f"{command.reason} (rejected so far: {dict(self.session.rejected)})",
                                          throttle_duration_sec=1.0)
            self._publish(command, msg.header.stamp)

        def _on_tick(self):
            with self.lock:
                command = self.session.on_tick(self._now_s())
            self._publish(command, self.get_clock().now().to_msg())

    rclpy.init(args=args if args is not None else sys.argv)
    try:
        node = GuidanceNode()
    except parameters.ParameterError as exc:
        print(f"guidance_node: {exc}", file=sys.stderr)
        rclpy.shutdown()
        return 2
    # rclpy's MultiThreadedExecutor costs tens to hundreds of ms per callback
    # here (measured: state->command p90 0.53 s against ~4 ms single-threaded),
    # so callbacks stay short on one executor thread and long work (solves)
    # runs in a worker thread of the engine, never inside a callback.
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
