"""Yan (2006) Ch. 2.4: inverted pendulum — one window, costate law, receding engine, inner QP, closed loops."""
from __future__ import annotations

import numpy as np
import pytest

from ps_guidance.problems.yan import YAN_ENTRIES, pendulum
from ps_guidance.realtime.ltv_tracking import LtvTrackingQP
from ps_guidance.realtime.pendulum_guidance import PendulumGuidanceProblem
from ps_guidance.realtime.receding import RecedingConfig, RecedingHorizonEngine
from ps_guidance.realtime.types import CommandStatus
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe
from ps_guidance.yan.pendulum_flight import PENDULUM_CASES, costate_check, fly_pendulum


def test_entries_are_registry_entries():
    names = [entry.name for entry in YAN_ENTRIES]
    assert names == ["yan_pendulum", "yan_npsat1_slew", "yan_magnetic_lq"]
    for entry in YAN_ENTRIES:
        assert entry.description and entry.setup().name == entry.name


def test_single_window_force_starts_at_lower_bound_and_costate_law_holds():
    check = costate_check(32)
    assert check["success"]
    assert check["force"][0] == pytest.approx(-3.0, abs=1e-6)
    assert check["max_abs_error_N"] < 1e-4                      # Eqs. 2.102-2.103 with 1.5/L
    assert check["max_abs_error_printed_factor_N"] > 1.0        # the printed 1.5 L is wrong


def test_nominal_closed_loop_settles_like_yan():
    figures = fly_pendulum(PENDULUM_CASES["nominal"]).figures
    assert figures["initial_force_N"] == pytest.approx(-3.0, abs=1e-6)
    assert figures["pendulum_settle_s"] < 3.5
    assert figures["cart_settle_s"] < 6.5
    assert figures["outer_status_counts"] == {"OK": 20}
    assert figures["inner_updates"] == 200 and figures["inner_failures"] == 0
    assert figures["min_force_N"] >= -3.0 - 1e-9 and figures["max_force_N"] <= 3.0 + 1e-9


def test_noisy_closed_loop_with_ekf_stays_upright():
    figures = fly_pendulum(PENDULUM_CASES["noisy"]).figures
    assert figures["max_abs_theta_after_3s_deg"] < 2.0
    assert figures["max_abs_x_after_6s_m"] < 0.4
    assert figures["max_estimate_error"][2] < np.radians(1.0)


@pytest.mark.parametrize("name", ["delay-compensated-quiet", "delay-uncompensated-quiet"])
def test_delayed_loops_stabilise(name):
    figures = fly_pendulum(PENDULUM_CASES[name]).figures
    assert figures["max_abs_theta_after_3s_deg"] < 2.0
    assert abs(figures["final_state"][2]) < np.radians(1.0)


def test_receding_engine_moves_window_and_falls_back():
    adapter = PendulumGuidanceProblem(16)
    engine = RecedingHorizonEngine(adapter, RecedingConfig())
    engine.initialize(adapter.measurement(0.0, np.array([0.0, 0.0, pendulum.INITIAL_ANGLE, 0.0])))
    snapshot = engine.replan(adapter.measurement(0.5, np.array([-0.2, -0.8, 0.05, -0.5])))
    assert snapshot.times[0] == pytest.approx(0.5) and snapshot.times[-1] == pytest.approx(10.5)
    command = engine.command_at(0.5)
    assert set(command.controls) == {"cart_force[N]"} and command.status == CommandStatus.OK
    engine.replan_vector(1.0, np.array([np.nan, 0, 0, 0]))
    assert engine.command_at(1.0).status == CommandStatus.FALLBACK_PREVIOUS_PLAN


def test_delay_makes_first_command_wait_when_literal():
    adapter = PendulumGuidanceProblem(16)
    engine = RecedingHorizonEngine(adapter, RecedingConfig(delay_s=0.12, compensate=False, preflight_first_plan=False))
    engine.initialize_vector(0.0, np.array([0.0, 0.0, np.radians(5.0), 0.0]))
    assert engine.command_at(0.05).status == CommandStatus.WAITING
    assert engine.controls_at(0.05)[0] == 0.0
    assert engine.command_at(0.2).status == CommandStatus.OK


def test_active_set_inner_qp_matches_daqp():
    solution = Solver(transcribe(pendulum.setup(), points=16)).solve()
    phase = solution.phase()
    qps = {name: LtvTrackingQP(pendulum.casadi_dynamics(), 16, np.eye(4), [[1.0]], 10 * np.eye(4), [-3.0], [3.0],
                               solver=name) for name in ("active_set", "daqp")}
    for k in range(8):
        t = 0.05 * k
        nodes = qps["daqp"].node_times(t, 10.0)
        values = phase.interpolate(nodes)
        x_ref = np.column_stack([values[n] for n in pendulum.STATE_NAMES])
        u_ref = np.clip(values["cart_force"], -3.0, 3.0)[:, None]    # as the flight clips the plan
        dx0 = np.array([0.01, -0.05, 0.01, 0.02]) * (1 + k % 3)
        results = {name: qp.solve(t, 10.0, x_ref, u_ref, dx0) for name, qp in qps.items()}
        assert all(r.success for r in results.values())
        assert np.max(np.abs(results["active_set"].delta_controls - results["daqp"].delta_controls)) < 1e-6
        total = u_ref + results["active_set"].delta_controls
        assert np.all(total >= -3.0 - 1e-6) and np.all(total <= 3.0 + 1e-6)
