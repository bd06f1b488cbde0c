"""sim_node and guidance_node as separate processes: states and commands cross DDS."""
from __future__ import annotations

import json
import threading

import pytest

from ps_guidance.ros.processes import ManagedProcess
from tests.ros.helpers import guidance_argv, node_env, running, sim_argv, wait_until


def test_states_and_commands_cross_between_processes(ros_node):
    from ps_guidance_msgs.msg import GuidanceCommand, VehicleState
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from std_msgs.msg import String

    lock = threading.Lock()
    states, commands, summaries = {}, [], []

    def on_state(msg):
        with lock:
            states[msg.sequence] = msg

    def on_command(msg):
        with lock:
            commands.append(msg)

    ros_node.create_subscription(VehicleState, "/vehicle/state", on_state, 100)
    command_sub = ros_node.create_subscription(GuidanceCommand, "/guidance/command", on_command, 100)
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_node.create_subscription(String, "/sim/summary", lambda m: summaries.append(json.loads(m.data)), latched)

    # the observer counts as a state subscriber, so the sim waits for it too
    with running(("guidance", guidance_argv())) as procs:
        # the sim waits for its own subscribers; the observer must also hear guidance before it starts
        assert wait_until(lambda: command_sub.get_publisher_count() > 0, 30.0)
        procs.append(ManagedProcess("sim", sim_argv(min_state_subscribers=2, t_final_s=60.0), node_env()))
        sim = procs[1]
        sim.wait_for_line("SIM_SUMMARY", 120.0)
        assert wait_until(lambda: summaries, 10.0), "no /sim/summary received"
    summary = summaries[0]
    assert summary["end"] == "time limit" and summary["command_timeouts"] == 0
    with lock:
        answered = {c.state_sequence: c for c in commands if c.state_sequence in states}
    # lockstep: every state of the run was answered by a command computed from it
    assert len(states) == summary["states_published"] == 121
    assert set(range(1, 121)) <= set(answered)
    for seq, cmd in answered.items():
        st = states[seq]
        burning = st.mass > 200.0
        assert cmd.status == (GuidanceCommand.STATUS_OK if burning else GuidanceCommand.STATUS_COAST)
        assert cmd.thrust == pytest.approx(15_000.0 if burning else 0.0)
        r = (st.position.x, st.position.y, st.position.z)
        norm = sum(v * v for v in r) ** 0.5
        d = (cmd.thrust_direction.x, cmd.thrust_direction.y, cmd.thrust_direction.z)
        assert all(abs(a - b / norm) < 1e-12 for a, b in zip(d, r))   # along the local vertical
    # burnout of 300 kg at 15 kN and Isp 250 s: t = 300 * 250 * 9.80665 / 15000 = 49.03 s
    assert summary["final_mass_kg"] == pytest.approx(200.0, abs=0.5)
