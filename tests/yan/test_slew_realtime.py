"""NPSAT1 slew, real-time re-solves on the segmented NLP (Yan 2006 Sec. 3.3.4.5; docs/yan.md §2).

Correctness only (no timings): the cold multi-start converges from nothing to the optimum basin at the
benchmark start, warm re-solves at Yan's 5.75 s spacing converge and stay within 0.2 % of a cold solve at
the same start time, the sweep bookkeeping judges each kind against the others only, and the branch pool
leaves a long branch and matches a cold multi-start over a window of the bench's grid (a single warm chain
does not), using only earlier start times.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ps_guidance.problems.yan import npsat1_slew as slew
from ps_guidance.solve import SolveStatus, pack_guess
from ps_guidance.yan.slew_study import (BranchPool, RealTimeSlew, SweepRecord, SweepResult,
                                        flown_polish_adaptive_options, flown_polish_retry_options, orbit_start_times,
                                        slew_time)

BENCHMARK_START = 1085.73      # the 32-point free-t0 optimum's start time (docs/yan.md §2)
# The bench's grid (bench_yan.py slew --starts 200): 200 start times over one orbit, 28.76 s apart.
ORBIT_STARTS = orbit_start_times(200, first=BENCHMARK_START)


@pytest.fixture(scope="module")
def realtime():
    return RealTimeSlew()


@pytest.fixture(scope="module")
def cold_at_optimum(realtime):
    return realtime.cold(BENCHMARK_START, budget_s=None)


def test_cold_multistart_reaches_the_optimum_basin(cold_at_optimum):
    solution, info = cold_at_optimum
    assert solution is not None and solution.success
    # Segmented-mesh optimum 232.8 s; the local minima seen at this start are >= 290 s (Yan: 293.7 s).
    assert slew_time(solution) == pytest.approx(232.8, rel=0.005)
    assert len(info["starts"]) == 3 and info["iterations"] > 0
    dipoles = np.array([solution.phase().controls[n] for n in slew.CONTROL_NAMES])
    assert np.max(np.abs(dipoles)) <= slew.MAX_DIPOLE + 1e-9        # no bound relaxation: |m_i| <= 30 exactly
    assert solution.max_defect < 1e-5


def test_free_final_scalar_part_still_reaches_the_target_attitude(cold_at_optimum):
    solution, _ = cold_at_optimum
    final = solution.phase().final()
    # q1..q3 are fixed at (0, 0, 1); q4 is left free (|q| is preserved) and must come out ~0.
    assert abs(final["q4"]) < 5e-3
    assert final["q3"] == pytest.approx(1.0)


def test_warm_steps_track_a_cold_reference(realtime, cold_at_optimum):
    previous, _ = cold_at_optimum
    for step in range(1, 4):
        t0 = BENCHMARK_START + 5.75 * step
        warm = realtime.warm(t0, previous)
        assert warm.success and warm.warm_started
        assert warm.phase().t0 == pytest.approx(t0)
        previous = warm
    reference, _ = realtime.cold(t0, budget_s=None)
    assert reference is not None
    assert slew_time(previous) <= slew_time(reference) * 1.002


def test_translated_plan_keeps_duration_and_duals(realtime, cold_at_optimum):
    solution, _ = cold_at_optimum
    moved = realtime.translated(solution, BENCHMARK_START + 100.0)
    layout = realtime.transcribed.layouts["slew"]
    scale = layout.time_scale
    assert moved.nlp.x[layout.t0_index] * scale == pytest.approx(BENCHMARK_START + 100.0)
    assert (moved.nlp.x[layout.tf_index] - moved.nlp.x[layout.t0_index]) * scale == pytest.approx(slew_time(solution))
    assert moved.nlp.lam_g is solution.nlp.lam_g


def test_guess_keeps_its_slew_time_at_a_late_start(realtime):
    # A Guess is clipped to the solver's current window (set_start), so the cold multi-start's slew-time
    # guesses reach IPOPT (before the core fix, tf was clipped to the build-time 2298.4 s at every
    # t0 > ~1700 s and the three guesses were one).
    layout = realtime.transcribed.layouts["slew"]
    solver = realtime.solver
    for duration in (240.0, 600.0):
        realtime.set_start(6000.0)
        x0, _, _ = pack_guess(realtime.transcribed, slew.linear_guess(realtime.mesh, 6000.0, duration),
                              bounds=(solver.lbx, solver.ubx))
        assert x0[layout.t0_index] * layout.time_scale == pytest.approx(6000.0)
        assert x0[layout.tf_index] * layout.time_scale == pytest.approx(6000.0 + duration)


def test_sweep_classification_uses_only_the_other_kinds():
    starts = np.array([0.0, 10.0])
    sweep = SweepResult(starts)
    sweep.records += [SweepRecord(0.0, "warm-forward", 300.0, True, 10, 0.1, 0.1, "SOLVED"),
                      SweepRecord(0.0, "cold", 250.0, True, 100, 1.0, 1.0, "ACCEPTABLE"),
                      SweepRecord(10.0, "warm-forward", 260.0, True, 10, 0.1, 0.1, "SOLVED"),
                      SweepRecord(10.0, "cold", math.nan, False, 100, 1.0, 1.0, "TIME_LIMIT")]
    forward = sweep.classify("warm-forward")
    assert forward["feasible_only"] == 1                   # 300 s against the cold 250 s
    assert forward["optimal"] == 1 and forward["no_reference"] == 1
    cold = sweep.classify("cold")
    assert cold["optimal"] == 1 and cold["failed"] == 1 and cold["shorter_than_reference"] == 1
    # the extra column: against the best of all kinds, the kind itself included
    assert forward["envelope_fraction"] == 0.5 and cold["envelope_fraction"] == 0.5
    # the solver's own test (Yan's "optimal"): tolerance met, on whatever branch
    assert forward["solved_fraction"] == 1.0 and cold["solved_fraction"] == 0.0


def test_branch_pool_merges_duplicates_and_flies_the_shortest(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    pool = BranchPool(realtime, explore_budget_s=1.5)
    pool.add(seed)
    pool.add(realtime.translated(seed, BENCHMARK_START))      # the same branch again: merged
    assert len(pool.plans) == 1
    t0 = BENCHMARK_START + 5.75
    plan, info = pool.step(t0)                                 # one warm re-solve, two polishes, one exploration
    assert plan is not None and plan.phase().t0 == pytest.approx(t0)
    assert len(info["branch_wall_s"]) == 1 and info["total_wall_s"] >= info["branch_wall_s"][0]
    planned = info["planned"]                                  # the pool's choice, before the tolerance polish
    assert planned is pool.plans[0]
    assert slew_time(planned) == min(slew_time(p) for p in pool.plans)
    assert plan is planned or info["flown_polish"]["polished"]
    assert slew_time(plan) <= slew_time(seed) * 1.01           # T(t0) is flat near the optimum


def test_branch_pool_uses_only_earlier_start_times(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    pool = BranchPool(realtime, polishers=(), explore_per_step=0)
    pool.add(seed)
    later = BENCHMARK_START + 28.76
    plan, info = pool.step(later)
    assert plan is not None and info["source"] == "track"
    assert [t for t, _ in pool.library] == [later]
    assert pool._library_seed(later, 0.0) is None               # a plan of the same start never seeds itself
    with pytest.raises(ValueError):
        pool.step(BENCHMARK_START)                               # no going back in time


def test_branch_pool_leaves_a_long_branch_and_matches_a_cold_multistart(realtime):
    """12 start times of the bench's grid, t0 = 6147–6463 s. The pool starts from the plan of an *earlier*
    start (4306.5 s, the branch that is best there) re-solved at 6147 s: that branch is > 20 % longer here.
    Reference: the cold multi-start at each start time (computed here). The pool must be within 0.2 % of
    it everywhere; a single warm chain from the same plan is not (it stays on its branch, and drifts among
    near-duplicate minima), so this test can fail."""
    window = ORBIT_STARTS[176:188]
    earlier, _ = realtime.cold(ORBIT_STARTS[112], budget_s=None)
    seed = realtime.warm(window[0], earlier)
    reference = []
    for t0 in window:
        solution, _ = realtime.cold(t0, budget_s=None)
        reference.append(slew_time(solution) if solution is not None else math.nan)
    assert seed.success and slew_time(seed) > 1.2 * reference[0]

    chain, previous = [], seed
    for t0 in window:
        solution = realtime.warm(t0, previous)
        chain.append(slew_time(solution))
        previous = solution if solution.success else previous
    pool = BranchPool(realtime)
    pool.add(seed)
    flown = []
    for t0 in window:
        plan, _ = pool.step(t0)
        assert plan is not None and plan.phase().t0 == pytest.approx(t0)
        flown.append(slew_time(plan))

    judged = [i for i, r in enumerate(reference) if math.isfinite(r)]
    assert len(judged) >= 10
    misses = [(round(window[i], 1), round(flown[i], 2), round(reference[i], 2)) for i in judged
              if not flown[i] <= reference[i] * 1.002]
    assert not misses
    chain_misses = sum(not chain[i] <= reference[i] * 1.002 for i in judged)
    assert chain_misses >= len(judged) // 2


def test_branch_pool_chain_lineage_is_the_plain_warm_chain(realtime, cold_at_optimum):
    """``chain=True``: the pool keeps the plain warm chain as a lineage of its own (never merged away), so
    it never flies a longer plan than the single warm chain from the same seed."""
    seed, _ = cold_at_optimum
    pool = BranchPool(realtime, polishers=(), explore_per_step=0, chain=True)
    pool.add(seed)
    previous = seed
    for t0 in ORBIT_STARTS[1:5]:
        plan, info = pool.step(t0)
        chained = realtime.warm(t0, previous)
        if chained.success:
            previous = chained
        assert slew_time(pool.chain_plan) == pytest.approx(slew_time(previous), rel=1e-9)
        if chained.success:
            assert slew_time(info["planned"]) <= slew_time(chained) + 1e-9
            # the flown plan may be its tolerance polish: never longer than the planned one beyond the slack
            assert slew_time(plan) <= slew_time(info["planned"]) * (1 + pool.polish_flown_slack) + 1e-9


# ---- the tolerance polish of the flown plan (BranchPool(polish_flown=True)) ------------------------------
# The first step of the bench's grid after t0*, tracked from the cold plan at t0*: the warm re-solve ends at
# IPOPT's acceptable level (233.281 s; measured), so the pool's plan is not a KKT point before the polish.
POLISH_START = ORBIT_STARTS[1]


def test_flown_plan_polish_turns_an_acceptable_plan_into_a_kkt_point(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    pool = BranchPool(realtime, polishers=(), explore_per_step=0)        # only the leader's re-solve
    pool.add(seed)
    plan, info = pool.step(POLISH_START)
    planned, polish = info["planned"], info["flown_polish"]
    assert planned.status is SolveStatus.ACCEPTABLE                    # the case the polish is for
    assert polish["attempted"] and polish["polished"] and polish["status"] == "SOLVED"
    assert plan is not planned and plan.status is SolveStatus.SOLVED
    assert plan.phase().t0 == pytest.approx(POLISH_START)
    # it stays at the point: same slew time within a rounding amount, constraints still met
    assert slew_time(plan) == pytest.approx(slew_time(planned), rel=1e-5)
    assert plan.max_violation < 1e-6
    assert 0 < polish["iterations"] <= pool.polish_flown_max_iter
    assert [s[0] for s in info["solves"]] == ["track", "flown polish"]
    # the first attempt was enough: the second is not run
    assert polish["attempt"] == 1 and len(polish["attempts"]) == 1 and polish["return_status"] == "Solve_Succeeded"
    # by default the pool keeps searching from the unpolished plan (its history is the one without the polish)
    assert pool.plans[0] is planned and pool.library[-1][1] is planned


def test_flown_plan_polish_feeds_back_when_asked(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    pool = BranchPool(realtime, polishers=(), explore_per_step=0, polish_feeds_back=True)
    pool.add(seed)
    plan, info = pool.step(POLISH_START)
    assert info["flown_polish"]["polished"]
    assert pool.plans[0] is plan and pool.library[-1][1] is plan and pool.last_flown is plan
    assert info["source"] == "track"


def test_failed_flown_plan_polish_falls_back_to_the_unpolished_plan(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    # caps of 0 iterations on all three attempts: each stops before its first step (MAX_ITER), so none converges
    pool = BranchPool(realtime, polishers=(), explore_per_step=0, polish_flown_max_iter=0,
                      polish_flown_retry_max_iter=0, polish_flown_adaptive_max_iter=0)
    pool.add(seed)
    plan, info = pool.step(POLISH_START)
    polish = info["flown_polish"]
    assert polish["attempted"] and not polish["polished"] and polish["status"] == "MAX_ITER"
    assert polish["attempt"] is None and [a["status"] for a in polish["attempts"]] == ["MAX_ITER"] * 3
    # IPOPT's own string is kept: the per-solve cap is the solver's iteration callback, so IPOPT reports a
    # user stop and the status maps it to MAX_ITER
    assert polish["return_status"] == "User_Requested_Stop"
    assert not any(a["accepted"] for a in polish["attempts"])
    assert plan is info["planned"] and plan.status is SolveStatus.ACCEPTABLE
    assert math.isnan(polish["slew_change_s"])


def test_second_polish_attempt_recovers_a_failed_first_attempt(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    # a cap of 1 iteration forces the first attempt to fail (it needs more, measured); the retry, from the
    # same unpolished plan with its own settings and cap, must end SOLVED and is the plan flown
    pool = BranchPool(realtime, polishers=(), explore_per_step=0, polish_flown_max_iter=1)
    pool.add(seed)
    plan, info = pool.step(POLISH_START)
    planned, polish = info["planned"], info["flown_polish"]
    assert planned.status is SolveStatus.ACCEPTABLE
    first, second = polish["attempts"]
    assert first["status"] == "MAX_ITER" and first["return_status"] == "User_Requested_Stop"
    assert first["iterations"] == 1 and not first["accepted"]
    assert second["accepted"] and second["status"] == "SOLVED" and second["return_status"] == "Solve_Succeeded"
    assert polish["polished"] and polish["attempt"] == 2 and polish["status"] == "SOLVED"
    assert 0 < second["iterations"] <= pool.polish_flown_retry_max_iter
    assert polish["iterations"] == first["iterations"] + second["iterations"]
    assert plan is not planned and plan.status is SolveStatus.SOLVED and plan.max_violation < 1e-6
    assert slew_time(plan) <= slew_time(planned) * (1 + pool.polish_flown_slack)
    # the history is still the unpolished plan's
    assert pool.plans[0] is planned and pool.library[-1][1] is planned
    # without the later attempts the same forced failure is flown unpolished
    off = BranchPool(realtime, polishers=(), explore_per_step=0, polish_flown_max_iter=1, polish_flown_retry=False,
                     polish_flown_adaptive=False)
    off.add(seed)
    plan_off, info_off = off.step(POLISH_START)
    assert off.flown_retry_polisher is None and len(info_off["flown_polish"]["attempts"]) == 1
    assert plan_off is info_off["planned"] and not info_off["flown_polish"]["polished"]


def test_third_polish_attempt_with_the_adaptive_barrier_recovers_two_failed_attempts(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    # caps of 1 iteration force the first two attempts to fail; the third (adaptive barrier update) starts
    # from the same unpolished plan, must end SOLVED within the slack, and is the plan flown
    pool = BranchPool(realtime, polishers=(), explore_per_step=0, polish_flown_max_iter=1,
                      polish_flown_retry_max_iter=1)
    pool.add(seed)
    plan, info = pool.step(POLISH_START)
    planned, polish = info["planned"], info["flown_polish"]
    first, second, third = polish["attempts"]
    assert [first["iterations"], second["iterations"]] == [1, 1] and not (first["accepted"] or second["accepted"])
    assert third["accepted"] and third["return_status"] == "Solve_Succeeded"
    assert polish["polished"] and polish["attempt"] == 3
    assert 0 < third["iterations"] <= pool.polish_flown_adaptive_max_iter
    assert plan.status is SolveStatus.SOLVED and slew_time(plan) <= slew_time(planned) * (1 + pool.polish_flown_slack)
    assert pool.plans[0] is planned
    # its options are the retry's with the adaptive update, and it is off when asked
    options = flown_polish_adaptive_options()
    assert options.ipopt["mu_strategy"] == "adaptive" and options.ipopt["acceptable_iter"] == 0
    assert (options.mu_init, options.push) == (flown_polish_retry_options().mu_init, flown_polish_retry_options().push)
    off = BranchPool(realtime, polishers=(), explore_per_step=0, polish_flown_max_iter=1,
                     polish_flown_retry_max_iter=1, polish_flown_adaptive=False)
    off.add(seed)
    plan_off, info_off = off.step(POLISH_START)
    assert off.flown_adaptive_polisher is None and len(info_off["flown_polish"]["attempts"]) == 2
    assert plan_off is info_off["planned"]


def test_flown_plan_polish_is_skipped_without_the_option_or_when_already_solved(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    off = BranchPool(realtime, polishers=(), explore_per_step=0, polish_flown=False)
    off.add(seed)
    plan, info = off.step(POLISH_START)
    assert off.flown_polisher is None and plan is info["planned"] and not info["flown_polish"]["attempted"]
    assert plan.status is SolveStatus.ACCEPTABLE
    on = BranchPool(realtime, polishers=(), explore_per_step=0)
    solved, record = on._polish_to_tolerance(BENCHMARK_START, seed)      # the cold plan ended SOLVED
    assert seed.status is SolveStatus.SOLVED and solved is seed and not record["attempted"]


def test_sweep_reports_kkt_before_and_after_the_flown_plan_polish():
    def attempt(status, return_status, cpu):
        return {"status": status, "return_status": return_status, "iterations": 10, "cpu_s": cpu,
                "accepted": status == "SOLVED"}

    def step(start, planned, flown, attempted, polished, status, cpu, attempts=()):
        return {"start_s": start, "cpu_s": 1.0, "planned_status": planned, "planned_slew_time_s": 250.0,
                "flown_status": flown, "polish_attempted": attempted, "polished": polished, "polish_status": status,
                "polish_iterations": 10 * len(attempts), "polish_cpu_s": cpu,
                "polish_slew_change_s": -0.025 if polished else math.nan,
                "polish_return_status": attempts[-1]["return_status"] if attempts else None,
                "polish_attempt": next((k + 1 for k, a in enumerate(attempts) if a["accepted"]), None),
                "polish_attempts": list(attempts)}
    sweep = SweepResult(np.array([0.0, 10.0, 20.0, 30.0, 40.0]))
    sweep.pool_steps += [step(0.0, "SOLVED", "SOLVED", False, False, None, 0.0),
                         step(10.0, "ACCEPTABLE", "SOLVED", True, True, "SOLVED", 0.2,
                              [attempt("SOLVED", "Solve_Succeeded", 0.2)]),
                         step(20.0, "ACCEPTABLE", "ACCEPTABLE", True, False, "MAX_ITER", 0.4,
                              [attempt("FAILED", "Error_In_Step_Computation", 0.1),
                               attempt("MAX_ITER", "Maximum_Iterations_Exceeded", 0.3)]),
                         step(30.0, "NONE", "NONE", False, False, None, 0.0),
                         step(40.0, "ACCEPTABLE", "SOLVED", True, True, "SOLVED", 0.5,
                              [attempt("MAX_ITER", "Maximum_Iterations_Exceeded", 0.2),
                               attempt("SOLVED", "Solve_Succeeded", 0.3)])]
    figures = sweep.summary()["flown_polish"]
    assert figures["kkt_before_fraction"] == 0.2 and figures["kkt_after_fraction"] == 0.6
    assert (figures["attempted"], figures["polished"], figures["failed"]) == (3, 2, 1)
    assert figures["failed_statuses"] == {"MAX_ITER (Maximum_Iterations_Exceeded)": 1}
    first, second = figures["by_attempt"][1], figures["by_attempt"][2]
    assert (first["ran"], first["accepted"], second["ran"], second["accepted"]) == (3, 1, 2, 1)
    assert first["failed_statuses"] == {"FAILED (Error_In_Step_Computation)": 1, "MAX_ITER (Maximum_Iterations_Exceeded)": 1}
    assert second["failed_statuses"] == {"MAX_ITER (Maximum_Iterations_Exceeded)": 1}
    assert second["cpu_median_s"] == pytest.approx(0.3) and first["cpu_max_s"] == pytest.approx(0.2)
    assert figures["polish_cpu_median_s"] == pytest.approx(0.4)
    assert figures["cpu_share"] == pytest.approx(1.1 / 5.0)
    assert figures["slew_change_max_rel"] == pytest.approx(1e-4)
    assert SweepResult(np.array([0.0])).flown_polish_summary() is None
