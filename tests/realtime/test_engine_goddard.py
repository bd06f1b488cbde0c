"""The engine on the COPS Goddard rocket: closed loop to apogee, statuses, deadlines, thread safety."""
from __future__ import annotations

import threading

import numpy as np
import pytest

from ps_guidance.realtime.engine import EngineConfig, GuidanceEngine
from ps_guidance.realtime.goddard_guidance import GoddardGuidanceProblem
from ps_guidance.realtime.types import CommandStatus, MeasuredState

PERIOD = 0.01          # guidance period, sqrt(h0/g0) (about 20 re-plans to apogee)
STEP = 2.5e-4


def state_at(t, x, sequence=0):
    return MeasuredState(time=t, position=[0.0, 0.0, x[0]], velocity=[0.0, 0.0, x[1]], mass=float(x[2]),
                         sequence=sequence)


def fly(engine, adapter, *, budget=None, t_end=0.3):
    """RK4 truth = the guidance model itself; commands from engine.command_at at every stage."""
    x, t = np.array([1.0, 0.0, 1.0]), 0.0
    engine.initialize(state_at(t, x))
    next_cycle, statuses = PERIOD, []

    def f(tt, xx):
        c = engine.command_at(tt)
        return adapter.derivative(tt, xx, c.thrust, c.attitude)

    while t < t_end:
        c = engine.command_at(t)
        statuses.append(c.status)
        if c.status == CommandStatus.CUTOFF:
            break
        k1 = f(t, x); k2 = f(t + STEP / 2, x + STEP / 2 * k1); k3 = f(t + STEP / 2, x + STEP / 2 * k2)
        k4 = f(t + STEP, x + STEP * k3)
        x, t = x + STEP / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + STEP
        if t >= next_cycle - 1e-12:
            engine.replan(state_at(t, x, len(statuses)), budget)
            next_cycle += PERIOD
    return t, x, statuses


@pytest.fixture(scope="module")
def adapter():
    return GoddardGuidanceProblem(points=20)


def test_closed_loop_reaches_the_optimal_apogee_and_cuts_off(adapter):
    engine = GuidanceEngine(adapter, EngineConfig(latency_s=0.002, terminal_time_s=0.015))
    t, x, statuses = fly(engine, adapter)
    assert statuses[-1] == CommandStatus.CUTOFF
    assert CommandStatus.COAST in statuses                     # the zero-thrust arc before apogee
    assert x[0] == pytest.approx(1.01283, abs=2e-4)            # COPS h(tf)
    assert abs(x[1]) < 5e-3                                     # cut off at apogee
    replans = [r for r in engine.records[1:] if r.solved]
    assert len(replans) >= 10
    assert all(r.status == CommandStatus.OK for r in replans)


def test_zero_budget_falls_back_to_the_previous_plan_and_never_returns_nothing(adapter):
    engine = GuidanceEngine(adapter, EngineConfig(terminal_time_s=0.015))
    x = np.array([1.0, 0.0, 1.0])
    first = engine.initialize(state_at(0.0, x))
    snapshot = engine.replan(state_at(0.01, x + [1e-5, 0.05, -0.02]), wall_budget_s=1e-9)
    assert snapshot.status == CommandStatus.FALLBACK_PREVIOUS_PLAN
    assert snapshot.plan_id == first.plan_id
    command = engine.command_at(0.012)
    assert command.status == CommandStatus.FALLBACK_PREVIOUS_PLAN and command.thrust > 0
    assert engine.records[-1].deadline_missed
    # an invalid state is answered with the previous plan too
    bad = MeasuredState(time=0.02, position=[0, 0, np.nan], velocity=[0, 0, 0.1], mass=0.9)
    assert engine.replan(bad, 0.5).status == CommandStatus.FALLBACK_PREVIOUS_PLAN
    # and a good one recovers
    assert engine.replan(state_at(0.02, x + [1e-5, 0.05, -0.02]), 5.0).status == CommandStatus.OK


