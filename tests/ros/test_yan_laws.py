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


def test_slew_engine_replans_from_the_measured_state_and_cuts_off_at_the_planned_end():
    from ps_guidance.ros.yan_laws import SlewEngine, SlewLaw

    engine = SlewEngine(32, terminal_s=40.0)
    preflight = engine.initialize()
    optimum = engine.optimum_figures["slew_time_s"]
    assert preflight.status == CommandStatus.OK and optimum == pytest.approx(231.41, abs=0.05)
    scenario = YanNpsat1Slew(start_time_s=engine.optimum_figures["start_s"])
    t, x = scenario.start_time_s, scenario.initial_state()
    engine.replan(_measured(scenario, t, x, 1), 30.0)
    assert engine.records[-1].status == CommandStatus.OK
    assert engine.current_plan.cutoff_time - t == pytest.approx(optimum, abs=1e-3)    # the optimum, moved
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
    snapshot = engine.replan(_measured(scenario, t, x, 12), 30.0)
    assert snapshot.status == CommandStatus.OK and snapshot.times[0] == pytest.approx(t)
    assert engine.current_plan.cutoff_time - scenario.start_time_s == pytest.approx(optimum, rel=0.05)
    tf = engine.current_plan.cutoff_time
    assert engine.replan_wanted(tf - 41.0) and not engine.replan_wanted(tf - 39.0)
    end = engine.command_at(tf)
    assert end.status == CommandStatus.CUTOFF and all(v == 0.0 for v in end.controls.values())
    assert end.cutoff_time == tf and math.isfinite(end.cutoff_time)
