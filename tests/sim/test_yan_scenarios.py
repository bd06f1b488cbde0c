"""sim_node's Yan (2006) truth scenarios, without ROS.

sim_node writes its own physics (it must not import guidance internals), so each truth is checked against
the independent guidance model of the same thesis equations, and against physics that needs no model.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim_node.scenarios import DIPOLE_KEYS, YanMagneticStabilization, YanNpsat1Slew, YanPendulum, rk4_step


class _Command:
    def __init__(self, controls: dict, sequence: int = 1):
        self.control_names, self.control_values = list(controls), list(controls.values())
        self.state_sequence = sequence


def _random_unit_quaternion(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def test_slew_truth_matches_the_guidance_model_of_eqs_3_10_to_3_19():
    from ps_guidance.problems.yan import npsat1_slew

    scenario, rng = YanNpsat1Slew(), np.random.default_rng(7)
    for _ in range(5):
        t = rng.uniform(0.0, 6000.0)
        w, q, m = rng.normal(size=3) * 0.01, _random_unit_quaternion(rng), rng.uniform(-30, 30, 3)
        wdot, qdot = npsat1_slew.rates(t, w, q, m)
        np.testing.assert_allclose(scenario.derivative(t, np.concatenate([w, q]), m), [*wdot, *qdot],
                                   rtol=1e-9, atol=1e-15)


def test_slew_published_attitude_is_the_orbit_attitude_seen_from_the_inertial_frame():
    from ps_guidance.models.attitude import rotation_matrix
    from ps_guidance.problems.yan import magnetic, npsat1_slew

    scenario, rng = YanNpsat1Slew(), np.random.default_rng(3)
    for _ in range(4):
        t, q = rng.uniform(0.0, 6000.0), _random_unit_quaternion(rng)
        fields = scenario.message_fields(t, np.concatenate([[0.0, 0.0, 0.0], q]))
        r_oe = np.array(magnetic.inertial_to_orbit(npsat1_slew.ORBIT_RATE * t, npsat1_slew.INCLINATION, 0.0))
        r_bo = np.array(magnetic.orbit_to_body(*q))               # Yan's Eq. 3.17 (orbit -> body)
        np.testing.assert_allclose(rotation_matrix(fields["attitude"]), r_oe.T @ r_bo.T, atol=1e-12)
        nadir = rotation_matrix(fields["attitude"]) @ (r_bo @ [0.0, 0.0, 1.0])      # orbit z in inertial
        np.testing.assert_allclose(nadir, -fields["position"] / np.linalg.norm(fields["position"]), atol=1e-12)
        assert list(fields["extra"]) == ["w1[rad/s]", "w2[rad/s]", "w3[rad/s]", "q1[-]", "q2[-]", "q3[-]", "q4[-]"]


def test_slew_body_at_rest_in_the_orbit_frame_stays_there_without_torque():
    scenario = YanNpsat1Slew()
    x, t = scenario.initial_state(), scenario.start_time_s
    for _ in range(300):                                       # 300 s, zero dipoles
        x = rk4_step(scenario.derivative, t, x, np.zeros(3), 1.0)
        t += 1.0
    assert scenario.rate_error_deg_s(x) < 1e-9
    assert scenario.pointing_error_deg(x) == pytest.approx(180.0, abs=1e-6)   # still at the start attitude
    assert abs(np.linalg.norm(x[3:7]) - 1.0) < 1e-12


def test_slew_dipoles_are_read_by_name_and_saturated():
    scenario = YanNpsat1Slew()
    scenario.initial_state()
    m = scenario.control_from_command(_Command(dict(zip(DIPOLE_KEYS, (45.0, -3.0, -31.0)))))
    np.testing.assert_array_equal(m, [30.0, -3.0, -30.0])
    np.testing.assert_array_equal(scenario.control_from_command(_Command({"cart_force[N]": 1.0}, 2)), np.zeros(3))
    summary = scenario.summary(scenario.start_time_s, scenario.initial_state())
    assert summary["commands_without_dipoles"] == 1 and summary["max_abs_dipole"] == 30.0


def test_magnetic_truth_matches_the_offline_plant_of_eqs_3_49_to_3_55():
    from ps_guidance.problems.yan import magnetic_stabilization as mst
    from ps_guidance.yan.stabilization import plant_rate

    rng = np.random.default_rng(5)
    for case in (1, 2):
        scenario = YanMagneticStabilization(inertia_case=case)
        orbit = mst.Orbit.perigee_altitude(mst.PERIGEE_ALTITUDE, 0.1)
        for _ in range(3):
            t = rng.uniform(0.0, 2 * scenario.period)
            y = np.concatenate([rng.normal(size=3) * 0.2, rng.normal(size=3) * 2e-3])
            m = rng.uniform(-1.0, 1.0, 3)
            np.testing.assert_allclose(scenario.derivative(t, y, m), plant_rate(t, y, m, orbit, mst.INERTIA_CASES[case]),
                                       rtol=1e-9, atol=1e-18)


def test_magnetic_orbit_has_the_table_3_2_perigee_and_keplers_period():
    scenario = YanMagneticStabilization()
    r_perigee, f0, _ = scenario.kepler(0.0)
    r_apogee, f_half, _ = scenario.kepler(scenario.period / 2)
    assert r_perigee == pytest.approx(6_378_137.0 + 560e3, rel=1e-12) and f0 == pytest.approx(0.0, abs=1e-12)
    assert r_apogee == pytest.approx(scenario.semimajor_axis * 1.1, rel=1e-12)
    assert abs(f_half) == pytest.approx(math.pi, abs=1e-9)
    fields = scenario.message_fields(1234.0, scenario.initial_state())
    r, v = fields["position"], fields["velocity"]
    energy = 0.5 * v @ v - 3.986004418e14 / np.linalg.norm(r)
    assert energy == pytest.approx(-3.986004418e14 / (2 * scenario.semimajor_axis), rel=1e-9)   # vis-viva


def test_pendulum_measurement_noise_has_the_eq_2_101_spread_and_leaves_truth_and_process_noise_alone():
    truth = np.array([0.01, -0.02, 0.03, -0.04])
    quiet = YanPendulum(process_noise=True, noise_seed=4)
    noisy = YanPendulum(process_noise=True, noise_seed=4, measurement_noise=True)
    samples = np.array([list(noisy.vehicle_state(truth)[3].values()) for _ in range(4000)])
    std = np.sqrt([0.0005, 1e-7, 0.06 * (math.pi / 180) ** 2, 3e-6 * (math.pi / 180) ** 2])
    np.testing.assert_allclose(samples.std(axis=0), std, rtol=0.05)
    assert np.all(np.abs(samples.mean(axis=0) - truth) < 4 * std / math.sqrt(4000))     # unbiased
    assert list(quiet.vehicle_state(truth)[3].values()) == pytest.approx(truth, abs=0)
    command = _Command({"cart_force[N]": 1.0})
    np.testing.assert_array_equal(quiet.control_from_command(command), noisy.control_from_command(command))
