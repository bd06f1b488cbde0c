"""The real-time bench's timing options (bench/bench_realtime.py): clock, untimed and the budget scale."""
from __future__ import annotations

import importlib.util
from dataclasses import replace
from pathlib import Path

import pytest

from ps_guidance.flight import case_named

BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_realtime.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_realtime", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_budget_scale_multiplies_the_budget_and_keeps_the_latency(bench):
    case = case_named("ours-IV-coast")
    scaled = bench.with_clock(case, "thread_cpu", 3.7)
    assert scaled.wall_budget_s == pytest.approx(3.7 * case.wall_budget_s)
    assert scaled.engine.latency_s == case.engine.latency_s            # the flown timeline is unchanged
    assert scaled.engine.deadline_clock == "thread_cpu"
    assert bench.with_clock(case, "wall").wall_budget_s == case.wall_budget_s
    assert bench.with_clock(case, "untimed", 3.7).wall_budget_s is None
    with pytest.raises(ValueError, match="budget_scale must be positive"):
        bench.with_clock(case, "wall", 0.0)


def test_emulated_timing_targets_are_judged_on_scaled_times_and_say_so(bench):
    class Report:                     # the fields targets() reads
        altitude_error_m = speed_error_m_s = inclination_error_deg = 0.0
        eccentricity = 0.0
        final_mass_fraction = 0.0435
        max_q_pa = 15_000.0
        replan_cpu_median_s, replan_cpu_p99_s = 0.15, 0.6
        replan_wall_median_s = replan_wall_p99_s = 9.9
        deadline_misses = 0

    measured = bench.targets(Report, 0.0435, "thread_cpu")
    assert not measured["median <= 50 ms"] and not measured["p99 <= 200 ms"]
    emulated = bench.targets(Report, 0.0435, "thread_cpu", budget_scale=3.7)
    assert emulated["median <= 50 ms (times / 3.7, emulated)"]      # 0.15 / 3.7 = 41 ms
    assert emulated["p99 <= 200 ms (times / 3.7, emulated)"]        # 0.6 / 3.7 = 162 ms


def test_the_paired_variants_change_only_what_they_name(bench):
    """``--hessian-shift on`` sets session 22's attitude Hessian shift; ``--refinement off`` adds
    min_refinement_steps 0 to the warm IPOPT options; the shipped variant of each pair is the case itself."""
    from ps_guidance.flight.cases import ATTITUDE_HESSIAN_SHIFT
    case = case_named("ours-IV-coast-dispersed", 3)
    assert bench.VARIANTS["exact Hessian"](case) is case
    assert bench.VARIANTS["one refinement step"](case) is case
    shifted = bench.VARIANTS["attitude Hessian shift"](case)
    assert shifted.guidance.attitude_hessian_shift == ATTITUDE_HESSIAN_SHIFT and not case.guidance.attitude_hessian_shift
    assert replace(shifted.guidance, attitude_hessian_shift=()) == case.guidance
    plain = bench.VARIANTS["no minimum refinement"](case)
    assert dict(plain.guidance.warm_ipopt) == {**dict(case.guidance.warm_ipopt), "min_refinement_steps": 0}
    assert replace(plain.guidance, warm_ipopt=case.guidance.warm_ipopt) == case.guidance
    direction = bench.VARIANTS["thrust-direction attitude"](case)
    assert direction.guidance.attitude == "thrust-direction" and case.guidance.attitude == "quaternion"
    assert replace(direction.guidance, attitude="quaternion") == case.guidance
    assert bench.VARIANTS["quaternion attitude"](case) is case
    single_phase = case_named("ours-IV")
    with pytest.raises(ValueError, match="burn-coast-burn"):
        bench.VARIANTS["attitude Hessian shift"](single_phase)
    with pytest.raises(ValueError, match="burn-coast-burn"):
        bench.VARIANTS["thrust-direction attitude"](single_phase)
