"""Benchmark of the LGL core (issue 3). Prints, in one run, medians of >= 5 runs:

* COPS Goddard, N = 40 LGL points (thesis N: 40 points, degree 39), one polynomial:
  build time, cold solve, warm re-solve of a receding-horizon step (full tolerance and real-time
  early exit), beside the naive rebuild-every-solve CasADi Opti baseline;
* the same with 3 x 20 and 2 x 20 segments;
* solve time against N (fitted exponent) and against the number of segments.

Timing: wall and CPU (process_time) of the IPOPT call; "call" adds our Python result extraction
(costates off, as a real-time loop runs it). The machine is shared: the load average is printed
before and after, and CPU time is the figure to trust when wall > CPU.

Run from the repository root:  OPENBLAS_NUM_THREADS=1 python bench/bench_core.py [--quick]
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from core_opti_baseline import solve_goddard_with_opti  # noqa: E402
from ps_guidance.problems import goddard_cops  # noqa: E402
from ps_guidance.solve import Solver, WarmStartOptions  # noqa: E402
from ps_guidance.transcription import Mesh, PhaseMesh, transcribe  # noqa: E402

REPEATS = 5
STEPS = 8          # receding-horizon steps for the warm figures
DT = 0.004         # horizon shift per step, sqrt(h0/g0) (as in the baseline study)


def timed(function, repeats=REPEATS):
    """Median wall and CPU seconds of ``function()`` and its last result."""
    walls, cpus, result = [], [], None
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        result = function()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return float(np.median(walls)), float(np.median(cpus)), result


def build(mesh, early_exit=False):
    problem = goddard_cops.setup()
    return Solver(transcribe(problem, mesh), warm_options=WarmStartOptions(early_exit=early_exit))


def cold_figures(solver):
    """Median wall/CPU of the whole cold solve() call and of the IPOPT call alone."""
    ipopt_walls = []

    def once():
        solution = solver.solve(costates=False)
        ipopt_walls.append(solution.solve_time_s)
        return solution

    wall, cpu, solution = timed(once)
    return {"wall": wall, "cpu": cpu, "ipopt": float(np.median(ipopt_walls)), "it": solution.iterations,
            "J": solution.objective, "ok": solution.success}


def receding_horizon(solver, repeats=REPEATS):
    """Cold plan at t = 0, then STEPS steps: t0 += DT, initial state = plan's prediction perturbed
    (v, m by 1e-3 relative noise, h by +1e-5·|noise| so it stays above h >= 1), warm-started from
    the previous plan's raw primal-dual vectors. Each step is timed ``repeats`` times."""
    rng = np.random.default_rng(7)
    solver.reset_bounds()
    plan = solver.solve(costates=False)
    walls, cpus, ipopt, iterations, deltas, cold_its, cold_walls = [], [], [], [], [], [], []
    for _ in range(STEPS):
        ascent = plan.phase("ascent")
        t0 = ascent.t0 + DT
        predicted = ascent.interpolate(t0)
        noise = rng.standard_normal(3)
        solver.fix_initial_state("ascent", {"h": predicted["h"][0] * (1 + 1e-5 * abs(noise[0])),
                                            "v": predicted["v"][0] * (1 + 1e-3 * noise[1]),
                                            "m": predicted["m"][0] * (1 + 1e-3 * noise[2])})
        solver.set_time("ascent", t0=t0)
        wall, cpu, warm = timed(lambda: solver.solve(plan, costates=False), repeats)
        cold = solver.solve(costates=False)
        walls.append(wall); cpus.append(cpu); ipopt.append(warm.solve_time_s)
        iterations.append(warm.iterations); cold_its.append(cold.iterations); cold_walls.append(cold.solve_time_s)
        deltas.append(abs(warm.objective - cold.objective))
        plan = warm if warm.success else cold
    return {"wall": np.median(walls), "cpu": np.median(cpus), "ipopt": np.median(ipopt),
            "it": np.median(iterations), "cold_it": np.median(cold_its), "cold_ipopt": np.median(cold_walls),
            "max_dJ": max(deltas)}


def opti_rebuild_figures(n_points):
    wall, cpu, result = timed(lambda: solve_goddard_with_opti(n_points))
    return {"wall": wall, "cpu": cpu, "it": result["iterations"], "J": result["objective"]}


