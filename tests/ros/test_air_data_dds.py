"""Air data over DDS: the sim's air-data readings reach guidance in the VehicleState, and guidance flies the air it
estimates from them (issue 5, "estimate the air in flight").

``demo --case ours-IV --density-scale 0.92``: the truth's air is 8 % thinner than the US 1976 standard the
guidance plans with. The sim publishes dynamic pressure and airspeed (1 % / 0.5 % noise) in
``extra_state``; guidance's estimate, reported on /diagnostics, must land on the truth's 0.92, and the flight
must still meet issue 5's orbit and q targets.
"""
from __future__ import annotations

import pytest

from tests.ros.helpers import demo_summary

TRUTH_DENSITY_SCALE = 0.92


@pytest.fixture(scope="module")
def thin_air_run(tmp_path_factory):
    bag = tmp_path_factory.mktemp("air") / "ours-IV-thin-air"
    # the default demo takes ~85 s here; the bounds leave room for a loaded machine
    return bag, demo_summary("ours-IV", bag, "--density-scale", str(TRUTH_DENSITY_SCALE), timeout_s=900.0,
                             wall_timeout_s=1200.0)


def test_thin_air_flight_reaches_orbit_within_q(thin_air_run):
    _, s = thin_air_run
    assert s["end"] == "guidance cutoff" and s["command_timeouts"] == 0
    assert abs(s["final_altitude_km"] - 400.0) < 0.1
    assert s["eccentricity"] < 1e-4
    assert s["max_q_pa"] <= 1.01 * 15_000.0


def test_readings_reach_guidance_and_its_estimate_is_the_truth_air(thin_air_run):
    from rclpy.serialization import deserialize_message
    from diagnostic_msgs.msg import DiagnosticArray
    from ps_guidance_msgs.msg import VehicleState
    from ps_guidance.recording.replay import read_bag

    bag, _ = thin_air_run
    messages = read_bag(bag, {"/vehicle/state", "/diagnostics"})
    states = [deserialize_message(m.data, VehicleState) for m in messages if m.topic == "/vehicle/state"]
    with_air = [st for st in states if "dynamic_pressure[Pa]" in st.extra_state_names]
    assert len(with_air) > 100                     # 10 states/s while q > the sensor's 200 Pa floor
    assert all("airspeed[m/s]" in st.extra_state_names for st in with_air)
    estimates = []
    for m in messages:
        if m.topic != "/diagnostics":
            continue
        for status in deserialize_message(m.data, DiagnosticArray).status:
            values = {kv.key: kv.value for kv in status.values}
            if "air_density_scale" in values:
                estimates.append((float(values["air_density_scale"]), int(values["air_data_samples"])))
    assert estimates, "guidance published no air estimate"
    scale, samples = estimates[-1]
    assert samples >= 20
    assert scale == pytest.approx(TRUTH_DENSITY_SCALE, abs=0.015)
