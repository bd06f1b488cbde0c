"""The README's main job end to end: three processes over DDS, a bag that independent readers open.

rosbags' AnyReader rebuilds every type from the definitions stored in the bag
and re-computes their RIHS01 hashes against the recorded ones; mcap_ros2
decodes with the embedded schemas alone. Both must agree with each other and
with what a live subscriber saw on the wire during the run.
"""
from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from tests.ros.helpers import node_env

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _field_tuple(msg):
    return (msg.sequence, msg.mission_time, msg.position.x, msg.position.y, msg.position.z,
            msg.velocity.x, msg.velocity.y, msg.velocity.z, msg.mass, msg.header.frame_id)


def test_demo_records_a_bag_that_rosbags_and_mcap_ros2_read_identically(tmp_path, ros_node):
    from ps_guidance_msgs.msg import VehicleState

    live, lock = {}, threading.Lock()

    def on_state(msg):
        with lock:
            live[msg.sequence] = _field_tuple(msg)

    ros_node.create_subscription(VehicleState, "/vehicle/state", on_state, 1000)
    bag = tmp_path / "run"
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", "vertical-ascent", "--json", "--bag", str(bag),
                          "--observers", "1"],
                         env=node_env(), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["bag"] == str(bag) and summary["bag_complete"] and summary["end"] == "apogee"
    assert summary["command_timeouts"] == 0 and set(summary["exit_codes"].values()) == {0}

    # --- rosbags (verifies type hashes) ------------------------------------------------------
    from rosbags.highlevel import AnyReader

    by_reader_a: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, _, raw in reader.messages():
            by_reader_a.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    assert types["/vehicle/state"] == "ps_guidance_msgs/msg/VehicleState"
    assert types["/guidance/command"] == "ps_guidance_msgs/msg/GuidanceCommand"
    states_a = {m.sequence: _field_tuple(m) for m in by_reader_a["/vehicle/state"]}
    assert len(states_a) == summary["states_published"] == len(by_reader_a["/vehicle/state"])
    assert len(by_reader_a["/clock"]) == summary["states_published"]
    assert json.loads(by_reader_a["/sim/summary"][0].data)["states_published"] == summary["states_published"]

    # --- mcap_ros2 (embedded schemas only) ---------------------------------------------------
    from mcap_ros2.reader import read_ros2_messages

    by_reader_b: dict[str, list] = {}
    for item in read_ros2_messages(str(next(Path(bag).glob("*.mcap")))):
        by_reader_b.setdefault(item.channel.topic, []).append(item.ros_msg)
    assert {t: len(v) for t, v in by_reader_b.items()} == {t: len(v) for t, v in by_reader_a.items()}
    states_b = {m.sequence: _field_tuple(m) for m in by_reader_b["/vehicle/state"]}
    assert states_b == states_a
    commands_a = [(m.status, m.thrust, m.state_sequence, m.attitude.w) for m in by_reader_a["/guidance/command"]]
    commands_b = [(m.status, m.thrust, m.state_sequence, m.attitude.w) for m in by_reader_b["/guidance/command"]]
    assert commands_a == commands_b

    # --- the live wire agrees with the bag ---------------------------------------------------
    with lock:
        seen = dict(live)
    assert len(seen) == len(states_a)             # the sim waited for this observer too
    for sequence, fields in seen.items():
        assert states_a[sequence] == fields

    # every state was answered by a command computed from it (lockstep)
    answered = {m.state_sequence for m in by_reader_a["/guidance/command"]}
    assert set(range(1, summary["states_published"])) <= answered


def test_recorder_killed_with_sigkill_leaves_a_recoverable_bag(tmp_path, ros_node):
    """Data older than the 1 s chunk period survives SIGKILL; bag-repair restores the summary."""
    import time

    from ps_guidance.recording.bag import bag_is_complete, repair_bag
    from ps_guidance.ros.processes import ManagedProcess, python_module_argv
    from rosbags.highlevel import AnyReader
    from std_msgs.msg import String

    bag = tmp_path / "killed"
    recorder = ManagedProcess("recorder", python_module_argv(
        "ps_guidance.recording.recorder", "--output", str(bag), "--topic", "/chatter", "std_msgs/msg/String"),
        node_env())
    try:
        recorder.wait_for_line("RECORDER_READY", 60.0)
        pub = ros_node.create_publisher(String, "/chatter", 100)
        deadline = time.monotonic() + 30.0
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)               # matched on our side; let the recorder's side match too
        payload = "x" * 2000          # ~2 kB each: 64 kB chunks close every ~30 messages
        for i in range(600):          # 200 Hz of 2 kB messages for 3 s
            pub.publish(String(data=f"{i:05d}{payload}"))
            time.sleep(0.005)
        time.sleep(1.5)               # > 1 s chunk period: the last chunk has been closed too
        recorder.kill()               # SIGKILL by PID: no chance to close the bag
    finally:
        recorder.stop()
    assert not bag_is_complete(bag)
    kept = repair_bag(bag)
    assert bag_is_complete(bag)
    with AnyReader([bag]) as reader:
        values = [int(reader.deserialize(raw, c.msgtype).data[:5]) for c, _, raw in reader.messages()]
    assert len(values) == kept
    first = values[0]
    assert values == list(range(first, first + len(values)))   # contiguous, in order, nothing corrupted
    assert first < 20                                  # (a late discovery may cost the first few)
    assert values[-1] == 599                           # nothing lost at the tail


def test_report_of_a_bag_summarises_and_plots(tmp_path):
    """`ps-guidance report BAG`: the table rows from the bag's summary and PNG figures."""
    bag = tmp_path / "run"
    demo = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", "vertical-ascent", "--json", "--bag", str(bag)],
                          env=node_env(), capture_output=True, text=True, timeout=600)
    assert demo.returncode == 0, demo.stderr[-2000:]
    summary = json.loads(demo.stdout.strip().splitlines()[-1])
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "report", str(bag), "--json", "--out",
                          str(tmp_path / "figures")], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    report = json.loads(out.stdout)
    assert report["states"] == summary["states_published"]
    assert report["summary"]["final_altitude_km"] == summary["final_altitude_km"]
    assert report["commands_by_status"]["OK"] > 0 and report["commands_by_status"]["COAST"] > 0
    for path in report["plots"]:
        data = Path(path).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    text = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "report", str(bag), "--no-plots"],
                          capture_output=True, text=True, timeout=300).stdout
    assert "Final Altitude (km)" in text and "apogee" in text