def fit_exponent(x, y):
    slope, _ = np.polyfit(np.log(x), np.log(y), 1)
    return slope


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes in the scaling sweeps")
    args = parser.parse_args()

    print("ps_guidance core benchmark — COPS Goddard (maximise h(tf), ref 1.01283)")
    print(f"python {platform.python_version()}, casadi {ca.__version__}, numpy {np.__version__}, "
          f"{os.cpu_count()} CPUs, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"medians of {REPEATS} runs; warm = median over {STEPS} receding-horizon steps (dt = {DT}), each timed {REPEATS}x")
    print("N = LGL points per segment (thesis convention)\n")

    rows = []
    configurations = [("1 x 40", Mesh.of(ascent=PhaseMesh.uniform(40))),
                      ("2 x 20", Mesh.of(ascent=PhaseMesh.uniform(20, 2))),
                      ("3 x 20", Mesh.of(ascent=PhaseMesh.uniform(20, 3)))]
    for label, mesh in configurations:
        build_wall, build_cpu, solver = timed(lambda: build(mesh))
        cold = cold_figures(solver)
        warm = receding_horizon(solver)
        realtime_solver = build(mesh, early_exit=True)
        realtime = receding_horizon(realtime_solver)
        rows.append((label, build_wall, cold, warm, realtime))

    opti = opti_rebuild_figures(40)

    print("times in ms as wall / CPU of the whole solve() call (IPOPT + our extraction, costates off)")
    print("| mesh | build s | cold (it) | warm (it) | warm early-exit (it) | cold re-solve of the steps (it) | max dJ warm-cold | cold J |")
    print("|---|---|---|---|---|---|---|---|")
    for label, build_wall, cold, warm, realtime in rows:
        print(f"| {label} | {build_wall:.3f} | {1e3 * cold['wall']:.1f} / {1e3 * cold['cpu']:.1f} ({cold['it']}) "
              f"| {1e3 * warm['wall']:.1f} / {1e3 * warm['cpu']:.1f} ({warm['it']:.0f}) "
              f"| {1e3 * realtime['wall']:.1f} / {1e3 * realtime['cpu']:.1f} ({realtime['it']:.0f}) "
              f"| {1e3 * warm['cold_ipopt']:.1f} ({warm['cold_it']:.0f}) "
              f"| {max(warm['max_dJ'], realtime['max_dJ']):.1e} | {cold['J']:.7f} |")

    label, build_wall, cold, warm, realtime = rows[0]
    print(f"\nnaive Opti, rebuilt every solve (N = 40, same run): {1e3 * opti['wall']:.1f} ms wall, "
          f"{1e3 * opti['cpu']:.1f} ms CPU, {opti['it']} it, J = {opti['J']:.7f}")
    print("| 1 x 40, CPU ms (wall) | ours | Opti rebuild | ratio Opti/ours | target |")
    print("|---|---|---|---|---|")
    for name, ours, target in (("cold solve", cold, "<= 100"), ("warm re-solve", warm, "<= 30"),
                               ("warm early-exit", realtime, "<= 30")):
        print(f"| {name} | {1e3 * ours['cpu']:.1f} ({1e3 * ours['wall']:.1f}) | {1e3 * opti['cpu']:.1f} "
              f"({1e3 * opti['wall']:.1f}) | {opti['cpu'] / ours['cpu']:.1f}x | {target} |")
    print(f"| build s (wall) | {build_wall:.3f} | (paid in every solve) | | <= 1 |")

    sizes = [10, 20, 30, 40, 60] if args.quick else [10, 20, 30, 40, 60, 80]
    print("\nsolve time vs N (one polynomial, cold; CPU ms of the solve() call, wall in brackets; medians):")
    print("| N | build s | solve ms | it | ms/it | h(tf) |")
    print("|---|---|---|---|---|---|")
    times, per_iteration = [], []
    for n in sizes:
        build_wall, _, solver = timed(lambda: build(Mesh.of(ascent=PhaseMesh.uniform(n))), 1)
        figures = cold_figures(solver)
        times.append(figures["cpu"]); per_iteration.append(figures["cpu"] / max(figures["it"], 1))
        print(f"| {n} | {build_wall:.3f} | {1e3 * figures['cpu']:.1f} ({1e3 * figures['wall']:.1f}) | {figures['it']} | "
              f"{1e3 * per_iteration[-1]:.2f} | {figures['J']:.7f} |")
    upper = [i for i, n in enumerate(sizes) if n >= 20]
    print(f"fitted exponent, solve time ~ N^p for N in [20, {sizes[-1]}]: p = {fit_exponent(np.array(sizes)[upper], np.array(times)[upper]):.2f}; "
          f"per iteration p = {fit_exponent(np.array(sizes)[upper], np.array(per_iteration)[upper]):.2f}")

    counts = [1, 2, 4] if args.quick else [1, 2, 4, 8]
    print("\nsolve time vs segments (20 points each, cold; CPU ms, wall in brackets; medians):")
    print("| K x 20 | build s | solve ms | it | ms/it | h(tf) |")
    print("|---|---|---|---|---|---|")
    times = []
    for k in counts:
        build_wall, _, solver = timed(lambda: build(Mesh.of(ascent=PhaseMesh.uniform(20, k))), 1)
        figures = cold_figures(solver)
        times.append(figures["cpu"])
        print(f"| {k} x 20 | {build_wall:.3f} | {1e3 * figures['cpu']:.1f} ({1e3 * figures['wall']:.1f}) | {figures['it']} | "
              f"{1e3 * figures['cpu'] / max(figures['it'], 1):.2f} | {figures['J']:.7f} |")
    print(f"fitted exponent, solve time ~ K^p: p = {fit_exponent(np.array(counts), np.array(times)):.2f}")
    print(f"\nload average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
