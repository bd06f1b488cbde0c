"""NPSAT1 time-optimal magnetic slew through the ROS stack: recorder + guidance_node (law ``npsat1_slew``) +
sim_node (scenario ``yan_npsat1_slew``) as real processes over loopback DDS, in lockstep at 1 s.

Guidance fixes the start time by the pre-flight free-t0 optimum (231.41 s at t0 = 1085.73 s, 32 points,
docs/yan.md), plans on the real-time study's 4 x 8 NLP (232.80 s there), re-plans from the measured state
every 10 s with a shrinking horizon, flies the last 40 s without re-planning, and schedules the end of the
slew (cutoff_time) where the sim stops. A re-solve that fails or lands on a longer branch keeps the plan in
force (FALLBACK_PREVIOUS_PLAN). Measured (load 1.5-1.7): 235.2 s, 0.13 deg and 3.0e-3 deg/s short of the
target, 18 s of demo wall time; two of 20 re-plans fell back.
"""
from __future__ import annotations


import numpy as np
import pytest

from sim_node.scenarios import DIPOLE_KEYS
from tests.ros.helpers import demo_summary

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

OFFLINE_OPTIMUM_S = 231.41          # `ps-guidance fly npsat1-slew`, 32 points
STATE_KEYS = ["w1[rad/s]", "w2[rad/s]", "w3[rad/s]", "q1[-]", "q2[-]", "q3[-]", "q4[-]"]
STATUS_OK, STATUS_FALLBACK, STATUS_CUTOFF = 0, 1, 6


def _angle_deg(p, q) -> float:
    return float(np.degrees(2.0 * np.arccos(min(1.0, abs(float(np.dot(p, q)))))))


def test_npsat1_slew_closed_loop_over_dds(tmp_path):
    bag = tmp_path / "slew"
    summary = demo_summary("yan-slew", bag, timeout_s=150)
    assert summary["scenario"] == "yan_npsat1_slew" and summary["end"] == "guidance cutoff"
    assert summary["bag_complete"] and set(summary["exit_codes"].values()) == {0}
    assert summary["command_timeouts"] == 0 and summary["commands_without_dipoles"] == 0
    counts = summary["status_counts"]
    assert set(counts) <= {str(STATUS_OK), str(STATUS_FALLBACK)} and counts[str(STATUS_OK)] > counts.get(
        str(STATUS_FALLBACK), 0)                                     # mostly fresh plans, never without one
    assert summary["start_time_s"] == pytest.approx(1085.73)
    # the closed loop ends at the target, at rest in the orbit frame, in a slew within 5 % of the optimum
    # (the 32-point NLP flown before reached 247.2 s, +6.8 %)
    assert OFFLINE_OPTIMUM_S - 1.0 < summary["slew_time_s"] < 1.05 * OFFLINE_OPTIMUM_S
    assert summary["final_pointing_error_deg"] < 1.0 and summary["final_rate_error_deg_s"] < 0.02
    # bang-bang: on the bound (the hold mean of a plan sitting on it within IPOPT tolerance: 29.9999)
    assert summary["max_abs_dipole"] == pytest.approx(30.0, abs=1e-3)
    assert summary["quaternion_norm_error"] < 1e-9

    from rosbags.highlevel import AnyReader

    topics: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            topics.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    states = sorted(topics["/vehicle/state"], key=lambda s: s.sequence)
    assert len(states) == summary["states_published"]
    assert all(s.has_attitude and list(s.extra_state_names) == STATE_KEYS for s in states)
    # commands from a plan: a fresh one, or the one in force after a failed / longer-branch re-solve
    commands = [c for c in topics["/guidance/command"] if c.status in (STATUS_OK, STATUS_FALLBACK)
                and c.state_sequence > 0]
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
