"""Bench of the Yan (2006) scenarios (docs/yan.md). Prints medians, ratios and the machine load.

    OPENBLAS_NUM_THREADS=1 python bench/bench_yan.py [pendulum] [slew] [law] [--starts 200] [--cold-every 20]
        [--no-backward] [--no-cold] [--shift S] [--no-polish-flown] [--no-polish-retry] [--no-polish-adaptive]
        [--png FILE] [--json FILE]

* pendulum: Table 2.3 node sweep 16/24/32 — outer warm/cold re-solve and inner QP (DAQP and our active set)
  medians from the nominal closed loop, beside Yan's column; targets outer warm ≤ 20 ms, inner ≤ 2 ms (32).
* slew: Yan's 32-point free-t0 optimum; then the real-time study on the segmented NLP: ``--starts`` start
  times over one orbit, the guidance's forward warm chain, a cold multi-start at every (``--cold-every``-th)
  start (3 s CPU budget) and a backward warm chain (skip with ``--no-backward``), and the branch pool
  (``BranchPool``, stepped forward only), each judged against the best of the others (and, an extra row,
  against the best of all kinds); ``--png`` draws the slew-time curve. ``--shift`` moves the whole grid
  later by that many seconds (docs/yan.md: "bench + 14.38 s", half a step). The pool polishes its flown
  plan to tolerance (``BranchPool(polish_flown=True)``), with a second and a third attempt under other
  barrier settings when the earlier ones fail; ``--no-polish-flown`` measures the pool without the polish,
  ``--no-polish-retry`` / ``--no-polish-adaptive`` without the second / third attempt. ``--no-cold
  --no-backward`` runs only the guidance's kinds (forward chain and pool): the KKT row is then complete,
  but the envelope test has only the forward chain for reference.
  The bench prints the envelope test beside the solver's own test (KKT to tolerance) before and after that
  polish. Targets: warm ≤ 150 ms median, cold ≤ 3 s, ≥ 99 % optimal.
* law: PS control law vs Riccati (30 points), speed ratio.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace

# One BLAS thread (before numpy/CasADi load OpenBLAS). With two, MUMPS's rounding changes, and the branch
# pool's history is chaotic: measured on the bench's grid, the pool's plans differ from step 9 on and its
# optimal fraction moved 99.0 -> 98.5 % (docs/yan.md §2). ``OPENBLAS_NUM_THREADS`` set outside still wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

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


YAN_SLEW = {"cold_mean_s": 19.0, "warm_mean_s": 0.45, "cold_feasible_only": 0.011, "warm_feasible_only": 0.008,
            "warm_optimal": 0.992, "starts": 1000, "spacing_s": 5.75}


def plot_slew_times(sweep, path: str) -> None:
    """Slew time against start time for each kind of solve (Yan Figs. 3.13–3.15), a small PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.0, 3.4), dpi=90)
    styles = {"cold": ("s", "tab:gray", 16), "warm-backward": ("^", "tab:orange", 10), "warm-forward": (".", "tab:blue", 14),
              "warm-pool": ("o", "tab:green", 6)}
    for kind in sweep.kinds():
        records = sweep.by_kind(kind)
        marker, colour, size = styles.get(kind, ("x", "k", 10))
        axes.scatter([r.start_s for r in records], [r.slew_time_s for r in records], s=size, marker=marker,
                     color=colour, label=kind, alpha=0.8, linewidths=0)
    axes.plot(sweep.start_times, sweep.envelope(), color="k", linewidth=0.7, label="best of all")
    axes.set_xlabel("start time t0 (s from the ascending node)")
    axes.set_ylabel("slew time (s)")
    axes.set_title("NPSAT1 180 deg magnetic slew over one orbit (4 x 8 LGL points)", fontsize=9)
    axes.legend(fontsize=7, markerscale=1.5)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def bench_slew(starts: int, cold_every: int, backward: bool, png: str | None, yan_steps: int = 100,
               shift_s: float = 0.0, polish_flown: bool = True, polish_retry: bool = True,
               polish_adaptive: bool = True, cold: bool = True) -> dict:
    """Yan's benchmark on his 32-point NLP, then the real-time study on the segmented NLP."""
    from ps_guidance.yan.slew_study import RealTimeSlew, SlewStudy, orbit_start_times, real_time_sweep, slew_time
    study = SlewStudy(32)
    _, optimum = study.optimum()
    print(f"slew (load {load()}): 32-point free-t0 optimum {optimum['slew_time_s']:.2f} s at t0 "
          f"{optimum['start_s']:.1f} s (Yan 232.7 s at 1098.4 s), {optimum['solve_time_s']:.2f} s, "
          f"{optimum['iterations']} it; switching agreement {optimum['switching_sign_agreement_saturated']}")
    realtime = RealTimeSlew()
    cold_solution, cold_info = realtime.cold(optimum["start_s"])
    cut = cold_solution is None
    if cut:
        # the 3-s wall budget ran out on a loaded machine: the Yan-spacing chain still needs its seed, so it
        # comes from the same multi-start with iteration caps only (the sweep's seeds are capped the same way)
        cold_solution = realtime.cold(optimum["start_s"], budget_s=None)[0]
    print(f"  segmented NLP ({realtime.mesh.describe()}): build {realtime.solver.build_time_s:.2f} s; cold "
          f"multi-start at t0* {'none converged within the 3-s wall budget (load); capped-only: ' if cut else ''}"
          f"{slew_time(cold_solution):.2f} s in {cold_info['wall_s']:.2f} s ({cold_info['iterations']} it)")
    chain = yan_spacing_chain(realtime, cold_solution, optimum["start_s"], yan_steps)
    times = orbit_start_times(starts, first=optimum["start_s"] + shift_s)
    started = time.time()
    sweep = real_time_sweep(times, realtime, cold=cold, cold_every=cold_every, backward=backward,
                            pool_options={"polish_flown": polish_flown, "polish_flown_retry": polish_retry,
                                          "polish_flown_adaptive": polish_adaptive},
                            progress=lambda text: print(f"    {text} ({time.time() - started:.0f} s, load {load()})",
                                                        flush=True))
    summary = sweep.summary()
    summary["wall_s"] = time.time() - started
    summary["load_end"] = load()
    columns = [k for k in ("warm-pool", "warm-forward", "cold", "warm-backward") if k in summary]
    print(f"  sweep: {starts} start times {summary['start_spacing_s']:.2f} s apart from t0* + {shift_s:g} s, "
          f"{summary['wall_s']:.0f} s wall, load {load()}; each kind judged against the best of the other kinds "
          f"at the same t0; warm-pool flown-plan polish {'on' if polish_flown else 'off'}")
    header = f"  {'':34}{'Yan warm':>12}{'Yan cold':>12}" + "".join(f"{k:>16}" for k in columns)
    print(header)

    def row(label, yan_warm, yan_cold, key, fmt):
        cells = "".join(f"{fmt(summary[k][key]):>16}" for k in columns)
        print(f"  {label:34}{yan_warm:>12}{yan_cold:>12}{cells}")

    percent = lambda v: f"{100 * v:.1f} %"
    seconds = lambda v: f"{v:.3f} s"
    row("optimal (within 0.2 %)", f"{100 * YAN_SLEW['warm_optimal']:.1f} %", f"{100 - 1.1:.1f} %", "optimal_fraction", percent)
    row("feasible only", "0.8 %", "1.1 %", "feasible_only_fraction", percent)
    row("failed", "0 %", "0 %", "failed_fraction", percent)
    row("solve wall median", "", "", "solve_time_median_s", seconds)
    row("solve wall mean", "0.45 s", "19 s", "solve_time_mean_s", seconds)
    row("solve wall p90", "", "", "solve_time_p90_s", seconds)
    row("solve wall max", "", "", "solve_time_max_s", seconds)
    row("optimal vs best of all kinds", "", "", "envelope_fraction", percent)
    row("KKT to tol (Yan's 'optimal')", f"{100 * YAN_SLEW['warm_optimal']:.1f} %", f"{100 - 1.1:.1f} %",
        "solved_fraction", percent)
    row("CPU median", "", "", "cpu_time_median_s", seconds)
    row("CPU p90", "", "", "cpu_time_p90_s", seconds)
    row("iterations median", "", "", "iterations_median", lambda v: f"{v:.0f}")
    row("iterations p90", "", "", "iterations_p90", lambda v: f"{v:.0f}")
    print(f"  slew time over the orbit {summary['slew_time_min_s']:.1f}-{summary['slew_time_max_s']:.1f} s "
          f"(Yan about 232-450 s)")
    branch = np.asarray(sweep.branch_solve_times)
    if branch.size:
        summary["pool_branch_solve_median_s"] = float(np.median(branch))
        summary["pool_branch_solve_p90_s"] = float(np.percentile(branch, 90))
        print(f"  warm-pool: one tracking re-solve median {1e3 * np.median(branch):.0f} ms wall, p90 "
              f"{1e3 * np.percentile(branch, 90):.0f} ms over {branch.size} re-solves; the rows above are the whole step")
    if sweep.pool_steps:
        steps = sweep.pool_steps
        leader = np.array([s["leader_cpu_s"] for s in steps])
        solves = np.array([s["solves"] for s in steps])
        sources = {}
        for s in steps:
            key = (s["source"] or "none").split()[0]
            sources[key] = sources.get(key, 0) + 1
        summary["pool_leader_cpu_median_s"] = float(np.median(leader))
        summary["pool_leader_cpu_p90_s"] = float(np.percentile(leader, 90))
        summary["pool_solves_per_step_median"] = float(np.median(solves))
        summary["pool_flown_plan_source"] = sources
        summary["pool_steps"] = steps
        print(f"  warm-pool: leader re-solve (first flyable plan of a step) CPU median {1e3 * np.median(leader):.0f} ms, "
              f"p90 {1e3 * np.percentile(leader, 90):.0f} ms; {np.median(solves):.0f} solves per step (median); "
              f"flown plan from {', '.join(f'{k} {v}' for k, v in sorted(sources.items()))}")
    polish = summary.get("flown_polish")
    if polish is not None:
        pool = summary["warm-pool"]
        failed = ", ".join(f"{k} {v}" for k, v in sorted(polish["failed_statuses"].items())) or "none"
        print(f"  warm-pool, the two tests side by side: envelope (within 0.2 % of the other kinds' best) "
              f"{100 * pool['optimal_fraction']:.1f} %; KKT to tol (IPOPT SOLVED) before the flown-plan polish "
              f"{100 * polish['kkt_before_fraction']:.1f} %, after {100 * polish['kkt_after_fraction']:.1f} %")
        print(f"  warm-pool flown-plan polish: attempted at {polish['attempted']} of {polish['steps']} start times "
              f"(the others were SOLVED already), polished {polish['polished']}, failed {polish['failed']} "
              f"({failed}); CPU median {1e3 * polish['polish_cpu_median_s']:.0f} ms, p90 "
              f"{1e3 * polish['polish_cpu_p90_s']:.0f} ms, {polish['polish_iterations_median']:.0f} it median "
              f"({polish['polish_iterations_p90']:.0f} p90), {100 * polish['cpu_share']:.1f} % of the steps' CPU; "
              f"largest slew-time change {100 * polish['slew_change_max_rel']:.4f} %")
        for number, figures in polish["by_attempt"].items():
            fails = ", ".join(f"{k} {v}" for k, v in sorted(figures["failed_statuses"].items())) or "none"
            label = {1: "flown_polish_options", 2: "retry", 3: "adaptive barrier"}[number]
            print(f"    polish attempt {number} ({label}): ran "
                  f"{figures['ran']}, accepted {figures['accepted']}, failed: {fails}; CPU median "
                  f"{1e3 * figures['cpu_median_s']:.0f} ms, max {1e3 * figures['cpu_max_s']:.0f} ms, "
                  f"{figures['iterations_median']:.0f} it median")
    warm = summary["warm-forward"]
    print(f"  targets: warm median {1e3 * warm['solve_time_median_s']:.0f} ms <= 150 ms: "
          f"{warm['solve_time_median_s'] <= 0.15} (x{YAN_SLEW['warm_mean_s'] / warm['solve_time_mean_s']:.1f} "
          f"faster than Yan's mean); optimal {100 * warm['optimal_fraction']:.1f} % >= 99 %: "
          f"{warm['optimal_fraction'] >= 0.99}")
    if "warm-pool" in summary:
        pool = summary["warm-pool"]
        print(f"  branch pool: optimal {100 * pool['optimal_fraction']:.1f} % >= 99 %: {pool['optimal_fraction'] >= 0.99}; "
              f"step CPU median {1e3 * pool['cpu_time_median_s']:.0f} ms, p90 {1e3 * pool['cpu_time_p90_s']:.0f} ms "
              f"(wall median {1e3 * pool['solve_time_median_s']:.0f} ms)")
    if "cold" in summary:
        cold = summary["cold"]
        print(f"  cold median {cold['solve_time_median_s']:.2f} s <= 3 s: {cold['solve_time_median_s'] <= 3.0} "
              f"(x{YAN_SLEW['cold_mean_s'] / cold['solve_time_mean_s']:.1f} faster than Yan's mean)")
    if png:
        plot_slew_times(sweep, png)
        print(f"  slew-time curve: {png} ({os.path.getsize(png) / 1024:.0f} kB)")
    summary["records"] = [vars(r) for r in sweep.records]
    return {"optimum": optimum, "cold_at_optimum": {"slew_time_s": slew_time(cold_solution), **cold_info},
            "yan_spacing_chain": chain, "sweep": summary}


