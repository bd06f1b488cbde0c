"""DDS-side performance of the ROS stack (no optimisation in the loop).

Prints, in one run (loopback DDS, private domain):
  1. state -> command latency through guidance_node (the vertical-ascent law: the solve is excluded),
     round trip measured by the publisher of the states: median, p90, p99;
  2. command-rate jitter of the guidance heartbeat at 50 Hz: period median / p1 / p99, std;
  3. recorder throughput: 100 Hz VehicleState + 50 Hz GuidanceCommand + 2 Hz GuidancePlan (40 nodes x 7
     states) for DURATION s into a bag, then messages sent vs recorded (drops);
  4. lockstep demo wall time (`ps-guidance demo`), per simulated cycle.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_dds.py [--duration 10]
"""
from __future__ import annotations

import argparse
import json
import os
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy: one BLAS thread (timings are per core)
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ps_guidance.ros.dds_guard import loopback_environment, require_loopback  # noqa: E402
from ps_guidance.ros.processes import ManagedProcess, python_module_argv, ros_args  # noqa: E402

os.environ.update(loopback_environment(int(os.environ.get("ROS_DOMAIN_ID", "0")) or 10 + os.getpid() % 90))


def pct(values, q):
    return float(np.percentile(values, q)) if len(values) else float("nan")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--duration", type=float, default=10.0, help="seconds per measurement")
    parser.add_argument("--demo-case", default="ours-IV", help="case of the lockstep demo to time (vertical-ascent "
                        "for a quick run)")
    args = parser.parse_args()
    require_loopback()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from ps_guidance_msgs.msg import GuidanceCommand, GuidancePlan, VehicleState

    env = dict(os.environ)
    print(f"machine: load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}, {os.cpu_count()} cores; "
          f"DDS domain {env['ROS_DOMAIN_ID']} on loopback")
    rclpy.init()
    node = rclpy.create_node("bench_dds")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    results = {}

    # 1 + 2: guidance node ------------------------------------------------------------------
    guidance = ManagedProcess("guidance", python_module_argv("ps_guidance.ros.guidance_node",
                                                             *ros_args({"command_rate_hz": 50.0})), env)
    try:
        guidance.wait_for_line("guidance_node up", 60.0)
        sent, answered, heartbeat = {}, {}, []
        lock = threading.Lock()

        def on_command(msg):
            now = time.monotonic()
            with lock:
                if msg.state_sequence in sent and msg.state_sequence not in answered:
                    answered[msg.state_sequence] = now
                heartbeat.append((now, msg.state_sequence))

        sub = node.create_subscription(GuidanceCommand, "/guidance/command", on_command, 1000)
        pub = node.create_publisher(VehicleState, "/vehicle/state", 100)
        deadline = time.monotonic() + 30
        while (pub.get_subscription_count() == 0 or sub.get_publisher_count() == 0) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)
        # jitter first: no states -> pure 50 Hz heartbeat
        t_start = time.monotonic()
        time.sleep(args.duration)
        with lock:
            beats = [t for t, _ in heartbeat if t >= t_start]
        periods = np.diff(beats) * 1e3
        results["heartbeat_period_ms"] = {"median": pct(periods, 50), "p1": pct(periods, 1),
                                          "p99": pct(periods, 99), "std": float(np.std(periods)),
                                          "n": int(len(periods))}
        # latency: 100 Hz states
        seq, t0 = 0, time.monotonic()
        while time.monotonic() - t0 < args.duration:
            seq += 1
            msg = VehicleState()
            msg.header.frame_id, msg.sequence, msg.mission_time = "eci", seq, seq * 0.01
            msg.position.x, msg.mass = 6_378_137.0, 400.0
            with lock:
                sent[seq] = time.monotonic()
            pub.publish(msg)
            time.sleep(max(0.0, t0 + seq * 0.01 - time.monotonic()))
        time.sleep(0.5)
        with lock:
            lat = np.array([(answered[k] - sent[k]) * 1e3 for k in answered])
        results["state_to_command_ms"] = {"median": pct(lat, 50), "p90": pct(lat, 90), "p99": pct(lat, 99),
                                          "answered": int(len(lat)), "sent": seq}
    finally:
        guidance.stop()

    # 3: recorder throughput ---------------------------------------------------------------
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "throughput"
        recorder = ManagedProcess("recorder", python_module_argv("ps_guidance.recording.recorder", "--output",
                                                                 str(bag)), env)
        try:
            recorder.wait_for_line("RECORDER_READY", 60.0)
            pubs = {"/vehicle/state": node.create_publisher(VehicleState, "/vehicle/state", 100),
                    "/guidance/command": node.create_publisher(GuidanceCommand, "/guidance/command", 100),
                    "/guidance/plan": node.create_publisher(GuidancePlan, "/guidance/plan", 10)}
            for topic in pubs:
                recorder.wait_for_line(f"RECORDER_MATCHED {topic}", 30.0)
            time.sleep(0.5)
            plan = GuidancePlan()
            plan.num_nodes, plan.state_names, plan.control_names = 40, [f"x{i}" for i in range(7)], ["T", "qx", "qy",
                                                                                                  "qz", "qw"]
            plan.times = list(np.linspace(0, 900, 40))
            plan.states, plan.controls = list(np.random.rand(280)), list(np.random.rand(200))
            counts = {t: 0 for t in pubs}
            t0, tick = time.monotonic(), 0
            while time.monotonic() - t0 < args.duration:
                tick += 1                                # 100 Hz ticks
                state = VehicleState()
                state.sequence = tick
                pubs["/vehicle/state"].publish(state)
                counts["/vehicle/state"] += 1
                if tick % 2 == 0:
                    pubs["/guidance/command"].publish(GuidanceCommand(state_sequence=tick))
                    counts["/guidance/command"] += 1
                if tick % 50 == 0:
                    plan.plan_id = tick
                    pubs["/guidance/plan"].publish(plan)
                    counts["/guidance/plan"] += 1
                time.sleep(max(0.0, t0 + tick * 0.01 - time.monotonic()))
            time.sleep(1.0)
        finally:
            recorder.stop()
        import yaml
        meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        recorded = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
        results["recorder"] = {t: {"sent": counts[t], "recorded": recorded.get(t, 0),
                                   "dropped": counts[t] - recorded.get(t, 0)} for t in counts}
        results["recorder_rate_hz"] = sum(counts.values()) / args.duration

    # 4: lockstep demo ----------------------------------------------------------------------
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", args.demo_case, "--json",
                              "--bag", f"{tmp}/demo"],
                             env=env, capture_output=True, text=True, timeout=900)
        demo = json.loads(out.stdout.strip().splitlines()[-1])
        results["lockstep_demo"] = {"wall_time_s": demo["demo_wall_time_s"], "sim_loop_s": demo["wall_time_s"],
                                    "cycles": demo["states_published"],
                                    "ms_per_cycle": 1e3 * demo["wall_time_s"] / demo["states_published"]}
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown()

    s, h = results["state_to_command_ms"], results["heartbeat_period_ms"]
    print(f"state -> command latency: median {s['median']:.2f} ms, p90 {s['p90']:.2f} ms, p99 {s['p99']:.2f} ms "
          f"({s['answered']}/{s['sent']} answered at 100 Hz)")
    print(f"heartbeat 50 Hz: period median {h['median']:.2f} ms (ideal 20.00), p1 {h['p1']:.2f}, p99 {h['p99']:.2f}, "
          f"std {h['std']:.2f} ms, ratio p99/ideal {h['p99'] / 20.0:.2f}")
    for topic, r in results["recorder"].items():
        print(f"recorder {topic:<18} sent {r['sent']:5d}  recorded {r['recorded']:5d}  dropped {r['dropped']}")
    d = results["lockstep_demo"]
    print(f"lockstep demo ({args.demo_case}): {d['cycles']} cycles, sim loop {d['sim_loop_s']:.2f} s ({d['ms_per_cycle']:.2f} ms/cycle), "
          f"whole run {d['wall_time_s']:.1f} s")
    print("JSON " + json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
