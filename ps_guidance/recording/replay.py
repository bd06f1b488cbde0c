"""Replay a recorded bag over DDS, and re-run guidance against a recorded flight.

``replay``: every message of the bag is republished as recorded (raw CDR, no
re-serialisation) at its original log-time offsets divided by ``rate``;
``/clock`` is among the recorded topics, so nodes with ``use_sim_time`` follow
the replayed simulation time.

``re-guidance``: only the recorded ``/vehicle/state`` (and ``/clock``) go out;
a fresh guidance node answers them, and each answer is compared with the
command recorded for the same state sequence (thrust, attitude angle, status).
That is the regression check for a new guidance version.
"""
from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import yaml


@dataclass(frozen=True)
class RecordedMessage:
    topic: str
    type_name: str
    log_time_ns: int
    data: bytes


def read_bag(bag: str | Path, topics: set[str] | None = None) -> list[RecordedMessage]:
    """All messages of a bag in log-time order (raw CDR)."""
    from mcap.reader import make_reader

    bag = Path(bag)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    out: list[RecordedMessage] = []
    for relative in meta["relative_file_paths"]:
        with open(bag / relative, "rb") as stream:
            reader = make_reader(stream)
            for schema, channel, message in reader.iter_messages(log_time_order=True):
                if topics is None or channel.topic in topics:
                    out.append(RecordedMessage(channel.topic, schema.name, message.log_time, bytes(message.data)))
    out.sort(key=lambda m: m.log_time_ns)
    return out


def _message_class(type_name: str):
    import importlib

    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def publish_messages(node, messages: list[RecordedMessage], rate: float = 1.0,
                     wait_for_subscribers_s: float = 10.0, progress=None) -> dict[str, int]:
    """Publish ``messages`` with their recorded spacing / ``rate``; returns counts per topic."""
    from rclpy.qos import DurabilityPolicy, QoSProfile

    publishers = {}
    for m in messages:
        if m.topic not in publishers:
            latched = m.topic == "/sim/summary"
            qos = QoSProfile(depth=1000, durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                             else DurabilityPolicy.VOLATILE)
            publishers[m.topic] = node.create_publisher(_message_class(m.type_name), m.topic, qos)
    deadline = time.monotonic() + wait_for_subscribers_s
    while time.monotonic() < deadline and not any(p.get_subscription_count() for p in publishers.values()):
        time.sleep(0.05)
    time.sleep(0.5 if any(p.get_subscription_count() for p in publishers.values()) else 0.0)
    counts = {t: 0 for t in publishers}
    if not messages:
        return counts
    t0_bag, t0_wall = messages[0].log_time_ns, time.monotonic()
    next_progress = t0_wall + 5.0
    for m in messages:
        due = t0_wall + (m.log_time_ns - t0_bag) / 1e9 / rate
        delay = due - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        publishers[m.topic].publish(m.data)
        counts[m.topic] += 1
        if progress and time.monotonic() > next_progress:
            progress(f"replay: {sum(counts.values())} of {len(messages)} messages")
            next_progress += 5.0
    return counts


def compare_commands(recorded: dict[int, object], replayed: dict[int, object]) -> dict:
    """Differences between two {state_sequence: GuidanceCommand} maps (same sequences only)."""
    import numpy as np

    recorded = {k: v for k, v in recorded.items() if k > 0}      # 0 = before any state (WAITING)
    replayed = {k: v for k, v in replayed.items() if k > 0}
    common = sorted(set(recorded) & set(replayed))
    thrust_diff, angle_diff, status_mismatch = [], [], 0
    for k in common:
        a, b = recorded[k], replayed[k]
        thrust_diff.append(abs(a.thrust - b.thrust))
        qa = np.array([a.attitude.x, a.attitude.y, a.attitude.z, a.attitude.w])
        qb = np.array([b.attitude.x, b.attitude.y, b.attitude.z, b.attitude.w])
        cos_half = min(1.0, abs(float(np.dot(qa, qb))) / (np.linalg.norm(qa) * np.linalg.norm(qb)))
        angle_diff.append(np.degrees(2.0 * np.arccos(cos_half)))
        status_mismatch += int(a.status != b.status)
    return {"compared": len(common), "recorded_only": len(set(recorded) - set(replayed)),
            "replayed_only": len(set(replayed) - set(recorded)),
            "max_thrust_diff_n": max(thrust_diff, default=0.0),
            "max_attitude_diff_deg": max(angle_diff, default=0.0), "status_mismatches": status_mismatch}