def yan_spacing_chain(realtime, seed, first: float, steps: int) -> dict:
    """Warm re-solves at Yan's 5.75 s spacing from the cold plan at t0*: solve time and iterations only
    (the sweep below judges optimality)."""
    from ps_guidance.yan.slew_study import slew_time
    previous, walls, cpus, iterations, times, failures = seed, [], [], [], [], 0
    for k in range(1, steps + 1):
        c0 = time.process_time()
        solution = realtime.warm(first + YAN_SLEW["spacing_s"] * k, previous)
        cpus.append(time.process_time() - c0)
        walls.append(solution.solve_time_s)
        iterations.append(solution.iterations)
        if solution.success:
            previous = solution
            times.append(slew_time(solution))
        else:
            failures += 1
    figures = {"steps": steps, "wall_median_s": float(np.median(walls)), "wall_p90_s": float(np.percentile(walls, 90)),
               "wall_max_s": float(np.max(walls)), "cpu_median_s": float(np.median(cpus)),
               "iterations_median": float(np.median(iterations)), "iterations_p90": float(np.percentile(iterations, 90)),
               "failed": failures, "slew_time_range_s": (float(min(times)), float(max(times))) if times else None}
    print(f"  warm chain at Yan's 5.75 s spacing, {steps} steps from t0* (load {load()}): wall median "
          f"{1e3 * figures['wall_median_s']:.0f} ms, p90 {1e3 * figures['wall_p90_s']:.0f} ms, max "
          f"{1e3 * figures['wall_max_s']:.0f} ms, CPU median {1e3 * figures['cpu_median_s']:.0f} ms, "
          f"{figures['iterations_median']:.0f} it median ({figures['iterations_p90']:.0f} p90), {failures} failed; "
          f"Yan warm mean 0.45 s; target <= 150 ms: {figures['wall_median_s'] <= 0.15}")
    return figures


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
    parser.add_argument("--cold-every", type=int, default=1, help="slew: cold multi-start at every k-th start")
    parser.add_argument("--no-backward", action="store_true", help="slew: skip the backward warm chain")
    parser.add_argument("--png", default=None, help="slew: write the slew-time curve to this PNG")
    parser.add_argument("--yan-steps", type=int, default=100, help="slew: warm steps at Yan's 5.75 s spacing")
    parser.add_argument("--shift", type=float, default=0.0, help="slew: move the start-time grid later by S s")
    parser.add_argument("--no-polish-flown", action="store_true",
                        help="slew: the branch pool without the tolerance polish of its flown plan")
    parser.add_argument("--no-polish-retry", action="store_true",
                        help="slew: the flown-plan polish without its second attempt")
    parser.add_argument("--no-polish-adaptive", action="store_true",
                        help="slew: the flown-plan polish without its third attempt (adaptive barrier)")
    parser.add_argument("--no-cold", action="store_true", help="slew: skip the cold multi-start kind")
    parser.add_argument("--json", metavar="FILE", default=None)
    args = parser.parse_args()
    out = {"load_start": load()}
    if "pendulum" in args.parts:
        out["pendulum"] = bench_pendulum()
    if "law" in args.parts:
        out["law"] = bench_law()
    if "slew" in args.parts:
        out["slew"] = bench_slew(args.starts, args.cold_every, not args.no_backward, args.png, args.yan_steps,
                                 args.shift, not args.no_polish_flown, not args.no_polish_retry,
                                 not args.no_polish_adaptive, not args.no_cold)
    out["load_end"] = load()
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(out, handle, indent=1, default=float)


if __name__ == "__main__":
    main()
