"""Offline flight simulator: short flights (the full Cases run in bench/bench_realtime.py and `fly`)."""
from __future__ import annotations

import argparse
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ps_guidance.flight import case_named, fly, report_of
from ps_guidance.flight.cases import CASES, draw_dispersions
from ps_guidance.models import (REA_SINGLE_STAGE_GUIDANCE, TabularAerodynamics, UsStandardAtmosphere1976,
                                launch_initial_state, truth_dynamics)
from ps_guidance.realtime.types import CommandStatus, MeasuredState


@pytest.fixture(scope="module")
def short_closed_loop():
    """ours-IV (tabular truth) for 40 s with a 5 s cycle: the pre-flight solve plus 8 warm re-plans."""
    case = replace(CASES["ours-IV"], cycle_s=5.0, wall_budget_s=None)
    return fly(case, stop_time=40.0)


def test_short_closed_loop_replans_and_records_between_nodes(short_closed_loop):
    result = short_closed_loop
    records = result.engine.records[1:]
    assert len(records) == 8
    assert all(r.status in (CommandStatus.OK, CommandStatus.INFEASIBLE_RELAXED) for r in records)
    # q and sensed acceleration are recorded at every integration step, far denser than the nodes
    assert result.times.size > 40.0 / result.case.step_s
    assert np.all(np.isfinite(result.dynamic_pressure)) and np.max(result.dynamic_pressure) > 1e3
    assert 1.0 < np.max(result.sensed_acceleration_g) < 4.5
    # each plan starts at the measurement time plus the compensated latency
    snapshot = result.engine.current_plan.snapshot
    assert snapshot.times[0] == pytest.approx(40.0 + result.case.engine.latency_s, abs=1e-9)
    report = report_of(result)
    assert report.cycles == 8 and report.status_counts


def test_rk4_truth_integration_matches_adaptive_dop853():
    """The simulator's fixed-step RK4 (0.05 s) against scipy DOP853 on 60 s of a fixed command history."""
    mission = REA_SINGLE_STAGE_GUIDANCE
    atmosphere, aero = UsStandardAtmosphere1976(), TabularAerodynamics()
    start = launch_initial_state(mission.launch_site, mission.vehicle.planet)
    x0 = np.concatenate([start.position, start.velocity, [mission.vehicle.initial_mass]])
    q_launch = start.quaternion

    def u(t):
        return np.concatenate([[mission.vehicle.max_thrust * (1.0 - 0.004 * t)], q_launch])

    def f(t, x):
        return truth_dynamics(t, x, u(t), mission.vehicle, atmosphere, aero)

    reference = solve_ivp(f, (0.0, 60.0), x0, method="DOP853", rtol=1e-11, atol=1e-6).y[:, -1]
    x, h = x0.copy(), 0.05
    for k in range(1200):
        t = k * h
        k1 = f(t, x); k2 = f(t + h / 2, x + h / 2 * k1); k3 = f(t + h / 2, x + h / 2 * k2); k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.max(np.abs(x[:3] - reference[:3])) < 1e-3       # m
    assert np.max(np.abs(x[3:6] - reference[3:6])) < 1e-4     # m/s


class _EngineOffAt:
    """A stand-in engine: full thrust along the launch attitude until ``t_off`` (inside a 0.05 s step), then
    a coast; its plan exposes that coast as the real plans do."""

    def __init__(self, t_off: float, attitude):
        from ps_guidance.realtime.plan import Coast
        self.t_off, self.attitude, self.records = t_off, np.asarray(attitude, dtype=float), []
        plan = type("Plan", (), {"coasts": (Coast(t_off, 1e9, self.attitude, self.attitude),), "burn_hold": None})()
        self._active = (plan, None)

    def initialize(self, state):
        return None

    def flown_switches(self):
        from ps_guidance.realtime.engine import engine_switches
        return engine_switches(self._active[0])

    def command_at(self, t):
        from ps_guidance.realtime.types import Command
        on = t < self.t_off
        return Command(time=float(t), status=CommandStatus.OK if on else CommandStatus.COAST,
                       thrust=REA_SINGLE_STAGE_GUIDANCE.vehicle.max_thrust if on else 0.0,
                       thrust_direction=np.array([1.0, 0.0, 0.0]), attitude=self.attitude)


