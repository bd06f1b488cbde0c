"""Replay: every message reaches a subscriber, in order, with its recorded timing; re-guidance compares."""
from __future__ import annotations

import json
import subprocess
import sys
import threading
import time

import numpy as np

from tests.ros.helpers import node_env


def _write_chatter_bag(path, n=100, spacing_ns=20_000_000):
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    from ps_guidance.recording.bag import BagWriter

    with BagWriter(path) as writer:
        writer.add_topic("/chatter", "std_msgs/msg/String")
        for i in range(n):
            writer.write("/chatter", serialize_message(String(data=str(i))), log_time_ns=1_000_000_000 + i * spacing_ns)


def test_replay_delivers_every_message_in_order_with_its_timing(tmp_path, ros_node):
    from std_msgs.msg import String

    bag = tmp_path / "chatter"
    _write_chatter_bag(bag)                     # 100 messages, 20 ms apart = 1.98 s
    arrivals, lock = [], threading.Lock()

    def on_message(msg):
        with lock:
            arrivals.append((time.monotonic(), int(msg.data)))

    ros_node.create_subscription(String, "/chatter", on_message, 1000)
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "replay", str(bag), "--rate", "2", "--json"],
                         env=node_env(), capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert json.loads(out.stdout.strip().splitlines()[-1])["published"] == {"/chatter": 100}
    time.sleep(0.3)
    with lock:
        got = list(arrivals)
    assert [i for _, i in got] == list(range(100))             # all, in order
    gaps = np.diff([t for t, _ in got])
    expected = 0.020 / 2                                        # rate 2: 10 ms apart
    span = got[-1][0] - got[0][0]
    assert abs(span - 99 * expected) < 0.15 * 99 * expected    # whole replay within 15 % of 0.99 s
    assert np.median(np.abs(gaps - expected)) < 0.004           # typical gap within 4 ms


def test_re_guidance_against_a_demo_bag_reproduces_every_command(tmp_path):
    bag = tmp_path / "demo"
    demo = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", "vertical-ascent", "--json", "--bag", str(bag)],
                          env=node_env(), capture_output=True, text=True, timeout=600)
    assert demo.returncode == 0, demo.stderr[-2000:]
    states = json.loads(demo.stdout.strip().splitlines()[-1])["states_published"]
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "replay", str(bag), "--re-guidance", "--json"],
                         env=node_env(), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    comparison = json.loads(out.stdout.strip().splitlines()[-1])["comparison"]
    # the same guidance version answers every recorded state exactly as recorded
    assert comparison["compared"] == states and comparison["recorded_only"] == 0
    assert comparison["max_thrust_diff_n"] == 0.0 and comparison["max_attitude_diff_deg"] < 1e-6
    assert comparison["status_mismatches"] == 0
