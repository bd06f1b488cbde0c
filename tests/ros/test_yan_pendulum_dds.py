"""Yan's inverted pendulum on a cart through the ROS stack: recorder + guidance_node (law ``pendulum``) +
sim_node (scenario ``yan_pendulum``) as real processes over loopback DDS, in lockstep at 0.05 s.

Yan (2006) Sec. 2.4.3 with Q = I (our choice, docs/yan.md): the force starts at the lower limit −3 N, the
pendulum is almost still by ≈3 s and the cart back by ≈6 s. The offline closed loop
(``fly-yan pendulum-nominal``) gives 2.13 s and 5.13 s; over DDS the controls are held over 0.05 s cycles
instead of varying every 2 ms, so the tolerances below are a few cycles either side of the offline figures,
and Yan's ≈3 s / ≈6 s are upper bounds.
"""
from __future__ import annotations

import json

import pytest

from tests.ros.helpers import demo_summary

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

STATE_KEYS = ["x[m]", "v[m/s]", "theta[rad]", "omega[rad/s]"]
OFFLINE_PENDULUM_SETTLE_S = 2.13      # docs/yan.md, nominal, 32 points
OFFLINE_CART_SETTLE_S = 5.13
STATUS_OK = 0


def test_yan_pendulum_closed_loop_over_dds(tmp_path):
    bag = tmp_path / "pendulum"
    summary = demo_summary("yan-pendulum", bag)
    assert summary["scenario"] == "yan_pendulum" and summary["end"] == "time limit"
    assert summary["bag_complete"] and set(summary["exit_codes"].values()) == {0}
    assert summary["command_timeouts"] == 0 and summary["commands_without_force"] == 0
    assert summary["states_published"] == 201                  # 10 s at 0.05 s, plus the final state
    assert summary["status_counts"] == {str(STATUS_OK): 200}    # every re-solve converged

    # --- Yan's described behaviour (Q = I) ---------------------------------------------------------
    assert summary["initial_force_N"] == pytest.approx(-3.0, abs=1e-6)
    assert summary["max_abs_force_N"] <= 3.0 + 1e-9
    assert summary["pendulum_settle_s"] == pytest.approx(OFFLINE_PENDULUM_SETTLE_S, abs=0.3)
    assert summary["pendulum_settle_s"] <= 3.0
    assert summary["cart_settle_s"] == pytest.approx(OFFLINE_CART_SETTLE_S, abs=0.5)
    assert summary["cart_settle_s"] <= 6.0
    assert summary["max_abs_theta_after_3s_deg"] < 1.0
    x, v, theta, omega = summary["final_state"]
    assert abs(x) < 0.01 and abs(v) < 0.01 and abs(theta) < 1e-3 and abs(omega) < 1e-3

    # --- the bag, read back with rosbags (type hashes verified) -----------------------------------
    from rosbags.highlevel import AnyReader

    topics: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, _, raw in reader.messages():
            topics.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    assert types["/vehicle/state"] == "ps_guidance_msgs/msg/VehicleState"
    assert types["/guidance/command"] == "ps_guidance_msgs/msg/GuidanceCommand"

    states = topics["/vehicle/state"]
    assert len(states) == summary["states_published"]
    assert all(list(s.extra_state_names) == STATE_KEYS for s in states)
    first, last = min(states, key=lambda s: s.sequence), max(states, key=lambda s: s.sequence)
    assert first.extra_state[2] == pytest.approx(0.2617993877991494)          # 15 deg
    assert list(last.extra_state) == pytest.approx(summary["final_state"])

    commands = topics["/guidance/command"]
    flown = [c for c in commands if c.status == STATUS_OK]
    assert len({c.state_sequence for c in flown}) >= 200
    assert all(list(c.control_names) == ["cart_force[N]"] for c in flown)
    assert all(-3.0 - 1e-9 <= c.control_values[0] <= 3.0 + 1e-9 for c in flown)
    answer_to_first = [c for c in flown if c.state_sequence == first.sequence]
    assert answer_to_first and answer_to_first[0].control_values[0] == pytest.approx(-3.0, abs=1e-6)

    plans = topics["/guidance/plan"]
    assert len(plans) >= 20 and {p.problem for p in plans} == {"yan_pendulum"}    # pre-flight + 19 re-solves
    assert all(p.num_nodes == 32 for p in plans)
    assert json.loads(topics["/sim/summary"][0].data)["cart_settle_s"] == summary["cart_settle_s"]