@pytest.mark.parametrize("continuation", [True, False])
def test_after_a_timed_out_re_solve_the_next_one_continues_from_its_iterate(adapter, monkeypatch, continuation):
    """``continuation_violation_tol``: the iterate a timed-out re-solve stopped on (never flown: the previous
    plan is) is the next re-solve's warm start; without it the next re-solve restarts from the last good plan."""
    from ps_guidance.solve import SolveStatus
    tol = 1e9 if continuation else None                 # any finite iterate: the test is about the plumbing
    engine = GuidanceEngine(adapter, EngineConfig(terminal_time_s=0.015, continuation_violation_tol=tol))
    x = np.array([1.0, 0.0, 1.0])
    first = engine.initialize(state_at(0.0, x))
    snapshot = engine.replan(state_at(0.01, x + [1e-5, 0.05, -0.02]), wall_budget_s=1e-9)
    assert snapshot.status == CommandStatus.FALLBACK_PREVIOUS_PLAN and snapshot.plan_id == first.plan_id
    assert ("continues from its iterate" in engine.command_at(0.012).reason) == continuation
    sources, original = [], adapter.warm_guess

    def recording(previous, times):
        sources.append(previous)
        return original(previous, times)

    monkeypatch.setattr(adapter, "warm_guess", recording)
    assert engine.replan(state_at(0.02, x + [1e-5, 0.05, -0.02]), 5.0).status == CommandStatus.OK
    if continuation:
        assert sources[0].status == SolveStatus.TIME_LIMIT
    else:
        assert sources[0].success
    engine.replan(state_at(0.03, x + [1e-5, 0.05, -0.02]), 5.0)        # one-shot: back to the good plan
    assert sources[1].success


def test_command_at_is_consistent_while_another_thread_replans(adapter):
    engine = GuidanceEngine(adapter, EngineConfig(terminal_time_s=0.015))
    x = np.array([1.0, 0.0, 1.0])
    engine.initialize(state_at(0.0, x))
    stop, seen, errors = threading.Event(), [], []

    def reader():
        while not stop.is_set():
            try:
                c = engine.command_at(0.015)
                assert np.isfinite(c.thrust) and abs(np.linalg.norm(c.attitude) - 1) < 1e-9
                seen.append(c.plan_id)
            except Exception as exc:            # pragma: no cover - reported below
                errors.append(exc)

    thread = threading.Thread(target=reader)
    thread.start()
    for k in range(1, 6):
        engine.replan(state_at(0.002 * k, x + [1e-6 * k, 0.01 * k, -0.005 * k]), 5.0)
    stop.set()
    thread.join()
    assert not errors and len(seen) > 0
    assert sorted(set(seen)) == sorted(set(seen) & set(range(1, 7)))


def test_plan_starts_after_the_latency_and_previous_plan_is_flown_until_then(adapter):
    engine = GuidanceEngine(adapter, EngineConfig(latency_s=0.004, terminal_time_s=0.015))
    x = np.array([1.0, 0.0, 1.0])
    first = engine.initialize(state_at(0.0, x))
    snapshot = engine.replan(state_at(0.01, x + [1e-5, 0.03, -0.01]), 5.0)
    assert snapshot.times[0] == pytest.approx(0.014)
    assert engine.command_at(0.012).plan_id == first.plan_id
    assert engine.command_at(0.0145).plan_id == snapshot.plan_id