def _fly_stub_engine(make_engine, switch: float, t_end: float = 8.0):
    """Fly rea-I open loop for ``t_end`` s with the stand-in engine ``make_engine(switch, attitude)``; returns
    (flight result, DOP853 of the same truth from lift-off with the switch as a break: (0, switch), then
    (switch, t_end) if the flight went on)."""
    mission = REA_SINGLE_STAGE_GUIDANCE
    start = launch_initial_state(mission.launch_site, mission.vehicle.planet)
    engine = make_engine(switch, start.quaternion)
    case = replace(CASES["rea-I"], cycle_s=math.inf, max_time_s=t_end)
    result = fly(case, engine=engine)
    from ps_guidance.flight.simulator import _truth_models
    atmosphere, aero = _truth_models(case)

    def f(t, x):
        command = engine.command_at(t)
        return truth_dynamics(t, x, np.concatenate([[command.thrust], command.attitude]), mission.vehicle,
                              atmosphere, aero)

    reference = np.concatenate([start.position, start.velocity, [mission.vehicle.initial_mass]])
    for a, b in ((0.0, switch), (switch, result.final_time)):
        if b > a:
            reference = solve_ivp(f, (a, b), reference, method="DOP853", rtol=1e-11, atol=1e-6).y[:, -1]
    return result, reference


def test_truth_integration_steps_onto_an_engine_cutoff():
    """An engine cut-off 22 ms into a 50-ms step: the simulator ends the step on it, so the burn is flown to
    the switch (before the fix RK4 straddled it and flew ~8 ms of the 22 ms: 0.16 m/s and, at a real
    cut-off, 1.4 km of apogee)."""
    t_off = 5.022
    result, reference = _fly_stub_engine(_EngineOffAt, t_off)
    assert result.times[-1] == pytest.approx(8.0)
    assert np.any(np.isclose(result.times, t_off, atol=1e-9))             # a step ends on the switch
    # measured: 3e-4 m/s and 8e-7 kg (a switch on a step boundary: 1.4e-3 m/s, the RK4 error of these
    # first seconds); straddled by RK4 (before): 0.16 m/s and 21 kg
    assert np.linalg.norm(result.final_state[3:6] - reference[3:6]) < 2e-3   # m/s
    assert abs(result.final_state[6] - reference[6]) < 1e-3                  # kg


class _CutoffAt(_EngineOffAt):
    """Full thrust until ``t_cut``, then CUTOFF (the engine's terminal cutoff on the target condition)."""

    def __init__(self, t_cut: float, attitude):
        super().__init__(1e9, attitude)
        self.t_cut = t_cut

    def command_at(self, t):
        from ps_guidance.realtime.types import Command
        on = t < self.t_cut
        return Command(time=float(t), status=CommandStatus.OK if on else CommandStatus.CUTOFF,
                       thrust=REA_SINGLE_STAGE_GUIDANCE.vehicle.max_thrust if on else 0.0,
                       thrust_direction=np.array([1.0, 0.0, 0.0]), attitude=self.attitude)


def test_the_flight_ends_on_a_cutoff_with_the_burn_flown_to_it():
    """A cutoff 28 ms into a 50-ms step: the last partial step burns up to the cutoff. Before the fix its
    last RK4 stage read the engine off (just past the cutoff), which lost 1/6 of the partial step's
    velocity increment: 0.056 m/s here (lift-off acceleration), -0.18 m/s at an ours-III-coast insertion."""
    t_cut = 5.028
    result, reference = _fly_stub_engine(_CutoffAt, t_cut)
    assert result.end_reason == "cutoff" and result.final_time == pytest.approx(t_cut, abs=1e-6)
    assert np.linalg.norm(result.final_state[3:6] - reference[3:6]) < 2e-3   # m/s
    assert abs(result.final_state[6] - reference[6]) < 1e-2                  # kg


def test_cases_are_defined_as_the_thesis_says():
    for name in ("rea-III", "rea-IV"):
        case = CASES[name]
        assert case.cycle_s == 50.0 and case.engine.max_iter == 10 and case.guidance.near_duration is None
        assert case.guidance.far_points == 20 and case.engine.latency_s == 0.0
    assert not CASES["rea-I"].closed_loop and not CASES["rea-II"].closed_loop
    assert CASES["rea-II"].truth_aero == "tabular" and CASES["rea-I"].truth_aero == "simplified"
    assert CASES["ours-IV"].cycle_s <= 1.0 and CASES["ours-IV"].guidance.near_duration
    a, b = draw_dispersions(CASES["ours-IV"], 3), draw_dispersions(CASES["ours-IV"], 3)
    assert a.dispersions.thrust_scale == b.dispersions.thrust_scale          # seeded: reproducible
    assert case_named("ours-IV-dispersed", 4).dispersions.thrust_scale != a.dispersions.thrust_scale