def _lockstep_states(node, messages, answers: dict, lock, say, answer_timeout_s: float = 5.0) -> dict[str, int]:
    """Publish clock + state one cycle at a time, each after the answer to the previous one."""
    from ps_guidance_msgs.msg import VehicleState
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock

    state_pub = node.create_publisher(VehicleState, "/vehicle/state", 100)
    clock_pub = node.create_publisher(Clock, "/clock", 100)
    deadline = time.monotonic() + 30.0
    while (state_pub.get_subscription_count() == 0 or clock_pub.get_subscription_count() == 0) \
            and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    counts = {"/vehicle/state": 0, "/clock": 0}
    unanswered = 0
    for m in messages:
        if m.topic == "/clock":
            clock_pub.publish(m.data)
            counts["/clock"] += 1
            continue
        sequence = deserialize_message(m.data, VehicleState).sequence
        state_pub.publish(m.data)
        counts["/vehicle/state"] += 1
        wait_until = time.monotonic() + answer_timeout_s
        while time.monotonic() < wait_until:
            with lock:
                if sequence in answers:
                    break
            time.sleep(0.0005)
        else:
            unanswered += 1
            say(f"re-guidance: no answer to state {sequence} within {answer_timeout_s} s")
    return counts


def run_replay(bag: Path, rate: float, re_guidance: bool, guidance_params: dict | None = None,
               say=print) -> dict:
    """Replay ``bag``; with ``re_guidance`` also run and compare a fresh guidance node."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.serialization import deserialize_message

    from ps_guidance.ros.dds_guard import require_loopback
    from ps_guidance.ros.processes import ManagedProcess, loopback_environment, python_module_argv, ros_args

    require_loopback()
    topics = {"/vehicle/state", "/clock"} if re_guidance else None
    messages = read_bag(bag, topics)
    recorded_commands = {}
    guidance = None
    if re_guidance:
        from ps_guidance_msgs.msg import GuidanceCommand
        for m in read_bag(bag, {"/guidance/command"}):
            cmd = deserialize_message(m.data, GuidanceCommand)
            recorded_commands.setdefault(cmd.state_sequence, cmd)   # the answer, not later heartbeats
        params = {"use_sim_time": True, **(guidance_params or {})}
        guidance = ManagedProcess("guidance", python_module_argv("ps_guidance.ros.guidance_node",
                                                                 *ros_args(params)), loopback_environment())
        guidance.wait_for_line("guidance_node up", 60.0)
    rclpy.init()
    node = rclpy.create_node("bag_replay")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    replayed_commands, lock = {}, threading.Lock()
    try:
        if re_guidance:
            from ps_guidance_msgs.msg import GuidanceCommand

            def on_command(msg):
                with lock:
                    replayed_commands.setdefault(msg.state_sequence, msg)
            node.create_subscription(GuidanceCommand, "/guidance/command", on_command, 1000)
        started = time.monotonic()
        if re_guidance:
            counts = _lockstep_states(node, messages, replayed_commands, lock, say)
        else:
            counts = publish_messages(node, messages, rate=rate, progress=say)
            time.sleep(1.0)                   # last messages in flight
        result = {"bag": str(bag), "rate": rate, "published": counts, "wall_time_s": time.monotonic() - started}
        if re_guidance:
            with lock:
                result["comparison"] = compare_commands(recorded_commands, dict(replayed_commands))
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        node.destroy_node()
        rclpy.shutdown()
        if guidance is not None:
            guidance.stop()
    return result


__all__ = ["RecordedMessage", "read_bag", "publish_messages", "compare_commands", "run_replay"]


if __name__ == "__main__":  # pragma: no cover - convenience
    import sys
    print(json.dumps(run_replay(Path(sys.argv[1]), 1.0, False)))
