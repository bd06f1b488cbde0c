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
from ps_guidance.solve import pack_guess
from ps_guidance.yan.slew_study import (BranchPool, RealTimeSlew, SweepRecord, SweepResult, orbit_start_times,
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
    assert plan is pool.plans[0]
    assert slew_time(plan) == min(slew_time(p) for p in pool.plans)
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
            assert slew_time(plan) <= slew_time(chained) + 1e-9
