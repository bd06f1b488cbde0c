"""The ascent re-solves' shifted warm start (session 6): controls linear between nodes, quaternions continuous.

Why it matters: an ours-III-coast boost re-plan warm-started from the control polynomials began with
quaternion-norm and roll rows violated by 0.15-0.35 and sensed-acceleration rows 35 % over their limit
(the far phase's controls swing between its 16 nodes, and a run of its nodes had the roll flipped by 180°);
IPOPT spent its first iterations on that, at the low barrier the flights need."""
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from ps_guidance.flight import fly
from ps_guidance.flight.cases import CASES
from ps_guidance.models.attitude import multiply, rotate
from ps_guidance.realtime.ascent_guidance import continuous_quaternion_array
from ps_guidance.realtime.horizon import shifted_guess
from ps_guidance.solve import SolveStatus
from ps_guidance.solve.solver import pack_guess


def _quaternion(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([np.sin(angle / 2) * axis, [np.cos(angle / 2)]])


def _body_z(q):
    return rotate(q, (0.0, 0.0, 1.0))


def _body_x(q):
    return rotate(q, (1.0, 0.0, 0.0))


def test_continuous_quaternions_undo_roll_flips_and_sign_flips():
    # a pitch-over about body Y with node 2 rolled 180° about body X and node 3 negated
    rows = [_quaternion([0, 1, 0], a) for a in np.linspace(0.0, 0.6, 5)]
    rows[2] = multiply(rows[2], [1.0, 0.0, 0.0, 0.0])          # rolled 180° about body X
    rows[3] = -rows[3]
    raw = np.array(rows)
    fixed = continuous_quaternion_array(raw)
    assert _body_z(raw[2]) @ _body_z(raw[1]) < -0.9              # the input really is flipped
    for k in range(1, 5):
        assert fixed[k] @ fixed[k - 1] > 0.9                     # neighbours are close as 4-vectors
        assert _body_z(fixed[k]) @ _body_z(fixed[k - 1]) > 0.9
    for k in range(5):
        np.testing.assert_allclose(_body_x(fixed[k]), _body_x(raw[k]), atol=1e-12)   # thrust axis kept
        assert np.linalg.norm(fixed[k]) == pytest.approx(1.0)
    np.testing.assert_allclose(fixed, np.array([_quaternion([0, 1, 0], a) for a in np.linspace(0.0, 0.6, 5)]),
                               atol=1e-12)


@pytest.fixture(scope="module")
def boost_replan():
    """An untimed ours-III-coast flight stopped at 50 s: its engine, adapter and the next re-plan's times."""
    result = fly(replace(CASES["ours-III-coast"], wall_budget_s=None), stop_time=50.0)
    engine = result.engine
    adapter = engine.problem
    state = engine._last_measured
    t_start = state.time + 1.0 + engine.config.latency_s
    predicted = engine._predict(state, t_start)
    times = adapter.configure(t_start, adapter.states_from_measurement(predicted), engine._good)
    return engine, adapter, times


def _path_violation(adapter, guess, rows=("unit quaternion", "roll", "max sensed acceleration")):
    """The guess's largest scaled violation of the path rows whose names start with ``rows``."""
    solver = adapter.solver
    tp = solver.transcribed
    x0, _, _ = pack_guess(tp, guess, bounds=(solver.lbx, solver.ubx))
    g = np.asarray(ca.Function("g", [tp.nlp["x"], tp.nlp["p"]], [tp.nlp["g"]])(x0, solver.parameter_values)).ravel()
    violation = np.maximum(solver.lbg - g, g - solver.ubg).clip(min=0.0)
    worst = 0.0
    for layout in tp.layouts.values():
        for j, name in enumerate(layout.path_names):
            if name.startswith(rows):
                worst = max(worst, float(violation[layout.path_rows[:, j]].max()))
    return worst


def _roll_flipped(solution, phase_name, nodes):
    """``solution`` with the quaternions of ``nodes`` of one phase rolled 180° about body X (the same thrust
    pointing, the same roll row), as the pre-flight plans carried them."""
    phases = []
    for phase in solution.phases:
        if phase.name == phase_name:
            q = np.column_stack([np.asarray(phase.controls[c], float) for c in ("qx", "qy", "qz", "qw")])
            for k in nodes:
                q[k] = multiply(q[k], [1.0, 0.0, 0.0, 0.0])
            phase = replace(phase, controls=dict(phase.controls, **{c: q[:, i] for i, c in
                                                                   enumerate(("qx", "qy", "qz", "qw"))}))
        phases.append(phase)
    return replace(solution, phases=tuple(phases))


def test_the_ascent_warm_start_satisfies_the_attitude_and_acceleration_rows(boost_replan):
    engine, adapter, times = boost_replan
    mesh = adapter.solver.transcribed.mesh
    flipped = _roll_flipped(engine._good, "burn1", range(6, 10))
    old_way = _path_violation(adapter, shifted_guess(flipped, mesh, times, adapter._names()))
    shipped = adapter.warm_guess(flipped, times)
    print("path-row violation of the warm start: polynomial controls %.2e, shipped %.2e"
          % (old_way, _path_violation(adapter, shipped)))
    assert old_way > 3e-2
    assert _path_violation(adapter, shipped) < 0.1 * old_way
    # unflipped, the linear controls still beat the polynomials (their swing between nodes)
    assert (_path_violation(adapter, adapter.warm_guess(engine._good, times))
            < _path_violation(adapter, shifted_guess(engine._good, mesh, times, adapter._names())))
    for pg in shipped.phases.values():
        q = np.vstack([pg.controls[c] for c in ("qx", "qy", "qz", "qw")])
        np.testing.assert_allclose(np.linalg.norm(q, axis=0), 1.0, atol=1e-12)


def test_shifted_guess_rejects_an_unknown_control_interpolation(boost_replan):
    engine, adapter, times = boost_replan
    with pytest.raises(ValueError, match="controls must be"):
        shifted_guess(engine._good, adapter.solver.transcribed.mesh, times, adapter._names(), controls="cubic")


def _replan_a_second_later(engine, solve):
    """``engine.replan`` 1 s after its last state, with its adapter's ``solver.solve`` replaced by ``solve``."""
    solver = engine.problem.solver
    solver.solve = solve
    try:
        state = engine._last_measured
        later = replace(state, time=state.time + 1.0, sequence=state.sequence + 1)
        return engine.replan(later, wall_budget_s=10.0)
    finally:
        del solver.solve


def test_a_re_solve_out_of_time_at_the_switch_hands_the_cycle_to_the_recovery_instance(boost_replan):
    engine, adapter, _ = boost_replan
    solver = adapter.solver
    assert solver.recovery_options is not None and engine.config.recovery_switch_fraction is not None
    calls = []
    real_solve = solver.solve

    def solve(guess, **kw):
        calls.append(kw.get("recovery", False))
        if not kw.get("recovery", False):              # the ordinary instance "runs out of time" at the switch
            return replace(real_solve(guess, **dict(kw, max_iter=1)), status=SolveStatus.TIME_LIMIT)
        return real_solve(guess, **kw)

    snapshot = _replan_a_second_later(engine, solve)
    assert calls == [False, True]
    assert snapshot.status.name in ("OK", "INFEASIBLE_RELAXED")
    assert "recovery instance" in engine.current_plan.reason
    assert not engine._recovering


def _timed_out_replan(engine, tol, caps):
    """One re-plan 1 s after the last state in which both IPOPT instances "run out of time": the ordinary one
    after ``caps[0]`` iterations, the recovery one after ``caps[1]``; ``deadline_feasibility_tol`` = ``tol``
    (a function of the two stopped iterates' violations). Returns the snapshot and the two stopped solutions."""
    solver = engine.problem.solver
    real_solve, stopped, config = solver.solve, [], engine.config

    def solve(guess, **kw):
        cap = caps[1] if kw.get("recovery", False) else caps[0]
        stopped.append(replace(real_solve(guess, **dict(kw, max_iter=cap)), status=SolveStatus.TIME_LIMIT))
        if len(stopped) == 2:
            engine.config = replace(config, deadline_feasibility_tol=tol(*(s.max_violation for s in stopped)))
        return stopped[-1]

    try:
        snapshot = _replan_a_second_later(engine, solve)
    finally:
        engine.config = config
    assert len(stopped) == 2
    return snapshot, stopped


def test_a_timed_out_re_solve_flies_its_least_violating_iterate_within_the_deadline_tolerance(boost_replan):
    engine, _, _ = boost_replan
    # both iterates within the tolerance: the one with the smaller violation is flown, as NEAR_FEASIBLE
    snapshot, stopped = _timed_out_replan(engine, lambda a, b: 10.0 * max(a, b), caps=(4, 0))
    best = min(stopped, key=lambda s: s.max_violation)
    assert snapshot.status.name in ("OK", "INFEASIBLE_RELAXED")
    assert snapshot.solver_status == "NEAR_FEASIBLE"
    assert engine._good.nlp is best.nlp and engine._good.status is SolveStatus.NEAR_FEASIBLE
    assert "near-feasible iterate at the hard limit" in engine.current_plan.reason
    assert ("recovery instance" in engine.current_plan.reason) == (best is stopped[1])
    record = engine.records[-1]
    assert not record.deadline_missed and record.solver_status == "NEAR_FEASIBLE"
    assert not engine._recovering
    print("stopped iterates' violations %.2e (ordinary, 4 it) / %.2e (recovery, 0 it)"
          % tuple(s.max_violation for s in stopped))


def test_a_timed_out_re_solve_beyond_the_deadline_tolerance_falls_back_to_the_previous_plan(boost_replan):
    engine, _, _ = boost_replan
    previous = engine.current_plan.snapshot.plan_id
    snapshot, stopped = _timed_out_replan(engine, lambda a, b: 0.5 * min(a, b), caps=(1, 0))
    assert snapshot.status.name == "FALLBACK_PREVIOUS_PLAN" and snapshot.plan_id == previous
    assert engine.records[-1].deadline_missed and engine._recovering
    # no tolerance at all (the default): the same
    engine._recovering = False
    snapshot, _ = _timed_out_replan(engine, lambda a, b: None, caps=(1, 0))
    assert snapshot.status.name == "FALLBACK_PREVIOUS_PLAN"
