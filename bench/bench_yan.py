"""Bench of the Yan (2006) scenarios (docs/yan.md). Prints medians, ratios and the machine load.

    OPENBLAS_NUM_THREADS=1 python bench/bench_yan.py [pendulum] [slew] [law] [--starts 200] [--cold-every 20]
        [--backward]

* pendulum: Table 2.3 node sweep 16/24/32 — outer warm/cold re-solve and inner QP (DAQP and our active set)
  medians from the nominal closed loop, beside Yan's column; targets outer warm ≤ 20 ms, inner ≤ 2 ms (32).
* slew: free-t0 optimum; ``--starts`` start times over one orbit, warm chain forward (and backward with
  ``--backward``), cold from the default guess at every ``--cold-every``-th start; targets warm ≤ 150 ms
  median, cold ≤ 3 s, ≥ 99 % optimal.
* law: PS control law vs Riccati (30 points), speed ratio.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace

import numpy as np

YAN_TABLE_2_3 = {16: (0.115, 0.011), 24: (0.241, 0.016), 32: (0.425, 0.031)}   # outer, inner (s)
YAN_TABLE_2_1 = {"inner": (0.0348, 0.172), "outer": (0.4366, 1.016)}          # warm, cold (s)


def load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def bench_pendulum() -> dict:
    from ps_guidance.yan.pendulum_flight import PENDULUM_CASES, fly_pendulum
    rows = {}
    print(f"pendulum (load {load()}): Table 2.3 node sweep, nominal closed loop, 20 outer / 200 inner updates")
    print(f"{'points':>6} {'outer warm med ms':>18} {'outer cold ms':>14} {'inner DAQP med ms':>18} "
          f"{'inner active-set med ms':>24} {'Yan outer s':>12} {'Yan inner s':>12}")
    for points in (16, 24, 32):
        base = replace(PENDULUM_CASES["nominal"], points=points)
        daqp = fly_pendulum(replace(base, inner_solver="daqp")).figures
        active = fly_pendulum(replace(base, inner_solver="active_set")).figures
        rows[points] = {"outer_warm_median_s": daqp["outer_warm_solve_median_s"], "outer_cold_s": daqp["outer_cold_solve_s"],
                        "inner_daqp_median_s": daqp["inner_solve_median_s"],
                        "inner_active_set_median_s": active["inner_solve_median_s"],
                        "yan_outer_s": YAN_TABLE_2_3[points][0], "yan_inner_s": YAN_TABLE_2_3[points][1]}
        r = rows[points]
        print(f"{points:>6} {1e3 * r['outer_warm_median_s']:>18.2f} {1e3 * r['outer_cold_s']:>14.2f} "
              f"{1e3 * r['inner_daqp_median_s']:>18.3f} {1e3 * r['inner_active_set_median_s']:>24.3f} "
              f"{r['yan_outer_s']:>12.3f} {r['yan_inner_s']:>12.3f}")
    r = rows[32]
    print(f"  targets (32 points): outer warm {1e3 * r['outer_warm_median_s']:.2f} ms <= 20 ms: "
          f"{r['outer_warm_median_s'] <= 0.020}; inner {1e3 * min(r['inner_daqp_median_s'], r['inner_active_set_median_s']):.3f} ms"
          f" <= 2 ms: {min(r['inner_daqp_median_s'], r['inner_active_set_median_s']) <= 0.002}")
    print(f"  Yan Table 2.1 (warm/cold): outer {YAN_TABLE_2_1['outer']}, inner {YAN_TABLE_2_1['inner']}")
    return rows


def bench_slew(starts: int, cold_every: int, backward: bool) -> dict:
    from ps_guidance.problems.yan import npsat1_slew as slew
    from ps_guidance.yan.slew_study import SlewStudy, orbit_start_times
    study = SlewStudy(32)
    _, optimum = study.optimum()
    print(f"slew (load {load()}): optimum {optimum['slew_time_s']:.2f} s at t0 {optimum['start_s']:.1f} s "
          f"(Yan 232.7 s at 1098.4 s), cold free-t0 solve {optimum['solve_time_s']:.2f} s, "
          f"{optimum['iterations']} it; switching agreement {optimum['switching_sign_agreement_saturated']}")
    times = orbit_start_times(starts, first=optimum["start_s"])
    started = time.time()
    sweep = study.sweep(times, cold=False, backward=backward)
    cold_times = times[::cold_every]
    for t0 in cold_times[1:]:
        c = time.process_time()
        solution = study.solve_at(t0, None, warm=False)
        from ps_guidance.yan.slew_study import SweepRecord
        sweep.records.append(SweepRecord(float(t0), "cold", float(solution.objective), solution.success,
                                         solution.iterations, solution.solve_time_s, time.process_time() - c))
    summary = sweep.summary()
    summary["wall_s"] = time.time() - started
    summary["local_minima"] = study.local_minima(slew.START_GUESS, guesses=5)
    print(json.dumps(summary, indent=1))
    warm = summary["warm-forward"]
    print(f"  targets: warm median {warm['solve_time_median_s']:.3f} s <= 0.150: {warm['solve_time_median_s'] <= 0.15}; "
          f"optimal fraction {warm['optimal_fraction']:.3f} >= 0.99: {warm['optimal_fraction'] >= 0.99}")
    if "cold" in summary:
        print(f"  cold median {summary['cold']['solve_time_median_s']:.2f} s <= 3 s: {summary['cold']['solve_time_median_s'] <= 3}")
    return {"optimum": optimum, "sweep": summary}


def bench_law() -> dict:
    from ps_guidance.yan.stabilization import compare_laws
    result = compare_laws(1, 30, repeats=5)
    print(f"law (load {load()}): PS law {1e3 * result['ps_law_cpu_median_s']:.1f} ms, Riccati gain "
          f"{1e3 * result['riccati_gain_cpu_median_s']:.1f} ms (x{result['speed_ratio_riccati_gain_over_ps']:.1f}), "
          f"Riccati route {1e3 * result['riccati_route_cpu_median_s']:.1f} ms "
          f"(x{result['speed_ratio_riccati_route_over_ps']:.1f}); Yan 0.3 s vs 4 s (x13); max gain difference "
          f"{100 * result['max_relative_gain_difference']:.2f} %")
    return result


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("parts", nargs="*", default=["pendulum", "law", "slew"])
    parser.add_argument("--starts", type=int, default=200)
    parser.add_argument("--cold-every", type=int, default=20)
    parser.add_argument("--backward", action="store_true")
    parser.add_argument("--json", metavar="FILE", default=None)
    args = parser.parse_args()
    out = {"load_start": load()}
    if "pendulum" in args.parts:
        out["pendulum"] = bench_pendulum()
    if "law" in args.parts:
        out["law"] = bench_law()
    if "slew" in args.parts:
        out["slew"] = bench_slew(args.starts, args.cold_every, args.backward)
    out["load_end"] = load()
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(out, handle, indent=1, default=float)


if __name__ == "__main__":
    main()
