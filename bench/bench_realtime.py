"""Real-time guidance bench: per-cycle re-solve times of the 3-D ascent in closed-loop flight, Rea's Cases
I-IV next to ours, and a dispersed sweep.

    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py cases            # rea-I..IV, ours-III, ours-IV
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py dispersed --runs 20
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py period --periods 1 0.5 0.25

Prints for every flight the thesis-format figures, max q / acceleration between nodes, solve-time median
and p99 (wall and CPU), deadline misses (re-solves whose wall time exceeded the budget = the compensated
latency), and the machine load (the machine is shared: wall time can exceed CPU time).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from ps_guidance.flight import case_named, fly, format_table, report_of  # noqa: E402
from ps_guidance.flight.reference import basin_optimum, converged_optimum, long_coast_optimum  # noqa: E402


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} / {five:.2f} / {fifteen:.2f} on {os.cpu_count()} CPUs"


def targets(report, reference) -> dict:
    """The issue's targets; ``reference`` = the mass yardstick (see :func:`yardsticks`)."""
    return {
        "|dh| < 100 m": abs(report.altitude_error_m) < 100.0,
        "|dv| < 0.5 m/s": abs(report.speed_error_m_s) < 0.5,
        "e < 1e-4": report.eccentricity < 1e-4,
        "|di| < 0.001 deg": abs(report.inclination_error_deg) < 1e-3,
        "mass within 0.5 % of optimum": abs(report.final_mass_fraction / reference - 1.0) < 5e-3,
        "max q <= 1.01 q_max": report.max_q_pa <= 1.01 * 15_000.0,
        "p99 <= 200 ms": report.replan_wall_p99_s <= 0.2,
        "median <= 50 ms": report.replan_wall_median_s <= 0.05,
        "no deadline misses": report.deadline_misses == 0,
    }


def yardsticks(aero: str, report) -> dict:
    """Mass against the open-loop optimum of the basin flown (the yardstick of the targets) and against the
    best optimum known (short- and long-coast basins; flight/reference.py)."""
    basin = basin_optimum(aero, report.final_time_s)
    best = max(converged_optimum(aero), long_coast_optimum(aero), key=lambda o: o.mass_fraction)
    return {"basin": basin.basin, "basin_optimum": basin.mass_fraction, "basin_tf_s": basin.final_time_s,
            "vs_basin_pct": 100 * (report.final_mass_fraction / basin.mass_fraction - 1),
            "best_optimum": best.mass_fraction, "best_tf_s": best.final_time_s,
            "vs_best_pct": 100 * (report.final_mass_fraction / best.mass_fraction - 1)}


def run_cases(names, with_reference=True):
    out = []
    for name in names:
        print(f"# {name} ({load()})", flush=True)
        report = report_of(fly(case_named(name), progress=True))
        marks = yardsticks(case_named(name).truth_aero, report) if with_reference else None
        reference = marks["basin_optimum"] if marks else None
        print(format_table(report, reference), flush=True)
        if marks is not None and name.startswith("ours"):
            print("mass yardsticks:", json.dumps(marks), flush=True)
            print("targets:", targets(report, reference), flush=True)
        print(json.dumps(report.to_json()), flush=True)
        out.append(report)
    return out


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("what", choices=("cases", "dispersed", "period"))
    parser.add_argument("--cases", nargs="*", default=["rea-I", "rea-II", "rea-III", "rea-IV", "ours-III", "ours-IV"])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed0", type=int, default=0)
    parser.add_argument("--base", default="ours-IV-dispersed")
    parser.add_argument("--periods", type=float, nargs="*", default=[1.0, 0.5, 0.25])
    args = parser.parse_args()
    print(load())
    if args.what == "cases":
        run_cases(args.cases)
    elif args.what == "dispersed":
        aero = "tabular" if "IV" in args.base else "simplified"
        reports, marks = [], []
        for seed in range(args.seed0, args.seed0 + args.runs):
            report = report_of(fly(case_named(args.base, seed)))
            reports.append(report)
            mark = yardsticks(aero, report)
            marks.append(mark)
            print(json.dumps({"seed": seed, **report.to_json(), "yardsticks": mark,
                              "targets": targets(report, mark["basin_optimum"])}), flush=True)
        for key in ("altitude_error_m", "speed_error_m_s", "eccentricity", "inclination_error_deg",
                    "final_mass_fraction", "final_time_s", "max_q_pa", "solve_time_median_s", "solve_time_p99_s",
                    "replan_wall_median_s", "replan_wall_p99_s", "replan_cpu_median_s", "replan_cpu_p99_s",
                    "deadline_misses"):
            values = np.array([getattr(r, key) for r in reports])
            worst = values[np.argmax(np.abs(values))] if key != "final_mass_fraction" else values.min()
            print(f"{key:24s} median {np.median(values):.6g}  worst {worst:.6g}")
        for key in ("vs_basin_pct", "vs_best_pct"):
            values = np.array([m[key] for m in marks])
            print(f"mass {key:12s} median {np.median(values):+.3f} %  worst {values.min():+.3f} %")
        met = [all(targets(r, m["basin_optimum"]).values()) for r, m in zip(reports, marks)]
        print(f"runs meeting every target: {sum(met)} / {len(met)}")
        print(load())
    else:
        for period in args.periods:
            case = case_named("ours-IV")
            budget = min(case.wall_budget_s, 0.4 * period)
            case = replace(case, cycle_s=period, wall_budget_s=budget,
                           engine=replace(case.engine, latency_s=budget), name=f"ours-IV@{period}s")
            report = report_of(fly(case))
            print(f"period {period} s: " + json.dumps(report.to_json()), flush=True)
        print(load())
    return 0


if __name__ == "__main__":
    sys.exit(main())
