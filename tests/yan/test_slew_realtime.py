"""NPSAT1 slew, real-time re-solves on the segmented NLP (Yan 2006 Sec. 3.3.4.5; docs/yan.md §2).

Correctness only (no timings): the cold multi-start converges from nothing to the optimum basin at the
benchmark start, warm re-solves at Yan's 5.75 s spacing converge and stay within 0.2 % of a cold solve at
the same start time, and the sweep bookkeeping judges each kind against the others only.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ps_guidance.problems.yan import npsat1_slew as slew
from ps_guidance.yan.slew_study import BranchPool, RealTimeSlew, SweepRecord, SweepResult, slew_time

BENCHMARK_START = 1085.73      # the 32-point free-t0 optimum's start time (docs/yan.md §2)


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


def test_sweep_classification_uses_only_the_other_kinds():
    starts = np.array([0.0, 10.0])
    sweep = SweepResult(starts)
    sweep.records += [SweepRecord(0.0, "warm-forward", 300.0, True, 10, 0.1, 0.1),
                      SweepRecord(0.0, "cold", 250.0, True, 100, 1.0, 1.0),
                      SweepRecord(10.0, "warm-forward", 260.0, True, 10, 0.1, 0.1),
                      SweepRecord(10.0, "cold", math.nan, False, 100, 1.0, 1.0)]
    forward = sweep.classify("warm-forward")
    assert forward["feasible_only"] == 1                   # 300 s against the cold 250 s
    assert forward["optimal"] == 1 and forward["no_reference"] == 1
    cold = sweep.classify("cold")
    assert cold["optimal"] == 1 and cold["failed"] == 1 and cold["shorter_than_reference"] == 1


def test_branch_pool_merges_duplicates_and_flies_the_shortest(realtime, cold_at_optimum):
    seed, _ = cold_at_optimum
    pool = BranchPool(realtime, explore_every=1, explore_budget_s=1.5, seed=3)
    pool.add(seed)
    pool.add(realtime.translated(seed, BENCHMARK_START))      # the same branch again: merged
    assert len(pool.plans) == 1
    t0 = BENCHMARK_START + 5.75
    plan, info = pool.step(t0)                                 # one warm re-solve plus one exploration
    assert plan is not None and plan.phase().t0 == pytest.approx(t0)
    assert len(info["branch_wall_s"]) == 1 and info["total_wall_s"] >= info["branch_wall_s"][0]
    assert plan is pool.plans[0]
    assert slew_time(plan) == min(slew_time(p) for p in pool.plans)
    assert slew_time(plan) <= slew_time(seed) * 1.01           # T(t0) is flat near the optimum
