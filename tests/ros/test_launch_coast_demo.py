"""The burn – Kepler coast – burn guidance over DDS (``demo --case ours-IV-coast``), in lockstep: three real
processes fly burn 1, the ~2000 s engine-off coast (commands status COAST, the engine turned off between
commands at the command's ``engine_off_time``) and the insertion burn to the 400 km / 28 deg orbit with the
Case IV mismatch (tabular aerodynamics in the truth, simplified in guidance).

Targets as tests/ros/test_launch_demo.py (issue 5). Mass: the same flight offline reached 0.04311–0.04313
(docs/realtime.md, "Burn – Kepler coast – burn guidance"), −1.4 % from the truth model's best optimum
0.043726; the floor below is the single-phase guidance's short-coast regression floor, which the coast
must beat."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.ros.helpers import node_env

from ps_guidance.models import REA_TARGET_400KM_28DEG as TARGET  # noqa: E402

SHORT_COAST_REGRESSION_TABULAR = 0.042591


@pytest.fixture(scope="module")
def coast_run(tmp_path_factory):
    bag = tmp_path_factory.mktemp("launch-coast") / "ours-IV-coast"
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", "ours-IV-coast", "--json",
                          "--bag", str(bag)], env=node_env(), capture_output=True, text=True, timeout=2400)
    assert out.returncode == 0, out.stderr[-4000:]
    return bag, json.loads(out.stdout.strip().splitlines()[-1])


def test_coast_ascent_over_dds_reaches_the_target_orbit(coast_run):
    _, s = coast_run
    assert s["end"] == "guidance cutoff" and s["command_timeouts"] == 0
    assert abs(s["final_altitude_km"] - 400.0) < 0.1
    # Measured over DDS (issue 5: 0.5 m/s, 1e-4): session 3 +0.21 m/s, e 5.8e-5; session 5, with the terminal
    # cutoff refreshed from every state and powered commands sampled mid-hold (docs/realtime.md), +0.001 m/s
    # and e 6.3e-7 / 5.1e-7 in two flights.
    assert abs(s["final_speed_km_s"] - TARGET.speed / 1e3) < 0.5e-3
    assert s["eccentricity"] < 1e-4
    assert abs(s["inclination_deg"] - 28.0) < 1e-3
    assert s["max_q_pa"] <= 1.01 * 15_000.0
    assert s["final_time_s"] > 1500.0        # the long coast (the short-coast demo ends near 980 s)
    assert s["final_mass_fraction"] > SHORT_COAST_REGRESSION_TABULAR


def test_coast_was_flown_engine_off(coast_run):
    _, s = coast_run
    coast = s["status_counts"].get("5", 0)                  # CommandStatus.COAST
    assert coast * 0.1 > 1500.0                             # > 1500 s of the flight at 10 commands/s


def test_diagnostics_report_the_thrust_estimate_and_the_value_the_nlps_plan_with(coast_run):
    """/diagnostics carries ``thrust_scale`` (the joint fit's estimate) and ``planned_thrust_scale`` (the coast
    NLPs' THRUST_SCALE, slewed toward it at 0.1 %/s); nominal thrust in the truth, so both end near 1, the
    slewed value on the estimate, and the slewed value stays within ±10 % throughout."""
    from rclpy.serialization import deserialize_message
    from diagnostic_msgs.msg import DiagnosticArray
    from ps_guidance.recording.replay import read_bag

    bag, _ = coast_run
    pairs = []
    for m in read_bag(bag, {"/diagnostics"}):
        for status in deserialize_message(m.data, DiagnosticArray).status:
            values = {kv.key: kv.value for kv in status.values}
            if "planned_thrust_scale" in values:
                pairs.append((float(values["thrust_scale"]), float(values["planned_thrust_scale"])))
    assert len(pairs) >= 10
    estimate, planned = pairs[-1]
    assert estimate == pytest.approx(1.0, abs=3e-3)
    assert planned == pytest.approx(estimate, abs=1e-3)
    assert all(0.9 < p < 1.1 for _, p in pairs)
