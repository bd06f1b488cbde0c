"""Yan's pendulum over DDS with the Eq. 2.100 process noise, the Eq. 2.101 measurement errors (added by
sim_node to the published states, seeded) and the EKF in guidance_node; and with the Eq. 2.104 delays
(0.12 s outer in guidance, 0.012 s inner as sim_node's actuation delay), compensated by state prediction.

Measured (docs/yan.md, "Through the ROS stack"): with noise and the EKF the pendulum settles (|θ| < 1° for
good) at 1.99 s, without the EKF the raw measurements keep it above 1° until 7.76 s; the noise-free delay
run with prediction settles at 2.26 s / 5.38 s against 2.28 s / 5.36 s offline (16 points).
"""
from __future__ import annotations


import pytest

from tests.ros.helpers import demo_summary

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

OFFLINE_DELAY_COMPENSATED_QUIET = (2.28, 5.36)      # `ps-guidance fly pendulum-delay-compensated-quiet`


def _demo(tmp_path, name, *options) -> dict:
    summary = demo_summary("yan-pendulum", tmp_path / name, *options)
    assert summary["end"] == "time limit" and summary["command_timeouts"] == 0
    assert summary["status_counts"] == {"0": 200} and summary["commands_without_force"] == 0
    return summary


def test_pendulum_with_measurement_noise_needs_the_ekf_over_dds(tmp_path):
    noisy = ("--process-noise", "--measurement-noise", "--seed", "0")
    filtered = _demo(tmp_path, "ekf", *noisy, "--ekf")
    raw = _demo(tmp_path, "raw", *noisy)
    assert filtered["measurement_noise"] and filtered["process_noise"]
    assert filtered["initial_force_N"] == pytest.approx(-3.0, abs=1e-6)
    assert filtered["pendulum_settle_s"] <= 3.0                        # Yan: almost still by ~3 s
    assert filtered["max_abs_theta_after_3s_deg"] < 1.0
    assert raw["pendulum_settle_s"] is None or raw["pendulum_settle_s"] > filtered["pendulum_settle_s"] + 2.0
    assert raw["max_abs_theta_after_3s_deg"] > filtered["max_abs_theta_after_3s_deg"]


def test_pendulum_with_eq_2_104_delays_and_prediction_over_dds(tmp_path):
    summary = _demo(tmp_path, "delay", "--delays", "--points", "16")
    theta_s, cart_s = OFFLINE_DELAY_COMPENSATED_QUIET
    assert summary["pendulum_settle_s"] == pytest.approx(theta_s, abs=0.3)
    assert summary["cart_settle_s"] == pytest.approx(cart_s, abs=0.5)
    assert summary["max_abs_theta_after_3s_deg"] < 1.0 and summary["max_abs_force_N"] <= 3.0 + 1e-9