def test_the_predictions_fly_what_command_at_says(adapter):
    """``flown_controls`` (what the delay, cut-off and estimator predictions integrate) is ``command_at``'s
    thrust and attitude to the bit: the previous plan before the new one starts, the new one after it, and the
    cut-off once it is set."""
    engine = GuidanceEngine(adapter, EngineConfig(latency_s=0.004, terminal_time_s=0.015))
    x = np.array([1.0, 0.0, 1.0])
    engine.initialize(state_at(0.0, x))
    engine.replan(state_at(0.01, x + [1e-5, 0.03, -0.01]), 5.0)
    times = np.concatenate([np.linspace(0.0, 0.3, 241), [0.014, 0.014 - 1e-12]])
    for cutoff in (None, 0.12):
        if cutoff is not None:
            engine._active = (engine._active[0].with_cutoff(cutoff), engine._active[1])
        for t in times:
            command = engine.command_at(float(t))
            thrust, attitude = engine.flown_controls(float(t))
            assert thrust == command.thrust
            np.testing.assert_array_equal(attitude, command.attitude)
    assert engine.flown_controls(0.2)[0] == 0.0 and engine.command_at(0.2).status == CommandStatus.CUTOFF


def test_refresh_cutoff_repredicts_from_each_state_in_the_terminal_phase(adapter):
    """``refresh_cutoff`` (guidance_node calls it on every state between re-plans): None before the terminal
    phase and for an invalid state; in it, the cutoff predicted from the given state, no re-plan record."""
    engine = GuidanceEngine(adapter, EngineConfig(latency_s=0.002, terminal_time_s=0.015))
    x, t = np.array([1.0, 0.0, 1.0]), 0.0
    engine.initialize(state_at(t, x))
    assert engine.refresh_cutoff(state_at(t, x)) is None
    h = 1e-4

    def f(tt, xx):
        c = engine.command_at(tt)
        return adapter.derivative(tt, xx, c.thrust, c.attitude)

    next_cycle = PERIOD
    while not engine.terminal:
        k1 = f(t, x); k2 = f(t + h / 2, x + h / 2 * k1); k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x, t = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
        if t >= next_cycle - 1e-12:
            engine.replan(state_at(t, x), None)
            next_cycle += PERIOD
        assert t < 0.3
    planned = engine.current_plan.cutoff_time
    records = len(engine.records)
    # 1 % faster climb than the plan's: apogee (the cutoff) comes later
    faster = engine.refresh_cutoff(state_at(t, x * [1.0, 1.01, 1.0]))
    assert faster == pytest.approx(engine._predict_cutoff(state_at(t, x * [1.0, 1.01, 1.0]), engine.current_plan))
    assert faster > planned and engine.current_plan.cutoff_time == faster
    assert engine.command_at(0.5 * (planned + faster)).status != CommandStatus.CUTOFF
    assert engine.command_at(faster).status == CommandStatus.CUTOFF
    assert engine.refresh_cutoff(state_at(t, x)) == pytest.approx(planned, abs=1e-6)   # back to the same state
    bad = MeasuredState(time=t, position=[0, 0, np.nan], velocity=[0, 0, 0.1], mass=0.9)
    assert engine.refresh_cutoff(bad) is None
    assert len(engine.records) == records


def test_a_receding_horizon_problem_is_refused_with_a_pointer_to_its_engine(adapter):
    class Receding(GoddardGuidanceProblem):
        horizon = "receding"
    with pytest.raises(ValueError, match="RecedingHorizonEngine"):
        GuidanceEngine(Receding.__new__(Receding))


def test_a_target_crossing_long_before_the_plans_end_is_not_taken_for_the_cutoff(adapter):
    """``EngineConfig.early_crossing_s``: a condition already met more than that before the plan's final
    time is a pass-through (the insertion case: |V| = V_f reached while the plan still turns the velocity);
    the cutoff is the plan's end. Without the rule, the first crossing (now)."""
    class MetAlready(GoddardGuidanceProblem):
        def cutoff_function(self, t, x):
            return 1.0
    met = MetAlready(points=20)
    x = np.array([1.0, 0.0, 1.0])
    for early, expected in ((0.5 * PERIOD, "final"), (None, "now")):
        engine = GuidanceEngine(met, EngineConfig(early_crossing_s=early))
        engine.initialize(state_at(0.0, x))
        cutoff = engine._predict_cutoff(state_at(0.0, x), engine.current_plan)
        final = met.final_time(engine._good)
        assert cutoff == pytest.approx(final if expected == "final" else 0.0)
