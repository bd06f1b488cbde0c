"""NPSAT1 time-optimal magnetic slew through the ROS stack: recorder + guidance_node (law ``npsat1_slew``) +
sim_node (scenario ``yan_npsat1_slew``) as real processes over loopback DDS, in lockstep at 1 s.

Guidance plans the 180° rest-to-rest slew from the pre-flight free-t0 optimum (231.41 s at t0 = 1085.73 s,
docs/yan.md), re-plans from the measured state with a shrinking horizon, flies the last 40 s without
re-planning, and schedules the end of the slew (cutoff_time) where the sim stops. The 32-point plan is not
exact between its nodes, so the truth drifts and the re-plans lengthen the slew. Measured: every 10 s (the
default) 247.2 s, 0.57° short, 2.2e-3 deg/s; every 20 s (here, to keep the test near 30 s of wall time)
257.9 s, 0.75°, 1.1e-2 deg/s -- the figures of the same loop closed offline.
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from sim_node.scenarios import DIPOLE_KEYS
from tests.ros.helpers import node_env

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

OFFLINE_OPTIMUM_S = 231.41          # `ps-guidance fly npsat1-slew`, 32 points
STATE_KEYS = ["w1[rad/s]", "w2[rad/s]", "w3[rad/s]", "q1[-]", "q2[-]", "q3[-]", "q4[-]"]
STATUS_OK, STATUS_CUTOFF = 0, 6


def _angle_deg(p, q) -> float:
    return float(np.degrees(2.0 * np.arccos(min(1.0, abs(float(np.dot(p, q)))))))


def test_npsat1_slew_closed_loop_over_dds(tmp_path):
    bag = tmp_path / "slew"
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", "yan-slew", "--json",
                          "--bag", str(bag), "--period", "20", "--timeout", "150"],
                         env=node_env(), capture_output=True, text=True, timeout=240)
    assert out.returncode == 0, out.stderr[-3000:]
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["scenario"] == "yan_npsat1_slew" and summary["end"] == "guidance cutoff"
    assert summary["bag_complete"] and set(summary["exit_codes"].values()) == {0}
    assert summary["command_timeouts"] == 0 and summary["commands_without_dipoles"] == 0
    assert set(summary["status_counts"]) == {str(STATUS_OK)}         # every re-plan converged
    assert summary["start_time_s"] == pytest.approx(1085.73)
    # the closed loop ends at the target, at rest in the orbit frame, in a slew within 15 % of the optimum
    assert OFFLINE_OPTIMUM_S - 1.0 < summary["slew_time_s"] < 1.15 * OFFLINE_OPTIMUM_S
    assert summary["final_pointing_error_deg"] < 1.0 and summary["final_rate_error_deg_s"] < 0.02
    assert summary["max_abs_dipole"] == pytest.approx(30.0)           # bang-bang: on the bound
    assert summary["quaternion_norm_error"] < 1e-9

    from rosbags.highlevel import AnyReader

    topics: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            topics.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    states = sorted(topics["/vehicle/state"], key=lambda s: s.sequence)
    assert len(states) == summary["states_published"]
    assert all(s.has_attitude and list(s.extra_state_names) == STATE_KEYS for s in states)
    commands = [c for c in topics["/guidance/command"] if c.status == STATUS_OK and c.state_sequence > 0]
    assert commands and all(list(c.control_names) == list(DIPOLE_KEYS) for c in commands)
    assert all(max(abs(v) for v in c.control_values) <= 30.0 + 1e-9 for c in commands)
    by_sequence = {c.state_sequence: c for c in commands}
    quat = (lambda q: np.array([q.x, q.y, q.z, q.w]))
    # the commanded attitude (body -> inertial from the plan) and the measured one share one frame:
    # equal at the start (both the orbit frame), 180 deg from it at the planned end
    first = by_sequence[states[0].sequence]
    assert _angle_deg(quat(first.attitude), quat(states[0].attitude)) < 1e-4
    last_answered = max(by_sequence)
    assert _angle_deg(quat(by_sequence[last_answered].attitude), quat(states[0].attitude)) > 170.0
    assert _angle_deg(quat(by_sequence[last_answered].attitude),
                      quat(states[last_answered - 1].attitude)) < 2.0
    assert all(abs(np.linalg.norm(quat(c.attitude)) - 1.0) < 1e-9 for c in commands)
    assert np.isfinite(first.cutoff_time) and first.cutoff_time > states[0].mission_time
    plans = topics["/guidance/plan"]
    assert {p.problem for p in plans} == {"yan_npsat1_slew"} and len(plans) >= 10   # pre-flight + re-plans
    assert all(p.num_nodes == 32 for p in plans)