def test_fly_command_prints_json(monkeypatch, capsys):
    from ps_guidance.commands import fly_cmd
    import ps_guidance.flight as flight

    real_fly = flight.fly
    monkeypatch.setattr(flight, "fly", lambda case, progress=False: real_fly(
        replace(case, cycle_s=10.0, wall_budget_s=None), stop_time=20.0))
    parser = argparse.ArgumentParser()
    fly_cmd.register(parser.add_subparsers())
    args = parser.parse_args(["fly", "ours-III", "--json"])
    assert args.func(args) == 0
    record = json.loads(capsys.readouterr().out)
    for key in ("final_altitude_km", "final_speed_km_s", "eccentricity", "inclination_deg", "final_mass_fraction",
                "trim_mass_fraction", "final_time_s", "max_q_pa", "max_sensed_accel_g", "cycles",
                "solve_time_median_s", "solve_time_p99_s", "deadline_misses", "near_feasible_plans", "status_counts"):
        assert key in record
    assert record["cycles"] == 2
    # where the maxima were flown, and under which command status (a timed excursion is traced from these)
    assert 0.0 <= record["max_q_time_s"] <= record["final_time_s"]
    assert 0.0 <= record["max_sensed_accel_time_s"] <= record["final_time_s"]
    assert record["max_sensed_accel_status"] in {s.name for s in CommandStatus}


@pytest.fixture(scope="module")
def q_bucket_flight():
    """ours-IV flown to 60 s (inside the q bucket) with a 10 s cycle and no wall budget."""
    case = replace(CASES["ours-IV"], cycle_s=10.0, wall_budget_s=None)
    return fly(case, stop_time=60.0)


def test_roll_is_pinned_in_the_guidance_plans(q_bucket_flight):
    """fix_roll: body +Z stays in the launch plane at every node of every plan (n·Z_body = 0)."""
    from ps_guidance.models.attitude import rotate
    from ps_guidance.problems.rea._ascent3d import orbit_plane_axes

    engine = q_bucket_flight.engine
    assert engine.problem.config.fix_roll
    normal = orbit_plane_axes(engine.problem.mission)[2]
    snapshot = engine.current_plan.snapshot
    quats = snapshot.controls[:, 1:5]
    assert max(abs(float(normal @ rotate(q / np.linalg.norm(q), (0.0, 0.0, 1.0)))) for q in quats) < 1e-5


def test_deadline_fallback_in_the_q_bucket_throttles_the_stale_plan(q_bucket_flight):
    """A missed deadline inside the q bucket flies the previous plan with a q-limiting thrust scale from the
    current state (FALLBACK_PREVIOUS_PLAN, the scale in the reason), not the stale plan at full thrust."""
    result = q_bucket_flight
    engine, adapter = result.engine, result.engine.problem
    x = result.final_state.copy()
    x[3:6] *= 1.05                                  # 5 % faster than the plan expects: q overshoots
    state = MeasuredState(time=result.final_time, position=x[:3], velocity=x[3:6], mass=float(x[6]), sequence=99)
    flown = engine.current_plan.snapshot.plan_id
    snapshot = engine.replan(state, wall_budget_s=1e-9)
    assert snapshot.status == CommandStatus.FALLBACK_PREVIOUS_PLAN and snapshot.plan_id == flown
    plan = engine.current_plan
    assert plan.throttle is not None and 0.0 <= plan.throttle[0] < 1.0
    t = state.time + result.case.engine.latency_s + 0.5
    command = engine.command_at(t)
    assert command.status == CommandStatus.FALLBACK_PREVIOUS_PLAN and "throttled" in command.reason
    assert command.thrust == pytest.approx(plan.throttle[0] * plan.planned_thrust(t), rel=1e-12)
    # the scale is the largest that keeps the guidance model's q within the limit over the horizon
    t0 = plan.throttle[1]
    x0 = adapter.state_vector(engine._predict(state, t0))
    again = adapter.fallback_thrust_scale(t0, x0, plan.with_throttle(None).command, engine.config.fallback_horizon_s)
    assert again[0] == pytest.approx(plan.throttle[0], abs=1e-9)
    # a good re-solve afterwards replaces the throttled plan
    assert engine.replan(state, None).status in (CommandStatus.OK, CommandStatus.INFEASIBLE_RELAXED)
    assert engine.current_plan.throttle is None
