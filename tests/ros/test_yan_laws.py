"""The guidance laws guidance_node runs for Yan's scenarios (ps_guidance.ros.yan_laws), closed offline on
sim_node's truth models: the same objects as over DDS, without the transport."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ps_guidance.realtime.types import CommandStatus, MeasuredState
from sim_node.scenarios import DIPOLE_KEYS, YanMagneticStabilization, YanNpsat1Slew, YanPendulum, rk4_step


def _measured(scenario, t, x, sequence):
    fields = scenario.message_fields(t, x)
    return MeasuredState(time=t, position=fields["position"], velocity=fields["velocity"], mass=fields["mass"],
                         sequence=sequence, attitude=fields["attitude"], angular_velocity=fields["angular_velocity"],
                         has_attitude=True, extra=fields["extra"])


def test_magnetic_law_over_the_sim_truth_reproduces_the_offline_receding_horizon_run():
    from ps_guidance.ros.yan_laws import MagneticLaw
    from ps_guidance.yan.stabilization import fly_stabilization

    updates, period = 12, 50.0
    offline = fly_stabilization(1, samples=updates, initial_euler_deg=(10.0, 10.0, 10.0))
    scenario = YanMagneticStabilization(inertia_case=1, initial_angle_deg=10.0)
    law = MagneticLaw(case=1, period_s=period)
    t, y = 0.0, scenario.initial_state()
    euler, dipoles = [], []
    for k in range(updates):
        command = law.command(_measured(scenario, t, y, k + 1))
        assert command.status == CommandStatus.OK and list(command.controls) == list(DIPOLE_KEYS)
        assert abs(np.linalg.norm(command.attitude) - 1.0) < 1e-12
        m = np.array([command.controls[key] for key in DIPOLE_KEYS])
        euler.append(np.degrees(y[:3]))
        dipoles.append(m)
        for i in range(50):
            y = rk4_step(scenario.derivative, t + i, y, m, 1.0)
        t += period
    np.testing.assert_allclose(euler, offline.euler_deg, atol=1e-9)
    np.testing.assert_allclose(dipoles, offline.dipole, atol=1e-9)
    assert law.updates == updates


def test_magnetic_law_holds_the_dipole_between_updates():
    from ps_guidance.ros.yan_laws import MagneticLaw

    scenario = YanMagneticStabilization(initial_angle_deg=5.0)
    law = MagneticLaw(case=1, period_s=50.0)
    y = scenario.initial_state()
    first = law.command(_measured(scenario, 0.0, y, 1))
    held = law.command(_measured(scenario, 25.0, y * 0.5, 2))
    fresh = law.command(_measured(scenario, 50.0, y * 0.5, 3))
    assert held.controls == first.controls and held.plan_id == first.plan_id == 1 and held.plan_age == 25.0
    assert fresh.plan_id == 2 and fresh.controls != first.controls


def test_pendulum_ekf_filters_the_eq_2_101_measurement_errors():
    from ps_guidance.ros.yan_laws import PendulumEstimator

    keys = ("x[m]", "v[m/s]", "theta[rad]", "omega[rad/s]")
    truth = YanPendulum(measurement_noise=True, noise_seed=11, initial_angle_deg=0.0)
    x = truth.initial_state()                       # upright at rest, no force: the truth stays there
    estimator = PendulumEstimator(keys)
    raw, filtered = [], []
    for k in range(100):                            # 5 s of 0.05-s states
        _, _, _, extra = truth.vehicle_state(x)
        state = MeasuredState(time=0.05 * k, position=np.zeros(3), velocity=np.zeros(3), mass=1.0, sequence=k + 1,
                              extra=extra)
        estimate = estimator.filter(state)
        estimator.note_force(state.time, 0.0)
        raw.append([extra[key] for key in keys])
        filtered.append([estimate.extra[key] for key in keys])
    raw, filtered = np.array(raw[20:]), np.array(filtered[20:])   # after the filter has converged
    assert np.sqrt(np.mean(filtered[:, 0] ** 2)) < 0.3 * np.sqrt(np.mean(raw[:, 0] ** 2))       # cart position
    assert np.sqrt(np.mean(filtered[:, 2] ** 2)) < 0.5 * np.sqrt(np.mean(raw[:, 2] ** 2))       # pendulum angle


FLIGHT_MESH_OPTIMUM_S = 232.80      # 4 x 8 points, controls free to jump at the knots, t0 = t0* (docs/yan.md)


@pytest.fixture(scope="module")
def slew_engine():
    """One built engine after its pre-flight plan (the NLP build and pre-flight solve cost ~3 s)."""
    from ps_guidance.ros.yan_laws import SlewEngine

    engine = SlewEngine(32, terminal_s=40.0, latency_s=0.0)
    engine.initialize()
    return engine


def test_slew_engine_replans_from_the_measured_state_and_cuts_off_at_the_planned_end(slew_engine):
    from ps_guidance.ros.yan_laws import SlewLaw

    engine = slew_engine
    optimum = engine.optimum_figures["slew_time_s"]
    assert optimum == pytest.approx(231.41, abs=0.05)                  # the free-t0 32-point benchmark
    assert engine.optimum_figures["flight_mesh_slew_time_s"] == pytest.approx(FLIGHT_MESH_OPTIMUM_S, abs=0.05)
    assert engine.current_plan.snapshot.times.size == 32
    scenario = YanNpsat1Slew(start_time_s=engine.optimum_figures["start_s"])
    t, x = scenario.start_time_s, scenario.initial_state()
    engine.replan(_measured(scenario, t, x, 1), 30.0)
    assert engine.records[-1].status == CommandStatus.OK and engine.records[-1].latency_s == 0.0
    assert engine.current_plan.cutoff_time - t == pytest.approx(FLIGHT_MESH_OPTIMUM_S, abs=0.05)
    law = SlewLaw(engine)
    previous = None
    for k in range(10):                             # fly 10 s of the plan, then re-plan from the truth
        command = law.command(_measured(scenario, t, x, k + 2))
        m = np.array([command.controls[key] for key in DIPOLE_KEYS])
        assert np.all(np.abs(m) <= 30.0) and abs(np.linalg.norm(command.attitude) - 1.0) < 1e-9
        if previous is not None:
            assert command.attitude @ previous > 0.99                  # continuous sign, small steps
        previous = command.attitude
        for i in range(10):
            x = rk4_step(scenario.derivative, t + 0.1 * i, x, m, 0.1)
        t += 1.0
    assert law.hold_s == pytest.approx(1.0)
    snapshot = engine.replan(_measured(scenario, t, x, 12), 30.0)
    assert snapshot.status == CommandStatus.OK and snapshot.times[0] == pytest.approx(t)
    assert engine.current_plan.cutoff_time - scenario.start_time_s == pytest.approx(FLIGHT_MESH_OPTIMUM_S, rel=0.02)
    tf = engine.current_plan.cutoff_time
    assert engine.replan_wanted(tf - 41.0) and not engine.replan_wanted(tf - 39.0)
    end = engine.command_at(tf)
    assert end.status == CommandStatus.CUTOFF and all(v == 0.0 for v in end.controls.values())
    assert end.cutoff_time == tf and math.isfinite(end.cutoff_time)


def test_slew_command_is_the_plan_mean_over_the_actuator_hold(slew_engine):
    engine = slew_engine
    phase = engine.current_plan.solution.phases[0]
    t = float(phase.t0) + 20.0
    grid = np.linspace(t, t + 1.0, 2001)
    mean = [np.mean(np.interp(grid, phase.time, phase.controls[n])) for n in engine.slew.CONTROL_NAMES]
    held = engine.command_at(t, hold_s=1.0)
    np.testing.assert_allclose([held.controls[k] for k in DIPOLE_KEYS], mean, atol=1e-3)
    point = engine.command_at(t)
    assert [point.controls[k] for k in DIPOLE_KEYS] == pytest.approx(
        [float(np.interp(t, phase.time, phase.controls[n])) for n in engine.slew.CONTROL_NAMES])


def test_slew_delay_compensation_plans_from_the_state_predicted_across_the_measured_latency():
    """While a re-plan runs the node keeps answering states from the plan in force; the engine measures that
    mission time and predicts the next re-plan's start state across it with the flown dipoles."""
    from ps_guidance.ros.yan_laws import SlewEngine

    engine = SlewEngine(32, terminal_s=40.0)                        # latency_s="measured"
    engine.initialize()
    scenario = YanNpsat1Slew(start_time_s=engine.optimum_figures["start_s"])
    t, x = scenario.start_time_s, scenario.initial_state()
    solve = engine.solver.solve

    def solve_while_states_arrive(*args, **kwargs):
        engine.command_at(t + 3.0)                                   # states answered during the solve
        return solve(*args, **kwargs)

    engine.solver.solve = solve_while_states_arrive
    engine.replan(_measured(scenario, t, x, 1), 30.0)
    first = engine.current_plan
    assert engine.records[-1].latency_s == 0.0 and engine.records[-1].measured_latency_s == pytest.approx(3.0)
    assert engine.expected_latency_s() == pytest.approx(3.0)
    for i in range(100):                                             # 10 s on the truth with the plan's dipoles
        m = engine._dipoles_at(t + 0.1 * i, hold_s=0.1)
        x = rk4_step(scenario.derivative, t + 0.1 * i, x, m, 0.1)
    t += 10.0
    engine.replan(_measured(scenario, t, x, 11), 30.0)
    second = engine.current_plan
    assert engine.records[-1].status == CommandStatus.OK and engine.records[-1].latency_s == pytest.approx(3.0)
    assert second.t0 == pytest.approx(t + 3.0)
    # the plan starts from the state the truth reaches under the flown dipoles (the old plan until t0)
    truth = x.copy()
    for i in range(300):
        m = engine._dipoles_at(t + 0.01 * i, first)
        truth = rk4_step(scenario.derivative, t + 0.01 * i, truth, m, 0.01)
    start = np.array([second.solution.phases[0].states[n][0] for n in engine.slew.STATE_NAMES])
    np.testing.assert_allclose(start[:3], truth[:3], atol=1e-7)
    np.testing.assert_allclose(start[3:], truth[3:] / np.linalg.norm(truth[3:]), atol=1e-6)
    assert np.linalg.norm(start[:3] - x[:3]) > 1e-5                 # the prediction moved it
    # until the new plan starts, the vehicle flies the previous one
    assert engine.command_at(t + 1.0).plan_id == first.plan_id and engine.command_at(t + 3.5).plan_id == second.plan_id


def test_slew_engine_rejects_a_bad_latency_setting():
    from ps_guidance.ros.yan_laws import SlewEngine

    with pytest.raises(ValueError, match="latency_s"):
        SlewEngine(latency_s=-1.0)
