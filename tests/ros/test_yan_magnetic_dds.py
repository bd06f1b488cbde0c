"""Yan's pseudospectral magnetic control law through the ROS stack: recorder + guidance_node (law
``magnetic``) + sim_node (scenario ``yan_magnetic``) as real processes over loopback DDS, in lockstep with
the 50-s gain updates (one orbit of the e = 0.1 orbit, inertia case 1, from 10° on every axis).

The sim integrates its own copy of the nonlinear plant (Eqs. 3.49–3.55) and guidance computes the one-orbit
PS law from the measured state, so the flown attitudes equal the offline receding-horizon run
(:func:`ps_guidance.yan.stabilization.fly_stabilization`) at every update time.
"""
from __future__ import annotations


import numpy as np
import pytest

from sim_node.scenarios import DIPOLE_KEYS
from tests.ros.helpers import demo_summary

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

UPDATES, PERIOD_S, INITIAL_DEG = 135, 50.0, 10.0       # 6750 s: one orbit (6736 s)


def test_magnetic_control_law_over_dds_matches_the_offline_run(tmp_path):
    from ps_guidance.yan.stabilization import fly_stabilization

    bag = tmp_path / "magnetic"
    summary = demo_summary("yan-magnetic", bag, "--duration", str(UPDATES * PERIOD_S), "--initial-libration",
                           str(INITIAL_DEG))
    assert summary["scenario"] == "yan_magnetic" and summary["end"] == "time limit"
    assert summary["bag_complete"] and set(summary["exit_codes"].values()) == {0}
    assert summary["command_timeouts"] == 0 and summary["commands_without_dipoles"] == 0
    assert summary["status_counts"] == {"0": UPDATES}
    assert summary["inertia_case"] == 1 and summary["eccentricity"] == 0.1

    offline = fly_stabilization(1, samples=UPDATES, initial_euler_deg=(INITIAL_DEG,) * 3)
    from rosbags.highlevel import AnyReader

    topics: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            topics.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    states = sorted(topics["/vehicle/state"], key=lambda s: s.sequence)[:UPDATES]
    np.testing.assert_allclose([s.mission_time for s in states], offline.times, atol=1e-9)
    flown = np.degrees([s.extra_state[:3] for s in states])
    np.testing.assert_allclose(flown, offline.euler_deg, atol=1e-6)         # same attitudes at every update
    commands = {c.state_sequence: c for c in topics["/guidance/command"] if c.state_sequence > 0}
    dipoles = np.array([commands[s.sequence].control_values for s in states])
    assert all(list(commands[s.sequence].control_names) == list(DIPOLE_KEYS) for s in states)
    np.testing.assert_allclose(dipoles, offline.dipole, atol=1e-6)
    # the attitude error decays from 10 deg towards case 1's residual librations (4-5 deg, docs/yan.md):
    # measured 5.16 deg at most over the last quarter orbit, offline and over DDS alike
    np.testing.assert_allclose(flown[0], [INITIAL_DEG] * 3, atol=1e-9)
    assert np.max(np.abs(flown[-34:])) < 0.6 * INITIAL_DEG
    assert max(summary["max_abs_euler_per_orbit_deg"][0]) >= INITIAL_DEG        # every step, first orbit
