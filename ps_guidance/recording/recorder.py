"""bag_recorder: record DDS topics to a rosbag2-compatible MCAP bag.

Raw (CDR) subscriptions: messages are stored exactly as they came off the
wire, never deserialised. Log time = reception time, publish time = the
writer's source timestamp (both system time, ns), as rosbag2 does.

    bag_recorder --output bags/run1 [--topic /vehicle/state ps_guidance_msgs/msg/VehicleState ...]
                 [--max-duration 600]

SIGINT/SIGTERM close the bag cleanly (summary + metadata.yaml). After SIGKILL
the bag still holds every closed chunk; ``ps-guidance bag-repair BAG`` (or
:func:`ps_guidance.recording.bag.repair_bag`) restores its summary.
"""
from __future__ import annotations

import argparse
import signal
import sys
import time

from ps_guidance.recording.bag import BagWriter, qos_profile_dict
from ps_guidance.ros.dds_guard import require_loopback
from ps_guidance.ros.processes import end_with_parent

#: What a demo run records: topic -> (type, transient_local)
DEFAULT_TOPICS = {
    "/vehicle/state": ("ps_guidance_msgs/msg/VehicleState", False),
    "/guidance/command": ("ps_guidance_msgs/msg/GuidanceCommand", False),
    "/guidance/plan": ("ps_guidance_msgs/msg/GuidancePlan", False),
    "/guidance/thrust": ("geometry_msgs/msg/Vector3Stamped", False),
    "/guidance/attitude": ("geometry_msgs/msg/QuaternionStamped", False),
    "/clock": ("rosgraph_msgs/msg/Clock", False),
    "/sim/summary": ("std_msgs/msg/String", True),
    "/diagnostics": ("diagnostic_msgs/msg/DiagnosticArray", False),
}

READY_LINE = "RECORDER_READY"
MATCHED_LINE = "RECORDER_MATCHED"


def _message_class(type_name: str):
    import importlib

    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bag_recorder", description=__doc__.split("\n")[0])
    parser.add_argument("--output", required=True, help="bag directory to create (must not exist or be empty)")
    parser.add_argument("--topic", nargs=2, action="append", metavar=("TOPIC", "TYPE"),
                        help="topic and type to record (repeatable); default: the demo's topics")
    parser.add_argument("--max-duration", type=float, default=3600.0, help="stop after this many s (wall)")
    args, ros_args = parser.parse_known_args(argv)
    end_with_parent()
    require_loopback()

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    topics = ({t: (ty, False) for t, ty in args.topic} if args.topic else DEFAULT_TOPICS)
    writer = BagWriter(args.output)
    rclpy.init(args=[sys.argv[0], *ros_args])
    node = rclpy.create_node("bag_recorder")
    received = {t: 0 for t in topics}

    def make_callback(topic: str):
        def on_message(data: bytes, info) -> None:
            writer.write(topic, data, log_time_ns=int(info["received_timestamp"]) or time.time_ns(),
                         publish_time_ns=int(info["source_timestamp"]) or None)
            received[topic] += 1
        return on_message

    subscriptions = []
    for topic, (type_name, latched) in topics.items():
        # Deep reader queues: a burst must wait for the writer, not overwrite samples not yet taken.
        qos = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
        writer.add_topic(topic, type_name, [qos_profile_dict(depth=10, transient_local=latched)])
        subscriptions.append(node.create_subscription(_message_class(type_name), topic, make_callback(topic), qos,
                                                      raw=True))
    stop = {"flag": False}

    def request_stop(signum, frame):
        stop["flag"] = True

    signal.signal(signal.SIGTERM, request_stop)
    signal.signal(signal.SIGINT, request_stop)
    print(f"{READY_LINE} {args.output}", flush=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + args.max_duration
    announced: set[str] = set()
    try:
        while not stop["flag"] and time.monotonic() < deadline and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
            writer.tick()       # idle or not, data older than ~1 s reaches the disk
            for sub in subscriptions:
                # Say when a topic has a publisher, so a runner can wait for the match
                # before the run starts (nothing of a lockstep run is then lost).
                if sub.topic_name not in announced and sub.get_publisher_count() > 0:
                    announced.add(sub.topic_name)
                    print(f"{MATCHED_LINE} {sub.topic_name}", flush=True)
        # drain what is already queued before closing
        for _ in range(50):
            executor.spin_once(timeout_sec=0.01)
    except ExternalShutdownException:
        pass
    finally:
        writer.close()
        executor.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    print(f"RECORDER_DONE {args.output} " + " ".join(f"{t}={n}" for t, n in received.items()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
